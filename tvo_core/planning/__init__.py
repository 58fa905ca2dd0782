"""Planning: exact 8-connected shortest paths, with closures and blame; points and places."""

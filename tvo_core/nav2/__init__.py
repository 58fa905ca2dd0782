"""What Nav2 reads: keepout masks, Vector Object parameters, merged maps and node parameters."""

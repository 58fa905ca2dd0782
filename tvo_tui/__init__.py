"""tvo_tui: the operator console, a Textual app over :mod:`tvo_core`."""

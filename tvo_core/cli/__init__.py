"""The tvo command line: one argparse tree; each command returns data that one place prints."""

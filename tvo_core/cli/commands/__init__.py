"""The sub-commands, one module each: register(sub) and run(args) -> Outcome."""

"""The ``tvo`` entry point: the console for no arguments or a file, the core CLI otherwise.

Textual is imported only when the console opens, so ``tvo plan`` and friends start fast.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence

SUBCOMMANDS = {"map", "plan", "check", "timeline", "export", "simulate", "reproduce", "-h", "--help"}


def main(argv: Sequence[str] | None = None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    if args and (args[0] in SUBCOMMANDS or args[0].startswith("-") and args[0] not in ("--schedule", "--at")):
        from datetime import datetime, timezone

        from tvo_core.cli import main as core_main

        # The one place the command line reads the clock; the core takes it as an argument.
        return core_main(args, now=datetime.now(timezone.utc))
    from .console_cli import main as console_main

    return console_main(args)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

"""The ``tvo`` entry point: the core's command tree with the console as its default command."""

from __future__ import annotations

import os
import sys
from collections.abc import Sequence
from datetime import datetime, timezone


def main(argv: Sequence[str] | None = None) -> int:
    from tvo_core.cli.main import main as cli_main

    from . import console_cli, web_cli

    try:
        # The one place the command line reads the clock; the core takes it as an argument.
        return cli_main(argv, now=datetime.now(timezone.utc), extra=(console_cli.register, web_cli.register))
    except BrokenPipeError:  # 'tvo timeline ... | head': the reader has what it wanted
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # no second error at exit
        return 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

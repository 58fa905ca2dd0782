"""Opening the console from the command line (filled in by the console issue)."""

from __future__ import annotations

from collections.abc import Sequence


def main(args: Sequence[str]) -> int:
    from tvo_core.cli import main as core_main

    return core_main(["--help"] if not args else list(args))

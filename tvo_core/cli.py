"""The ``tvo`` command line (everything but the console, which lives in :mod:`tvo_tui`).

Exit codes: 0 success, 1 the question has a negative answer (no path, robot did not arrive),
2 bad input. Errors are one line on stderr naming the file and the reason, never a traceback.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from collections.abc import Callable, Sequence
from datetime import datetime
from typing import Any

from .errors import NoPathError, TvoError

EXIT_OK, EXIT_NEGATIVE, EXIT_BAD_INPUT = 0, 1, 2


class UsageError(TvoError):
    """A command-line argument is malformed."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # argparse exits 2 as well; keep its wording short
        self.print_usage(sys.stderr)
        self.exit(EXIT_BAD_INPUT, f"tvo: error: {message}\n")


_FLAT_LIST = re.compile(r"\[\s+([^\[\]{}]*?)\s+\]")


def to_json(payload: dict[str, Any]) -> str:
    """Indented JSON, with lists of plain values (points, ids) kept on one line."""
    text = json.dumps(payload, indent=2)
    return _FLAT_LIST.sub(lambda m: "[" + re.sub(r",\s+", ", ", m.group(1)) + "]", text)


def _emit(args: argparse.Namespace, payload: dict[str, Any], text: Callable[[], str]) -> None:
    if getattr(args, "json", False):
        print(to_json(payload))
    else:
        print(text())


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="tvo",
        description="Transient Virtual Obstacles: close passages on a robot's map for a time window.",
        epilog="Run 'tvo' with no arguments to open the console on the bundled demo, or "
        "'tvo MAP.yaml [--schedule FILE]' / 'tvo SCHEDULE.yaml' to open your own.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    from . import commands

    commands.register(sub)
    return parser


def main(argv: Sequence[str] | None = None, *, now: "datetime | None" = None) -> int:
    """Run one command. ``now`` is the current time, passed in by the entry point: the core
    never reads the clock (it is used for warnings such as a one-off window in the past)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser()
    args = parser.parse_args(argv)
    args.now = now
    if not getattr(args, "handler", None):
        parser.print_help()
        return EXIT_OK
    try:
        return int(args.handler(args) or EXIT_OK)
    except NoPathError as exc:
        print(f"tvo: no path: {exc}", file=sys.stderr)
        return EXIT_NEGATIVE
    except TvoError as exc:
        print(f"tvo: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:
        # The reader went away (``tvo ... | head``): stop quietly, as Unix tools do.
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_OK

"""The ``tvo`` command line: one argparse tree, with the console as its default command.

Each command lives in ``commands/NAME.py`` as ``register(sub)`` and ``run(args) -> Outcome``;
:func:`main` parses, runs, and prints the outcome in one place. Exit codes: 0 success, 1 the
question has a negative answer (no path, the robot did not arrive), 2 bad input. Errors are one
line on stderr naming the file and the reason, never a traceback.

The console is registered by :mod:`tvo_tui` through ``extra``, so this package never imports
the UI: ``tvo_core`` stays usable from a script or a ROS node with no terminal at all.
"""

from __future__ import annotations

import argparse
import gc
import importlib
import os
import re
import sys
from collections.abc import Callable, Sequence
from datetime import datetime
from pathlib import Path
from typing import cast

from .. import __version__
from ..errors import NoPathError, TvoError
from .options import Parser
from .output import EXIT_BAD_INPUT, EXIT_NEGATIVE, EXIT_OK, Outcome, emit

#: The core's commands: each is the module of its name in ``.commands``, whose ``register``
#: adds it. Only the command being run is imported (``tvo --help`` imports them all): a plan
#: in a fresh process need not load the service's HTTP server.
COMMANDS = (
    "map",
    "plan",
    "check",
    "timeline",
    "agenda",
    "forecast",
    "impact",
    "export",
    "simulate",
    "crowd",
    "serve",
    "nav2",
    "reproduce",
)
DEFAULT_COMMAND = "console"
ONE_SHOT_GC_THRESHOLD = 200_000  # allocations between young collections (Python: 700)
Register = Callable[["argparse._SubParsersAction[argparse.ArgumentParser]"], None]


class _Help(argparse.Action):
    """``tvo --help``: the command list, then the default command's own options."""

    def __init__(self, option_strings: Sequence[str], dest: str = argparse.SUPPRESS, **kwargs: object) -> None:
        super().__init__(option_strings, dest, nargs=0, default=argparse.SUPPRESS, help="show this help and exit")

    def __call__(
        self,
        parser: argparse.ArgumentParser,
        namespace: argparse.Namespace,
        values: object,
        option_string: str | None = None,
    ) -> None:
        parser.print_help()
        default = getattr(parser, "default_parser", None)
        if default is not None:
            lines = default.format_help().splitlines()
            body = lines[lines.index("") :] if "" in lines else []
            usage = default.format_usage().replace(f"tvo {DEFAULT_COMMAND} ", "tvo [console] ").rstrip()
            print(f"\nthe default command, '{DEFAULT_COMMAND}':\n{usage}")
            print("\n".join(body))
        parser.exit()


def _register(name: str, sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    importlib.import_module(f"{__package__}.commands.{name}").register(sub)


def build_parser(extra: Sequence[Register] = (), only: str | None = None) -> Parser:
    """The tree: the core's commands (or ``only`` that one of them, with every name still
    known) plus those that ``extra`` registers (the console)."""
    parser = Parser(
        prog="tvo",
        description="Transient Virtual Obstacles: close passages on a robot's map for a time window.",
        epilog="With no command, tvo opens the console: 'tvo' on the bundled demo, 'tvo MAP.yaml "
        "[--schedule FILE]' or 'tvo SCHEDULE.yaml' on your own files.",
        add_help=False,
    )
    parser.add_argument("-h", "--help", action=_Help)
    parser.add_argument("--version", action="version", version=f"tvo {__version__}")
    sub = cast(
        "argparse._SubParsersAction[argparse.ArgumentParser]",
        parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser),
    )
    for register in extra or ():
        register(sub)
    for name in COMMANDS:
        if only is None or name == only:
            _register(name, sub)
    parser.command_names = frozenset(sub.choices) | frozenset(COMMANDS)
    parser.default_parser = sub.choices.get(DEFAULT_COMMAND)
    return parser


def _with_default_command(argv: list[str], names: set[str]) -> list[str]:
    """Put the console in front when no command is named: nothing, an option, or a file."""
    if not argv:
        return [DEFAULT_COMMAND]
    first = argv[0]
    if first in names or first in ("-h", "--help", "--version"):
        return argv
    if first.startswith("-") or _looks_like_file(first):
        return [DEFAULT_COMMAND, *argv]
    return argv  # argparse says "invalid choice"; main turns that into "unknown command"


_POINT_FLAGS = ("--start", "--goal")
_NEGATIVE_POINT = re.compile(r"^-[0-9.][^,]*,")


def _join_negative_points(argv: list[str]) -> list[str]:
    """``--start -1.5m,2m`` as ``--start=-1.5m,2m``: argparse would take the value for an option."""
    out: list[str] = []
    i = 0
    while i < len(argv):
        if argv[i] in _POINT_FLAGS and i + 1 < len(argv) and _NEGATIVE_POINT.match(argv[i + 1]):
            out.append(f"{argv[i]}={argv[i + 1]}")
            i += 2
        else:
            out.append(argv[i])
            i += 1
    return out


def _looks_like_file(word: str) -> bool:
    return os.sep in word or Path(word).suffix.lower() in (".yaml", ".yml", ".pgm", ".png") or Path(word).exists()


def main(argv: Sequence[str] | None = None, *, now: datetime | None = None, extra: Sequence[Register] = ()) -> int:
    """Run one command. ``now`` is the current time, passed in by the entry point: the core
    never reads the clock (it is used for warnings such as a one-off window in the past)."""
    names = set(COMMANDS) | set(build_parser(extra, only="").command_names)
    args_list = _with_default_command(list(sys.argv[1:] if argv is None else argv), names)
    word = args_list[0] if args_list else ""
    parser = build_parser(extra, only=word if word in names else None)  # --help, a typo: all of them
    if args_list and not args_list[0].startswith("-") and args_list[0] not in names:
        listed = ", ".join(sorted(names))
        print(
            f"tvo: error: unknown command {args_list[0]!r} (commands: {listed}; "
            "or give a map or schedule file to open the console)",
            file=sys.stderr,
        )
        return EXIT_BAD_INPUT
    args = parser.parse_args(_join_negative_points(args_list))
    args.now = now
    if not getattr(args, "long_running", False):
        # A one-shot command builds many small objects and little cyclic garbage (a year's
        # timeline is tens of thousands of intervals): collect less often, as mypy does, instead
        # of spending a good part of the run there (benchmarks/bench_tricks.py measures what it
        # buys). The console and the service keep Python's default.
        gc.set_threshold(ONE_SHOT_GC_THRESHOLD, *gc.get_threshold()[1:])
    run: Callable[[argparse.Namespace], Outcome] | None = getattr(args, "run", None)
    if run is None:
        parser.print_help()
        return EXIT_OK
    try:
        return emit(run(args), as_json=bool(getattr(args, "json", False)))
    except NoPathError as exc:
        print(f"tvo: no path: {exc}", file=sys.stderr)
        return EXIT_NEGATIVE
    except TvoError as exc:
        print(f"tvo: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except BrokenPipeError:  # before OSError, its base class, which would catch it first
        # The reader went away (``tvo ... | head``): stop quietly, as Unix tools do.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_OK
    except OSError as exc:  # a file or folder the system refused: say which and why, no traceback
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"tvo: error: {where}{exc.strerror or exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        return 130

"""``tvo web``: the same console in a web browser, for operators who do not live in terminals.

textual-serve runs one console per browser tab (``tvo console ...`` with Textual's web driver)
and serves it as a page; loopback only unless ``--host`` says otherwise, because the console
edits schedule files with the rights of whoever runs it.
"""

from __future__ import annotations

import argparse
import shlex
import sys

from tvo_core.cli.options import add_nav2, add_robot
from tvo_core.cli.output import EXIT_OK, Outcome
from tvo_core.errors import TvoError, UsageError

LOOPBACK = ("127.0.0.1", "localhost", "::1")


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    web = sub.add_parser("web", help="the console in a web browser (textual-serve)")
    web.add_argument("file", nargs="?", help="a map YAML or a schedule YAML (default: the bundled demo)")
    web.add_argument("--schedule", metavar="FILE", help="with a map: the schedule to edit (created on save)")
    web.add_argument("--at", metavar="TIME", help="start each console's clock here, paused (default: now, running)")
    web.add_argument("--host", default="127.0.0.1", help="address to listen on (default 127.0.0.1: this machine only)")
    web.add_argument("--port", type=int, default=8000, help="port (default 8000)")
    add_robot(web)
    add_nav2(web)
    web.set_defaults(run=run, long_running=True)


def console_command(options: argparse.Namespace) -> str:
    """The command line each browser tab's console runs: this Python, the same options."""
    argv = [sys.executable, "-m", "tvo_tui.launcher", "console"]
    if options.file:
        argv.append(options.file)
    for flag, value in (
        ("--schedule", options.schedule),
        ("--at", options.at),
        ("--robot", options.robot),
        ("--nav2", options.nav2),
    ):
        if value:
            argv += [flag, value]
    return shlex.join(argv)


def run(options: argparse.Namespace) -> Outcome:
    if not 0 < options.port < 65536:
        raise UsageError(f"--port {options.port}: give a port from 1 to 65535")
    try:
        from textual_serve.server import Server
    except ImportError as exc:  # pragma: no cover - a dependency, installed with tvo
        raise TvoError(f"tvo web needs textual-serve: {exc}") from None
    from .console_cli import build_app

    build_app(options)  # every tab would open these files: a bad one is said here, not in a page that never loads
    if options.host not in LOOPBACK:
        print(f"tvo web: serving on {options.host}: anyone who can reach it can edit the schedule", file=sys.stderr)
    Server(console_command(options), host=options.host, port=options.port, title="tvo").serve()
    return Outcome(code=EXIT_OK)

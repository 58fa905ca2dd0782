"""The console as the default command of ``tvo``: ``tvo``, ``tvo MAP.yaml [--schedule F]``, ``tvo F``.

Registered into the core's one command tree by :mod:`tvo_tui.launcher`. Textual is imported
only when the console really opens, so ``tvo plan`` and friends start fast.
"""

from __future__ import annotations

import argparse
from datetime import datetime, timezone
from pathlib import Path
from typing import TYPE_CHECKING

from tvo_core.cli.options import add_nav2, add_robot
from tvo_core.cli.output import EXIT_OK, Outcome
from tvo_core.errors import TvoError

if TYPE_CHECKING:
    from .app import TvoApp


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    console = sub.add_parser("console", help="open the operator console (the default command)")
    console.add_argument("file", nargs="?", help="a map YAML or a schedule YAML (default: the bundled demo)")
    console.add_argument("--schedule", metavar="FILE", help="with a map: the schedule to edit (created on save)")
    console.add_argument(
        "--at", metavar="TIME", help="start the clock here, paused: ISO or HH:MM today (default: now, running)"
    )
    console.add_argument(
        "--timezone",
        metavar="ZONE",
        help="for a new schedule: the IANA zone its times are in (default: this machine's, else UTC)",
    )
    add_robot(console)
    add_nav2(console)
    console.set_defaults(run=run, long_running=True)


def local_zone() -> str:
    """This machine's IANA zone name (``TZ``, else where /etc/localtime points), else UTC."""
    import os

    from tvo_core.errors import TimeFormatError
    from tvo_core.schedules.timeparse import zone

    candidates = [os.environ.get("TZ", "").lstrip(":")]
    try:
        target = os.path.realpath("/etc/localtime")
        if "zoneinfo/" in target:
            candidates.append(target.split("zoneinfo/", 1)[1])
    except OSError:
        pass
    for name in candidates:
        try:
            if name:
                zone(name)
                return name
        except TimeFormatError:
            continue
    return "UTC"


def run(options: argparse.Namespace) -> Outcome:
    build_app(options).run()
    return Outcome(code=EXIT_OK)


def build_app(options: argparse.Namespace) -> TvoApp:
    """The console the options ask for, its files read and checked (TvoError names what is
    wrong); ``tvo web`` builds one first, so a bad file is said before a page is served."""
    from tvo_core.data import demo_schedule
    from tvo_core.schedules.checking import declared
    from tvo_core.schedules.timeparse import UTC, parse_when

    now: datetime = options.now or datetime.now(timezone.utc)  # the clock starts here unless --at says otherwise
    demo = options.file is None and options.schedule is None
    new_schedule = None
    schedule: Path | str | None = None
    map_path = None
    if demo:
        schedule = demo_schedule()
    elif options.file is not None:
        path = Path(options.file)
        if not path.exists():
            raise TvoError(f"{path}: file not found")
        if declared(path).is_map:
            map_path = path
            schedule = options.schedule
            if schedule is not None and not Path(schedule).exists():
                new_schedule = Path(schedule)  # opened empty; ctrl+s creates it
                schedule = None
        else:
            schedule = path
    else:
        schedule = options.schedule
    timezone_name = None
    asked_zone = getattr(options, "timezone", None)  # tvo web has no --timezone
    if map_path is not None and schedule is None:  # a new schedule: in the operator's zone
        from tvo_core.schedules.timeparse import zone

        timezone_name = asked_zone or local_zone()
        zone(timezone_name)  # a bad --timezone is refused here, with the name
    elif asked_zone:
        raise TvoError("--timezone is for a new schedule; an existing one keeps its 'timezone:'")
    running = options.at is None
    if options.at:
        from tvo_core.schedules.checking import check_schedule

        found, _ = check_schedule(schedule) if schedule else (None, [])
        now = parse_when(options.at, found.tz if found else UTC, now)
    from .app import make_app

    app = make_app(
        schedule=schedule,
        map_path=map_path,
        now=now,
        running=running,
        demo=demo,
        robot=options.robot,
        new_schedule=new_schedule,
        timezone_name=timezone_name or "UTC",
        nav2=options.nav2,
    )
    return app

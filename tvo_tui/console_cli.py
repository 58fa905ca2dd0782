"""Opening the console from the command line: ``tvo``, ``tvo MAP.yaml [--schedule F]``, ``tvo F``."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from datetime import datetime, timezone
from pathlib import Path

from tvo_core.errors import TvoError


def _is_map_yaml(path: Path) -> bool:
    import yaml

    try:
        doc = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, yaml.YAMLError):
        return False
    return isinstance(doc, dict) and "image" in doc and "resolution" in doc


def main(args: Sequence[str]) -> int:
    parser = argparse.ArgumentParser(prog="tvo", description="Open the tvo console.",
                                     epilog="Other commands: tvo map info | plan | check | timeline | export | simulate | reproduce (tvo --help)")
    parser.add_argument("file", nargs="?", help="a map YAML or a schedule YAML (default: the bundled demo)")
    parser.add_argument("--schedule", metavar="FILE", help="with a map: the schedule to edit (created on save)")
    parser.add_argument("--at", metavar="ISO", help="start the clock at this time instead of now (paused)")
    parser.add_argument("--robot", default="turtlebot", choices=["p3dx", "turtlebot"])
    options = parser.parse_args(list(args))

    from tvo_core.data import demo_schedule
    from tvo_core.timeparse import UTC, parse_instant

    now = datetime.now(timezone.utc)  # the console's clock starts here, unless --at says otherwise
    demo = options.file is None and options.schedule is None
    new_schedule = None
    try:
        schedule = map_path = None
        if demo:
            schedule = demo_schedule()
        elif options.file is not None:
            path = Path(options.file)
            if not path.exists():
                raise TvoError(f"{path}: file not found")
            if _is_map_yaml(path):
                map_path = path
                schedule = options.schedule
                if schedule is not None and not Path(schedule).exists():
                    new_schedule = Path(schedule)  # opened empty; ctrl+s creates it
                    schedule = None
            else:
                schedule = path
        else:
            schedule = options.schedule
        running = options.at is None
        if options.at:
            from tvo_core.schedule_file import check_schedule

            found, _ = check_schedule(schedule) if schedule else (None, [])
            now = parse_instant(options.at, found.tz if found else UTC)
        from .app import make_app

        app = make_app(schedule=schedule, map_path=map_path, now=now, running=running, demo=demo, robot=options.robot,
                       new_schedule=new_schedule)
    except TvoError as exc:
        print(f"tvo: error: {exc}", file=sys.stderr)
        return 2
    app.run()
    return 0

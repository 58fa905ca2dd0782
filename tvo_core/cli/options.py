"""Arguments that several commands share, defined once."""

from __future__ import annotations

import argparse
import math
import sys
from datetime import datetime, tzinfo
from typing import TYPE_CHECKING

from ..errors import UsageError
from ..robot.model import PRESETS
from .output import EXIT_BAD_INPUT

if TYPE_CHECKING:
    from ..maps.grid import OccupancyGrid
    from ..maps.nav2_rules import Rules

DEFAULT_ROBOT = "turtlebot"


class Parser(argparse.ArgumentParser):
    """argparse with tvo's exit code for bad input and a short error line."""

    #: Set on the top-level parser by ``build_parser``: the commands, and the default one's parser.
    command_names: frozenset[str] = frozenset()
    default_parser: argparse.ArgumentParser | None = None

    def error(self, message: str) -> None:  # type: ignore[override]
        self.print_usage(sys.stderr)
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


def add_robot(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--robot", default=DEFAULT_ROBOT, choices=sorted(PRESETS), help=f"the robot preset (default {DEFAULT_ROBOT})"
    )


def planning_radius(args: argparse.Namespace) -> tuple[float, str]:
    """The body every planning command plans for, and its words: ``--radius M`` (0: a point, as
    the paper plans), else ``--robot``, else the default robot, as the console and ``tvo
    simulate`` do: one default everywhere."""
    radius = getattr(args, "radius", None)
    if radius is not None:
        if not (math.isfinite(radius) and radius >= 0):
            raise UsageError(f"--radius must be a number of metres, zero or more, got {radius}")
        return radius, "a point" if radius == 0 else f"a disc of {radius:g} m"
    robot = PRESETS[getattr(args, "robot", None) or DEFAULT_ROBOT]
    return robot.planning_radius, f"{robot.name}, r {robot.radius:.3f} m + 1 cm"


def top_speed(args: argparse.Namespace) -> float:
    """The top speed routes are timed at (m/s): ``--robot``'s, else the default robot's (with
    ``--radius`` too: a disc has no speed of its own)."""
    return PRESETS[getattr(args, "robot", None) or DEFAULT_ROBOT].max_speed


BODY_HELP = (
    f"plan for this robot's body: its radius plus a 1 cm margin (default {DEFAULT_ROBOT}, as the console and "
    "simulate do)"
)
RADIUS_HELP = "plan for a disc of M metres instead (0: a point, as the paper plans)"


def add_body(parser: argparse.ArgumentParser, *, prefix: str = "") -> None:
    """``--robot R`` or ``--radius M``, one or the other: the body :func:`planning_radius` reads."""
    body = parser.add_mutually_exclusive_group()
    body.add_argument("--robot", choices=sorted(PRESETS), help=f"{prefix}{BODY_HELP}")
    body.add_argument("--radius", type=float, metavar="M", help=f"{prefix}{RADIUS_HELP}")


def output_prefix(text: str, flag: str = "-o") -> str:
    """``PREFIX`` for ``PREFIX.yaml`` and its image: refused when it names a folder."""
    import os

    if not text or text.endswith(("/", os.sep)) or os.path.isdir(text):
        raise UsageError(
            f"{flag} {text}: that is a folder; give a file prefix such as {text.rstrip('/') or '.'}/keepout"
        )
    return text


TIME_HELP = "ISO (2026-12-14T12:00) or HH:MM today, in the schedule's zone"


def when(text: str | None, tz: tzinfo, now: datetime | None) -> datetime:
    """``--at`` and friends: ISO, or ``HH:MM`` on today's date, in the schedule's zone; none
    given means now (the time the command line was started), to the second, in that zone."""
    from ..schedules.timeparse import parse_when
    from .clocks import WallClock

    reference = now or WallClock().now()  # the launcher passes the time it was started
    return reference.astimezone(tz).replace(microsecond=0) if text is None else parse_when(text, tz, reference)


def span(t_from: str | None, t_to: str | None, tz: tzinfo, now: datetime | None) -> tuple[datetime, datetime]:
    """``--from``/``--to``: from now by default, for 24 hours by default. A bare ``HH:MM`` for
    ``--to`` is read on ``--from``'s day, and on the next day when that would not be after it
    (``--from 22:00 --to 02:00`` is four hours)."""
    from datetime import timedelta

    from ..errors import UsageError

    t0 = when(t_from, tz, now)
    if t_to is None:
        return t0, t0 + timedelta(hours=24)
    t1 = when(t_to, tz, t0)
    if t1 <= t0 and ":" in t_to and "T" not in t_to and len(t_to.strip()) <= 5:
        t1 = when(t_to, tz, t0 + timedelta(days=1))
    if t1 <= t0:
        raise UsageError(f"--to {t_to} is not after --from {t_from or 'now'}")
    return t0, t1


def add_json(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", action="store_true", help="print JSON")


def add_nav2(parser: argparse.ArgumentParser) -> None:
    from ..maps.nav2_rules import RELEASES, RULES

    parser.add_argument(
        "--nav2",
        choices=RULES,
        help="read the map by the rules of the Nav2 the robots run: "
        + "; ".join(f"{r}: {RELEASES[r]}" for r in RULES)
        + " (default: the schedule's nav2:, else current)",
    )


SITE_HELP = "the map; or a schedule, whose 'map:' is used (then no --schedule)"


def add_site(parser: argparse.ArgumentParser, *, schedule_help: str = "the schedule whose closures apply") -> None:
    """The site as ``MAP.yaml --schedule FILE`` or, when the schedule names its map, ``SCHEDULE.yaml``."""
    parser.add_argument("map", metavar="MAP_OR_SCHEDULE.yaml", help=SITE_HELP)
    parser.add_argument("--schedule", metavar="FILE", help=schedule_help)


def site_files(args: argparse.Namespace, *, need_schedule: bool) -> None:
    """Settle ``args.map`` and ``args.schedule`` from :func:`add_site`'s arguments: a schedule
    given where the map goes brings its map (a broken one says what is wrong with it)."""
    from ..schedules.checking import declared

    if args.schedule is None:
        said = declared(args.map)
        if said.is_schedule:
            if said.map_path is None:
                raise UsageError(f"{args.map} names no map: give MAP.yaml --schedule {args.map}")
            args.map, args.schedule = str(said.map_path), args.map
    if need_schedule and args.schedule is None:
        raise UsageError(f"a schedule is needed: give SCHEDULE.yaml, or {args.map} --schedule FILE")


def site_map(map_path: object, args: argparse.Namespace, schedule_path: object = None) -> OccupancyGrid:
    """Load the site's map by the Nav2 rules in force: ``--nav2``, else the schedule's ``nav2:``,
    else the current rules."""
    from ..maps.mapio import load_map

    return load_map(str(map_path), rules=map_rules(args, schedule_path))


def map_rules(args: argparse.Namespace, schedule_path: object = None) -> Rules:
    from ..maps.nav2_rules import in_force

    chosen = getattr(args, "nav2", None)
    if chosen is None and schedule_path is not None:
        from ..schedules.checking import declared

        chosen = declared(str(schedule_path)).nav2
    return in_force(chosen)


GROW_HELP = (
    "grow the closures in the keepout mask and vector objects by a robot's body, so that a Nav2 robot keeps "
    "all of it out and not just its centre (Nav2's filters run after inflation): a preset ("
    + ", ".join(sorted(PRESETS))
    + ": its radius plus the 1 cm margin tvo plans with) or M metres (default: as drawn)"
)


def add_grow(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--grow", metavar="ROBOT|M", help=GROW_HELP)


def grow_metres(text: str | None) -> float:
    """``--grow``: a robot preset's planning radius, or metres (``0.3`` or ``0.3m``)."""
    import math

    if text is None:
        return 0.0
    if text in PRESETS:
        return PRESETS[text].planning_radius
    number = text.strip().removesuffix("m")
    try:
        metres = float(number)
    except ValueError:
        metres = math.nan
    if not (math.isfinite(metres) and 0 <= metres <= 100):
        raise UsageError(
            f"--grow {text!r}: expected a robot ({', '.join(sorted(PRESETS))}) or metres from 0 to 100, e.g. 0.3"
        )
    return metres

"""``tvo timeline``: which closures apply when, over a span of time."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

from ...errors import TvoError, UsageError
from ...schedules.checking import Declared, declared, load_schedule
from ...schedules.timeline import timeline
from ...schedules.timeparse import iso
from ..options import TIME_HELP, add_json, span
from ..output import Outcome

if TYPE_CHECKING:
    from datetime import datetime

    from ...maps.grid import OccupancyGrid
    from ...schedules.schedule import Schedule


def declared_grid(said: Declared) -> OccupancyGrid | None:
    """The schedule's own map, which polygon corners in metres need; None when it names none or it
    cannot be loaded (a timeline of rects needs no map, and says nothing of one)."""
    if said.map_path is None:
        return None
    from ...maps.mapio import load_map  # only where a map is named
    from ...maps.nav2_rules import in_force

    try:
        return load_map(said.map_path, rules=in_force(said.nav2))
    except TvoError:
        return None


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    tl = sub.add_parser("timeline", help="which closures apply when, over a span of time")
    tl.add_argument("schedule", metavar="FILE")
    tl.add_argument("--from", dest="t_from", metavar="TIME", help=f"{TIME_HELP} (default: now)")
    tl.add_argument("--to", dest="t_to", metavar="TIME", help="as --from (default: 24 hours after --from)")
    tl.add_argument(
        "--format",
        choices=("text", "ics"),
        default="text",
        help="ics: the closures as an iCalendar file to subscribe to",
    )
    tl.add_argument(
        "-o", "--output", metavar="FILE", help="with --format ics: write the calendar there (else to stdout)"
    )
    add_json(tl)
    tl.set_defaults(run=run)


def run(args: argparse.Namespace) -> Outcome:
    said = declared(args.schedule)
    schedule = load_schedule(args.schedule, grid=declared_grid(said), now=args.now, parsed=said.parsed)
    t0, t1 = span(args.t_from, args.t_to, schedule.tz, args.now)
    if args.format == "ics":
        return _calendar(args, schedule, t0, t1)
    if args.output:
        raise UsageError("-o goes with --format ics (a timeline is printed)")
    segments = timeline(schedule.closures, t0, t1, schedule.tz)
    # Each boundary ends one interval and starts the next: written once, used twice.
    stamps = [iso(s.start, schedule.tz) for s in segments] + [iso(segments[-1].end, schedule.tz)] if segments else []
    payload = {
        "timezone": schedule.timezone,
        "intervals": [{"start": stamps[i], "end": stamps[i + 1], "active": s.active} for i, s in enumerate(segments)],
    }

    def text() -> str:
        lines = [f"{args.schedule} ({schedule.timezone})"]
        for i, s in enumerate(segments):
            lines.append(f"  {stamps[i]}  {stamps[i + 1]}  {', '.join(s.active) or '-'}")
        return "\n".join(lines)

    return Outcome(payload, text)


def _calendar(args: argparse.Namespace, schedule: Schedule, t0: datetime, t1: datetime) -> Outcome:
    """``--format ics``: every occurrence over the span as an event (to ``-o FILE``, or stdout)."""
    from ...safe_write import atomic_write
    from ...schedules.calendar_out import closures_calendar
    from ..clocks import WallClock

    stamp = args.now or WallClock().now()
    data = closures_calendar(schedule.closures, t0, t1, schedule.tz, str(args.schedule), stamp)
    events = data.count(b"BEGIN:VEVENT")
    payload = {"events": events, "output": args.output, "from": iso(t0, schedule.tz), "to": iso(t1, schedule.tz)}
    if args.output:
        atomic_write(args.output, data, check=False, backup=False)
        return Outcome(payload, lambda: f"wrote {events} event(s) to {args.output}")
    return Outcome(payload, lambda: data.decode("utf-8").rstrip("\r\n"))

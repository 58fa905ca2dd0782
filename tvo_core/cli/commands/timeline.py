"""``tvo timeline``: which closures apply when, over a span of time."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

from ...errors import TvoError
from ...schedules.checking import Declared, declared, load_schedule
from ...schedules.timeline import timeline
from ...schedules.timeparse import iso
from ..options import TIME_HELP, add_json, span
from ..output import Outcome

if TYPE_CHECKING:
    from ...maps.grid import OccupancyGrid


def _declared_grid(said: Declared) -> OccupancyGrid | None:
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
    add_json(tl)
    tl.set_defaults(run=run)


def run(args: argparse.Namespace) -> Outcome:
    said = declared(args.schedule)
    schedule = load_schedule(args.schedule, grid=_declared_grid(said), now=args.now, parsed=said.parsed)
    t0, t1 = span(args.t_from, args.t_to, schedule.tz, args.now)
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

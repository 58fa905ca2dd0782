"""``tvo timeline``: which closures apply when, over a span of time."""

from __future__ import annotations

import argparse

from ...errors import UsageError
from ...schedules.schedule_file import load_schedule
from ...schedules.timeline import timeline
from ...schedules.timeparse import iso, parse_instant
from ..options import add_json
from ..output import Outcome


def register(sub: argparse._SubParsersAction) -> None:
    tl = sub.add_parser("timeline", help="which closures apply when, over a span of time")
    tl.add_argument("schedule", metavar="FILE")
    tl.add_argument("--from", dest="t_from", required=True, metavar="ISO")
    tl.add_argument("--to", dest="t_to", required=True, metavar="ISO")
    add_json(tl)
    tl.set_defaults(run=run)


def run(args: argparse.Namespace) -> Outcome:
    schedule = load_schedule(args.schedule, now=args.now)
    t0 = parse_instant(args.t_from, schedule.tz)
    t1 = parse_instant(args.t_to, schedule.tz)
    if t1 <= t0:
        raise UsageError(f"--to {args.t_to} is not after --from {args.t_from}")
    segments = timeline(schedule.closures, t0, t1, schedule.tz)
    payload = {
        "timezone": schedule.timezone,
        "intervals": [
            {"start": iso(s.start, schedule.tz), "end": iso(s.end, schedule.tz), "active": list(s.active)}
            for s in segments
        ],
    }

    def text() -> str:
        lines = [f"{args.schedule} ({schedule.timezone})"]
        for s in segments:
            lines.append(f"  {iso(s.start, schedule.tz)}  {iso(s.end, schedule.tz)}  {', '.join(s.active) or '-'}")
        return "\n".join(lines)

    return Outcome(payload, text)

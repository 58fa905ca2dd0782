"""``tvo timeline``: which closures apply when, over a span of time."""

from __future__ import annotations

import argparse

from ...schedules.schedule_file import load_schedule
from ...schedules.timeline import timeline
from ...schedules.timeparse import iso
from ..options import TIME_HELP, add_json, span
from ..output import Outcome


def register(sub: argparse._SubParsersAction) -> None:
    tl = sub.add_parser("timeline", help="which closures apply when, over a span of time")
    tl.add_argument("schedule", metavar="FILE")
    tl.add_argument("--from", dest="t_from", metavar="TIME", help=f"{TIME_HELP} (default: now)")
    tl.add_argument("--to", dest="t_to", metavar="TIME", help="as --from (default: 24 hours after --from)")
    add_json(tl)
    tl.set_defaults(run=run)


def run(args: argparse.Namespace) -> Outcome:
    schedule = load_schedule(args.schedule, now=args.now)
    t0, t1 = span(args.t_from, args.t_to, schedule.tz, args.now)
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

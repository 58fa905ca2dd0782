"""``tvo agenda``: day by day, what closes when (a week from today by default)."""

from __future__ import annotations

import argparse

from ...errors import UsageError
from ...schedules.agenda import MAX_AGENDA_DAYS, agenda, agenda_lines
from ...schedules.checking import declared, load_schedule
from ...schedules.timeparse import iso
from ..options import TIME_HELP, add_json, when
from ..output import Outcome
from .timeline import declared_grid


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    ag = sub.add_parser("agenda", help="day by day, what closes when (7 days from today)")
    ag.add_argument("schedule", metavar="FILE")
    ag.add_argument("--from", dest="t_from", metavar="TIME", help=f"{TIME_HELP}: its day first (default: today)")
    ag.add_argument("--days", default="7", metavar="N", help=f"days shown (default 7, at most {MAX_AGENDA_DAYS})")
    add_json(ag)
    ag.set_defaults(run=run)


def run(args: argparse.Namespace) -> Outcome:
    try:
        days = int(args.days)
    except ValueError:
        days = 0
    if not 1 <= days <= MAX_AGENDA_DAYS:
        raise UsageError(f"--days {args.days}: give a whole number of days from 1 to {MAX_AGENDA_DAYS}")
    said = declared(args.schedule)
    schedule = load_schedule(args.schedule, grid=declared_grid(said), now=args.now, parsed=said.parsed)
    tz = schedule.tz
    first = when(args.t_from, tz, args.now).astimezone(tz).date()
    found = agenda(schedule.closures, first, days, tz)
    payload = {
        "timezone": schedule.timezone,
        "days": [
            {
                "date": d.day.isoformat(),
                "closures": [
                    {
                        "id": e.closure_id,
                        "label": e.label,
                        "start": iso(e.start, tz),
                        "end": iso(e.end, tz),
                        "from_day_before": e.from_day_before,
                        "into_next_day": e.into_next_day,
                    }
                    for e in d.entries
                ],
            }
            for d in found
        ],
    }
    return Outcome(payload, lambda: "\n".join([f"{args.schedule} ({schedule.timezone})", *agenda_lines(found)]))

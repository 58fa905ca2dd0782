"""``tvo forecast``: the route between two points over a span of time, stretch by stretch."""

from __future__ import annotations

import argparse
import time
from typing import Any

from ...errors import UsageError
from ...planning.points import parse_point
from ...schedules.timeparse import iso
from ..options import TIME_HELP, add_body, add_json, add_nav2, span, top_speed
from ..output import Outcome
from .impact import site
from .plan import POINT_HELP


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:

    fc = sub.add_parser("forecast", help="the route between two points over a span of time, stretch by stretch")
    fc.add_argument("schedule", metavar="FILE")
    fc.add_argument("--map", metavar="MAP.yaml", help="the map (default: the one the schedule names)")
    fc.add_argument("--start", required=True, help=POINT_HELP)
    fc.add_argument("--goal", required=True, help="as --start")
    fc.add_argument("--from", dest="t_from", metavar="TIME", help=f"{TIME_HELP} (default: now)")
    fc.add_argument("--to", dest="t_to", metavar="TIME", help="as --from (default: 24 hours after --from)")
    add_body(fc)
    add_nav2(fc)
    add_json(fc)
    fc.set_defaults(run=run)


def run(args: argparse.Namespace) -> Outcome:
    from ...planning.footprint import BodyGrid
    from ...planning.forecast import forecast
    from ...planning.slow_zones import Pace

    schedule, grid, radius_m = site(args)
    t0, t1 = span(args.t_from, args.t_to, schedule.tz, args.now)
    places = schedule.place_cells()
    start = parse_point(args.start, grid, places, "--start")
    goal = parse_point(args.goal, grid, places, "--goal")
    if start == goal:
        raise UsageError("--start and --goal are the same cell")
    began = time.perf_counter()
    body = BodyGrid(grid, radius_m)
    pace = Pace(top_speed(args), grid.resolution)
    stretches = forecast(
        body.base(), schedule.closures, start, goal, t0, t1, schedule.tz, grow=body.radius_cells, pace=pace
    )
    slow = any(c.limit is not None for c in schedule.closures)
    elapsed_ms = (time.perf_counter() - began) * 1000
    res = grid.resolution
    rows: list[dict[str, Any]] = [
        {
            "start": iso(s.start, schedule.tz),
            "end": iso(s.end, schedule.tz),
            "active": list(s.active),
            "length": None if s.length is None else round(s.length, 3),
            "length_m": None if s.length is None else round(s.length * res, 3),
            "time_s": None if s.time_s is None else round(s.time_s, 3),
            "reachable": s.length is not None,
            "blocking": list(s.blocking),
        }
        for s in stretches
    ]
    payload = {
        "timezone": schedule.timezone,
        "start": list(start),
        "goal": list(goal),
        "radius_m": radius_m,
        "stretches": rows,
        "searches": sum(s.searched for s in stretches),
        "plan_ms": round(elapsed_ms, 1),
    }

    def text() -> str:
        lines = [f"{start} to {goal}, radius {radius_m:.3f} m ({schedule.timezone})"]
        for r in rows:
            closed = ", ".join(r["active"]) or "nothing closed"
            if r["reachable"]:
                what = f"{r['length']:.1f} px ({r['length_m']:.1f} m)"
                if slow:  # the time, where slow zones make it more than the length says
                    what += f" {r['time_s']:.1f} s"
            else:
                what = f"no route (blocked by {', '.join(r['blocking']) or 'the map'})"
            lines.append(f"  {r['start']}  {r['end']}  {what}  [{closed}]")
        return "\n".join(lines)

    return Outcome(payload, text)

"""``tvo plan``: the shortest path between two points, optionally on a schedule at a time."""

from __future__ import annotations

import argparse
from typing import Any

from ...errors import UsageError
from ...maps.mapio import load_map
from ...planning.points import parse_point
from ..options import add_json
from ..output import Outcome

POINT_HELP = "X,Y in pixels, Xm,Ym in world metres (write --start=-1m,2m for negatives), or a place name"


def register(sub: argparse._SubParsersAction) -> None:
    plan = sub.add_parser("plan", help="shortest path between two points, optionally at a time")
    plan.add_argument("map", metavar="MAP.yaml")
    plan.add_argument("--start", required=True, help=POINT_HELP)
    plan.add_argument("--goal", required=True, help="as --start")
    plan.add_argument("--radius", type=float, default=0.0, metavar="M", help="inflate obstacles by M metres")
    plan.add_argument("--allow-unknown", action="store_true", help="let the path cross unknown cells")
    plan.add_argument("--schedule", metavar="FILE", help="apply the closures of this schedule")
    plan.add_argument("--at", metavar="ISO", help="the time to plan at (with --schedule)")
    add_json(plan)
    plan.set_defaults(run=run)


def run(args: argparse.Namespace) -> Outcome:
    from ...planning.planner import blocked_for, explain_endpoint, plan

    if args.radius < 0:
        raise UsageError(f"--radius must not be negative, got {args.radius}")
    if args.at and not args.schedule:
        raise UsageError("--at needs --schedule")
    grid = load_map(args.map)
    places: dict[str, tuple[int, int]] = {}
    schedule = None
    if args.schedule:
        from ...schedules.schedule_file import load_schedule

        schedule = load_schedule(args.schedule, map_size=(grid.width, grid.height))
        places = schedule.place_cells()
    start = parse_point(args.start, grid, places, "--start")
    goal = parse_point(args.goal, grid, places, "--goal")
    base = blocked_for(grid, radius_m=args.radius, allow_unknown=args.allow_unknown)
    explain_endpoint(grid, base, start, "start", allow_unknown=args.allow_unknown)
    explain_endpoint(grid, base, goal, "goal", allow_unknown=args.allow_unknown)
    payload: dict[str, Any] = {}
    if schedule is not None:
        from ...planning.with_closures import plan_at
        from ...schedules.timeparse import parse_instant

        if not args.at:
            raise UsageError("--schedule needs --at ISO (the time to plan at)")
        at = parse_instant(args.at, schedule.tz)
        result = plan_at(base, schedule.closures, at, start, goal, schedule.tz)
        path = result.path
        payload["at"] = at.isoformat()
        payload["active"] = list(result.active)
    else:
        path = plan(base, start, goal)
    payload.update(
        {
            "length": path.length,
            "length_m": path.length * grid.resolution,
            "cells": len(path.cells),
            "expanded": path.expanded,
            "elapsed_ms": round(path.elapsed_ms, 3),
            "path": path.as_list(),
        }
    )

    def text() -> str:
        lines = [
            f"path from {start} to {goal}: {path.length:.1f} cells, "
            f"{path.length * grid.resolution:.2f} m, {len(path.cells)} cells on the path",
            f"  expanded {path.expanded:,} cells in {path.elapsed_ms:.1f} ms",
        ]
        if "active" in payload:
            active = ", ".join(payload["active"]) or "none"
            lines.insert(0, f"at {payload['at']}: active closures: {active}")
        return "\n".join(lines)

    return Outcome(payload, text)

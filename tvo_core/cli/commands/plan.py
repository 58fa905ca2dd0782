"""``tvo plan``: the shortest path between two points, optionally on a schedule at a time."""

from __future__ import annotations

import argparse
import time
from dataclasses import replace
from typing import Any

from ...errors import UsageError
from ...planning.points import parse_point
from ..options import (
    TIME_HELP,
    add_body,
    add_json,
    add_nav2,
    add_site,
    planning_radius,
    site_files,
    site_map,
    top_speed,
    when,
)
from ..output import Outcome

POINT_HELP = "X,Y in pixels, Xm,Ym in world metres (write --start=-1m,2m for negatives), or a place name"


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    plan = sub.add_parser("plan", help="shortest path between two points, optionally at a time")
    add_site(plan, schedule_help="apply the closures of this schedule")
    plan.add_argument("--start", required=True, help=POINT_HELP)
    plan.add_argument("--goal", required=True, help="as --start")
    add_body(plan)
    plan.add_argument("--allow-unknown", action="store_true", help="let the path cross unknown cells")
    plan.add_argument("--at", metavar="TIME", help=f"with --schedule: the time to plan at, {TIME_HELP} (default: now)")
    add_nav2(plan)
    add_json(plan)
    plan.set_defaults(run=run)


def run(args: argparse.Namespace) -> Outcome:
    from ...planning.planner import blocked_for, explain_endpoint, plan

    radius_m, body_words = planning_radius(args)
    site_files(args, need_schedule=False)
    if args.at and not args.schedule:
        raise UsageError("--at needs a schedule: give SCHEDULE.yaml, or MAP.yaml --schedule FILE")
    grid = site_map(args.map, args, args.schedule)
    places: dict[str, tuple[int, int]] = {}
    schedule = None
    if args.schedule:
        from ...schedules.checking import load_schedule

        schedule = load_schedule(args.schedule, grid=grid)
        places = schedule.place_cells()
    start = parse_point(args.start, grid, places, "--start")
    goal = parse_point(args.goal, grid, places, "--goal")
    began = time.perf_counter()  # plan_ms: all planning work once the map is loaded
    base = blocked_for(grid, radius_m=radius_m, allow_unknown=args.allow_unknown)
    grow = radius_m / grid.resolution
    explain_endpoint(grid, base, start, "start", allow_unknown=args.allow_unknown)
    explain_endpoint(grid, base, goal, "goal", allow_unknown=args.allow_unknown)
    payload: dict[str, Any] = {}
    gaps: list[Any] = []
    if schedule is not None:
        from ...planning.gaps import gaps_used
        from ...planning.slow_zones import Pace
        from ...planning.with_closures import keepouts, plan_at

        at = when(args.at, schedule.tz, args.now)
        pace = Pace(top_speed(args), grid.resolution)
        result = plan_at(base, schedule.closures, at, start, goal, schedule.tz, grow=grow, pace=pace)
        path = result.path
        payload["at"] = at.isoformat()
        payload["active"] = list(result.active)
        on = keepouts(c for c in schedule.closures if c.id in result.active)
        slow = [c for c in schedule.closures if c.id in result.active and c.limit is not None]
        payload["slow_zones"] = [{"id": c.id, "limit": c.limit.text()} for c in slow if c.limit is not None]
        walls = base if radius_m == 0 and not args.allow_unknown else grid.blocked()
        gaps = gaps_used(walls, on, path.cells, grid.resolution)
        payload["gaps"] = [
            {"closure": g.closure, "side": g.side, "width_m": round(g.width_m, 3), "sealed": g.sealed.as_list()}
            for g in gaps
        ]
    else:
        path = plan(base, start, goal)
    if path.time_s is None:
        from ...planning.slow_zones import Pace, travel_time

        path = replace(path, time_s=travel_time(path.cells, None, Pace(top_speed(args), grid.resolution)))
    plan_ms = (time.perf_counter() - began) * 1000
    payload.update(
        {
            "length": path.length,
            "length_m": path.length * grid.resolution,
            "time_s": round(path.time_s or 0.0, 3),
            "top_speed_mps": top_speed(args),
            "cells": len(path.cells),
            "expanded": path.expanded,
            "elapsed_ms": round(path.elapsed_ms, 3),
            "plan_ms": round(plan_ms, 3),
            "radius_m": radius_m,
            "body": body_words,
            "path": path.as_list(),
        }
    )

    def text() -> str:
        lines = [
            f"path from {start} to {goal} for {body_words}: {path.length:.1f} cells, "
            f"{path.length * grid.resolution:.2f} m, {len(path.cells)} cells on the path",
            f"  expanded {path.expanded:,} cells in {path.elapsed_ms:.1f} ms",
        ]
        zones = payload.get("slow_zones")
        if zones:
            limits = ", ".join(f"{z['id']} {z['limit']}" for z in zones)
            lines.insert(
                1, f"  least time through slow zones {limits}: {path.time_s:.1f} s at up to {top_speed(args):g} m/s"
            )
        if "active" in payload:
            active = ", ".join(payload["active"]) or "none"
            lines.insert(0, f"at {payload['at']}: active closures: {active}")
        return "\n".join(lines)

    notes = tuple(f"tvo: warning: {g}" for g in gaps) if schedule is not None else ()
    return Outcome(payload, text, notes=notes)

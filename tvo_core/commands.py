"""The sub-commands of ``tvo``: each parses its arguments and calls into the core."""

from __future__ import annotations

import argparse
import time
from typing import Any

from . import cli
from .errors import TvoError
from .mapio import load_map
from .points import parse_point


def register(sub: argparse._SubParsersAction) -> None:
    map_cmd = sub.add_parser("map", help="inspect maps")
    map_sub = map_cmd.add_subparsers(dest="map_command", metavar="ACTION", parser_class=cli._Parser)
    info = map_sub.add_parser("info", help="size, resolution, origin and cell counts of a map")
    info.add_argument("map", metavar="MAP.yaml")
    info.add_argument("--json", action="store_true", help="print JSON")
    info.set_defaults(handler=cmd_map_info)

    plan = sub.add_parser("plan", help="shortest path between two points, optionally at a time")
    plan.add_argument("map", metavar="MAP.yaml")
    plan.add_argument("--start", required=True, help="X,Y in pixels, Xm,Ym in world metres (write --start=-1m,2m for negatives), or a place name")
    plan.add_argument("--goal", required=True, help="as --start")
    plan.add_argument("--radius", type=float, default=0.0, metavar="M", help="inflate obstacles by M metres")
    plan.add_argument("--allow-unknown", action="store_true", help="let the path cross unknown cells")
    plan.add_argument("--schedule", metavar="FILE", help="apply the closures of this schedule")
    plan.add_argument("--at", metavar="ISO", help="the time to plan at (with --schedule)")
    plan.add_argument("--json", action="store_true", help="print JSON")
    plan.set_defaults(handler=cmd_plan)


def cmd_map_info(args: argparse.Namespace) -> int:
    grid = load_map(args.map)
    counts = grid.counts()
    payload: dict[str, Any] = {
        "width": grid.width,
        "height": grid.height,
        "resolution": grid.resolution,
        "origin": list(grid.origin),
        "free": counts["free"],
        "occupied": counts["occupied"],
        "unknown": counts["unknown"],
    }
    if counts["partial"]:
        payload["partial"] = counts["partial"]

    def text() -> str:
        w_m, h_m = grid.width * grid.resolution, grid.height * grid.resolution
        lines = [
            f"{args.map}",
            f"  size        {grid.width} x {grid.height} pixels ({w_m:.2f} x {h_m:.2f} m)",
            f"  resolution  {grid.resolution} m/pixel",
            f"  origin      x {grid.origin[0]}, y {grid.origin[1]}, yaw {grid.origin[2]}",
            f"  free        {counts['free']:,}",
            f"  occupied    {counts['occupied']:,}",
            f"  unknown     {counts['unknown']:,}",
        ]
        if counts["partial"]:
            lines.append(f"  1..99       {counts['partial']:,} (traversable)")
        return "\n".join(lines)

    cli._emit(args, payload, text)
    return cli.EXIT_OK


def cmd_plan(args: argparse.Namespace) -> int:
    from .planner import blocked_for, explain_endpoint, plan

    if args.radius < 0:
        raise cli.UsageError(f"--radius must not be negative, got {args.radius}")
    if args.at and not args.schedule:
        raise cli.UsageError("--at needs --schedule")
    grid = load_map(args.map)
    places: dict[str, tuple[int, int]] = {}
    schedule = None
    if args.schedule:
        from .schedule_file import load_schedule

        schedule = load_schedule(args.schedule)
        places = schedule.place_cells()
    start = parse_point(args.start, grid, places, "--start")
    goal = parse_point(args.goal, grid, places, "--goal")
    base = blocked_for(grid, radius_m=args.radius, allow_unknown=args.allow_unknown)
    explain_endpoint(grid, base, start, "start", allow_unknown=args.allow_unknown)
    explain_endpoint(grid, base, goal, "goal", allow_unknown=args.allow_unknown)
    payload: dict[str, Any] = {}
    if schedule is not None:
        from .closures import plan_at
        from .timeparse import parse_instant

        at = parse_instant(args.at, schedule.tz) if args.at else None
        if at is None:
            raise cli.UsageError("--schedule needs --at ISO (the time to plan at)")
        result = plan_at(base, schedule.closures, at, start, goal)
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

    cli._emit(args, payload, text)
    return cli.EXIT_OK


def _now_ms() -> float:  # pragma: no cover - tiny helper for timings
    return time.perf_counter() * 1000.0


__all__ = ["register", "TvoError"]

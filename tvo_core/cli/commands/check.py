"""``tvo check``: every problem in a schedule file, each with its file and line."""

from __future__ import annotations

import argparse
from datetime import datetime
from pathlib import Path

from ...errors import Problem, TvoError, UsageError
from ...maps.geometry import Rect
from ...maps.grid import OccupancyGrid
from ...maps.mapio import load_map
from ...maps.nav2_rules import Rules, in_force
from ...schedules.checking import check_schedule, declared
from ...schedules.closure import Closure
from ...schedules.schedule import Schedule
from ..clocks import WallClock
from ..options import add_body, add_json, add_nav2, planning_radius
from ..output import EXIT_BAD_INPUT, EXIT_OK, Outcome


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    check = sub.add_parser("check", help="validate a schedule file (every problem, with its line)")
    check.add_argument("schedule", metavar="FILE")
    check.add_argument("--map", metavar="MAP.yaml", help="check rects against this map (default: the file's map)")
    check.add_argument(
        "--impact",
        action="store_true",
        help="also warn, at each closure's line, what it does to the routes between the places over the next 24 h",
    )
    add_body(check, prefix="with --impact: ")
    add_nav2(check)
    add_json(check)
    check.set_defaults(run=run)


def schedule_and_map(
    schedule_path: str, map_path: str | None, now: datetime | None, rules: Rules | None = None
) -> tuple[Schedule | None, OccupancyGrid | None, list[Problem]]:
    """Load the map the user named (or the schedule's own), by the Nav2 rules asked for (or the
    schedule's own, or the current ones), and check the schedule against it."""
    grid = None
    problems = []
    said = declared(schedule_path)
    if map_path is None:
        map_path = str(said.map_path) if said.map_path is not None else None
    if map_path is not None:
        try:
            grid = load_map(map_path, rules=in_force(rules, said.nav2))
        except TvoError as exc:
            problems.append(Problem(str(Path(schedule_path)), None, f"its map cannot be loaded: {exc}"))
    schedule, found = check_schedule(schedule_path, grid=grid, now=now, parsed=said.parsed)
    return schedule, grid, problems + found


def _area(closure: Closure, grid: OccupancyGrid | None) -> dict[str, object]:
    """What a closure covers, by the coverage rule (cells whose centres are inside)."""
    kind = "rect" if isinstance(closure.shape, Rect) else "polygon"
    out: dict[str, object] = {"id": closure.id, "shape": kind, "cells": closure.shape.area}
    if grid is not None:
        out["area_m2"] = round(closure.shape.area * grid.resolution**2, 4)
    return out


def impact_problems(schedule: Schedule, grid: OccupancyGrid, radius_m: float, now: datetime) -> list[Problem]:
    """What the closures do to the site over the next 24 hours, as warnings at their lines."""
    from datetime import timedelta

    from ...planning.footprint import BodyGrid
    from ...planning.impact import SiteImpact
    from .impact import findings_by_closure, stretch_json

    impact = SiteImpact.for_body(BodyGrid(grid, radius_m), schedule.places, schedule.closures)
    lines = {c.id: c.line for c in schedule.closures}
    seen: set[tuple[int | None, str]] = set()
    out = []
    for stretch in impact.over(now, now + timedelta(hours=24), schedule.tz):
        if not stretch.findings:
            continue
        when = f"{stretch.start.astimezone(schedule.tz):%H:%M}-{stretch.end.astimezone(schedule.tz):%H:%M}"
        segment = stretch_json(stretch, grid.resolution, schedule.tz)
        for text, about in findings_by_closure(segment):
            for cid in about:
                others = [o for o in stretch.active if o != cid]
                message = f"{when}: {text}" + (f" (with {', '.join(others)} closed too)" if others else "")
                if (lines[cid], message) not in seen:
                    seen.add((lines[cid], message))
                    out.append(Problem(str(schedule.path), lines[cid], f"closure {cid!r}: {message}", "warning"))
    return out


def run(args: argparse.Namespace) -> Outcome:
    schedule, grid, problems = schedule_and_map(args.schedule, args.map, args.now, args.nav2)
    if args.impact and schedule is not None and not any(p.severity == "error" for p in problems):
        if grid is None:
            raise UsageError(f"--impact needs the map: {args.schedule} names none, give --map MAP.yaml")
        radius_m, _ = planning_radius(args)
        now = args.now or WallClock().now()
        problems = problems + impact_problems(schedule, grid, radius_m, now)
    errors = [p for p in problems if p.severity == "error"]
    payload = {
        "valid": not errors,
        "closures": len(schedule.closures) if schedule else 0,
        "areas": [_area(c, grid) for c in schedule.closures] if schedule else [],
        "problems": [{"file": p.path, "line": p.line, "severity": p.severity, "message": p.message} for p in problems],
    }
    notes = tuple(str(p) for p in problems)
    if errors or schedule is None:
        return Outcome(payload, None, EXIT_BAD_INPUT, notes + (f"{args.schedule}: {len(errors)} error(s)",))
    checked = f", checked against {grid.width} x {grid.height} map" if grid is not None else ""
    summary = f"{args.schedule}: ok, {len(schedule.closures)} closure(s){checked}"
    return Outcome(payload, lambda: summary, EXIT_OK, notes)

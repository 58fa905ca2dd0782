"""``tvo check``: every problem in a schedule file, each with its file and line."""

from __future__ import annotations

import argparse
from datetime import datetime
from pathlib import Path

from ...errors import Problem, TvoError
from ...maps.geometry import Rect
from ...maps.grid import OccupancyGrid
from ...maps.mapio import load_map
from ...schedules.closure import Closure
from ...schedules.schedule_file import Schedule, check_schedule, declared_map
from ..options import add_json
from ..output import EXIT_BAD_INPUT, EXIT_OK, Outcome


def register(sub: argparse._SubParsersAction) -> None:
    check = sub.add_parser("check", help="validate a schedule file (every problem, with its line)")
    check.add_argument("schedule", metavar="FILE")
    check.add_argument("--map", metavar="MAP.yaml", help="check rects against this map (default: the file's map)")
    add_json(check)
    check.set_defaults(run=run)


def schedule_and_map(
    schedule_path: str, map_path: str | None, now: datetime | None
) -> tuple[Schedule | None, OccupancyGrid | None, list[Problem]]:
    """Load the map the user named (or the schedule's own) and check the schedule against it."""
    grid = None
    problems = []
    if map_path is None:
        declared = declared_map(schedule_path)
        map_path = str(declared) if declared is not None else None
    if map_path is not None:
        try:
            grid = load_map(map_path)
        except TvoError as exc:
            problems.append(Problem(str(Path(schedule_path)), None, f"its map cannot be loaded: {exc}"))
    schedule, found = check_schedule(schedule_path, grid=grid, now=now)
    return schedule, grid, problems + found


def _area(closure: Closure, grid: OccupancyGrid | None) -> dict[str, object]:
    """What a closure covers, by the coverage rule (cells whose centres are inside)."""
    kind = "rect" if isinstance(closure.shape, Rect) else "polygon"
    out: dict[str, object] = {"id": closure.id, "shape": kind, "cells": closure.shape.area}
    if grid is not None:
        out["area_m2"] = round(closure.shape.area * grid.resolution**2, 4)
    return out


def run(args: argparse.Namespace) -> Outcome:
    schedule, grid, problems = schedule_and_map(args.schedule, args.map, args.now)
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

"""The sub-commands of ``tvo``: each parses its arguments and calls into the core."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from . import cli
from .errors import Problem, TvoError
from .mapio import load_map
from .points import parse_point


def register(sub: argparse._SubParsersAction) -> None:
    map_cmd = sub.add_parser("map", help="inspect maps")
    map_sub = map_cmd.add_subparsers(dest="map_command", metavar="ACTION", parser_class=cli._Parser)
    info = map_sub.add_parser("info", help="size, resolution, origin and cell counts of a map")
    info.add_argument("map", metavar="MAP.yaml")
    info.add_argument("--json", action="store_true", help="print JSON")
    info.set_defaults(handler=cmd_map_info)

    build = map_sub.add_parser("build", help="map a site in simulation: drive the waypoints, scan, write a map")
    build.add_argument("map", metavar="MAP.yaml", help="the ground truth the simulated laser sees")
    build.add_argument("--waypoints", nargs="+", required=True, metavar="X,Y", help="two or more points to drive through")
    build.add_argument("-o", "--output", required=True, metavar="PREFIX", help="writes PREFIX.yaml and PREFIX.pgm")
    build.add_argument("--robot", default="turtlebot", choices=["p3dx", "turtlebot"])
    build.add_argument("--seed", type=int, default=0, help="sensor noise seed (default 0)")
    build.add_argument("--json", action="store_true", help="print JSON")
    build.set_defaults(handler=cmd_map_build)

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

    check = sub.add_parser("check", help="validate a schedule file (every problem, with its line)")
    check.add_argument("schedule", metavar="FILE")
    check.add_argument("--map", metavar="MAP.yaml", help="check rects against this map (default: the file's map)")
    check.add_argument("--json", action="store_true", help="print JSON")
    check.set_defaults(handler=cmd_check)

    tl = sub.add_parser("timeline", help="which closures apply when, over a span of time")
    tl.add_argument("schedule", metavar="FILE")
    tl.add_argument("--from", dest="t_from", required=True, metavar="ISO")
    tl.add_argument("--to", dest="t_to", required=True, metavar="ISO")
    tl.add_argument("--json", action="store_true", help="print JSON")
    tl.set_defaults(handler=cmd_timeline)

    export = sub.add_parser("export", help="write a Nav2 keepout mask (or the merged map) for an instant")
    export.add_argument("map", metavar="MAP.yaml")
    export.add_argument("--schedule", required=True, metavar="FILE")
    export.add_argument("--at", required=True, metavar="ISO")
    export.add_argument("-o", "--output", required=True, metavar="PREFIX", help="writes PREFIX.yaml and PREFIX.pgm")
    export.add_argument("--effective", action="store_true",
                        help="write the merged map (map_server) instead of a keepout mask")
    export.add_argument("--json", action="store_true", help="print JSON")
    export.set_defaults(handler=cmd_export)

    sim = sub.add_parser("simulate", help="drive a simulated robot from start to goal on the schedule")
    sim.add_argument("map", metavar="MAP.yaml")
    sim.add_argument("--schedule", required=True, metavar="FILE")
    sim.add_argument("--at", required=True, metavar="ISO", help="departure time")
    sim.add_argument("--start", required=True, help="X,Y pixels, Xm,Ym metres, or a place name")
    sim.add_argument("--goal", required=True, help="as --start")
    sim.add_argument("--robot", default="turtlebot", choices=["p3dx", "turtlebot"])
    sim.add_argument("--rate", type=float, default=20.0, metavar="HZ", help="control rate (default 20)")
    sim.add_argument("--json", action="store_true", help="print JSON")
    sim.add_argument("--trace", action="store_true", help="with --json: every control step's pose")
    sim.set_defaults(handler=cmd_simulate)

    repro = sub.add_parser("reproduce", help="recompute the paper's two experiments from the shipped files")
    repro.add_argument("--json", action="store_true", help="print JSON")
    repro.set_defaults(handler=cmd_reproduce)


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

        schedule = load_schedule(args.schedule, map_size=(grid.width, grid.height))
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

    cli._emit(args, payload, text)
    return cli.EXIT_OK



def _schedule_and_map(schedule_path: str, map_path: str | None, now):
    """Load the map the user named (or the schedule's own) and check the schedule against it."""
    from pathlib import Path

    from .schedule_file import check_schedule, declared_map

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
    size = (grid.width, grid.height) if grid is not None else None
    schedule, found = check_schedule(schedule_path, map_size=size, now=now)
    return schedule, grid, problems + found


def cmd_check(args: argparse.Namespace) -> int:
    schedule, grid, problems = _schedule_and_map(args.schedule, args.map, args.now)
    errors = [p for p in problems if p.severity == "error"]
    payload = {
        "valid": not errors,
        "closures": len(schedule.closures) if schedule else 0,
        "problems": [
            {"file": p.path, "line": p.line, "severity": p.severity, "message": p.message} for p in problems
        ],
    }
    if args.json:
        print(cli.to_json(payload))
    else:
        for problem in problems:
            print(problem, file=sys.stderr)
        if not errors and schedule is not None:
            checked = f", checked against {grid.width} x {grid.height} map" if grid is not None else ""
            print(f"{args.schedule}: ok, {len(schedule.closures)} closure(s){checked}")
        else:
            print(f"{args.schedule}: {len(errors)} error(s)", file=sys.stderr)
    return cli.EXIT_OK if not errors else cli.EXIT_BAD_INPUT


def cmd_timeline(args: argparse.Namespace) -> int:
    from .closures import timeline
    from .schedule_file import load_schedule
    from .timeparse import iso, parse_instant

    schedule = load_schedule(args.schedule, now=args.now)
    t0 = parse_instant(args.t_from, schedule.tz)
    t1 = parse_instant(args.t_to, schedule.tz)
    if t1 <= t0:
        raise cli.UsageError(f"--to {args.t_to} is not after --from {args.t_from}")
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

    cli._emit(args, payload, text)
    return cli.EXIT_OK


def cmd_export(args: argparse.Namespace) -> int:
    from .export import export_at
    from .schedule_file import load_schedule
    from .timeparse import parse_instant

    grid = load_map(args.map)
    schedule = load_schedule(args.schedule, map_size=(grid.width, grid.height), now=args.now)
    at = parse_instant(args.at, schedule.tz)
    meta, image, ids = export_at(grid, schedule.closures, at, schedule.tz, args.output, effective=args.effective)
    payload = {"yaml": str(meta), "image": str(image), "at": at.isoformat(), "active": list(ids),
               "kind": "effective" if args.effective else "keepout"}

    def text() -> str:
        kind = "merged map" if args.effective else "keepout mask"
        return f"wrote {kind} {meta} and {image} (active at {at.isoformat()}: {', '.join(ids) or 'none'})"

    cli._emit(args, payload, text)
    return cli.EXIT_OK


def cmd_reproduce(args: argparse.Namespace) -> int:
    from .paper import reproduce

    result = reproduce()
    e1, e2 = result["experiment1"], result["experiment2"]

    def text() -> str:
        paper = e2["paper"]
        arrow = " -> ".join
        def row(name: str, ours: dict, theirs: dict) -> str:
            return (f"  {name:<10}{arrow(theirs['nodes']):<31}{theirs['length']:>7}    "
                    f"{arrow(ours['nodes']):<31}{ours['length']:>8.1f}")

        change = (e2["with"]["length"] / e2["without"]["length"] - 1) * 100
        rows = [
            "Experiment 2: the building, cafeteria passage closed 11:30-13:30 (the paper's Table 1)",
            f"  {'':<10}{'paper: path':<31}{'length':>7}    {'tvo: path':<31}{'length':>8}",
            row("without", e2["without"], paper["without"]),
            row("with", e2["with"], paper["with"]),
            f"  {'ratio':<10}{'':<31}{paper['ratio']:>7.4f}    {'':<31}{e2['ratio']:>8.4f}  (detour +{change:.1f} %)",
            "",
            f"Experiment 1: the lab, obstacle {e1['t5']['active'][0] if e1['t5']['active'] else ''} placed at "
            f"{e1['placed']} for 20 min; start {tuple(e1['start'])}, goal {tuple(e1['goal'])}",
            f"  t = 5 min   {arrow(e1['t5']['nodes']):<22} {e1['t5']['length']:7.1f}  active: {', '.join(e1['t5']['active']) or 'none'}",
            f"  t = 25 min  {arrow(e1['t25']['nodes']):<22} {e1['t25']['length']:7.1f}  active: {', '.join(e1['t25']['active']) or 'none'}",
        ]
        return "\n".join(rows)

    cli._emit(args, result, text)
    return cli.EXIT_OK


def cmd_simulate(args: argparse.Namespace) -> int:
    from .robot import PRESETS
    from .schedule_file import load_schedule
    from .simulate import simulate
    from .timeparse import iso, parse_instant

    if not (1.0 <= args.rate <= 1000.0):
        raise cli.UsageError(f"--rate must be between 1 and 1000 Hz, got {args.rate}")
    grid = load_map(args.map)
    schedule = load_schedule(args.schedule, map_size=(grid.width, grid.height), now=args.now)
    places = schedule.place_cells()
    start = parse_point(args.start, grid, places, "--start")
    goal = parse_point(args.goal, grid, places, "--goal")
    depart = parse_instant(args.at, schedule.tz)
    robot = PRESETS[args.robot]
    events, trace = [], []
    last = None
    replans = 0
    for frame in simulate(grid, schedule.closures, schedule.tz, depart, start, goal, robot, rate_hz=args.rate):
        last = frame
        for event in frame.events:
            events.append({"t_s": round(event.t_s, 3), "kind": event.kind, "detail": event.detail})
            if event.kind == "replan":
                replans += 1
        if args.trace:
            trace.append([round(frame.t_s, 3), round(frame.x, 4), round(frame.y, 4), round(frame.theta, 5)])
    arrived = last is not None and last.status == "arrived"
    payload = {
        "arrived": arrived,
        "arrival": iso(last.at, schedule.tz) if arrived else None,
        "duration_s": round(last.t_s, 3),
        "distance_m": round(last.distance_m, 3),
        "replans": replans,
        "robot": args.robot,
        "events": events,
    }
    if args.trace:
        payload["trace"] = trace

    def text() -> str:
        head = (f"arrived at {payload['arrival']} after {last.t_s:.1f} s" if arrived
                else f"did not arrive ({last.status}) after {last.t_s:.1f} s")
        lines = [f"{robot.name}: {head}, {last.distance_m:.1f} m driven, {replans} replan(s)"]
        for event in events:
            lines.append(f"  {event['t_s']:9.1f} s  {event['kind']:<9} {event['detail']}")
        return "\n".join(lines)

    cli._emit(args, payload, text)
    return cli.EXIT_OK if arrived else cli.EXIT_NEGATIVE


def cmd_map_build(args: argparse.Namespace) -> int:
    from .mapio import save_map
    from .robot import PRESETS
    from .survey import agreement, survey

    truth = load_map(args.map)
    waypoints = [parse_point(w, truth, {}, "--waypoints") for w in args.waypoints]
    if len(waypoints) < 2:
        raise cli.UsageError("--waypoints needs at least two points")
    result = survey(truth, waypoints, PRESETS[args.robot], seed=args.seed)
    meta, image = save_map(result.built, args.output)
    counts = result.built.counts()
    payload = {
        "yaml": str(meta), "image": str(image), "scans": result.scans, "distance_m": round(result.distance_m, 3),
        "free": counts["free"], "occupied": counts["occupied"], "unknown": counts["unknown"],
        "agreement": round(agreement(result.built, truth), 4),
    }

    def text() -> str:
        return (f"wrote {meta} and {image}: {result.scans} scans over {result.distance_m:.1f} m; "
                f"{counts['free']:,} free, {counts['occupied']:,} occupied, {counts['unknown']:,} unknown; "
                f"agrees with the ground truth on {payload['agreement'] * 100:.1f} % of the cells it knows")

    cli._emit(args, payload, text)
    return cli.EXIT_OK

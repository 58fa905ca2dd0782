"""``tvo simulate``: drive a simulated robot from start to goal on the schedule."""

from __future__ import annotations

import argparse
from typing import Any

from ...errors import UsageError
from ...planning.points import parse_point
from ...robot.model import PRESETS
from ...schedules.checking import load_schedule
from ...schedules.timeparse import iso
from ..options import TIME_HELP, add_json, add_nav2, add_robot, add_site, site_files, site_map, when
from ..output import EXIT_NEGATIVE, EXIT_OK, Outcome


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    sim = sub.add_parser("simulate", help="drive a simulated robot from start to goal on the schedule")
    add_site(sim)
    sim.add_argument("--at", metavar="TIME", help=f"departure: {TIME_HELP} (default: now)")
    sim.add_argument("--start", required=True, help="X,Y pixels, Xm,Ym metres, or a place name")
    sim.add_argument("--goal", required=True, help="as --start")
    add_robot(sim)
    sim.add_argument("--rate", type=float, default=20.0, metavar="HZ", help="control rate (default 20)")
    add_nav2(sim)
    add_json(sim)
    sim.add_argument(
        "--trace",
        action="store_true",
        help="with --json: every control step's pose, and whether the robot is escaping a closure",
    )
    sim.set_defaults(run=run)


def run(args: argparse.Namespace) -> Outcome:
    from ...robot.simulate import Frame, simulate  # numba: loaded when a simulation is asked for

    if not (1.0 <= args.rate <= 1000.0):
        raise UsageError(f"--rate must be between 1 and 1000 Hz, got {args.rate}")
    site_files(args, need_schedule=True)
    grid = site_map(args.map, args, args.schedule)
    schedule = load_schedule(args.schedule, grid=grid, now=args.now)
    places = schedule.place_cells()
    start = parse_point(args.start, grid, places, "--start")
    goal = parse_point(args.goal, grid, places, "--goal")
    depart = when(args.at, schedule.tz, args.now)
    robot = PRESETS[args.robot]
    events: list[dict[str, Any]] = []
    planned: float | None = None
    trace: list[list[float]] = []
    last: Frame | None = None
    replans = 0
    for frame in simulate(grid, schedule.closures, schedule.tz, depart, start, goal, robot, rate_hz=args.rate):
        last = frame
        if planned is None:
            from ...planning.planner import path_length

            planned = path_length(frame.path)
        for event in frame.events:
            events.append({"t_s": round(event.t_s, 3), "kind": event.kind, "detail": event.detail})
            if event.kind == "replan":
                replans += 1
        if args.trace:
            trace.append(
                [round(frame.t_s, 3), round(frame.x, 4), round(frame.y, 4), round(frame.theta, 5), frame.escaping]
            )
    assert last is not None  # simulate always yields the departure frame
    end = last
    arrived = end.status == "arrived"
    payload: dict[str, Any] = {
        "arrived": arrived,
        "arrival": iso(end.at, schedule.tz) if arrived else None,
        "duration_s": round(end.t_s, 3),
        "distance_m": round(end.distance_m, 3),
        "replans": replans,
        "planned_length": planned,
        "preset": args.robot,
        "robot": robot.as_json(),
        "events": events,
    }
    if args.trace:
        payload["trace"] = trace

    def text() -> str:
        head = (
            f"arrived at {payload['arrival']} after {end.t_s:.1f} s"
            if arrived
            else f"did not arrive ({end.status}) after {end.t_s:.1f} s"
        )
        lines = [f"{robot.name}: {head}, {end.distance_m:.1f} m driven, {replans} replan(s)"]
        for event in events:
            lines.append(f"  {event['t_s']:9.1f} s  {event['kind']:<9} {event['detail']}")
        return "\n".join(lines)

    return Outcome(payload, text, EXIT_OK if arrived else EXIT_NEGATIVE)

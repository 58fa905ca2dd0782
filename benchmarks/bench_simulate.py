"""Simulation speed: the lunch route (about 2450 cells) at a 20 Hz control rate, to the end.

    python benchmarks/bench_simulate.py

The console animates at 30 frames a second; to leave it most of a core, simulating the whole
mission must take well under its real duration. Peer in the same run: the same mission with a
control rate of 100 Hz, and the planner alone.
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from benchmarks._common import ROOT, best_of, table, write_json_if_asked  # noqa: E402
from tvo_core.maps.mapio import load_map  # noqa: E402
from tvo_core.planning.planner import plan  # noqa: E402
from tvo_core.robot.model import PRESETS  # noqa: E402
from tvo_core.robot.simulate import simulate  # noqa: E402
from tvo_core.schedules.checking import load_schedule  # noqa: E402
from tvo_core.schedules.timeparse import parse_instant  # noqa: E402


def run(schedule, grid, at, robot, rate):
    last = None
    steps = 0
    for frame in simulate(
        grid,
        schedule.closures,
        schedule.tz,
        parse_instant(at, schedule.tz),
        schedule.places["S"],
        schedule.places["G"],
        PRESETS[robot],
        rate_hz=rate,
    ):
        last = frame
        steps += 1
    return last, steps


def main() -> None:
    schedule = load_schedule(ROOT / "schedules" / "lunch.yaml")
    grid = load_map(schedule.map_path)
    run(schedule, grid, "2026-12-14T12:00", "turtlebot", 20)  # warm the kernels
    rows = []
    for label, at, robot, rate in (
        ("lunch detour, TurtleBot, 20 Hz", "2026-12-14T12:00", "turtlebot", 20),
        ("lunch detour, P3-DX, 20 Hz", "2026-12-14T12:00", "p3dx", 20),
        ("closure starts on the way (replan), 20 Hz", "2026-12-14T11:29", "turtlebot", 20),
        ("lunch detour, TurtleBot, 100 Hz", "2026-12-14T12:00", "turtlebot", 100),
    ):
        ms, (last, steps) = best_of(lambda: run(schedule, grid, at, robot, rate), 3)
        rows.append([label, f"{last.t_s:.0f} s", f"{steps:,}", f"{ms:.0f} ms", f"{last.t_s * 1000 / ms:.0f}x"])
    plan_ms, path = best_of(lambda: plan(grid.blocked(), schedule.places["S"], schedule.places["G"]), 3)
    print(table(rows, ["mission", "simulated", "control steps", "wall time", "faster than real time"]))
    print(f"\nfor scale: one plan of the route alone, tables included: {plan_ms:.0f} ms ({path.length:.0f} cells)")


if __name__ == "__main__":
    main()
    write_json_if_asked()

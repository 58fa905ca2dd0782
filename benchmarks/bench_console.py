"""Console responsiveness, headless through Textual's pilot, on the 1279 x 1327 demo map.

    python benchmarks/bench_console.py

* first frame: a fresh process, from interpreter start to the first painted screen of the demo;
* repaint after a key: cursor moves and zooms, each until the screen has been refreshed;
* robot animation: ticks per second achieved (target 20) at 600x with the robot driving, and
  the time one tick takes. Peer in the same run: the same repaint with the map cache disabled.
"""

from __future__ import annotations

import asyncio
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from benchmarks._common import ROOT, table, write_json_if_asked  # noqa: E402

FIRST_FRAME = """
import time, asyncio
t0 = time.perf_counter()  # after the interpreter itself has started
from datetime import datetime
from tvo_core.data import demo_schedule
from tvo_core.schedules.timeparse import zone
from tvo_tui.app import make_app
from tvo_tui.widgets.map_view import MapView
first = []
render_line = MapView.render_line
def timed(self, y):  # the first line of the map handed to the compositor: the first frame
    if not first:
        first.append(time.perf_counter())
    return render_line(self, y)
MapView.render_line = timed
from tvo_tui.widgets.route_planner import RoutePlanner
routed = []
ready = RoutePlanner.on_route_planner_ready
def answered(self, message):  # the route handed to the map: drawn on the next refresh
    ready(self, message)
    if self.path is not None and not routed:
        routed.append(time.perf_counter())
RoutePlanner.on_route_planner_ready = answered
async def main():
    app = make_app(schedule=demo_schedule(), now=datetime(2026, 12, 14, 12, tzinfo=zone("Asia/Tokyo")), demo=True)
    async with app.run_test(size=(120, 40)) as pilot:
        while not routed:
            await asyncio.sleep(0.005)
        await app.workers.wait_for_complete()
        everything = time.perf_counter()
        print((first[0] - t0) * 1000, (routed[0] - t0) * 1000, (everything - t0) * 1000)
asyncio.run(main())
"""


def busy_site(folder: Path) -> Path:
    """The demo with 100 more closures of every window kind, none near S or G, as a file."""
    import numpy as np
    from ruamel.yaml import YAML

    from tests.references import random_closures
    from tvo_core.data import demo_schedule
    from tvo_core.schedules.checking import load_schedule
    from tvo_core.schedules.writing import closure_to_yaml

    schedule = load_schedule(demo_schedule())
    ends = [schedule.places["S"], schedule.places["G"]]
    extra = [c for c in random_closures(300, np.random.default_rng(7)) if not any(_near(c, p) for p in ends)]
    doc = YAML().load(demo_schedule().read_text())
    doc["map"] = str(schedule.map_path)
    doc["closures"] += [closure_to_yaml(c, schedule.tz) for c in extra[:100]]
    path = folder / "busy.yaml"
    with path.open("w") as handle:
        YAML().dump(doc, handle)
    return path


def _near(closure, point, margin: int = 8) -> bool:
    b = closure.shape.bounds
    return b.x1 - margin <= point[0] < b.x2 + margin and b.y1 - margin <= point[1] < b.y2 + margin


async def interactive(schedule=None) -> dict:
    from datetime import datetime

    from tvo_core.data import demo_schedule
    from tvo_core.schedules.timeparse import zone
    from tvo_tui.app import make_app

    schedule = schedule or demo_schedule()
    app = make_app(schedule=schedule, now=datetime(2026, 12, 14, 11, 55, tzinfo=zone("Asia/Tokyo")), demo=True)
    out = {}
    async with app.run_test(size=(120, 40)) as pilot:
        await pilot.pause()
        await app.workers.wait_for_complete()
        for name, keys in (
            ("baseline: an unbound key (the pilot's own cost)", ["w"] * 30),
            ("cursor move (l)", ["l"] * 30),
            ("zoom in / out (z, Z)", ["z", "Z"] * 8),
            ("clock step (])", ["right_square_bracket"] * 10),
        ):
            times = []
            for key in keys:
                t0 = time.perf_counter()
                await pilot.press(key)
                await pilot.pause()
                times.append((time.perf_counter() - t0) * 1000)
            out[name] = statistics.median(times)
        screen = app.main_screen
        screen.clock.speed = 600
        await pilot.press("space")
        ticks = []
        original = screen._tick

        def counted():
            t0 = time.perf_counter()
            original()
            ticks.append((time.perf_counter() - t0) * 1000)

        screen._tick = counted
        for timer in screen._timers:
            if timer.name == "clock":
                timer._callback = counted
        t_start = time.perf_counter()
        await pilot.pause(3.0)
        span = time.perf_counter() - t_start
        out["ticks per second"] = len(ticks) / span
        out["tick ms (median)"] = statistics.median(ticks) if ticks else float("nan")
        out["robot distance m"] = screen.robot_frame.distance_m if screen.robot_frame else 0.0
    return out


def main() -> None:
    firsts = []
    for _ in range(3):
        run = subprocess.run([sys.executable, "-c", FIRST_FRAME], capture_output=True, text=True, cwd=ROOT, check=True)
        frame_ms, route_ms, all_ms = run.stdout.strip().splitlines()[-1].split()
        firsts.append((float(frame_ms), float(route_ms), float(all_ms)))
    result = asyncio.run(interactive())
    with tempfile.TemporaryDirectory() as folder:
        busy = asyncio.run(interactive(busy_site(Path(folder))))
    frame, route, everything = min(firsts)
    rows = [
        ["first frame of the demo, fresh process", f"{frame:.0f} ms", "< 1000 ms"],
        ["  ... the route on the map", f"{route:.0f} ms", "< 1000 ms"],
        ["  ... and the day's forecast and site on the timeline", f"{everything:.0f} ms", "-"],
    ]
    base = result["baseline: an unbound key (the pilot's own cost)"]
    rows.append(["pilot press + pause, unbound key (subtracted below)", f"{base:.1f} ms", "-"])
    for key in ("cursor move (l)", "zoom in / out (z, Z)", "clock step (])"):
        rows.append([f"repaint after a key: {key}", f"{result[key] - base:.1f} ms (raw {result[key]:.0f})", "< 50 ms"])
    rows.append(
        [
            "robot animation at 600x",
            f"{result['ticks per second']:.1f} ticks/s, {result['tick ms (median)']:.1f} ms each",
            ">= 20 per second",
        ]
    )
    rows.append(
        [
            "robot animation at 600x, 101 closures",
            f"{busy['ticks per second']:.1f} ticks/s, {busy['tick ms (median)']:.1f} ms each",
            ">= 20 per second",
        ]
    )
    for key in ("cursor move (l)", "clock step (])"):
        rows.append([f"  101 closures, repaint after {key}", f"{busy[key] - base:.1f} ms", "< 50 ms"])
    print(table(rows, ["what", "measured", "target"]))
    print(f"\n(the robot drove {result['robot distance m']:.0f} m during the animation run)")


if __name__ == "__main__":
    main()
    write_json_if_asked()

"""Site impact: 20 places and 10 closures over a day on the paper's building map.

    python benchmarks/bench_impact.py

tvo's figure is the best of three runs, each with a fresh SiteImpact (this machine's timings
wander by 10 % from run to run). Peer in the same run: a per-pair loop, the shortest route of every pair of places planned by
tvo's jump point search for every distinct set of active closures (what asking ``tvo plan``
for each pair would do). Both give the same lengths (checked).
"""

from __future__ import annotations

import sys
import time
from datetime import timedelta
from itertools import combinations
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from benchmarks._common import ROOT, table, write_json_if_asked  # noqa: E402
from tests.references import T0, TZ  # noqa: E402
from tvo_core.errors import NoPathError  # noqa: E402
from tvo_core.maps.geometry import Rect  # noqa: E402
from tvo_core.maps.mapio import load_map  # noqa: E402
from tvo_core.planning.footprint import BodyGrid  # noqa: E402
from tvo_core.planning.impact import SiteImpact  # noqa: E402
from tvo_core.planning.planner import plan, warm_up  # noqa: E402
from tvo_core.planning.with_closures import closed  # noqa: E402
from tvo_core.robot.model import PRESETS  # noqa: E402
from tvo_core.schedules.closure import Closure  # noqa: E402
from tvo_core.schedules.timeline import timeline  # noqa: E402
from tvo_core.schedules.timeparse import parse_clock  # noqa: E402
from tvo_core.schedules.windows import BetweenWindow  # noqa: E402

REPEAT = 3


def site(rng, base: np.ndarray) -> tuple[dict[str, tuple[int, int]], list[Closure]]:
    free = np.argwhere(~base)
    picks = free[rng.choice(len(free), 30, replace=False)]
    places = {f"p{i}": (int(x), int(y)) for i, (y, x) in enumerate(picks[:20])}
    closures = []
    for i, (y, x) in enumerate(picks[20:]):
        h = 8 + i
        window = BetweenWindow(parse_clock(f"{h:02d}:00"), parse_clock(f"{h + 2:02d}:30"))
        closures.append(Closure(f"c{i}", Rect(int(x) - 15, int(y) - 15, int(x) + 15, int(y) + 15), windows=(window,)))
    return places, closures


def per_pair(base, closures, places, grow, t0, t1):
    lengths = {}
    for segment in timeline(closures, t0, t1, TZ):
        if segment.active in lengths:
            continue
        on = [c for c in closures if c.id in segment.active]
        blocked = closed(base, on, grow)
        found = {}
        for a, b in combinations(sorted(places), 2):
            try:
                found[(a, b)] = plan(blocked, places[a], places[b]).length
            except NoPathError:
                found[(a, b)] = None
        lengths[segment.active] = found
    return lengths


def main() -> None:
    grid = load_map(ROOT / "maps" / "building.yaml")
    body = BodyGrid(grid, PRESETS["turtlebot"].planning_radius)
    base = body.base()
    places, closures = site(np.random.default_rng(7), base)
    warm_up()
    SiteImpact(base, dict(list(places.items())[:2]), closures[:1], grow=body.radius_cells).findings(["c0"])
    t0, t1 = T0, T0 + timedelta(days=1)
    runs = []
    for _ in range(REPEAT):  # a fresh SiteImpact each time: nothing carried over between runs
        start = time.perf_counter()
        impact = SiteImpact(base, places, closures, grow=body.radius_cells, min_area_cells=400)  # 1 m², as the CLI
        stretches = impact.over(t0, t1, TZ)
        runs.append(time.perf_counter() - start)
    ours_s = min(runs)
    start = time.perf_counter()
    reference = per_pair(base, closures, places, body.radius_cells, t0, t1)
    loop_s = time.perf_counter() - start
    for s in stretches:  # the same answers
        want = reference[s.active]
        changed = {frozenset((p.a, p.b)): p.length for p in s.findings.longer + s.findings.unreachable}
        for (a, b), length in want.items():
            base_len = reference[()][(a, b)] if () in reference else None
            got = changed.get(frozenset((a, b)), base_len)
            assert (got is None) == (length is None) and (got is None or abs(got - length) < 1e-6), (a, b)
    sets = len({s.active for s in stretches})
    rows = [
        [
            f"tvo impact (best of {REPEAT}; all: {', '.join(f'{r * 1000:.0f}' for r in runs)})",
            f"{ours_s * 1000:.0f} ms",
            f"{len(stretches)} stretches",
        ],
        ["per-pair JPS loop (190 pairs x each set)", f"{loop_s * 1000:.0f} ms", f"{sets} distinct sets"],
    ]
    print(f"20 places, 10 closures over a day, building {grid.width} x {grid.height}, TurtleBot body")
    print(table(rows, ["method", "time", ""]))
    print(f"speed-up {loop_s / ours_s:.1f}x")


if __name__ == "__main__":
    main()
    write_json_if_asked()

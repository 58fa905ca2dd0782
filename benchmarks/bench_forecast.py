"""The route over a day with many closures: ``tvo forecast`` (and the console's timeline).

    python benchmarks/bench_forecast.py

Peer in the same run: planning every distinct set of active closures afresh (what the forecast
did before). Both give the same length in every stretch (checked).
"""

from __future__ import annotations

import sys
import time
from datetime import timedelta
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from benchmarks._common import ROOT, table, write_json_if_asked  # noqa: E402
from tests.references import T0, TZ, random_closures  # noqa: E402
from tvo_core.errors import NoPathError  # noqa: E402
from tvo_core.maps.mapio import load_map  # noqa: E402
from tvo_core.planning.forecast import Forecaster  # noqa: E402
from tvo_core.planning.planner import warm_up  # noqa: E402
from tvo_core.planning.with_closures import plan_with  # noqa: E402
from tvo_core.schedules.timeline import timeline  # noqa: E402


def every_set(base, closures, start, goal, t0, t1):
    out = {}
    for segment in timeline(closures, t0, t1, TZ):
        if segment.active not in out:
            on = [c for c in closures if c.id in segment.active]
            try:
                out[segment.active] = plan_with(base, on, start, goal).length
            except NoPathError:
                out[segment.active] = None
    return out


def on_the_route(n: int, base: np.ndarray, start, goal) -> list:
    """``n`` closures of :func:`random_closures`' windows, each a small box moved onto a cell of the
    route with nothing closed: most active sets meet the route, so most need a search."""
    from dataclasses import replace

    from tvo_core.maps.geometry import Rect
    from tvo_core.planning.planner import plan

    rng = np.random.default_rng(5)
    route = plan(base, start, goal).cells
    out = []
    for closure in random_closures(n, np.random.default_rng(3)):
        x, y = (int(v) for v in route[int(rng.integers(5, len(route) - 5))])
        r = int(rng.integers(1, 4))
        out.append(replace(closure, shape=Rect(x - r, y - r, x + r + 1, y + r + 1)))
    return out


def main() -> None:
    base = load_map(ROOT / "maps" / "building.yaml").blocked()
    start, goal = (499, 82), (760, 1255)
    warm_up()
    rows = []
    scenarios = [(f"{n} closures", random_closures(n, np.random.default_rng(3))) for n in (10, 100)]
    scenarios.append(("100 closures on the route", on_the_route(100, base, start, goal)))
    for label, closures in scenarios:
        t0, t1 = T0, T0 + timedelta(days=1)
        began = time.perf_counter()
        forecaster = Forecaster(base, closures, start, goal)
        stretches = forecaster.over(t0, t1, TZ)
        ours = time.perf_counter() - began
        assert stretches is not None
        began = time.perf_counter()
        reference = every_set(base, closures, start, goal, t0, t1)
        theirs = time.perf_counter() - began
        for s in stretches:
            want = reference[s.active]
            assert (s.length is None) == (want is None) and (want is None or abs(s.length - want) < 1e-9)
        searched = forecaster.searches - forecaster.mended
        rows.append(
            [f"{label}, {len(stretches)} stretches, {len(reference)} sets", f"{ours * 1000:.0f} ms",
             f"{searched} searches, {forecaster.mended} mended", f"{theirs * 1000:.0f} ms", f"{theirs / ours:.1f}x"]
        )  # fmt: skip
    print("S to G on the building over a day (point robot)")
    print(table(rows, ["schedule", "tvo forecast", "", "every set afresh", "speed-up"]))


if __name__ == "__main__":
    main()
    write_json_if_asked()

"""Schedule engine speed: merging 100 active closures; a week's timeline for 200 closures.

    python benchmarks/bench_schedules.py

Peers in the same run: the paper's way (write the closures into a copy of the map with Python
loops, as Algorithm 2 does) for the merge, and one ``active_at`` call per minute of the week
(what a naive poller would do) for the timeline.
"""

from __future__ import annotations

import sys
from datetime import datetime, timedelta
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from benchmarks._common import ROOT, best_of, table  # noqa: E402
from tvo_core.schedules.timeline import active, timeline  # noqa: E402
from tvo_core.schedules.merge import effective_blocked  # noqa: E402
from tvo_core.maps.geometry import Rect  # noqa: E402
from tvo_core.maps.mapio import load_map  # noqa: E402
from tvo_core.schedules.windows import AlwaysWindow, BetweenWindow, CronWindow, OneOffWindow  # noqa: E402
from tvo_core.schedules.closure import Closure  # noqa: E402
from tvo_core.schedules.timeparse import parse_clock, parse_duration, zone  # noqa: E402

TZ = zone("Asia/Tokyo")
T0 = datetime(2026, 12, 14, tzinfo=TZ)


def closures(n: int, rng) -> list[Closure]:
    out = []
    for i in range(n):
        x, y = int(rng.integers(0, 1200)), int(rng.integers(0, 1250))
        rect = Rect(x, y, x + int(rng.integers(5, 60)), y + int(rng.integers(5, 60)))
        kind = i % 4
        if kind == 0:
            h = int(rng.integers(0, 23))
            window = BetweenWindow(parse_clock(f"{h:02d}:00"), parse_clock(f"{h + 1:02d}:30"))
        elif kind == 1:
            window = CronWindow(f"{int(rng.integers(0, 59))} */3 * * 1-5", parse_duration("45m"))
        elif kind == 2:
            start = T0 + timedelta(hours=int(rng.integers(0, 160)))
            window = OneOffWindow(start, start + timedelta(minutes=20))
        else:
            window = AlwaysWindow()
        out.append(Closure(f"c{i}", rect, windows=(window,)))
    return out


def paper_merge(base: np.ndarray, rects: list[Rect]) -> np.ndarray:
    grid = base.copy()
    for r in rects:
        i = r.y1
        while i < r.y2:
            j = r.x1
            while j < r.x2:
                grid[i, j] = True
                j += 1
            i += 1
    return grid


def main() -> None:
    rng = np.random.default_rng(1)
    base = load_map(ROOT / "maps" / "building.yaml").blocked()
    hundred = [Closure(f"a{i}", c.rect, windows=(AlwaysWindow(),)) for i, c in enumerate(closures(100, rng))]
    merge_ms, merged = best_of(lambda: effective_blocked(base, hundred), 20)
    paper_ms, reference = best_of(lambda: paper_merge(base, [c.rect for c in hundred]), 3)
    assert np.array_equal(merged, reference)
    two_hundred = closures(200, rng)
    week_ms, segments = best_of(lambda: timeline(two_hundred, T0, T0 + timedelta(days=7), TZ), 3)
    minutes = [T0 + timedelta(minutes=m) for m in range(0, 7 * 24 * 60, 60)]  # hourly, then scaled
    poll_ms, _ = best_of(lambda: [active(two_hundred, t, TZ) for t in minutes], 1)
    rows = [
        ["effective grid, 100 active closures, 1279x1327", f"{merge_ms:.2f} ms", f"{paper_ms:.0f} ms (Algorithm 2 loops)", "< 5 ms"],
        ["timeline, 200 closures, one week", f"{week_ms:.0f} ms ({len(segments)} segments)",
         f"{poll_ms * 60:.0f} ms (active_at every minute, extrapolated from hourly)", "< 200 ms"],
    ]
    print(table(rows, ["what", "tvo", "peer in the same run", "target"]))


if __name__ == "__main__":
    main()

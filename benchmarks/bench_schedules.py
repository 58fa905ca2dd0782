"""Schedule engine speed: merging 100 active closures; a week's timeline for 200 closures.

    python benchmarks/bench_schedules.py

Peers in the same run: the paper's way (write the closures into a copy of the map with Python
loops, as Algorithm 2 does) for the merge, and one ``active_at`` call per minute of the week
(what a naive poller would do) for the timeline.
"""

from __future__ import annotations

import sys
from datetime import timedelta
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from benchmarks._common import ROOT, best_of, table  # noqa: E402
from tests.references import T0, TZ, paper_merge, random_closures  # noqa: E402
from tvo_core.maps.mapio import load_map  # noqa: E402
from tvo_core.schedules.closure import Closure  # noqa: E402
from tvo_core.schedules.merge import effective_blocked  # noqa: E402
from tvo_core.schedules.timeline import active, timeline  # noqa: E402
from tvo_core.schedules.windows import AlwaysWindow  # noqa: E402


def main() -> None:
    rng = np.random.default_rng(1)
    base = load_map(ROOT / "maps" / "building.yaml").blocked()
    hundred = [Closure(f"a{i}", c.shape, windows=(AlwaysWindow(),)) for i, c in enumerate(random_closures(100, rng))]
    merge_ms, merged = best_of(lambda: effective_blocked(base, hundred), 20)
    paper_ms, reference = best_of(lambda: paper_merge(base, [c.shape for c in hundred]), 3)
    assert np.array_equal(merged, reference)
    two_hundred = random_closures(200, rng)
    week_ms, segments = best_of(lambda: timeline(two_hundred, T0, T0 + timedelta(days=7), TZ), 3)
    minutes = [T0 + timedelta(minutes=m) for m in range(0, 7 * 24 * 60, 60)]  # hourly, then scaled
    poll_ms, _ = best_of(lambda: [active(two_hundred, t, TZ) for t in minutes], 1)
    rows = [
        [
            "effective grid, 100 active closures, 1279x1327",
            f"{merge_ms:.2f} ms",
            f"{paper_ms:.0f} ms (the paper's Algorithm 2 loops, fixed: j reset for every row)",
            "< 5 ms",
        ],
        [
            "timeline, 200 closures, one week",
            f"{week_ms:.0f} ms ({len(segments)} segments)",
            f"{poll_ms * 60:.0f} ms (active_at every minute, extrapolated from hourly)",
            "< 200 ms",
        ],
    ]
    print(table(rows, ["what", "tvo", "peer in the same run", "target"]))


if __name__ == "__main__":
    main()

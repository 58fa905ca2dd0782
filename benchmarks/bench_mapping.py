"""Algorithm 1 speed: one scan (751 beams) cast and integrated into the 1279 x 1327 map.

    python benchmarks/bench_mapping.py

Peer in the same run: the paper's per-cell loop in plain Python (Algorithm 1 as printed, cell
by cell), timed on the same scan and the same cells.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from benchmarks._common import ROOT, best_of, table, write_json_if_asked  # noqa: E402
from tests.references import per_cell  # noqa: E402
from tvo_core.maps.mapio import load_map  # noqa: E402
from tvo_core.sensing.laser import UHG_08LX, scan  # noqa: E402
from tvo_core.sensing.mapping import LogOddsMap  # noqa: E402


def main() -> None:
    grid = load_map(ROOT / "maps" / "building.yaml")
    x, y = 152.5 * 0.05, (1327 - 700.5) * 0.05  # in the west corridor, long views both ways
    rng = np.random.default_rng(0)
    scan(grid, x, y, math.pi / 2)
    cast_ms, s = best_of(lambda: scan(grid, x, y, math.pi / 2, rng=rng), 20)
    built = LogOddsMap(grid)
    integrate_ms, _ = best_of(lambda: built.integrate(s, UHG_08LX), 20)
    t0 = time.perf_counter()
    reference = per_cell(grid, s, built.model, UHG_08LX)
    loop_ms = (time.perf_counter() - t0) * 1000
    check = LogOddsMap(grid)
    check.integrate(s, UHG_08LX)
    same = float(np.mean(np.isclose(reference, check.log_odds - check.model.l0, atol=1e-5)))
    rows = [
        ["cast one scan (751 beams, up to 8 m)", f"{cast_ms:.2f} ms", "-"],
        ["integrate one scan (Algorithm 1, vectorised)", f"{integrate_ms:.2f} ms", "< 20 ms"],
        ["  peer: the same, a Python loop per cell", f"{loop_ms:.0f} ms", f"cells agreeing: {same * 100:.2f} %"],
    ]
    print(table(rows, ["what", "measured", "target / check"]))


if __name__ == "__main__":
    main()
    write_json_if_asked()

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

from benchmarks._common import ROOT, best_of, table  # noqa: E402
from tvo_core.sensing.laser import UHG_08LX, scan  # noqa: E402
from tvo_core.maps.mapio import load_map  # noqa: E402
from tvo_core.sensing.mapping import InverseModel, LogOddsMap  # noqa: E402


def per_cell(grid, s, model: InverseModel, laser) -> np.ndarray:
    """Algorithm 1 literally: a Python loop over the cells in reach."""
    res, height = grid.resolution, grid.height
    out = np.zeros(grid.shape, np.float32)
    reach = int(math.ceil(laser.max_range / res)) + 1
    px, py = int(s.x / res), int(height - s.y / res)
    for y in range(max(0, py - reach), min(grid.height, py + reach + 1)):
        for x in range(max(0, px - reach), min(grid.width, px + reach + 1)):
            cx, cy = (x + 0.5) * res, (height - y - 0.5) * res
            r = math.hypot(cx - s.x, cy - s.y)
            phi = (math.atan2(cy - s.y, cx - s.x) - s.theta + math.pi) % (2 * math.pi) - math.pi
            k = int(round((phi - s.angles[0]) / laser.increment))
            if not 0 <= k < len(s.angles):
                continue
            z = s.ranges[k]
            if r > min(laser.max_range, z + model.thickness / 2) or abs(phi - s.angles[k]) > laser.increment / 2:
                p = model.l0
            elif z < laser.max_range and abs(r - z) < model.thickness / 2:
                p = model.l_occupied
            elif r <= z:
                p = model.l_free
            else:
                p = model.l0
            out[y, x] += p - model.l0
    return out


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

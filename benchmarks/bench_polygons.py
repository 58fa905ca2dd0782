"""Polygon closures: rasterising and checking a 10,000-vertex polygon on a 4000 x 4000 map.

    python benchmarks/bench_polygons.py

Peers in the same run: Pillow's ``ImageDraw.polygon`` (C, its own fill rule: a speed peer) and
a plain numpy even-odd test of every cell centre against every edge, on a band of rows (scaled
up to the whole map), which is what rasterising without a scanline costs.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from benchmarks._common import best_of, table, write_json_if_asked  # noqa: E402
from tvo_core.maps.polygon import Polygon, problem, shape_mask  # noqa: E402

SIZE = 4000
VERTICES = 10_000


def wobbly_ring(n: int) -> Polygon:
    a = np.linspace(0, 2 * np.pi, n, endpoint=False)
    r = 1900 + 80 * np.sin(a * 37)
    return Polygon(tuple(zip((2000 + r * np.cos(a)).tolist(), (2000 + r * np.sin(a)).tolist())))


def per_cell_band(polygon: Polygon, rows: int) -> np.ndarray:
    """Even-odd for each cell centre of ``rows`` rows through the middle, against all edges."""
    v = np.asarray(polygon.vertices)
    ax, ay, bx, by = v[:, 0], v[:, 1], np.roll(v[:, 0], -1), np.roll(v[:, 1], -1)
    out = np.zeros((rows, SIZE), bool)
    xs = np.arange(SIZE) + 0.5
    for k in range(rows):
        py = SIZE // 2 + k + 0.5
        spans = (ay > py) != (by > py)
        cross = ax[spans] + (py - ay[spans]) * (bx[spans] - ax[spans]) / (by[spans] - ay[spans])
        out[k] = (xs[:, None] < cross[None, :]).sum(axis=1) % 2 == 1
    return out


def main() -> None:
    polygon = wobbly_ring(VERTICES)
    ours_ms, mask = best_of(lambda: shape_mask(polygon, SIZE, SIZE), 5)
    check_ms, why = best_of(lambda: problem(polygon), 3)
    assert why is None

    def pillow() -> np.ndarray:
        image = Image.new("1", (SIZE, SIZE), 0)
        ImageDraw.Draw(image).polygon([(x - 0.5, y - 0.5) for x, y in polygon.vertices], fill=1)
        return np.asarray(image)

    pillow_ms, theirs = best_of(pillow, 5)
    band = 40
    band_ms, ref = best_of(lambda: per_cell_band(polygon, band), 1)
    assert np.array_equal(ref, mask[SIZE // 2 : SIZE // 2 + band])
    differ = int((theirs != mask).sum())
    rows = [
        ("tvo scanline (exact, vectorised)", f"{ours_ms:.0f} ms", f"{int(mask.sum()):,} cells"),
        ("tvo check of the polygon (incl. self-crossing)", f"{check_ms:.0f} ms", "simple"),
        ("Pillow ImageDraw.polygon (C)", f"{pillow_ms:.0f} ms", f"{differ:,} cells differ (its own rule)"),
        ("numpy per-cell even-odd, whole map (scaled)", f"{band_ms * SIZE / band:.0f} ms", "same cells on its band"),
    ]
    print(f"a {VERTICES:,}-vertex polygon on a {SIZE} x {SIZE} map")
    print(table([list(r) for r in rows], ["method", "time", "result"]))


if __name__ == "__main__":
    main()
    write_json_if_asked()

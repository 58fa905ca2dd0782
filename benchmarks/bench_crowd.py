"""The crowd simulation's cost: the compiled social force step against the same forces in numpy
(all pairs at once, the way one would write it first), and the default ``tvo crowd`` run on the
bundled lunch schedule (the issue's goal: under 2 minutes on 2 cores).

    python benchmarks/bench_crowd.py [--repeat 5] [--skip-run] [--json FILE]

The numpy step is also a cross-check: one slice of it must move everyone as the kernel does.
"""

from __future__ import annotations

import argparse
import math
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from benchmarks._common import ROOT, median_of, table, write_json_if_asked  # noqa: E402
from tvo_core.crowds import _social_force as sf  # noqa: E402
from tvo_core.crowds.walkers import _params  # noqa: E402


def numpy_step(pos, vel, v0, rad, ex, ey, params, dt):
    """One slice of the kernel's forces between people (no walls, no robot), all pairs in numpy."""
    tau, a_p, b_p = params[sf.TAU], params[sf.A], params[sf.B]
    k_body, k_slide, lam, look = params[sf.K_BODY], params[sf.K_SLIDE], params[sf.LAMBDA], params[sf.LOOKAHEAD]
    cutoff = params[sf.CUTOFF]
    dx = pos[:, None, 0] - pos[None, :, 0]
    dy = pos[:, None, 1] - pos[None, :, 1]
    d = np.hypot(dx, dy)
    np.fill_diagonal(d, np.inf)
    use = d <= cutoff
    nx, ny = np.where(use, dx / d, 0.0), np.where(use, dy / d, 0.0)
    reach = rad[:, None] + rad[None, :]
    weight = lam + (1 - lam) * 0.5 * (1 - (nx * ex[:, None] + ny * ey[:, None]))
    yx = (vel[None, :, 0] - vel[:, None, 0]) * look
    yy = (vel[None, :, 1] - vel[:, None, 1]) * look
    mx, my = dx - yx, dy - yy
    m = np.hypot(mx, my)
    b2 = (d + m) ** 2 - (yx**2 + yy**2)
    ok = use & (b2 > 1e-12) & (m > 1e-9)
    b = 0.5 * np.sqrt(np.where(ok, b2, 1.0))
    g = np.where(ok, a_p * np.exp((reach - b) / b_p) * weight * (d + m) / (4 * b), 0.0)
    ax = (v0 * ex - vel[:, 0]) / tau + (g * (nx + np.where(ok, mx / np.where(ok, m, 1), 0))).sum(1)
    ay = (v0 * ey - vel[:, 1]) / tau + (g * (ny + np.where(ok, my / np.where(ok, m, 1), 0))).sum(1)
    overlap = np.where(use, np.maximum(reach - d, 0.0), 0.0)
    tx, ty = -ny, nx
    slide = (vel[None, :, 0] - vel[:, None, 0]) * tx + (vel[None, :, 1] - vel[:, None, 1]) * ty
    ax += (k_body * overlap * nx + k_slide * overlap * slide * tx).sum(1)
    ay += (k_body * overlap * ny + k_slide * overlap * slide * ty).sum(1)
    vel = vel + np.stack([ax, ay], 1) * dt
    speed = np.hypot(vel[:, 0], vel[:, 1])
    vel *= np.minimum(1.0, 1.3 * v0 / np.maximum(speed, 1e-12))[:, None]
    return pos + vel * dt, vel


def people(n: int, seed: int = 0):
    """``n`` people walking east in a room 40 m x 10 m, at about 1 per 4 m2 ... 1 per 2 m2."""
    rng = np.random.default_rng(seed)
    side = math.sqrt(n * 2.0)
    pos = rng.uniform(5, 5 + side, (n, 2))
    vel = np.column_stack([rng.uniform(0.8, 1.4, n), rng.normal(0, 0.1, n)])
    v0 = np.clip(rng.normal(1.34, 0.26, n), 0.82, 1.86)
    return pos, vel, v0, np.full(n, 0.23)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--skip-run", action="store_true", help="leave out the default tvo crowd run")
    parser.add_argument("--json", metavar="FILE")
    args = parser.parse_args()
    params = _params()
    h, w = 1200, 1200
    gx = np.ones((1, h, w), np.float32)
    gy = np.zeros((1, h, w), np.float32)
    wall = np.full((h, w, 2), 1e3, np.float32)  # no wall within reach
    no_robot = np.zeros(5)
    rows = []
    for n in (50, 100, 200, 400):
        pos, vel, v0, rad = people(n)
        layer = np.zeros(n, np.int64)
        p1, v1 = pos.copy(), vel.copy()
        sf.step(p1, v1, v0, rad, layer, gx, gy, wall, 0.05, no_robot, params, 0.05, 1)
        p2, v2 = numpy_step(pos, vel, v0, rad, np.ones(n), np.zeros(n), params, 0.05)
        assert np.allclose(p1, p2, atol=1e-9) and np.allclose(v1, v2, atol=1e-9), "the numpy step disagrees"

        def kernel() -> None:
            p, v = pos.copy(), vel.copy()
            sf.step(p, v, v0, rad, layer, gx, gy, wall, 0.05, no_robot, params, 0.05, 3)

        def plain() -> None:
            p, v = pos, vel
            for _ in range(3):
                p, v = numpy_step(p, v, v0, rad, np.ones(n), np.zeros(n), params, 0.05 / 3)

        ours, peer = median_of(kernel, args.repeat * 20), median_of(plain, args.repeat * 20)
        rows.append([str(n), f"{ours:.3f} ms", f"{peer:.3f} ms", f"{peer / ours:.1f}x"])
    print("One control step (3 slices of 1/60 s) of the social force model, median:")
    print(table(rows, ["people", "compiled kernel", "numpy, all pairs", "speed-up"]))
    if not args.skip_run:
        t0 = time.perf_counter()
        subprocess.run(
            [str(Path(sys.executable).parent / "tvo"), "crowd", str(ROOT / "schedules" / "lunch.yaml"),
             "--start", "S", "--goal", "G", "--from", "2026-12-14T11:30", "--to", "2026-12-14T13:30", "--json"],
            check=True, capture_output=True, cwd=ROOT,
        )  # fmt: skip
        took = time.perf_counter() - t0
        print()
        print(table([["tvo crowd on schedules/lunch.yaml, 36 pairs, 2 workers", f"{took:.1f} s", "120 s"]],
                    ["run", "wall time", "goal"]))  # fmt: skip
    write_json_if_asked()


if __name__ == "__main__":
    main()

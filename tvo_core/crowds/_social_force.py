"""The social force model's step, compiled by numba: Helbing and Molnar (1995) in the form of
Helbing, Farkas and Vicsek (2000), with the anisotropy of Helbing and Johansson (2009).

Each person ``i`` accelerates towards their desired velocity and is pushed by the others, the
walls and the robot, per unit mass:

    a_i = (v0_i e_i - v_i) / tau
          + sum_j [A exp((r_ij - d_ij) / B) w(phi_ij) + k g(r_ij - d_ij)] n_ij
                  + kappa g(r_ij - d_ij) (dv_ji . t_ij) t_ij
          + the same from the nearest wall point, and from the robot (with its own range)

with ``n_ij`` the unit vector from j to i, ``t_ij`` its normal, ``r_ij`` the sum of the radii,
``g(x) = max(x, 0)`` (the body and sliding forces act only on contact) and ``w(phi) = lambda +
(1 - lambda)(1 + cos phi) / 2`` weighting what is ahead over what is behind. All positions are
metres in the map's pixel frame (x right, y down); a person's desired direction ``e_i`` comes
from the distance field to their goal (``gx, gy``, one layer per goal).

Velocities are updated from all accelerations first, then positions (semi-implicit Euler, in
``substeps`` slices of ``dt``: the body force is stiff). Speeds are capped at 1.3 v0, as HFV do.
"""

from __future__ import annotations

import math

import numpy as np

from ..jit_cache import njit

#: Indices into the parameter vector the kernel takes (see :mod:`.walkers` for the values).
TAU, A, B, K_BODY, K_SLIDE, LAMBDA, A_WALL, B_WALL, A_ROBOT, B_ROBOT, CUTOFF, LOOKAHEAD = range(12)


@njit(cache=True, nogil=True, error_model="numpy")
def step(pos, vel, v0, rad, layer, gx, gy, wall, res, robot, params, dt, substeps):
    """Advance ``pos`` and ``vel`` ((N, 2) float64) by ``dt`` seconds in place.

    ``layer`` (N,) int64 picks each person's goal field in ``gx``/``gy`` ((F, H, W) float32, unit
    vectors towards the goal, 0 where there is none); ``wall`` ((H, W, 2) float32) is the vector
    from each cell's centre to its nearest wall point, metres; ``robot`` is (x, y, vx, vy, radius),
    a radius of 0 meaning no robot."""
    n = pos.shape[0]
    h, w = wall.shape[0], wall.shape[1]
    acc = np.zeros((n, 2))
    tau, a_p, b_p = params[TAU], params[A], params[B]
    k_body, k_slide, lam = params[K_BODY], params[K_SLIDE], params[LAMBDA]
    a_w, b_w, a_r, b_r, cutoff = params[A_WALL], params[B_WALL], params[A_ROBOT], params[B_ROBOT], params[CUTOFF]
    lookahead = params[LOOKAHEAD]
    h_dt = dt / substeps
    for _ in range(substeps):
        for i in range(n):
            cx = min(max(int(pos[i, 0] / res), 0), w - 1)
            cy = min(max(int(pos[i, 1] / res), 0), h - 1)
            ex = gx[layer[i], cy, cx]
            ey = gy[layer[i], cy, cx]
            ax = (v0[i] * ex - vel[i, 0]) / tau
            ay = (v0[i] * ey - vel[i, 1]) / tau
            # Others.
            for j in range(n):
                if j == i:
                    continue
                dx = pos[i, 0] - pos[j, 0]
                dy = pos[i, 1] - pos[j, 1]
                if abs(dx) > cutoff or abs(dy) > cutoff:
                    continue
                d = math.sqrt(dx * dx + dy * dy)
                if d < 1e-9 or d > cutoff:
                    continue
                nx, ny = dx / d, dy / d
                reach = rad[i] + rad[j]
                cos_phi = -(nx * ex + ny * ey)
                weight = lam + (1.0 - lam) * 0.5 * (1.0 + cos_phi)
                # Elliptical specification II: the range shrinks along the relative velocity.
                yx = (vel[j, 0] - vel[i, 0]) * lookahead
                yy = (vel[j, 1] - vel[i, 1]) * lookahead
                mx, my = dx - yx, dy - yy
                m = math.sqrt(mx * mx + my * my)
                b2 = (d + m) * (d + m) - (yx * yx + yy * yy)
                if b2 > 1e-12 and m > 1e-9:
                    b = 0.5 * math.sqrt(b2)
                    g = a_p * math.exp((reach - b) / b_p) * weight * (d + m) / (4.0 * b)
                    ax += g * (nx + mx / m)
                    ay += g * (ny + my / m)
                overlap = reach - d
                if overlap > 0.0:
                    tx, ty = -ny, nx
                    slide = (vel[j, 0] - vel[i, 0]) * tx + (vel[j, 1] - vel[i, 1]) * ty
                    ax += k_body * overlap * nx + k_slide * overlap * slide * tx
                    ay += k_body * overlap * ny + k_slide * overlap * slide * ty
            # The nearest wall.
            wx = wall[cy, cx, 0] + (cx + 0.5) * res - pos[i, 0]  # from the person to the wall point
            wy = wall[cy, cx, 1] + (cy + 0.5) * res - pos[i, 1]
            d = math.sqrt(wx * wx + wy * wy)
            if d > 1e-9 and d < cutoff:
                nx, ny = -wx / d, -wy / d
                f = a_w * math.exp((rad[i] - d) / b_w)
                overlap = rad[i] - d
                if overlap > 0.0:
                    f += k_body * overlap
                ax += f * nx
                ay += f * ny
            # The robot: a body like a person's, kept at a further distance.
            if robot[4] > 0.0:
                dx = pos[i, 0] - robot[0]
                dy = pos[i, 1] - robot[1]
                d = math.sqrt(dx * dx + dy * dy)
                if d > 1e-9 and d < cutoff:
                    nx, ny = dx / d, dy / d
                    reach = rad[i] + robot[4]
                    cos_phi = -(nx * ex + ny * ey)
                    weight = lam + (1.0 - lam) * 0.5 * (1.0 + cos_phi)
                    f = a_r * math.exp((reach - d) / b_r) * weight
                    overlap = reach - d
                    if overlap > 0.0:
                        f += k_body * overlap
                    ax += f * nx
                    ay += f * ny
            acc[i, 0] = ax
            acc[i, 1] = ay
        for i in range(n):
            vx = vel[i, 0] + acc[i, 0] * h_dt
            vy = vel[i, 1] + acc[i, 1] * h_dt
            speed = math.sqrt(vx * vx + vy * vy)
            top = 1.3 * v0[i]
            if speed > top:
                vx *= top / speed
                vy *= top / speed
            vel[i, 0] = vx
            vel[i, 1] = vy
            pos[i, 0] += vx * h_dt
            pos[i, 1] += vy * h_dt

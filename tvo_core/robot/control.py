"""Driving a path of straight segments: turn on the spot to face the next waypoint, then drive straight to it.

A differential-drive robot can follow such a path exactly: turning in place (``l = -r``) does not
move its centre, and driving with ``l = r`` moves it along a straight line (the paper's Eq. 5).
The waypoints come from :func:`tvo_core.planning.sight.waypoints`, every segment between them
through cells where the whole disc is clear, so the robot never cuts a corner.

Each turn and each straight is driven to a profile computed when it starts: the speed of every
control step, from rest to rest. It is a trapezoid in discrete time, ``min(k a dt, top, (n - k) a dt)``
for steps ``k = 1 .. n - 1``, with the fewest steps ``n`` that cover the distance, scaled down so
that the steps add up to it exactly. Scaling down keeps every limit: the speed never exceeds its
maximum and changes by at most ``a dt`` from one step to the next, braking included.

Everything is in the map frame: metres, y up, angles counter-clockwise.
"""

from __future__ import annotations

import math

import numpy as np

from .model import Pose, RobotModel, step

#: Distances (m) and angles (rad) below this need no motion.
NEGLIGIBLE = 1e-9


def profile(distance: float, top: float, accel: float, dt: float) -> np.ndarray:
    """The speed of each control step that covers ``distance`` from rest to rest (``speed * dt``
    moved per step), never above ``top`` and changing by at most ``accel * dt`` per step."""
    if distance <= NEGLIGIBLE:
        return np.zeros(0)

    def speeds(n: int) -> np.ndarray:
        k = np.arange(1, n, dtype=np.float64)
        return np.minimum(np.minimum(k * accel * dt, top), (n - k) * accel * dt)

    lo, hi = 1, 2
    while speeds(hi).sum() * dt < distance:
        lo, hi = hi, hi * 2
    while hi - lo > 1:  # the fewest steps that can cover it
        mid = (lo + hi) // 2
        if speeds(mid).sum() * dt >= distance:
            hi = mid
        else:
            lo = mid
    out = speeds(hi)
    return np.asarray(out * (distance / (out.sum() * dt)))


def braking(speed: float, decel: float, dt: float) -> np.ndarray:
    """The speeds of each step of stopping from ``speed`` at ``decel`` (ending with 0)."""
    if speed <= 0:
        return np.zeros(0)
    steps = int(math.ceil(speed / (decel * dt) - 1e-12))
    return np.asarray(np.maximum(0.0, speed - decel * dt * np.arange(1, steps + 1)))


def braking_distance(speed: float, decel: float, dt: float) -> float:
    return float(braking(speed, decel, dt).sum() * dt)


def wrap(angle: float) -> float:
    """``angle`` in (-pi, pi]."""
    return math.atan2(math.sin(angle), math.cos(angle))


def turn_profile(pose: Pose, heading: float, robot: RobotModel, dt: float) -> np.ndarray:
    """Signed turn rates, one per step, that take ``pose`` to face ``heading`` by the shorter way."""
    left = wrap(heading - pose.theta)
    return math.copysign(1.0, left) * profile(abs(left), robot.max_turn_rate, robot.max_angular_accel, dt)


def drive_profile(pose: Pose, target: tuple[float, float], robot: RobotModel, dt: float) -> np.ndarray:
    return profile(math.hypot(target[0] - pose.x, target[1] - pose.y), robot.max_speed, robot.max_accel, dt)


def move(pose: Pose, speed: float, rate: float, robot: RobotModel, dt: float) -> Pose:
    """One control step at ``speed`` (m/s) and turn ``rate`` (rad/s), through the paper's model."""
    half = robot.wheel_separation / 2 * rate * dt
    return step(pose, speed * dt - half, speed * dt + half, robot.wheel_separation)


#: A step faster than a cap's limit ends this far (m) before the cap begins, never on its edge.
CAP_MARGIN = 1e-6


def _over_limit_distance(speed: float, limit: float, accel: float, dt: float) -> float:
    """How far the robot drives, braking from ``speed`` at ``accel`` one step at a time, in the
    steps still above ``limit`` (the steps ``speed - j accel dt``, j >= 1, that exceed it)."""
    if speed <= limit:
        return 0.0
    m = max(0, math.ceil((speed - limit) / (accel * dt) - 1e-12) - 1)
    return (m * speed - accel * dt * m * (m + 1) / 2.0) * dt


def limited_profile(
    distance: float, top: float, accel: float, dt: float, caps: list[tuple[float, float, float]]
) -> np.ndarray:
    """The speeds that cover ``distance`` from rest to rest, as :func:`profile`, never faster
    than a cap's limit while the centre is within the cap's ``[start, end)`` (metres along the way)
    and slowing before each one within ``accel``: at every step the fastest speed from which the
    robot can still brake at ``accel`` to each limit ahead before reaching it, and to rest at the
    end. A step above a limit ends before the cap begins."""
    if distance <= NEGLIGIBLE:
        return np.zeros(0)
    out: list[float] = []
    s, v = 0.0, 0.0

    def fits(speed: float) -> bool:
        end = s + speed * dt
        if end + _over_limit_distance(speed, 0.0, accel, dt) > distance + 1e-12:
            return False
        for start, stop, limit in caps:
            if stop <= s:
                continue
            if start <= s:
                if speed > limit + 1e-12:
                    return False
            elif speed > limit and end + _over_limit_distance(speed, limit, accel, dt) > start - CAP_MARGIN:
                return False
        return True

    for _ in range(10_000_000):
        if distance - s <= NEGLIGIBLE:
            break
        lo, hi = max(0.0, v - accel * dt), min(top, v + accel * dt)
        if fits(hi):
            v = hi
        elif not fits(lo):
            v = lo  # braking as hard as allowed already (not reached from a feasible step)
        else:
            for _ in range(40):
                mid = 0.5 * (lo + hi)
                lo, hi = (mid, hi) if fits(mid) else (lo, mid)
            v = lo
        if v <= 0.0:  # too close to the end to move at a step's speed: the rest in one crawl
            v = min(accel * dt, (distance - s) / dt)
        out.append(v)
        s += v * dt
    speeds = np.asarray(out)
    return np.asarray(speeds * (distance / (speeds.sum() * dt)))

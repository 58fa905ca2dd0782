"""Following a planned path: pure pursuit with speed limits, turning in place when needed.

The follower turns grid cells into wheel travel per control step. It respects the robot's top
speed, acceleration and turn rate, slows for curvature (a lateral-acceleration limit) and for
the goal (so it can stop within its acceleration), and turns on the spot when the path heads
off behind it. It works in the map frame: metres, y up.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .model import Pose, RobotModel

LATERAL_ACCEL = 0.4  # m/s^2: how hard the follower may corner
TURN_IN_PLACE = math.radians(60)  # beyond this heading error, stop and turn on the spot


@dataclass(frozen=True, eq=False)
class Track:
    """A path in metres with its cumulative arc length, for the follower to look along."""

    points: np.ndarray  # (N, 2) metres
    arc: np.ndarray  # (N,) metres from the first point

    @classmethod
    def from_points(cls, points: np.ndarray) -> "Track":
        points = np.asarray(points, dtype=np.float64)
        if len(points) == 1:
            return cls(points, np.zeros(1))
        seg = np.hypot(*np.diff(points, axis=0).T)
        return cls(points, np.concatenate([[0.0], np.cumsum(seg)]))

    @property
    def length(self) -> float:
        return float(self.arc[-1])

    @property
    def end(self) -> tuple[float, float]:
        return float(self.points[-1, 0]), float(self.points[-1, 1])


@dataclass(frozen=True)
class Command:
    """One control step's output: speeds and the wheel travel that realises them."""

    v: float
    omega: float
    left: float
    right: float
    progress: int  # index of the nearest track point, so the next search starts there


def lookahead_for(robot: RobotModel) -> float:
    return max(0.35, 2.0 * robot.radius)


def follow(
    pose: Pose,
    speed: float,
    track: Track,
    progress: int,
    robot: RobotModel,
    dt: float,
    lookahead: float | None = None,
    turn_threshold: float = TURN_IN_PLACE,
) -> Command:
    """Pure pursuit on ``track`` from ``pose`` moving at ``speed``; returns the next command.

    When the path lies more than ``turn_threshold`` off the heading the robot brakes in a
    straight line (so it does not sweep sideways into a wall) and then turns on the spot.
    """
    lookahead = lookahead or lookahead_for(robot)
    pts = track.points
    # Nearest point, searched a little ahead of the last one (paths do not double back fast).
    window = pts[progress : progress + 80]
    nearest = progress + int(np.argmin(np.hypot(window[:, 0] - pose.x, window[:, 1] - pose.y)))
    target_arc = track.arc[nearest] + lookahead
    target = int(np.searchsorted(track.arc, target_arc))
    tx, ty = pts[min(target, len(pts) - 1)]
    dx, dy = tx - pose.x, ty - pose.y
    distance = math.hypot(dx, dy)
    remaining = (track.length - track.arc[nearest]) + math.hypot(pts[nearest, 0] - pose.x, pts[nearest, 1] - pose.y)
    c, s = math.cos(pose.theta), math.sin(pose.theta)
    local_x, local_y = c * dx + s * dy, -s * dx + c * dy
    alpha = math.atan2(local_y, local_x) if distance > 1e-9 else 0.0
    half = robot.wheel_separation / 2.0

    if abs(alpha) > turn_threshold:
        v = max(0.0, speed - robot.max_accel * dt)
        if v > 0:
            omega = 0.0
        else:
            omega = math.copysign(robot.max_turn_rate, alpha) * min(1.0, abs(alpha) / TURN_IN_PLACE)
    else:
        curvature = 2.0 * math.sin(alpha) / max(distance, 1e-6)
        bend = abs(curvature)
        v_turn = math.sqrt(LATERAL_ACCEL / bend) if bend > 1e-6 else robot.max_speed
        v_wheels = robot.max_speed / (1.0 + bend * half)  # the outer wheel at its top speed
        v_rate = robot.max_turn_rate / bend if bend > 1e-6 else robot.max_speed
        v_stop = math.sqrt(max(0.0, 2.0 * robot.max_accel * remaining))
        v_target = min(robot.max_speed, v_turn, v_wheels, v_rate, v_stop)
        v = min(max(v_target, speed - robot.max_accel * dt), speed + robot.max_accel * dt)
        v = max(0.0, min(v, robot.max_speed))
        # Speed obeys the acceleration limit exactly; if the curve asks for more turn than the
        # wheels or the turn-rate limit allow at this speed, the robot turns less this step.
        omega = v * curvature
        limit = min(robot.max_turn_rate, max(0.0, (robot.max_speed - v) / half))
        omega = max(-limit, min(limit, omega))
    left, right = (v - omega * half) * dt, (v + omega * half) * dt
    return Command(v, omega, left, right, nearest)

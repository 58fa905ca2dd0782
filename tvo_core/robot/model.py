"""The paper's differential-drive motion model (Section 4.1, Eqs. 1-5), with Eq. (4) corrected.

Over one step the left and right wheels travel ``l`` and ``r``; ``W`` is the wheel separation.
Eq. (1): ``beta = (r - l) / W`` and ``R = l / beta`` (the left wheel's turning radius), so the
robot's centre turns on a circle of radius ``R + W/2`` about the centre of rotation
Eq. (2): ``C = P - (R + W/2) (sin t, -cos t)``. Turning by ``beta`` about C puts the robot at
``C + (R + W/2) (sin t', -cos t')``: the vector from C to the robot rotates with the heading,
and at t' = t this must give back P. The paper prints ``C - ...`` (Eq. 4), which would put the
robot on the far side of C. We use the correct geometry in a form that stays exact as
``beta -> 0``: with ``d = (l + r) / 2``, ``P' - P = d * sinc(beta / 2) * (cos(t + beta/2),
sin(t + beta/2))``, identical to corrected Eq. (4) for ``beta != 0`` and to Eq. (5) for
``beta = 0``. Poses are in metres with y up (the ROS map frame), never in pixels.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class Pose:
    """Position in metres (y up) and heading in radians, counter-clockwise from +x, in [0, 2 pi)."""

    x: float
    y: float
    theta: float


#: Planning keeps the disc this much further from walls and closures than its radius (metres),
#: so every point of the robot clears them by at least this, whatever the rounding.
CLEARANCE_MARGIN = 0.01


@dataclass(frozen=True)
class RobotModel:
    """A differential-drive robot: the figures the path follower respects at every control step."""

    name: str
    wheel_separation: float  # W_r, metres
    max_speed: float  # m/s, forward
    max_accel: float  # m/s^2, speeding up and slowing down in normal driving
    max_turn_rate: float  # rad/s
    radius: float  # m: the footprint, a disc about the point between the wheels
    max_decel: float  # m/s^2: the hardest braking allowed, for emergencies only
    max_angular_accel: float  # rad/s^2

    @property
    def planning_radius(self) -> float:
        """The radius every planner uses for this robot: its disc plus :data:`CLEARANCE_MARGIN`."""
        return self.radius + CLEARANCE_MARGIN

    def as_json(self) -> dict[str, object]:
        return {
            "name": self.name,
            "radius_m": self.radius,
            "max_speed_mps": self.max_speed,
            "max_accel_mps2": self.max_accel,
            "max_decel_mps2": self.max_decel,
            "max_angular_speed_rps": self.max_turn_rate,
            "max_angular_accel_rps2": self.max_angular_accel,
        }


PRESETS = {
    # Pioneer P3-DX: 381 mm wide body, 195 mm wheels on a track of about 330 mm, swing radius
    # 26.7 cm and a top speed of 1.2 m/s (Adept MobileRobots P3-DX datasheet); ARIA's default
    # translational acceleration is 300 mm/s^2 and its default rotational velocity limit 100 deg/s.
    # Ours, not from a data sheet (the firmware's absolute maxima are read from the robot at
    # connect time and not published): emergency braking 1.0 m/s^2 and angular acceleration
    # 100 deg/s^2, both conservative for a 9 kg base.
    "p3dx": RobotModel("Pioneer P3-DX", 0.33, 1.2, 0.3, math.radians(100), 0.267, 1.0, math.radians(100)),
    # TurtleBot 2 on a Kobuki base: wheel separation 230 mm, top speed 0.7 m/s and 180 deg/s
    # (Kobuki user guide), 354 mm diameter; 0.5 m/s^2 is a conservative acceleration limit
    # (the Kobuki velocity smoother's defaults are of that order).
    # Ours, not from a data sheet: emergency braking 1.0 m/s^2, angular acceleration 180 deg/s^2.
    "turtlebot": RobotModel("TurtleBot 2 (Kobuki)", 0.23, 0.7, 0.5, math.radians(180), 0.177, 1.0, math.radians(180)),
}


def turn_geometry(pose: Pose, l: float, r: float, wheel_separation: float) -> tuple[float, float, float, float]:
    """Eqs. (1)-(3) as printed: (beta, R, Cx, Cy) for a turning step (r != l)."""
    beta = (r - l) / wheel_separation
    radius = l / beta
    arm = radius + wheel_separation / 2.0
    cx = pose.x - arm * math.sin(pose.theta)
    cy = pose.y + arm * math.cos(pose.theta)
    return beta, radius, cx, cy


def step(pose: Pose, l: float, r: float, wheel_separation: float) -> Pose:
    """The pose after the wheels travel ``l`` (left) and ``r`` (right) metres."""
    beta = (r - l) / wheel_separation
    d = 0.5 * (l + r)
    half = 0.5 * beta
    sinc = math.sin(half) / half if abs(half) > 1e-9 else 1.0 - half * half / 6.0
    heading = pose.theta + half
    return Pose(
        pose.x + d * sinc * math.cos(heading),
        pose.y + d * sinc * math.sin(heading),
        (pose.theta + beta) % TWO_PI,
    )


def step_eq4_corrected(pose: Pose, l: float, r: float, wheel_separation: float) -> Pose:
    """Eqs. (1)-(4) literally, with the sign of Eq. (4) corrected; for tests and readers."""
    if r == l:
        return Pose(pose.x + l * math.cos(pose.theta), pose.y + l * math.sin(pose.theta), pose.theta)
    beta, radius, cx, cy = turn_geometry(pose, l, r, wheel_separation)
    theta = (pose.theta + beta) % TWO_PI
    arm = radius + wheel_separation / 2.0
    return Pose(cx + arm * math.sin(theta), cy - arm * math.cos(theta), theta)


def step_eq4_as_printed(pose: Pose, l: float, r: float, wheel_separation: float) -> Pose:
    """Eq. (4) exactly as the paper prints it (``C - ...``): wrong, kept to show that it is."""
    beta, radius, cx, cy = turn_geometry(pose, l, r, wheel_separation)
    theta = (pose.theta + beta) % TWO_PI
    arm = radius + wheel_separation / 2.0
    return Pose(cx - arm * math.sin(theta), cy + arm * math.cos(theta), theta)

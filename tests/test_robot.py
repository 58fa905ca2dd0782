"""The paper's motion model with Eq. (4) corrected, checked against geometry and integration."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tvo_core.robot.model import PRESETS, Pose, step, step_eq4_as_printed, step_eq4_corrected

W = 0.33


def close(a: Pose, b: Pose, tol=1e-9):
    dtheta = (a.theta - b.theta + math.pi) % (2 * math.pi) - math.pi
    return math.hypot(a.x - b.x, a.y - b.y) < tol and abs(dtheta) < tol


def test_straight_step_moves_by_l():
    p = step(Pose(1.0, 2.0, math.radians(30)), 0.5, 0.5, W)
    assert (p.x, p.y) == pytest.approx((1.0 + 0.5 * math.cos(math.radians(30)), 2.0 + 0.5 * math.sin(math.radians(30))))
    assert p.theta == pytest.approx(math.radians(30))


def test_spin_in_place_keeps_position():
    p = step(Pose(1.0, 2.0, 0.4), -0.1, 0.1, W)
    assert (p.x, p.y) == pytest.approx((1.0, 2.0), abs=1e-12)
    assert p.theta == pytest.approx(0.4 + 0.2 / W)


def test_full_circle_returns_to_start():
    pose = Pose(0.3, -0.2, 1.0)
    l, r = 0.01, 0.02  # beta = 0.01 / W per step
    n = 2 * math.pi / ((r - l) / W)
    steps = int(round(n))
    scale = n / steps
    for _ in range(steps):
        pose = step(pose, l * scale, r * scale, W)
    assert close(pose, Pose(0.3, -0.2, 1.0), tol=1e-9)


def test_left_turn_goes_left():
    p = step(Pose(0.0, 0.0, 0.0), 0.1, 0.2, W)  # right wheel faster: counter-clockwise
    assert p.y > 0 and p.theta > 0


def test_tiny_beta_converges_to_the_straight_formula():
    start = Pose(0.0, 0.0, 0.7)
    straight = step(start, 0.2, 0.2, W)
    for eps in (1e-4, 1e-7, 1e-10, 1e-13):
        bent = step(start, 0.2, 0.2 + eps, W)
        assert math.hypot(bent.x - straight.x, bent.y - straight.y) < 2 * eps + 1e-15


@settings(max_examples=200, deadline=None)
@given(st.floats(-2, 2), st.floats(-2, 2), st.floats(0, 2 * math.pi), st.floats(-0.3, 0.3), st.floats(-0.3, 0.3))
def test_matches_corrected_eq4_and_fine_integration(x, y, theta, l, r):
    start = Pose(x, y, theta)
    ours = step(start, l, r, W)
    if abs(r - l) > 1e-6:
        assert close(ours, step_eq4_corrected(start, l, r, W), tol=1e-9)
    # Unicycle ODE integrated in many small steps: v = (l + r) / 2, omega = (r - l) / W per unit time.
    n = 2000
    px, py, pt = x, y, theta
    v, w = (l + r) / 2 / n, (r - l) / W / n
    for _ in range(n):
        mid = pt + w / 2
        px += v * math.cos(mid)
        py += v * math.sin(mid)
        pt += w
    assert close(ours, Pose(px, py, pt % (2 * math.pi)), tol=1e-6)


def test_eq4_as_printed_is_wrong():
    start = Pose(0.0, 0.0, 0.0)
    right = step(start, 0.1, 0.2, W)
    printed = step_eq4_as_printed(start, 0.1, 0.2, W)
    assert math.hypot(printed.x - right.x, printed.y - right.y) > 0.5  # lands on the far side of C


def test_presets_are_plausible():
    for robot in PRESETS.values():
        assert 0.1 < robot.wheel_separation < 0.5
        assert 0.3 <= robot.max_speed <= 1.5 and robot.max_accel > 0 and robot.radius > robot.wheel_separation / 2

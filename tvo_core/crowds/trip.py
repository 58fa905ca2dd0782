"""One robot trip among people, and what it measured.

The robot follows the route tvo plans for its disc (:class:`tvo_core.robot.simulate.Mission`:
walls and the active closures grown by its planning radius, straight legs, turns on the spot),
replanning when the active closures change, and keeps every limit of its model. People are
its only moving obstacles; it reacts to them as Nav2's collision monitor does, by zones round
its footprint, counted on the people ahead of its centre (a disc turning on the spot sweeps
nothing, so turns are never held):

* **stop**: a person's body within ``STOP_GAP_M`` of the robot's: it stops at once, at its
  emergency rate (``max_decel``) where its normal rate would not stop it in time; such a brake
  harder than ``max_accel`` is counted as a hard brake;
* **slowdown**: within ``SLOW_GAP_M``: at most ``SLOW_RATIO`` of its top speed.

People see the robot as a body and give it a wider berth than each other (:mod:`.walkers`).
Nothing stops a person walking into a robot that stands still, so contacts can happen; every
one is counted (a gap below zero), never hidden.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass, field
from datetime import datetime, timedelta, tzinfo

import numpy as np

from ..errors import NoPathError
from ..maps.grid import OccupancyGrid
from ..planning.planner import Point
from ..robot.model import RobotModel
from ..robot.simulate import Mission, Route
from ..schedules.closure import Closure
from ..schedules.timeline import active, next_change
from .walkers import Walkers

STOP_GAP_M = 0.3
SLOW_GAP_M = 1.0
SLOW_RATIO = 0.3
#: A trip not arrived after this many times its time on an empty route, plus this, is ended
#: there and counted as not arrived (a robot that waits for people can wait for ever in a jam).
LIMIT_FACTOR, LIMIT_SLACK_S = 2.0, 180.0
#: Gaps the experiment counts people within, metres (body to body).
NEAR_M, CLOSE_M = 1.2, 0.5
RATE_HZ = 20.0


@dataclass
class TripRecord:
    """What one trip measured. ``frames``: (t, x, y, theta) of the robot in pixels (theta in the
    ROS frame, as ``tvo simulate``), and the people (id, x, y) in pixels, when asked for."""

    trip_s: float = 0.0
    arrived: bool = False
    stops: int = 0
    hard_brakes: int = 0
    min_gap_m: float = math.inf
    people_within_0_5m: int = 0
    people_within_1_2m: int = 0
    person_seconds_within_1_2m: float = 0.0
    contacts: int = 0
    distance_m: float = 0.0
    frames: list[tuple[float, float, float, float]] = field(default_factory=list)
    people: list[list[tuple[int, float, float]]] = field(default_factory=list)


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2 * math.pi) - math.pi


class _Robot:
    """The robot's state and controller, in metres of the pixel frame (x right, y down)."""

    def __init__(self, grid: OccupancyGrid, robot: RobotModel, start: Point, dt: float) -> None:
        self.res, self.model, self.dt = grid.resolution, robot, dt
        self.x, self.y = (start[0] + 0.5) * self.res, (start[1] + 0.5) * self.res
        self.theta = 0.0  # heading, y down: counter-clockwise on screen is negative
        self.v = self.w = 0.0
        self.waypoints: list[tuple[float, float]] = []
        self.turning = True

    def follow(self, route: Route) -> None:
        self.waypoints = [(float(x) * self.res, float(y) * self.res) for x, y in route.waypoints]
        self.turning = True

    def pixel(self) -> tuple[float, float]:
        return self.x / self.res, self.y / self.res

    def step(self, cap: float, emergency: bool) -> bool:
        """One control step towards the next waypoint at most at ``cap`` m/s; True if it braked
        harder than its normal rate. Turns on the spot, then drives straight."""
        m, dt = self.model, self.dt
        while self.waypoints and math.hypot(self.waypoints[0][0] - self.x, self.waypoints[0][1] - self.y) < 1e-6:
            self.x, self.y = self.waypoints.pop(0)
            self.turning = True
        if not self.waypoints:
            self.v = self.w = 0.0
            return False
        tx, ty = self.waypoints[0]
        heading = math.atan2(ty - self.y, tx - self.x)
        error = _wrap(heading - self.theta)
        if self.turning and self.v == 0.0:
            want = math.copysign(min(m.max_turn_rate, math.sqrt(2 * m.max_angular_accel * abs(error))), error)
            step = m.max_angular_accel * dt
            self.w = min(max(want, self.w - step), self.w + step)
            if abs(error) <= abs(self.w) * dt or abs(error) < 1e-9:
                self.theta, self.w, self.turning = heading, 0.0, False
            else:
                self.theta = _wrap(self.theta + self.w * dt)
            return False
        self.w = 0.0
        remaining = math.hypot(tx - self.x, ty - self.y)
        if abs(error) > 1e-6:  # the way on is not straight ahead: stop at the normal rate, then turn
            self.v = max(0.0, self.v - m.max_accel * dt)
            self.x += self.v * dt * math.cos(self.theta)
            self.y += self.v * dt * math.sin(self.theta)
            self.turning = self.v == 0.0
            return False
        # The fastest speed from which steps slowing by max_accel * dt still stop on the waypoint:
        # v dt + (v - a dt) dt + ... = v^2 / 2a + v dt / 2 <= remaining.
        a_dt = m.max_accel * dt
        stoppable = (-a_dt + math.sqrt(a_dt * a_dt + 8 * m.max_accel * remaining)) / 2
        target = min(m.max_speed, cap, stoppable)
        hard = False
        if target >= self.v:
            self.v = min(target, self.v + m.max_accel * dt)
        elif emergency and self.v - m.max_accel * dt > target:
            self.v = max(target, self.v - m.max_decel * dt)
            hard = m.max_decel > m.max_accel
        else:
            self.v = max(target, self.v - m.max_accel * dt)
        travel = self.v * dt
        if travel >= remaining:
            self.x, self.y = tx, ty
            self.waypoints.pop(0)
            self.turning = True
            self.v = 0.0 if not self.waypoints else self.v
            if self.waypoints:
                nx, ny = self.waypoints[0]
                if abs(_wrap(math.atan2(ny - ty, nx - tx) - self.theta)) > 1e-6:
                    self.v = 0.0  # the next leg starts with a turn on the spot
                else:
                    self.turning = False
        else:
            self.x += travel * math.cos(self.theta)
            self.y += travel * math.sin(self.theta)
        return hard

    @property
    def done(self) -> bool:
        return not self.waypoints


#: How far ahead (metres) and how finely (pixels) the robot reads the slow zones on its way.
ZONE_LOOKAHEAD_M, ZONE_STEP_PX = 3.0, 0.25


def _zone_cap(robot: _Robot, speeds: np.ndarray | None) -> float:
    """The fastest the robot may go now for the slow zones: at most the limit where it is, and
    slow enough to brake at its normal rate to each limit ahead on this leg before reaching it
    (a step early, for the discrete steps)."""
    if speeds is None or not robot.waypoints:
        return math.inf
    res, m, dt = robot.res, robot.model, robot.dt
    tx, ty = robot.waypoints[0]
    length = min(math.hypot(tx - robot.x, ty - robot.y), ZONE_LOOKAHEAD_M)
    n = max(2, math.ceil(length / res / ZONE_STEP_PX) + 1)
    along = np.linspace(0.0, length, n)
    ux, uy = math.cos(robot.theta), math.sin(robot.theta)
    xs = np.clip(((robot.x + ux * along) / res).astype(np.int64), 0, speeds.shape[1] - 1)
    ys = np.clip(((robot.y + uy * along) / res).astype(np.int64), 0, speeds.shape[0] - 1)
    limits = speeds[ys, xs]
    a, a_dt = m.max_accel, m.max_accel * dt
    # v^2 + a dt v - (L^2 + 2 a d) <= 0: from v, steps slowing by a dt reach L within d
    d = np.maximum(0.0, along - m.max_speed * dt - res * ZONE_STEP_PX)
    reach = (-a_dt + np.sqrt(a_dt * a_dt + 4 * (limits * limits + 2 * a * d))) / 2
    return float(min(limits[0], reach.min()))


def _gaps(robot: _Robot, radius: float, people: Walkers) -> np.ndarray:
    """Every person's body-to-body gap to the robot, metres."""
    return np.asarray(np.hypot(people.pos[:, 0] - robot.x, people.pos[:, 1] - robot.y) - people.rad - radius)


def _zones(robot: _Robot, gaps: np.ndarray, people: Walkers) -> tuple[float, bool]:
    """The speed cap the zones give for the people ahead, and whether the stop zone holds one."""
    if not len(gaps) or len(gaps) != len(people.ids):
        return math.inf, False
    if gaps.min() >= SLOW_GAP_M:
        return math.inf, False
    dx, dy = people.pos[:, 0] - robot.x, people.pos[:, 1] - robot.y
    ahead = dx * math.cos(robot.theta) + dy * math.sin(robot.theta) > 0
    if np.any(ahead & (gaps < STOP_GAP_M)):
        return 0.0, True
    if np.any(ahead & (gaps < SLOW_GAP_M)):
        return SLOW_RATIO * robot.model.max_speed, False
    return math.inf, False


@dataclass
class Moment:
    """The trip after one control step: the robot, the people, what its monitor sees."""

    t: float  # seconds since departure
    robot: _Robot
    people: Walkers
    gaps: np.ndarray  # each person's body to the robot's, metres (what the monitor sees next)
    active: tuple[Closure, ...]
    hard: bool  # it braked harder than its normal rate in this step
    held: bool  # standing for people (not for a turn, nor to replan)


def trip_limit_s(grid: OccupancyGrid, start: Point, goal: Point, robot: RobotModel) -> float:
    """How long a trip from ``start`` to ``goal`` may take before it is ended (``LIMIT_FACTOR``
    times its time on the empty route, plus ``LIMIT_SLACK_S``)."""
    free = Mission(grid, (), goal, robot).route((start[0] + 0.5, start[1] + 0.5), ())
    return LIMIT_FACTOR * free.length * grid.resolution / robot.max_speed + LIMIT_SLACK_S


def warm_up(people: Walkers, warmup_s: float, dt: float) -> float:
    """Walk ``people`` for ``warmup_s`` with no robot (the passage as full as it is in the
    steady state); the people's clock after it."""
    t_people = 0.0
    while t_people + dt <= warmup_s + 1e-9:
        people.step(t_people, dt)
        t_people += dt
    return t_people


def moments(
    grid: OccupancyGrid,
    mission: Mission,
    closures: tuple[Closure, ...],
    tz: tzinfo,
    depart: datetime,
    start: Point,
    people: Walkers,
    warmup_s: float,
    *,
    limit_s: float,
) -> Iterator[Moment]:
    """The trip from ``start`` to the mission's goal leaving at ``depart`` through ``people``, one
    control step at a time, until it arrives or ``limit_s`` has passed."""
    dt = 1.0 / RATE_HZ
    t_people = warm_up(people, warmup_s, dt)
    robot = _Robot(grid, mission.robot, start, dt)
    active_set = active(closures, depart, tz)
    change = next_change(closures, depart, tz) if closures else None
    robot.follow(mission.route((start[0] + 0.5, start[1] + 0.5), active_set))
    replan = False
    t = 0.0
    radius = mission.robot.radius
    gaps = _gaps(robot, radius, people)
    while True:
        now = depart + timedelta(seconds=t)
        if change is not None and now >= change:
            before = {c.id for c in active_set}
            active_set = active(closures, now, tz)
            change = next_change(closures, now, tz)
            # A closure lifting leaves the route as safe as it was: only a new one asks for a new route.
            replan = replan or not {c.id for c in active_set} <= before
        cap, emergency = _zones(robot, gaps, people)
        cap = min(cap, _zone_cap(robot, mission.speeds(active_set)))
        if replan:
            cap = 0.0  # stop (at the normal rate), then plan from where it stands
            if robot.v == 0.0:
                replan = False
                try:
                    robot.follow(mission.route(robot.pixel(), active_set))
                except NoPathError:
                    pass  # keep the route it has (tvo simulate waits for the way to open; here it goes on)
        hard = robot.step(cap, emergency)
        held = cap == 0.0 and not replan and robot.v == 0.0 and not robot.turning
        vx, vy = robot.v * math.cos(robot.theta), robot.v * math.sin(robot.theta)
        people.step(t_people, dt, np.array([robot.x, robot.y, vx, vy, radius]))
        t_people += dt
        t += dt
        gaps = _gaps(robot, radius, people)  # what the monitor sees at the next step
        yield Moment(t, robot, people, gaps, active_set, hard, held)
        if robot.done or t > limit_s:
            return


def drive_among(
    grid: OccupancyGrid,
    mission: Mission,
    closures: tuple[Closure, ...],
    tz: tzinfo,
    depart: datetime,
    start: Point,
    people: Walkers,
    warmup_s: float,
    *,
    limit_s: float,
    trace: bool = False,
) -> TripRecord:
    """Drive ``start`` to the mission's goal leaving at ``depart`` through ``people``, whose
    clock began ``warmup_s`` before (so the passage is as full as it is in the steady state)."""
    dt = 1.0 / RATE_HZ
    record = TripRecord()
    near: set[int] = set()
    close: set[int] = set()
    touching: set[int] = set()
    stopped_for_people = braking_hard = False
    t = 0.0
    for moment in moments(grid, mission, closures, tz, depart, start, people, warmup_s, limit_s=limit_s):
        robot, gaps, t = moment.robot, moment.gaps, moment.t
        if moment.hard and not braking_hard:
            record.hard_brakes += 1
        braking_hard = moment.hard
        if moment.held:
            if not stopped_for_people:
                record.stops += 1
            stopped_for_people = True
        elif robot.v > 0:
            stopped_for_people = False
        record.distance_m += robot.v * dt
        if len(gaps):
            record.min_gap_m = min(record.min_gap_m, float(gaps.min()))
            ids = people.ids
            near.update(int(i) for i in ids[gaps < NEAR_M])
            close.update(int(i) for i in ids[gaps < CLOSE_M])
            touching.update(int(i) for i in ids[gaps < 0])
            record.person_seconds_within_1_2m += float(np.count_nonzero(gaps < NEAR_M)) * dt
        if trace:
            px, py = robot.pixel()
            record.frames.append((round(t, 3), px, py, (-robot.theta) % (2 * math.pi)))
            record.people.append(
                [(int(i), float(x / robot.res), float(y / robot.res)) for i, (x, y) in zip(people.ids, people.pos)]
            )
        record.arrived = robot.done
    record.trip_s = t
    record.people_within_1_2m, record.people_within_0_5m, record.contacts = len(near), len(close), len(touching)
    return record

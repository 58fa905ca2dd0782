"""A mission on a schedule: the robot drives, and replans exactly when the active set changes.

``simulate`` is a generator of frames (state plus the events of that step) that the console
animates and the CLI runs to the end. Between changes of the active closures the plan is reused;
at each change the robot brakes, the map is merged again and it replans from where it stopped.
It never reads the wall clock: the departure time comes in and time advances by ``dt``.

Safety with the robot's body, each tested on traces:
* it plans on the *safe grid*: walls and active closures grown by its planning radius by the
  exact rule of :mod:`tvo_core.planning.footprint`, so anywhere in a free cell the whole disc is
  clear; it drives straight segments through free cells only and turns on the spot, so it never
  cuts a corner (:mod:`tvo_core.robot.control`);
* every limit of the robot holds at every step: speed, acceleration, turn rate and angular
  acceleration always, and braking at ``max_decel`` only in an emergency;
* when a closure opens, it brakes: normally if it can stop clear of the closure, else at
  ``max_decel``. If it then stands in the closure (it opened over the robot, or too close to
  stop), it leaves by the shortest way that is safe from walls for its disc and leads towards
  the goal (an ``escape``; ``Frame.escaping`` marks those steps), then goes on;
* if the goal is cut off it stops, says which closures are to blame, and resumes when a window ends.

The escape itself is :mod:`tvo_core.planning.escape`'s, the controller :mod:`.control`'s. Over
400 lines because a mission is one state machine (drive, brake, escape, wait, resume) whose steps
share the plan, the pose and the clock.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from datetime import datetime, timedelta, tzinfo
from typing import Literal

import numpy as np

from ..errors import NoPathError
from ..maps.grid import OccupancyGrid
from ..planning.escape import escape_route
from ..planning.footprint import blocks, inflate_walls
from ..planning.planner import Point, plan
from ..planning.sight import visible, waypoints
from ..planning.slow_zones import Pace, plan_timed, speed_field
from ..planning.with_closures import closed, connects, keepouts, to_blame
from ..schedules.closure import Closure
from ..schedules.timeline import active, next_change
from .control import braking, braking_distance, drive_profile, limited_profile, move, turn_profile
from .model import Pose, RobotModel

#: Leaving a closure: exits up to this far (metres) beyond the nearest are weighed, the nearest
#: in each of a number of directions, by the way out counted this many times plus the way on.
ESCAPE_REACH_M = 4.0
ESCAPE_SECTORS = 16
#: Pixels between the points looked at along the heading for driving on out of a closure.
DRIVE_THROUGH_STEP = 0.25
#: Pixels between the points of a straight at which the slow zones' limits are read.
CAP_STEP = 0.25


#: What a mission reports, as types: a kind the core never emits cannot be handled by mistake.
EventKind = Literal["depart", "closures", "replan", "escape", "blocked", "resume", "arrived", "timeout", "stopped"]
Status = Literal["driving", "waiting", "arrived", "stopped"]


@dataclass(frozen=True)
class Event:
    t_s: float
    kind: EventKind
    detail: str


@dataclass(frozen=True, eq=False)
class Frame:
    """The state after one control step, in map pixels for drawing (y down)."""

    t_s: float
    at: datetime
    x: float  # pixels, fractional: cell (i, j) covers [i, i+1) x [j, j+1)
    y: float
    theta: float  # radians, counter-clockwise from +x with y up (the ROS map frame)
    speed: float
    status: Status
    active: tuple[str, ...]
    path: np.ndarray  # (N, 2) cells of the plan being followed
    distance_m: float
    events: tuple[Event, ...] = field(default=())
    turn_rate: float = 0.0  # rad/s, counter-clockwise
    escaping: bool = False  # inside (or braking into) a closure that opened too close to avoid
    people: np.ndarray | None = None  # (N, 2) pixels: the people walking round it, on a trip among a crowd


@dataclass(frozen=True)
class Route:
    cells: np.ndarray  # (N, 2) cells from where the robot is to the goal
    waypoints: np.ndarray  # (K, 2) fractional pixels to drive through, in order
    escape_until: int  # waypoints before this index lead out of a closure
    length: float  # cells, the planned path from the robot's cell
    final: bool = True  # it ends on the goal (else it only leads out of a closure, to wait there)


def disc_overlaps(cells: np.ndarray, point: tuple[float, float], radius: float) -> bool:
    """Whether a disc of ``radius`` (pixels) at ``point`` (fractional pixels) overlaps a true cell
    of ``cells`` (each the square [i, i+1) x [j, j+1)): exact, not a cell's worth conservative."""
    px, py = point
    h, w = cells.shape
    x0, x1 = max(0, math.floor(px - radius)), min(w, math.floor(px + radius) + 1)
    y0, y1 = max(0, math.floor(py - radius)), min(h, math.floor(py + radius) + 1)
    ys, xs = np.nonzero(cells[y0:y1, x0:x1])
    if not len(xs):
        return False
    gap_x = np.maximum(0.0, np.abs(xs + x0 + 0.5 - px) - 0.5)
    gap_y = np.maximum(0.0, np.abs(ys + y0 + 0.5 - py) - 0.5)
    return bool((np.hypot(gap_x, gap_y) < radius).any())


class Mission:
    """The planning side of a simulation: the safe grids, and routes from a point."""

    def __init__(self, grid: OccupancyGrid, closures: Sequence[Closure], goal: Point, robot: RobotModel) -> None:
        self.grid = grid
        self.closures = tuple(closures)
        self.goal = goal
        self.robot = robot
        self.walls = grid.blocked()
        self.radius = robot.planning_radius / grid.resolution
        self.safe_walls = inflate_walls(self.walls, self.radius)
        self.pace = Pace(robot.max_speed, grid.resolution)
        self._speeds: dict[tuple[str, ...], np.ndarray | None] = {}

    def safe_grid(self, active_set: Sequence[Closure]) -> np.ndarray:
        return closed(self.safe_walls, active_set, self.radius)

    def speeds(self, active_set: Sequence[Closure]) -> np.ndarray | None:
        """The fastest the centre may go in each cell with ``active_set``'s slow zones (grown by the
        robot's radius: the body is slowed as soon as it overlaps one); None with no zone active."""
        key = tuple(c.id for c in active_set if c.limit is not None)
        if key not in self._speeds:
            self._speeds[key] = speed_field(self.walls.shape, active_set, self.radius, self.robot.max_speed)
        return self._speeds[key]

    def near(self, active_set: Sequence[Closure], cell: Point) -> list[str]:
        """The closures (grown by the robot's radius) that ``cell`` is in; slow zones are driven through."""
        return [c.id for c in active_set if c.is_keepout and blocks(c.shape, cell, self.radius)]

    def route(self, point: tuple[float, float], active_set: Sequence[Closure]) -> Route:
        """The way from ``point`` (fractional pixels) to the goal; NoPathError names the culprits."""
        safe = self.safe_grid(active_set)
        gx, gy = self.goal
        if safe[gy, gx]:
            covering = self.near(active_set, self.goal)
            if covering:
                raise NoPathError(
                    f"the goal is inside active closure {', '.join(repr(c) for c in covering)}",
                    blocking=tuple(covering),
                )
            raise NoPathError("the goal is too close to an obstacle or the map's edge for the robot's radius")
        cell = (int(math.floor(point[0])), int(math.floor(point[1])))
        escape: list[Point] = []
        start = cell
        if safe[cell[1], cell[0]]:
            escape = self._escape(cell, safe)
            if not escape:
                raise NoPathError("the robot is walled in by the closures")
            start = escape[-1]
        speeds = self.speeds(active_set)
        try:
            main = (
                plan(safe, start, self.goal)
                if speeds is None
                else plan_timed(safe, speeds, start, self.goal, self.pace)
            )
        except NoPathError as exc:
            culprits = to_blame(keepouts(active_set), lambda others: connects(self.safe_grid(others), start, self.goal))
            if culprits:
                verb = "is" if len(culprits) == 1 else "are"
                raise NoPathError(
                    f"no way to the goal while {', '.join(repr(c) for c in culprits)} {verb} closed",
                    blocking=tuple(culprits),
                ) from None
            raise NoPathError(f"no way to the goal: {exc}") from None
        if not escape:
            return Route(main.cells, waypoints(safe, main.cells, point), 0, main.length)
        out_cells = np.array(escape, dtype=np.int64).reshape(-1, 2)
        leave = waypoints(self.safe_walls, out_cells, point)
        rest = waypoints(safe, main.cells, (start[0] + 0.5, start[1] + 0.5))
        cells = np.vstack([out_cells[:-1], main.cells])
        return Route(cells, np.vstack([leave, rest]), len(leave), main.length)

    def way_out(self, point: tuple[float, float], active_set: Sequence[Closure]) -> Route | None:
        """Out of the closures the robot stands in, to wait outside them; None if it stands in none."""
        safe = self.safe_grid(active_set)
        cell = (int(math.floor(point[0])), int(math.floor(point[1])))
        if not safe[cell[1], cell[0]]:
            return None
        escape = self._escape(cell, safe)
        if not escape:
            return None
        cells = np.array(escape, dtype=np.int64).reshape(-1, 2)
        leave = waypoints(self.safe_walls, cells, point)
        return Route(cells, leave, len(leave), float(len(cells)), final=False)

    def _escape(self, cell: Point, safe: np.ndarray) -> list[Point]:
        """The way out of the closures from ``cell`` (see :mod:`tvo_core.planning.escape`)."""
        slack = ESCAPE_REACH_M / self.grid.resolution
        return escape_route(self.safe_walls, safe, cell, self.goal, slack=slack, sectors=ESCAPE_SECTORS)


def simulate(
    grid: OccupancyGrid,
    closures: Sequence[Closure],
    tz: tzinfo,
    depart: datetime,
    start: Point,
    goal: Point,
    robot: RobotModel,
    *,
    rate_hz: float = 20.0,
    limit_s: float = 6 * 3600.0,
) -> Iterator[Frame]:
    """Drive from ``start`` to ``goal`` leaving at ``depart``; yields a frame per control step."""
    dt = 1.0 / rate_hz
    mission = Mission(grid, closures, goal, robot)
    check_ends(grid, mission, start, goal)
    return _Drive(grid, mission, tz, depart, start, robot, dt, limit_s).run()


def check_ends(grid: OccupancyGrid, mission: Mission, start: Point, goal: Point) -> None:
    """:class:`NoPathError` if the start or the goal is off the map, on a wall or too close to one."""
    for which, (px, py) in (("start", start), ("goal", goal)):
        if not grid.contains(px, py):
            raise NoPathError(f"{which} ({px}, {py}) is outside the map ({grid.width} x {grid.height} pixels)")
        if mission.walls[py, px]:
            raise NoPathError(f"{which} ({px}, {py}) is on an occupied or unknown cell")
        if mission.safe_walls[py, px]:
            raise NoPathError(
                f"{which} ({px}, {py}) is too close to a wall for the robot's radius ({mission.robot.radius:.3f} m)"
            )


class _Drive:
    """The driving side: one control step at a time, through the queued profile of the current leg."""

    def __init__(
        self,
        grid: OccupancyGrid,
        mission: Mission,
        tz: tzinfo,
        depart: datetime,
        start: Point,
        robot: RobotModel,
        dt: float,
        limit_s: float,
    ) -> None:
        self.grid, self.mission, self.tz, self.robot, self.dt, self.limit_s = grid, mission, tz, robot, dt, limit_s
        self.depart = depart
        x, y = grid.pixel_to_map(start[0] + 0.5, start[1] + 0.5)
        self.pose = Pose(x, y, 0.0)
        self.t_s = 0.0
        self.steps = 0
        self.now = depart
        self.speed = self.rate = 0.0
        self.distance = 0.0
        self.events: list[Event] = []
        self.active_set = active(mission.closures, depart, tz)
        self.change_at = next_change(mission.closures, depart, tz)
        self.route: Route | None = None
        self.leg = 0  # the waypoint being driven to
        self.queue: list[tuple[str, np.ndarray]] = []  # ("turn" | "drive" | "leave" | "brake", per-step values)
        self.status: Status = "driving"
        self.escaping = False
        self.replan_pending = False
        self.replans = 0
        self._target = (x, y, 0.0)  # where the current leg ends, and its heading

    # -- geometry ---------------------------------------------------------------------------

    def pixel(self) -> tuple[float, float]:
        px, py = self.grid.map_to_pixel(self.pose.x, self.pose.y)
        return float(px), float(py)

    def cell(self) -> Point:
        px, py = self.pixel()
        return int(min(max(math.floor(px), 0), self.grid.width - 1)), int(
            min(max(math.floor(py), 0), self.grid.height - 1)
        )

    def frame(self) -> Frame:
        px, py = self.pixel()
        path = self.route.cells if self.route is not None else np.array([self.cell()], dtype=np.int64)
        out = Frame(
            self.t_s,
            self.now,
            px,
            py,
            self.pose.theta,
            self.speed,
            self.status,
            tuple(c.id for c in self.active_set),
            path,
            self.distance,
            tuple(self.events),
            self.rate,
            self.escaping,
        )
        self.events.clear()
        return out

    # -- planning -------------------------------------------------------------------------------

    def replan(self, reason: str | None) -> None:
        here = self.cell()
        inside = self.mission.near(self.active_set, here)
        try:
            route = self.mission.route(self.pixel(), self.active_set)
        except NoPathError as exc:
            out = self.mission.way_out(self.pixel(), self.active_set)
            if out is not None:  # cut off, and standing in a closure: leave it, then wait outside
                self.route, self.leg, self.queue, self.status, self.escaping = out, 0, [], "driving", True
                names = ", ".join(repr(n) for n in inside)
                self.events.append(
                    Event(
                        self.t_s,
                        "escape",
                        f"leaving closure {names} by the shortest way out, to wait outside it: {exc}",
                    )
                )
                return
            self.route, self.status, self.queue = None, "waiting", []
            until = (
                f"; waiting for the next change at {self.change_at.astimezone(self.tz):%H:%M:%S}"
                if self.change_at
                else ""
            )
            self.events.append(Event(self.t_s, "blocked", f"{exc}{until}"))
            return
        if self.status == "waiting":
            self.events.append(Event(self.t_s, "resume", "a way to the goal is open again"))
        self.status = "driving"
        self.route, self.leg, self.queue = route, 0, []
        self.escaping = route.escape_until > 0
        if route.escape_until and inside:
            self.events.append(
                Event(
                    self.t_s,
                    "escape",
                    f"leaving closure {', '.join(repr(n) for n in inside)} by the "
                    f"shortest way out that leads towards the goal "
                    f"({route.escape_until} segment(s))",
                )
            )
        if reason:
            self.events.append(Event(self.t_s, "replan", f"{reason}: {route.length:.0f} px to go"))

    def closures_changed(self) -> None:
        previous = {c.id for c in self.active_set}
        self.active_set = active(self.mission.closures, self.now, self.tz)
        self.change_at = next_change(self.mission.closures, self.now, self.tz)
        current = {c.id for c in self.active_set}
        if current == previous:
            return
        opened, closed = sorted(previous - current), sorted(current - previous)
        parts = ([f"closed: {', '.join(closed)}"] if closed else []) + (
            [f"lifted: {', '.join(opened)}"] if opened else []
        )
        self.events.append(Event(self.t_s, "closures", "; ".join(parts)))
        self.replans += 1
        if self.speed > 0 or self.rate != 0:
            self.replan_pending = True
            self._brake()
        else:
            self.replan("closures changed")

    def _brake(self) -> None:
        """Stop before replanning: at the normal rate if that stops clear of the new closures, else hard."""
        robot, dt = self.robot, self.dt
        safe = self.mission.safe_grid(self.active_set)
        px, py = self.pixel()
        reach = braking_distance(self.speed, robot.max_accel, dt) / self.grid.resolution
        ahead = (px + reach * math.cos(self.pose.theta), py - reach * math.sin(self.pose.theta))
        decel = robot.max_accel
        cx, cy = self.cell()
        if (safe[cy, cx] or self._stops_inside()) and self._drive_through(safe):
            return
        if safe[cy, cx]:
            self.escaping = True  # it opened over the robot: stop, then leave it
        if self.speed > 0 and not visible(safe, (px, py), ahead):
            decel = robot.max_decel  # it opened too close to stop clear of it at the normal rate
            self.escaping = True
        speeds = braking(self.speed, decel, dt)
        rates = math.copysign(1.0, self.rate) * braking(abs(self.rate), robot.max_angular_accel, dt)
        n = max(len(speeds), len(rates))
        self.queue = [
            ("brake", np.column_stack([np.pad(speeds, (0, n - len(speeds))), np.pad(rates, (0, n - len(rates)))]))
        ]

    def _stops_inside(self) -> bool:
        """Whether even an emergency stop, straight on, ends with the robot's body over an active
        closure (it opened just ahead): driving on through is then less time in it than
        stopping there and turning back, and no sudden stop among its people."""
        if self.speed <= 0 or self.rate != 0.0:
            return False
        res = self.grid.resolution
        cells = closed(np.zeros_like(self.mission.walls), self.active_set, 0.0)
        hard = braking_distance(self.speed, self.robot.max_decel, self.dt) / res
        px, py = self.pixel()
        dx, dy = math.cos(self.pose.theta), -math.sin(self.pose.theta)
        radius = self.robot.radius / res
        return any(
            disc_overlaps(cells, (px + k * dx, py + k * dy), radius)
            for k in np.append(np.arange(0.0, hard, DRIVE_THROUGH_STEP), hard)
        )

    def _drive_through(self, safe: np.ndarray) -> bool:
        """A closure opened over the robot, or so close ahead that not even an emergency stop
        ends clear of it, as it drives straight on: if keeping its speed takes it out beyond (its
        disc clear of walls) with room to stop at the normal rate, clear of every closure, it
        does that, instead of an emergency stop among the people the closure is for; then it
        replans from where it stopped. False (nothing queued) if it cannot."""
        if self.speed <= 0 or self.rate != 0.0:
            return False
        robot, dt, res = self.robot, self.dt, self.grid.resolution
        px, py = self.pixel()
        dx, dy = math.cos(self.pose.theta), -math.sin(self.pose.theta)  # pixel rows grow downwards
        h, w = safe.shape
        cx, cy = self.cell()
        entered = bool(safe[cy, cx])  # in it already, or (just ahead of it) once the ray enters it
        out_at = None  # how far ahead the first cell out of every closure (and wall) lies
        for k in np.arange(DRIVE_THROUGH_STEP, ESCAPE_REACH_M / res, DRIVE_THROUGH_STEP):
            ix, iy = math.floor(px + k * dx), math.floor(py + k * dy)
            if not (0 <= ix < w and 0 <= iy < h):
                return False
            if not entered:
                entered = bool(safe[iy, ix])
                continue
            if not safe[iy, ix]:
                out_at = float(k)
                break
        # Out of it clear of walls (every cell the segment crosses, as the route is checked) ...
        if out_at is None or not visible(self.mission.safe_walls, (px, py), (px + out_at * dx, py + out_at * dy)):
            return False
        # ... and beyond it room to stop clear of every closure: the step that crosses the edge,
        # then braking from there.
        ahead = out_at + self.speed * dt / res
        reach = ahead + braking_distance(self.speed, robot.max_accel, dt) / res
        if not visible(safe, (px + out_at * dx, py + out_at * dy), (px + reach * dx, py + reach * dy)):
            return False
        cruise = np.full(max(1, math.ceil(out_at * res / (self.speed * dt))), self.speed)
        speeds = braking(self.speed, robot.max_accel, dt)
        self.queue = [
            ("leave", np.column_stack([cruise, np.zeros(cruise.size)])),
            ("brake", np.column_stack([speeds, np.zeros(speeds.size)])),
        ]
        self.escaping = True
        names = ", ".join(repr(n) for n in self.mission.near(self.active_set, self.cell()))
        self.events.append(
            Event(self.t_s, "escape", f"closure {names} opened over the robot: driving on out of it, then stopping")
        )
        return True

    # -- driving --------------------------------------------------------------------------------

    def next_leg(self) -> bool:
        """Queue the turn and the straight to the next waypoint; False when there is none left."""
        route = self.route
        if route is None or self.leg >= len(route.waypoints):
            return False
        tx, ty = route.waypoints[self.leg]
        target = self.grid.pixel_to_map(tx + 0.0, ty + 0.0)
        self.escaping = self.leg < route.escape_until
        dx, dy = target[0] - self.pose.x, target[1] - self.pose.y
        self.queue = []
        if math.hypot(dx, dy) > 1e-9:
            heading = math.atan2(dy, dx)
            self.queue.append(("turn", turn_profile(self.pose, heading, self.robot, self.dt)))
            caps = self._caps(target)
            if caps:
                top, accel = self.robot.max_speed, self.robot.max_accel
                drive = limited_profile(math.hypot(dx, dy), top, accel, self.dt, caps)
            else:
                drive = drive_profile(self.pose, target, self.robot, self.dt)
            self.queue.append(("drive", drive))
            self._target = (target[0], target[1], heading)
        else:
            self._target = (target[0], target[1], self.pose.theta)
        self.leg += 1
        return True

    def _caps(self, target: tuple[float, float]) -> list[tuple[float, float, float]]:
        """The stretches of the straight from here to ``target`` (metres along it) where an active
        slow zone holds, with its limit: sampled every :data:`CAP_STEP` pixels, each stretch widened
        by a sample at both ends so no cell of it is missed between two samples."""
        speeds = self.mission.speeds(self.active_set)
        if speeds is None:
            return []
        res = self.grid.resolution
        length = math.hypot(target[0] - self.pose.x, target[1] - self.pose.y)
        n = max(2, math.ceil(length / res / CAP_STEP) + 1)
        along = np.linspace(0.0, length, n)
        px, py = self.pixel()
        tx, ty = self.grid.map_to_pixel(target[0], target[1])
        xs = np.clip(np.floor(px + (tx - px) * along / max(length, 1e-12)).astype(np.int64), 0, speeds.shape[1] - 1)
        ys = np.clip(np.floor(py + (ty - py) * along / max(length, 1e-12)).astype(np.int64), 0, speeds.shape[0] - 1)
        limits = speeds[ys, xs]
        top = self.robot.max_speed
        caps: list[tuple[float, float, float]] = []
        step = length / (n - 1)
        for i in np.flatnonzero(limits < top):
            lo, hi, limit = float(along[i]) - step, float(along[i]) + step, float(limits[i])
            if caps and caps[-1][2] == limit and caps[-1][1] >= lo:
                caps[-1] = (caps[-1][0], hi, limit)
            else:
                caps.append((max(lo, -1.0), hi, limit))
        return caps

    def step(self) -> None:
        """One control step of whatever is queued."""
        while self.queue and len(self.queue[0][1]) == 0:
            kind, _ = self.queue.pop(0)
            self._finished(kind)
        if not self.queue:
            self.speed = self.rate = 0.0
            return
        kind, values = self.queue[0]
        value, self.queue[0] = values[0], (kind, values[1:])
        before = self.pose
        if kind == "turn":
            self.speed, self.rate = 0.0, float(value)
        elif kind == "drive":
            self.speed, self.rate = float(value), 0.0
        else:
            self.speed, self.rate = float(value[0]), float(value[1])
        self.pose = move(self.pose, self.speed, self.rate, self.robot, self.dt)
        self.distance += math.hypot(self.pose.x - before.x, self.pose.y - before.y)
        if len(self.queue[0][1]) == 0:
            self.queue.pop(0)
            self._finished(kind)

    def _finished(self, kind: str) -> None:
        x, y, heading = self._target
        if kind == "leave":
            self.escaping = False  # out of the closure: the rest is braking clear of it
        elif kind == "turn":
            self.pose = Pose(self.pose.x, self.pose.y, heading % (2 * math.pi))  # exactly on it, not 1e-15 off
        elif kind == "drive":
            self.pose = Pose(x, y, self.pose.theta)

    def run(self) -> Iterator[Frame]:
        mission, tz = self.mission, self.tz
        start = self.cell()
        self.events.append(
            Event(0.0, "depart", f"from {start} to {mission.goal} at {self.now.astimezone(tz):%Y-%m-%d %H:%M:%S}")
        )
        self.replan(None)
        if self.route is not None and len(self.route.waypoints):
            tx, ty = self.route.waypoints[0]
            target = self.grid.pixel_to_map(tx, ty)
            self.pose = Pose(
                self.pose.x, self.pose.y, math.atan2(target[1] - self.pose.y, target[0] - self.pose.x) % (2 * math.pi)
            )
        yield self.frame()
        while True:
            if self.replan_pending and not self.queue:
                self.replan_pending = False
                self.speed = self.rate = 0.0
                self.replan("closures changed")
            if self.status == "driving" and not self.queue and not self.replan_pending and not self.next_leg():
                if self.route is not None and not self.route.final:
                    self.replan("out of the closure")  # now wait outside it (or go on, if a way opened)
                    continue
                self.arrive()  # nothing to drive at all: the start is the goal
                yield self.frame()
                return
            self.step()
            self.advance(1)
            if self.status == "driving" and not self.queue and not self.replan_pending and self.done():
                self.arrive()  # on the step that ends the last leg: no repeated sample
                yield self.frame()
                return
            if self.change_at is not None and self.now >= self.change_at:
                self.closures_changed()  # before the frame: it is what holds at the frame's instant
            if self.t_s > self.limit_s:
                self.status = "stopped"
                self.events.append(Event(self.t_s, "timeout", f"not arrived after {self.limit_s / 60:.0f} min"))
                yield self.frame()
                return
            if self.status == "waiting" and self.change_at is None:
                self.events.append(
                    Event(self.t_s, "stopped", "the goal stays unreachable: nothing in the schedule changes")
                )
                self.status = "stopped"
                yield self.frame()
                return
            if self.status == "waiting" and self.change_at is not None and self.now < self.change_at:
                # Nothing moves until the next change: jump there in whole control steps.
                self.advance(max(0, int(math.ceil((self.change_at - self.now).total_seconds() / self.dt)) - 1))
            yield self.frame()

    def done(self) -> bool:
        """Every leg of a route to the goal is driven: the robot stands on the goal."""
        return self.route is not None and self.route.final and self.leg >= len(self.route.waypoints)

    def arrive(self) -> None:
        """Stand on the goal. The frame keeps the speed of the step that got there, as every frame does."""
        self.status = "arrived"
        self.escaping = False
        self.events.append(
            Event(
                self.t_s,
                "arrived",
                f"at {self.now.astimezone(self.tz):%Y-%m-%d %H:%M:%S}, "
                f"{self.distance:.1f} m driven, {self.replans} replan(s)",
            )
        )

    def advance(self, steps: int) -> None:
        """Move the clock on by whole control steps (counted, so no rounding builds up)."""
        self.steps += steps
        self.t_s = self.steps * self.dt
        self.now = self.depart + timedelta(microseconds=round(self.steps * self.dt * 1e6))

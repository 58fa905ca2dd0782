"""A mission on a schedule: the robot drives, and replans exactly when the active set changes.

``simulate`` is a generator of frames (state plus the events of that step) that the console
animates and the CLI runs to the end. Between changes of the active closures the plan is reused
(the paper's cache); at each change the map is merged again and the robot replans from where it
is. It never reads the wall clock: the departure time comes in and time advances by ``dt``.

Safety rules, each tested:
* the robot plans on the map inflated by its footprint radius and with the active closures
  grown by the same margin, and never steps into an occupied cell or an active closure;
* if a closure becomes active over the robot, it leaves by the shortest way out (an
  ``escape`` event), so it is never trapped;
* if the goal becomes unreachable it stops, says why, and resumes when a window ends.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field
from datetime import datetime, timedelta, tzinfo
from typing import Iterator, Sequence

import numpy as np

from ..errors import NoPathError
from ..maps.grid import OccupancyGrid
from ..planning.planner import Point, inflate, plan
from ..planning.with_closures import connects, to_blame
from ..schedules.closure import Closure
from ..schedules.timeline import active, next_change
from .control import TURN_IN_PLACE, Track, follow, lookahead_for
from .model import Pose, RobotModel, step

GOAL_TOLERANCE = 0.10  # metres
CAREFUL_TURN = math.radians(8)  # after an emergency stop: face the path before moving again
STUCK_AFTER = 40  # emergency stops without getting anywhere before the robot gives up


@dataclass(frozen=True)
class Event:
    t_s: float
    kind: str  # depart, closures, replan, escape, blocked, resume, arrived, timeout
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
    status: str  # driving, waiting, arrived, stopped
    active: tuple[str, ...]
    path: np.ndarray  # (N, 2) cells of the plan being followed
    distance_m: float
    events: tuple[Event, ...] = field(default=())


def _escape(walls: np.ndarray, blocked: np.ndarray, start: Point) -> list[Point]:
    """Shortest 8-connected way (through cells free of walls) from ``start`` to a cell not in
    ``blocked``; [] when none (the robot is walled in)."""
    h, w = blocked.shape
    sx, sy = start
    parent: dict[Point, Point | None] = {start: None}
    queue = deque([start])
    while queue:
        x, y = queue.popleft()
        if not blocked[y, x]:
            out: list[Point] = []
            node: Point | None = (x, y)
            while node is not None:
                out.append(node)
                node = parent[node]
            return out[::-1]
        for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1)):
            nx, ny = x + dx, y + dy
            if not (0 <= nx < w and 0 <= ny < h) or walls[ny, nx] or (nx, ny) in parent:
                continue
            if dx and dy and (walls[y, nx] or walls[ny, x]):
                continue
            parent[(nx, ny)] = (x, y)
            queue.append((nx, ny))
    return []


class Mission:
    """The planning side of a simulation: the grids, and replanning from a pose."""

    def __init__(
        self, grid: OccupancyGrid, closures: Sequence[Closure], tz: tzinfo, goal: Point, robot: RobotModel
    ) -> None:
        self.grid = grid
        self.closures = tuple(closures)
        self.tz = tz
        self.goal = goal
        self.robot = robot
        self.walls = grid.blocked()
        self.margin = robot.radius / grid.resolution
        self.inflated = inflate(self.walls, self.margin)
        self.grow = int(math.ceil(self.margin))

    def planning_grid(self, active_set: Sequence[Closure]) -> np.ndarray:
        grid = self.inflated.copy()
        h, w = grid.shape
        for c in active_set:
            r = c.rect
            grid[
                max(0, r.y1 - self.grow) : min(h, r.y2 + self.grow), max(0, r.x1 - self.grow) : min(w, r.x2 + self.grow)
            ] = True
        return grid

    def replan(self, cell: Point, active_set: Sequence[Closure]) -> tuple[np.ndarray, list[Point]]:
        """A path of cells from ``cell`` to the goal, and the escape part of it (maybe empty).

        Raises NoPathError naming the closures to blame when the goal is cut off."""
        blocked = self.planning_grid(active_set)
        gx, gy = self.goal
        if blocked[gy, gx]:
            covering = [c.id for c in active_set if c.rect.contains(gx, gy)]
            if covering:
                raise NoPathError(
                    f"the goal is inside active closure {', '.join(repr(c) for c in covering)}",
                    blocking=tuple(covering),
                )
            raise NoPathError("the goal is too close to an obstacle for the robot's radius")
        escape: list[Point] = []
        start = cell
        if blocked[cell[1], cell[0]]:
            escape = _escape(self.walls, blocked, cell)
            if not escape:
                raise NoPathError("the robot is walled in")
            start = escape[-1]
        try:
            main = plan(blocked, start, self.goal)
        except NoPathError as exc:
            culprits = to_blame(active_set, lambda others: connects(self.planning_grid(others), start, self.goal))
            if culprits:
                raise NoPathError(
                    f"no way to the goal while {', '.join(repr(c) for c in culprits)} "
                    f"{'is' if len(culprits) == 1 else 'are'} closed",
                    blocking=tuple(culprits),
                ) from None
            raise NoPathError(f"no way to the goal: {exc}") from None
        cells = (
            main.cells if not escape else np.vstack([np.array(escape[:-1], dtype=np.int64).reshape(-1, 2), main.cells])
        )
        return cells, escape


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
    mission = Mission(grid, closures, tz, goal, robot)
    gx_m, gy_m = grid.pixel_to_map(goal[0] + 0.5, goal[1] + 0.5)
    for which, (px, py) in (("start", start), ("goal", goal)):
        if not grid.contains(px, py):
            raise NoPathError(f"{which} ({px}, {py}) is outside the map ({grid.width} x {grid.height} pixels)")
        if mission.walls[py, px]:
            raise NoPathError(f"{which} ({px}, {py}) is on an occupied or unknown cell")

    x_m, y_m = grid.pixel_to_map(start[0] + 0.5, start[1] + 0.5)
    t_s = 0.0
    speed = 0.0
    distance = 0.0
    now = depart
    active_set = active(closures, now, tz)
    change_at = next_change(closures, now, tz)
    events: list[Event] = [Event(0.0, "depart", f"from {start} to {goal} at {now.astimezone(tz):%Y-%m-%d %H:%M:%S}")]
    track: Track | None = None
    path = np.array([start], dtype=np.int64)
    progress = 0
    status = "driving"
    theta = 0.0

    def cell_of(mx: float, my: float) -> Point:
        px, py = grid.map_to_pixel(mx, my)
        return int(min(max(math.floor(px), 0), grid.width - 1)), int(min(max(math.floor(py), 0), grid.height - 1))

    def make_plan(reason: str | None, mx: float, my: float) -> None:
        nonlocal track, path, progress, status, theta
        here = cell_of(mx, my)
        try:
            cells, escape = mission.replan(here, active_set)
        except NoPathError as exc:
            track, status = None, "waiting"
            path = np.array([here], dtype=np.int64)
            until = f"; waiting for the next change at {change_at.astimezone(tz):%H:%M:%S}" if change_at else ""
            events.append(Event(t_s, "blocked", f"{exc}{until}"))
            return
        names = [c.id for c in active_set if c.rect.contains(*here)]
        if escape and names:  # (merely being within the obstacle margin is routine, not news)
            events.append(
                Event(
                    t_s,
                    "escape",
                    f"leaving closure {', '.join(repr(n) for n in names)} "
                    f"by the shortest way out ({len(escape) - 1} cells)",
                )
            )
        if status == "waiting":
            events.append(Event(t_s, "resume", "a way to the goal is open again"))
        status = "driving"
        path = cells
        pts = np.column_stack(grid.pixel_to_map(cells[:, 0] + 0.5, cells[:, 1] + 0.5))
        track = Track.from_points(pts)
        progress = 0
        if reason:
            events.append(Event(t_s, "replan", f"{reason}: {track.length / grid.resolution:.0f} px to go"))
        if t_s == 0.0 and len(pts) > 1:  # face along the path at departure
            look = pts[min(len(pts) - 1, 6)]
            theta = math.atan2(look[1] - pts[0, 1], look[0] - pts[0, 0]) % (2 * math.pi)

    make_plan(None, x_m, y_m)
    pose = Pose(x_m, y_m, theta)
    replans = 0
    careful_until = -1.0  # distance driven at which careful (turn-first) mode ends
    stops_in_a_row = 0

    def frame() -> Frame:
        px, py = grid.map_to_pixel(pose.x, pose.y)
        out = Frame(
            t_s, now, px, py, pose.theta, speed, status, tuple(c.id for c in active_set), path, distance, tuple(events)
        )
        events.clear()
        return out

    yield frame()
    while True:
        if change_at is not None and now >= change_at:
            previous = {c.id for c in active_set}
            active_set = active(closures, now, tz)
            change_at = next_change(closures, now, tz)
            current = {c.id for c in active_set}
            if current != previous:
                opened, closed = sorted(previous - current), sorted(current - previous)
                parts = ([f"closed: {', '.join(closed)}"] if closed else []) + (
                    [f"lifted: {', '.join(opened)}"] if opened else []
                )
                events.append(Event(t_s, "closures", "; ".join(parts)))
                replans += 1
                make_plan("closures changed", pose.x, pose.y)
        if status == "driving" and track is not None:
            if math.hypot(pose.x - gx_m, pose.y - gy_m) <= GOAL_TOLERANCE and speed <= robot.max_accel * dt + 1e-9:
                status = "arrived"
                speed = 0.0
                events.append(
                    Event(
                        t_s,
                        "arrived",
                        f"at {now.astimezone(tz):%Y-%m-%d %H:%M:%S}, {distance:.1f} m driven, {replans} replan(s)",
                    )
                )
                yield frame()
                return
            careful = distance < careful_until
            command = follow(
                pose, speed, track, progress, robot, dt, turn_threshold=CAREFUL_TURN if careful else TURN_IN_PLACE
            )
            progress = command.progress
            moved = step(pose, command.left, command.right, robot.wheel_separation)
            cx, cy = cell_of(moved.x, moved.y)
            escaping = any(c.rect.contains(*cell_of(pose.x, pose.y)) for c in active_set)
            into_closure = not escaping and any(c.rect.contains(cx, cy) for c in active_set)
            if mission.walls[cy, cx] or into_closure:
                # Never into an obstacle or an active closure: emergency stop and plan again.
                speed = 0.0
                stops_in_a_row += 1
                what = "an active closure" if into_closure else "an obstacle"
                events.append(Event(t_s, "stop", f"emergency stop short of {what} at ({cx}, {cy})"))
                if stops_in_a_row >= STUCK_AFTER:
                    status = "stopped"
                    events.append(Event(t_s, "stuck", "cannot move without touching an obstacle; giving up"))
                    yield frame()
                    return
                replans += 1
                make_plan("after an emergency stop", pose.x, pose.y)
                careful_until = distance + lookahead_for(robot)
            else:
                step_length = math.hypot(moved.x - pose.x, moved.y - pose.y)
                distance += step_length
                if step_length > 1e-6:
                    stops_in_a_row = 0
                pose = moved
                speed = command.v
        t_s += dt
        now = depart + timedelta(seconds=t_s)
        if t_s > limit_s:
            status = "stopped"
            events.append(Event(t_s, "timeout", f"not arrived after {limit_s / 60:.0f} min"))
            yield frame()
            return
        if status == "waiting" and change_at is None:
            events.append(Event(t_s, "stopped", "the goal stays unreachable: nothing in the schedule changes"))
            status = "stopped"
            yield frame()
            return
        if status == "waiting" and change_at is not None and now < change_at:
            # Nothing moves until the next change: jump there in whole control steps.
            steps = max(1, int(math.ceil((change_at - now).total_seconds() / dt)))
            t_s += (steps - 1) * dt
            now = depart + timedelta(seconds=t_s)
        yield frame()

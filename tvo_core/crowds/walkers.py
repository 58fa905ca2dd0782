"""People walking a site: where they come from, where they head, and the social force step.

A :class:`WalkingSite` holds what depends only on the map and the crowds' ends (the vector to
the nearest wall from every cell, and for every end the walking direction towards it from
every cell); :class:`Walkers` is one run's people. Arrivals are drawn from the seed alone, in
advance (a Poisson stream per direction, gated by the crowd's windows), so two runs with the
same seed have the same people leaving at the same instants from the same spots, whatever the
robot does in each: that is what pairs the variants of an experiment.

Everything is in metres in the map's pixel frame (x right, y down), as :mod:`._social_force`.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Sequence
from dataclasses import dataclass
from datetime import datetime, timedelta, tzinfo
from typing import Any

import numpy as np
import skfmm
from scipy import ndimage

from ..kept import Kept
from ..maps.grid import OccupancyGrid
from ..schedules.crowd import Crowd, End
from ..schedules.windows import merge_intervals
from . import _social_force

#: The model's parameters, per unit mass. The body and sliding forces are HFV's (2000) divided
#: by their 80 kg; A, B and lambda were chosen (from the range Johansson, Helbing and Shukla 2007
#: fit to video) so that a ring corridor 2.25 m wide walks Weidmann's fundamental diagram within
#: 0.2 m/s from 0.25 to 2.5 people per square metre (tests/test_crowds.py holds it there).
PARAMETERS = {
    "tau_s": 0.5,  # relaxation time towards the desired velocity
    "a_mps2": 2.0,  # repulsion between people at contact
    "b_m": 0.3,  # its range
    "k_body": 1500.0,  # body compression, per metre of overlap (1.2e5 N/m / 80 kg)
    "k_slide": 3000.0,  # sliding friction (2.4e5 kg/(m s) / 80 kg)
    "lambda": 0.2,  # weight of what is behind against what is ahead
    "a_wall_mps2": 5.0,
    "b_wall_m": 0.1,
    "a_robot_mps2": 6.0,
    "b_robot_m": 0.5,
    "cutoff_m": 3.0,  # nobody further than this pushes
    "lookahead_s": 0.5,  # how far ahead people reckon with others' relative motion (elliptical II)
}
#: The compiled step (numba's dispatcher, typed by what it is given).
_STEP: Any = _social_force.step
#: Control slices per step: the body force is stiff (k = 1500 /s^2 wants slices under 0.05 s).
SUBSTEPS = 3
#: A person arrives when this close to a point end (or inside an area end), metres.
ARRIVED_M = 0.6
#: People start within this of a point end, metres.
SPREAD_M = 1.0
#: Nobody sets off closer than this to the robot's body, metres.
SET_OFF_GAP_M = 0.5
#: Cells of wall growth for the walking directions: people's centres keep off walls.
KEEP_OFF_WALLS_M = 0.25


def _params() -> np.ndarray:
    p = PARAMETERS
    return np.array(
        [
            p["tau_s"],
            p["a_mps2"],
            p["b_m"],
            p["k_body"],
            p["k_slide"],
            p["lambda"],
            p["a_wall_mps2"],
            p["b_wall_m"],
            p["a_robot_mps2"],
            p["b_robot_m"],
            p["cutoff_m"],
            p["lookahead_s"],
        ]
    )


def centre(end: End) -> tuple[float, float]:
    if len(end) == 2:
        return end[0] + 0.5, end[1] + 0.5
    x1, y1, x2, y2 = end
    return (x1 + x2) / 2, (y1 + y2) / 2


class WalkingSite:
    """The map as people walk it, towards each of the ``ends`` (computed once, shared by runs)."""

    def __init__(self, grid: OccupancyGrid, ends: list[End]) -> None:
        self.grid = grid
        self.res = grid.resolution
        walls = grid.blocked().copy()
        walls[0, :] = walls[-1, :] = walls[:, 0] = walls[:, -1] = True  # the map's edge is a wall
        self.walls = walls
        _, (iy, ix) = ndimage.distance_transform_edt(~walls, return_indices=True)
        h, w = walls.shape
        ys, xs = np.mgrid[0:h, 0:w]
        vx, vy = (ix - xs).astype(np.float32), (iy - ys).astype(np.float32)
        length = np.hypot(vx, vy)
        # To the wall cell's near side, not its centre: half a cell less along the way to it.
        shorten = np.where(length > 0, np.maximum(length - 0.5, 0) / np.maximum(length, 1e-9), 0)
        self.wall = np.ascontiguousarray(np.stack([vx * shorten, vy * shorten], axis=-1) * self.res, dtype=np.float32)
        keep_off = ndimage.binary_dilation(walls, iterations=max(1, round(KEEP_OFF_WALLS_M / self.res)))
        self.ends = list(dict.fromkeys(ends))
        self.gx = np.zeros((len(self.ends), h, w), np.float32)
        self.gy = np.zeros((len(self.ends), h, w), np.float32)
        self.togo: list[np.ndarray] = []  # metres still to walk to each end, from every cell
        for k, end in enumerate(self.ends):
            field = _everywhere(self._walking_distance(end, keep_off))
            self.togo.append((field * self.res).astype(np.float32))
            self.gx[k], self.gy[k] = _directions(field)
        self.layer = {end: k for k, end in enumerate(self.ends)}

    def _walking_distance(self, end: End, blocked: np.ndarray) -> np.ndarray:
        """Cells to the end over the cells not ``blocked``, as the crow flies where nothing is in
        the way: the eikonal distance by fast marching (scikit-fmm), the floor field of pedestrian
        models. (The planner's 8-connected lengths would send people off at 22.5 degree steps.)
        ``inf`` where the end cannot be reached."""
        h, w = blocked.shape
        ys, xs = np.mgrid[0:h, 0:w]
        if len(end) == 4:
            x1, y1, x2, y2 = end
            inside = (xs >= x1) & (xs < x2) & (ys >= y1) & (ys < y2)
        else:
            cx, cy = centre(end)
            inside = np.hypot(xs + 0.5 - cx, ys + 0.5 - cy) * self.res <= ARRIVED_M
        inside &= ~blocked
        if not inside.any():
            sx, sy = self._source(end, blocked)
            inside[sy, sx] = True
        phi = np.where(inside, -1.0, 1.0)
        try:
            distance = skfmm.distance(np.ma.MaskedArray(phi, blocked), dx=1.0)
        except ValueError:  # nothing to march from
            return np.full((h, w), np.inf)
        out = np.ma.filled(distance.astype(np.float64), np.inf)
        return np.asarray(np.where(inside, 0.0, np.maximum(out, 0.0)))

    def _source(self, end: End, blocked: np.ndarray) -> tuple[int, int]:
        """The free cell nearest the end's centre (people head there)."""
        cx, cy = centre(end)
        free = ~blocked
        x0, y0 = int(cx), int(cy)
        h, w = blocked.shape
        for r in range(0, 200):
            ys, xs = np.mgrid[max(0, y0 - r) : min(h, y0 + r + 1), max(0, x0 - r) : min(w, x0 + r + 1)]
            ok = free[ys, xs]
            if ok.any():
                d = (xs - cx) ** 2 + (ys - cy) ** 2
                d = np.where(ok, d, np.inf)
                k = int(np.argmin(d))
                return int(xs.ravel()[k]), int(ys.ravel()[k])
        raise ValueError(f"no free cell near the crowd end {end}")

    def remaining_m(self, end: End, xy_m: np.ndarray) -> np.ndarray:
        """Metres still to walk to ``end`` from each position ((N, 2) metres)."""
        field = self.togo[self.layer[end]]
        h, w = field.shape
        cx = np.clip((xy_m[:, 0] / self.res).astype(np.int64), 0, w - 1)
        cy = np.clip((xy_m[:, 1] / self.res).astype(np.int64), 0, h - 1)
        return np.asarray(field[cy, cx], dtype=np.float64)

    def spot(self, end: End, rng: np.random.Generator) -> tuple[float, float]:
        """A starting spot at ``end`` (metres), on a cell people may walk: uniform in an area, or
        within SPREAD_M of a point. Draws the same number of values whatever it finds."""
        tries = rng.random((16, 2))
        cx, cy = centre(end)
        for u, v in tries:
            if len(end) == 4:
                x1, y1, x2, y2 = end
                px, py = x1 + u * (x2 - x1), y1 + v * (y2 - y1)
            else:
                r, a = SPREAD_M / self.res * math.sqrt(u), 2 * math.pi * v
                px, py = cx + r * math.cos(a), cy + r * math.sin(a)
            ix, iy = int(px), int(py)
            if 0 <= iy < self.walls.shape[0] and 0 <= ix < self.walls.shape[1] and not self.walls[iy, ix]:
                return px * self.res, py * self.res
        return cx * self.res, cy * self.res


def _everywhere(field: np.ndarray) -> np.ndarray:
    """The field carried to the cells it does not reach (those near walls, which people's bodies
    may still push them into): there, the value of the nearest reached cell plus the way to it,
    so the slope from anywhere leads back into the walkable middle and on to the goal."""
    reached = np.isfinite(field)
    if not reached.any():
        return np.zeros_like(field)
    distance, (iy, ix) = ndimage.distance_transform_edt(~reached, return_indices=True)
    return np.asarray(field[iy, ix] + distance)


def _directions(f: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit vectors down the field (towards its source)."""
    gy, gx = np.gradient(f)
    norm = np.hypot(gx, gy)
    ok = np.isfinite(norm) & (norm > 1e-9)
    ux = np.where(ok, -gx / np.where(ok, norm, 1.0), 0.0)
    uy = np.where(ok, -gy / np.where(ok, norm, 1.0), 0.0)
    return ux.astype(np.float32), uy.astype(np.float32)


def _goal_box(end: End) -> tuple[float, ...]:
    cx, cy = centre(end)
    if len(end) == 4:
        return (*(float(v) for v in end), cx, cy, 1.0)
    return (0.0, 0.0, 0.0, 0.0, cx, cy, 0.0)


@dataclass(frozen=True)
class Arrival:
    """One person: when they set off, from where, towards which end, how fast and how big."""

    person: int
    t_s: float
    x_m: float
    y_m: float
    goal: End
    v0: float
    radius: float


#: Sites worked out, by the map (its fingerprint) and the crowds' ends (the few a console or a test uses).
_SITES: Kept[tuple[object, ...], WalkingSite] = Kept(4)


def walking_site(grid: OccupancyGrid, crowds: Sequence[Crowd]) -> WalkingSite:
    """The map as ``crowds`` walk it: a few seconds of fast marching, worked out once for a map and
    the crowds' ends and kept (every trip and walk of a console, every console)."""
    ends = tuple(end for crowd in crowds for end in crowd.ends)
    return _SITES.get((grid.fingerprint, ends), lambda: WalkingSite(grid, list(ends)))


#: The longest warm-up: by then the slowest walk of the site's crowds is in its steady state.
MAX_WARMUP_S = 180.0


def warmup_for(site: WalkingSite, crowds: tuple[Crowd, ...]) -> float:
    """How long people walk before the robot sets off, so the passage is as full as it is in the
    steady state: the slowest walker's longest walk, at most ``MAX_WARMUP_S``."""
    longest = 0.0
    for crowd in crowds:
        for origin, goal in crowd.directions():
            cx, cy = centre(origin)
            walk = float(site.remaining_m(goal, np.array([[cx * site.res, cy * site.res]]))[0])
            if math.isfinite(walk):
                longest = max(longest, walk / max(0.5, crowd.speed_mps[0] - crowd.speed_mps[1]))
    return min(MAX_WARMUP_S, longest)


def arrivals(
    site: WalkingSite,
    crowds: tuple[Crowd, ...],
    seed: int,
    start: datetime,
    horizon_s: float,
    tz: tzinfo,
) -> list[Arrival]:
    """Everyone who sets off in ``[start, start + horizon_s)``, in order, from the seed alone.
    Each crowd and direction has its own stream of the seed, so scaling one crowd's rate
    changes nobody else's arrivals."""
    out: list[Arrival] = []
    root = np.random.SeedSequence([seed, int(start.timestamp())])  # each departure its own crowd
    streams = root.spawn(max(1, 2 * len(crowds)))
    end = start + timedelta(seconds=horizon_s)
    for c, crowd in enumerate(crowds):
        # When it walks, worked out once: asking the windows at every draw cost a millisecond each.
        spans = merge_intervals([iv for w in crowd.windows for iv in w.occurrences(start, end, tz)])
        begins = [s for s, _ in spans]

        def walking(at: datetime) -> bool:
            k = bisect.bisect_right(begins, at) - 1
            return k >= 0 and at < spans[k][1]

        for d, (origin, goal) in enumerate(crowd.directions()):
            rng = np.random.default_rng(streams[2 * c + d])
            rate = crowd.rate_per_min / 60.0
            t = 0.0
            while True:
                t += float(rng.exponential(1.0 / rate))
                mean, spread = crowd.speed_mps
                v0 = float(np.clip(rng.normal(mean, spread), max(0.3, mean - 2 * spread), mean + 2 * spread))
                x, y = site.spot(origin, rng)
                if t >= horizon_s:
                    break
                if walking(start + timedelta(seconds=t)):
                    out.append(Arrival(0, t, x, y, goal, v0, crowd.radius_m))
    out.sort(key=lambda a: (a.t_s, a.x_m, a.y_m))
    return [Arrival(k, a.t_s, a.x_m, a.y_m, a.goal, a.v0, a.radius) for k, a in enumerate(out)]


class Walkers:
    """One run's people: set off as ``arrivals`` say, walk by the social force model, leave at
    their goal. ``done`` maps each person who arrived to the second they did."""

    def __init__(self, site: WalkingSite, plan: list[Arrival]) -> None:
        self.site = site
        self.plan = plan
        self.next = 0
        self.ids = np.zeros(0, np.int64)
        self.pos = np.zeros((0, 2))
        self.vel = np.zeros((0, 2))
        self.v0 = np.zeros(0)
        self.rad = np.zeros(0)
        self.layer = np.zeros(0, np.int64)
        self.goals: list[End] = []
        self.box = np.zeros((0, 7))  # each goal as x1, y1, x2, y2, cx, cy, is-an-area (pixels)
        self.done: dict[int, float] = {}
        self.waiting: list[Arrival] = []  # due, but the robot stands where they would appear
        self._params = _params()
        self._no_robot = np.zeros(5)

    def step(self, t_s: float, dt: float, robot: np.ndarray | None = None) -> None:
        """From ``t_s`` to ``t_s + dt``: those due set off, everyone moves, those there leave.
        ``robot``: (x, y, vx, vy, radius) in metres, or None."""
        self._set_off(t_s + dt, robot)
        if len(self.ids):
            _STEP(
                self.pos,
                self.vel,
                self.v0,
                self.rad,
                self.layer,
                self.site.gx,
                self.site.gy,
                self.site.wall,
                self.site.res,
                self._no_robot if robot is None else robot,
                self._params,
                dt,
                SUBSTEPS,
            )
            self._leave(t_s + dt)

    def _set_off(self, until_s: float, robot: np.ndarray | None) -> None:
        """Those due set off, except where the robot stands: they wait until it has moved on
        (nobody appears inside it; the same person sets off, a little later)."""
        while self.next < len(self.plan) and self.plan[self.next].t_s < until_s:
            self.waiting.append(self.plan[self.next])
            self.next += 1
        if not self.waiting:
            return
        new: list[Arrival] = []
        still: list[Arrival] = []
        for a in self.waiting:
            blocked = (
                robot is not None
                and robot[4] > 0
                and math.hypot(a.x_m - robot[0], a.y_m - robot[1]) < robot[4] + a.radius + SET_OFF_GAP_M
            )
            (still if blocked else new).append(a)
        self.waiting = still
        if not new:
            return
        layer = self.site.layer
        self.ids = np.concatenate([self.ids, [a.person for a in new]])
        self.pos = np.vstack([self.pos, [[a.x_m, a.y_m] for a in new]])
        self.vel = np.vstack([self.vel, [self._walking(a) for a in new]])
        self.v0 = np.concatenate([self.v0, [a.v0 for a in new]])
        self.rad = np.concatenate([self.rad, [a.radius for a in new]])
        self.layer = np.concatenate([self.layer, [layer[a.goal] for a in new]]).astype(np.int64)
        self.goals.extend(a.goal for a in new)
        self.box = np.vstack([self.box, [_goal_box(a.goal) for a in new]])

    def _walking(self, arrival: Arrival) -> tuple[float, float]:
        """A person sets off already walking, at their speed towards their goal (they come from
        somewhere: starting from a standstill in a stream would jam its source)."""
        site = self.site
        k = site.layer[arrival.goal]
        h, w = site.walls.shape
        cx = min(max(int(arrival.x_m / site.res), 0), w - 1)
        cy = min(max(int(arrival.y_m / site.res), 0), h - 1)
        return arrival.v0 * float(site.gx[k, cy, cx]), arrival.v0 * float(site.gy[k, cy, cx])

    def _leave(self, t_s: float) -> None:
        """Those at their goal leave: inside its box, or within ARRIVED_M of its point."""
        x, y = self.pos[:, 0] / self.site.res, self.pos[:, 1] / self.site.res
        box = self.box
        inside = (x >= box[:, 0]) & (x < box[:, 2]) & (y >= box[:, 1]) & (y < box[:, 3])
        near = np.hypot(x - box[:, 4], y - box[:, 5]) * self.site.res <= ARRIVED_M
        there = np.where(box[:, 6] > 0, inside, near)
        if not there.any():
            return
        for person in self.ids[there]:
            self.done[int(person)] = t_s
        keep = ~there
        self.ids, self.pos, self.vel = self.ids[keep], self.pos[keep], self.vel[keep]
        self.v0, self.rad, self.layer, self.box = self.v0[keep], self.rad[keep], self.layer[keep], self.box[keep]
        self.goals = [g for g, k in zip(self.goals, keep) if k]

    def finish_estimates(self, t_s: float) -> dict[int, float]:
        """Each person's arrival second: when they arrived, or ``t_s`` plus what is left to walk
        at their own speed for those still walking or held back (those not due yet are left out)."""
        out = dict(self.done)
        for k, person in enumerate(self.ids):
            left = self.site.remaining_m(self.goals[k], self.pos[k : k + 1])[0]
            out[int(person)] = t_s + (float(left) if math.isfinite(left) else 0.0) / self.v0[k]
        for a in self.waiting:  # held back by the robot: all their way still to walk
            left = self.site.remaining_m(a.goal, np.array([[a.x_m, a.y_m]]))[0]
            out[a.person] = t_s + (float(left) if math.isfinite(left) else 0.0) / a.v0
        return out

"""Mapping a site in simulation: drive from waypoint to waypoint, scanning, and build the map.

The robot plans with the planner and follows with the path follower on the ground-truth map
(``simulate``), the laser scans ten times a second, and each scan goes through Algorithm 1.
"""

from __future__ import annotations

from dataclasses import dataclass
from datetime import datetime, timezone

import numpy as np

from ..errors import NoPathError
from ..maps.grid import OccupancyGrid
from ..planning.planner import Point
from ..robot.model import RobotModel
from ..robot.simulate import simulate
from .laser import UHG_08LX, LaserModel, scan
from .mapping import InverseModel, LogOddsMap

SCAN_EVERY_S = 0.1
_EPOCH = datetime(2026, 1, 1, tzinfo=timezone.utc)


@dataclass(frozen=True, eq=False)
class Survey:
    built: OccupancyGrid
    scans: int
    distance_m: float
    route: np.ndarray  # (N, 2) cells the robot's centre passed through


def survey(
    truth: OccupancyGrid,
    waypoints: list[Point],
    robot: RobotModel,
    *,
    seed: int = 0,
    laser: LaserModel = UHG_08LX,
    model: InverseModel | None = None,
) -> Survey:
    """Drive through ``waypoints`` in order on ``truth``, scanning; raises NoPathError if a leg
    cannot be driven."""
    if len(waypoints) < 2:
        raise NoPathError("give at least two waypoints")
    rng = np.random.default_rng(seed)
    built = LogOddsMap(truth, model or InverseModel())
    opaque = (truth.data >= 100) | (truth.data < 0)
    scans = 0
    distance = 0.0
    route: list[tuple[int, int]] = []
    next_scan = 0.0
    elapsed = 0.0
    for leg, (a, b) in enumerate(zip(waypoints, waypoints[1:])):
        last = None
        for frame in simulate(truth, [], timezone.utc, _EPOCH, a, b, robot):
            last = frame
            t = elapsed + frame.t_s
            if t >= next_scan:
                x_m, y_m = truth.pixel_to_map(frame.x, frame.y)
                built.integrate(scan(truth, x_m, y_m, frame.theta, model=laser, rng=rng, opaque=opaque), laser)
                scans += 1
                next_scan = t + SCAN_EVERY_S
            cell = (int(frame.x), int(frame.y))
            if not route or route[-1] != cell:
                route.append(cell)
        if last is None or last.status != "arrived":
            why = last.events[-1].detail if last is not None and last.events else "no path"
            raise NoPathError(f"leg {leg + 1} from {a} to {b} could not be driven: {why}")
        elapsed += last.t_s
        distance += last.distance_m
    return Survey(built.to_grid(), scans, distance, np.array(route, dtype=np.int64))


def agreement(built: OccupancyGrid, truth: OccupancyGrid) -> float:
    """The share of the cells the built map claims to know (free or occupied) on which it agrees
    with the ground truth; ground-truth unknown cells count as occupied (they stopped beams)."""
    known = built.data != -1
    if not known.any():
        return 0.0
    truth_blocked = (truth.data >= 100) | (truth.data < 0)
    built_blocked = built.data >= 100
    return float(np.mean(truth_blocked[known] == built_blocked[known]))


@dataclass(frozen=True)
class Fidelity:
    """How well a built map puts walls where they are, against a ground truth of the same geometry.

    * ``agreement``: of the cells the built map knows, the share it gets right (free or not);
    * ``precision``: of the cells it marks occupied, the share occupied in the truth;
    * ``precision_within_1``: ... the share within one cell (8-neighbourhood) of a true obstacle;
    * ``recall_within_1``: of the true obstacle cells the robot could have seen (next to a cell
      the built map knows), the share within one cell of a cell the built map marks occupied.
    Ground-truth unknown cells count as obstacles: they stopped the beams.
    """

    agreement: float
    precision: float
    precision_within_1: float
    recall_within_1: float

    def as_json(self) -> dict[str, float]:
        return {k: round(v, 4) for k, v in self.__dict__.items()}


def fidelity(built: OccupancyGrid, truth: OccupancyGrid) -> Fidelity:
    from scipy.ndimage import binary_dilation

    if built.shape != truth.shape:
        raise NoPathError(
            f"the truth is {truth.width} x {truth.height} pixels, the built map {built.width} x {built.height}"
        )
    ring = np.ones((3, 3), bool)
    marked = built.data >= 100
    obstacle = (truth.data >= 100) | (truth.data < 0)
    near_obstacle = binary_dilation(obstacle, ring)
    near_marked = binary_dilation(marked, ring)
    seen = binary_dilation(built.data != -1, ring) & (truth.data >= 100)
    count = max(1, int(marked.sum()))
    return Fidelity(
        agreement(built, truth),
        float((marked & obstacle).sum() / count),
        float((marked & near_obstacle).sum() / count),
        float((seen & near_marked).sum() / max(1, int(seen.sum()))),
    )

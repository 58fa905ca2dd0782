"""Occupancy grid mapping with log-odds: the paper's Algorithm 1 (Thrun et al.'s inverse model).

For each cell within the sensor's reach: r, the range to the cell's centre, phi, its bearing
relative to the heading, and k, the beam nearest that bearing (Algorithm 1, lines 4 to 6). Then,
as in Probabilistic Robotics' ``inverse_range_sensor_model`` that the paper cites, each rule
applying only when the ones before did not (the paper's listing drops the 'else' between them;
read literally, line 11 would undo line 9 on the near half of every obstacle):
  * prior (l0) if r > min(z_max, z_k + eta) or |phi - theta_k| > Gamma/2 (line 7);
  * occupied if z_k < z_max and z_k <= r < z_k + eta (line 9);
  * free if r < z_k - 2 sigma(z_k) (line 11).
Line 13 adds P - l0 to the cell, as the paper states it.

Two readings differ from a band centred on the hit (``|r - z_k| < eta/2``), which put walls one
cell too thick: half the band lay in front of the wall, so the free cell before every wall was
marked occupied.
  * The obstacle thickness eta lies *behind* the hit: a beam stops on the wall's face, and the
    cell it entered is the wall. By default eta is half a cell's diagonal, as far as that cell's
    centre can lie behind the face.
  * The laser's range noise sigma(z) (1 cm up to 1 m, then 1 % of the range) is respected: the
    free region stops 2 sigma short of the hit, and a hit's occupied evidence is weighted by
    (res / (res + 2 sigma))**2, how surely it falls in one cell. Near hits place walls; far ones
    mostly confirm them.
All of it is vectorised over the square of cells in reach.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..maps.grid import FREE, OCCUPIED, UNKNOWN, OccupancyGrid
from .laser import LaserModel, Scan


@dataclass(frozen=True)
class InverseModel:
    l0: float = 0.0  # log-odds of the prior, p = 0.5
    l_occupied: float = 0.85  # p = 0.70
    l_free: float = -0.4  # p = 0.40
    thickness: float | None = None  # eta, metres behind the hit; default: half a cell's diagonal
    beam_width: float | None = None  # Gamma, radians; default: the laser's beam spacing
    free_margin: float = 2.0  # the free region stops this many sigma short of the hit
    weight_power: float = 2.0  # occupied evidence x (res / (res + 2 sigma)) ** this


class LogOddsMap:
    """Log-odds per cell (float32), the geometry of the map it is built for."""

    def __init__(self, like: OccupancyGrid, model: InverseModel | None = None) -> None:
        model = model or InverseModel()
        self.geometry = like
        self.model = model
        self.log_odds = np.full(like.shape, model.l0, dtype=np.float32)

    def integrate(self, scan: Scan, laser: LaserModel) -> None:
        """Algorithm 1 for one scan: update every cell within the laser's reach."""
        g = self.geometry
        res, height = g.resolution, g.height
        m = self.model
        width_beam = m.beam_width if m.beam_width is not None else laser.increment
        eta = m.thickness if m.thickness is not None else res / math.sqrt(2.0)
        reach = int(math.ceil(laser.max_range / res)) + 1
        px, py = scan.x / res, height - scan.y / res
        x0, x1 = max(0, int(px) - reach), min(g.width, int(px) + reach + 1)
        y0, y1 = max(0, int(py) - reach), min(g.height, int(py) + reach + 1)
        if x0 >= x1 or y0 >= y1:
            return
        cx = (np.arange(x0, x1, dtype=np.float32) + 0.5) * res  # cell centres, map frame
        cy = (height - np.arange(y0, y1, dtype=np.float32) - 0.5) * res
        dx = cx[None, :] - np.float32(scan.x)
        dy = cy[:, None] - np.float32(scan.y)
        r = np.hypot(dx, dy)
        phi = np.arctan2(dy, dx) - np.float32(scan.theta)
        phi = (phi + np.float32(math.pi)) % np.float32(2 * math.pi) - np.float32(math.pi)
        first = scan.angles[0]
        k = np.rint((phi - first) / laser.increment).astype(np.int64)
        inside = (k >= 0) & (k < len(scan.angles))
        k = np.clip(k, 0, len(scan.angles) - 1)
        z = scan.ranges[k].astype(np.float32)
        off_beam = np.abs(phi - scan.angles[k].astype(np.float32)) > width_beam / 2.0
        sigma = np.where(z <= 1.0, laser.near_noise, laser.far_noise * z).astype(np.float32) / 3.0
        prior = ~inside | off_beam | (r > np.minimum(laser.max_range, z + eta))
        occupied = ~prior & (z < laser.max_range) & (r >= z) & (r < z + eta)
        free = ~prior & ~occupied & (r < z - m.free_margin * sigma)
        sure = (res / (res + 2.0 * sigma)) ** m.weight_power  # how surely the hit lies in one cell
        update = np.where(occupied, (m.l_occupied - m.l0) * sure, np.where(free, m.l_free - m.l0, 0.0))
        self.log_odds[y0:y1, x0:x1] += update.astype(np.float32)

    def to_grid(self, occupied_p: float = 0.65, free_p: float = 0.196) -> OccupancyGrid:
        """Trinary cells: occupied above ``occupied_p``, free below ``free_p``, else unknown
        (which includes every cell whose log-odds never moved from the prior)."""
        occ_l = math.log(occupied_p / (1 - occupied_p))
        free_l = math.log(free_p / (1 - free_p))
        cells = np.full(self.log_odds.shape, UNKNOWN, dtype=np.int8)
        cells[self.log_odds < free_l] = FREE
        cells[self.log_odds > occ_l] = OCCUPIED
        return self.geometry.with_data(cells)

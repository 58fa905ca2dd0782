"""Distance fields for the site's impact: one search from a place settles all its partners, and
the workers keep their buffers from one field to the next."""

from __future__ import annotations

import math
import threading
from collections.abc import Iterable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

import numpy as np

from .. import _compiled
from .._field_state import WALL, WANT
from ..planner import Point, pad

WORKERS = 2  # distance fields run in threads (the kernel releases the GIL)
Answer = tuple[float, np.ndarray]  # a length and one shortest route (flat cell ids)


@dataclass(frozen=True, eq=False)
class FieldGrid:
    """A blocked grid as the field kernels take it: uint8 (for routes) and padded state bits."""

    blocked: np.ndarray
    state: np.ndarray

    @classmethod
    def of(cls, blocked: np.ndarray) -> FieldGrid:
        assert WALL == 1  # the planner's padding is the field's state (see _field_state)
        return cls(np.ascontiguousarray(blocked, dtype=np.uint8), pad(blocked).ravel())

    def padded(self, flat: np.ndarray) -> np.ndarray:
        """Flat cell ids of the grid as ids of its padded state."""
        w = self.blocked.shape[1]
        return np.asarray((flat // w + 1) * (w + 2) + flat % w + 1)


@dataclass(frozen=True, eq=False)
class FieldJob:
    """One distance field: from ``source`` over ``grid``, until ``targets`` are settled."""

    grid: FieldGrid
    source: Point
    targets: list[Point]
    also: list[Point] = field(default_factory=list)  # answered too if the search settled them


def answers(jobs: Iterable[FieldJob]) -> list[list[Answer | None]]:
    """For each job, the length and a shortest route to each target, then to each of ``also``
    (None for those the search had not settled when it stopped). Each
    worker keeps its state and field buffers from one job to the next (tens of megabytes on a
    big map: allocating and faulting them in anew cost a good part of a field)."""
    settle, descend = _compiled.kernel("settle"), _compiled.kernel("descend")
    local = threading.local()

    def one(job: FieldJob) -> list[Answer | None]:
        h, w = job.grid.blocked.shape
        if getattr(local, "state", None) is None or local.state.size != job.grid.state.size:
            local.state, local.dist = np.empty_like(job.grid.state), np.empty(job.grid.state.size)
        state, dist = local.state, local.dist
        np.copyto(state, job.grid.state)
        dist.fill(np.inf)
        left = 0
        if job.targets:
            want = np.unique(job.grid.padded(np.array([y * w + x for x, y in job.targets], np.int64)))
            state[want] |= WANT
            left = len(want)
        x0, y0 = job.source
        settle(state, dist, w + 2, (y0 + 1) * (w + 2) + x0 + 1, left)
        distances = dist.reshape(h + 2, w + 2)[1 : h + 1, 1 : w + 1]

        def to(x: int, y: int) -> Answer:
            return float(distances[y, x]), descend(distances, job.grid.blocked, x, y)

        found = [to(x, y) for x, y in job.targets]
        # Stopped in the bucket of the farthest target: every cell below that bucket is settled
        # (all of them when it searched everything: no targets, or one it never reached).
        farthest = max((length for length, _ in found), default=math.inf)
        settled = math.floor(farthest) if math.isfinite(farthest) else math.inf
        return [*found, *(to(x, y) if distances[y, x] < settled else None for x, y in job.also)]

    with ThreadPoolExecutor(WORKERS) as pool:
        return list(pool.map(one, jobs))  # submitted as ``jobs`` yields them

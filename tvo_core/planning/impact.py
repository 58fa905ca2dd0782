"""What closures do to a whole site: every route between its places, rooms cut off, places shut in.

The site's places are its stations. For each stretch of time with one set of closures active:
- pairs of places whose shortest route gets longer (lengths without and with the closures);
- pairs that become unreachable, with the closures to blame: those whose lifting alone would
  reconnect them, or none (``blocking == ()``: only together);
- regions cut off: free space that the closures split from the rest (the largest part), holding
  a place or at least ``min_area_cells``;
- places inside an active closure.

Work is shared, so it runs live. Distance fields from the places (all targets from one search,
see :mod:`._field`; each stops once its partners are settled) give every base length and one
shortest route per pair. A closure touches a pair when that route comes near the closure's
cells (a cell it closes or one of their eight neighbours: a diagonal step squeezes past a
neighbour's corner); a closure that misses it leaves the route open, and so the length alone,
which makes the skip exact. A pair is
searched with only the active closures that touch it closed (its relevant set), and the answer
is kept for that set: any later set with the same relevant closures for the pair reuses it, as
long as its route also misses the closures left out; a route that meets one adds it to the
relevant set and the pair is searched again (closing more cannot shorten a route, so a route
that stays clear of the rest is shortest with them too). Closures apart from each other are
thus searched once each, however many sets of the day combine them. The searches left are one
field per source for all its partners, two at a time. Reachability is connected components of
the free space (without corner cutting, 8-connected moves connect exactly what 4-connected ones
do), so an unreachable pair costs no search at all.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Callable, Iterable, Iterator, Sequence
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass, field
from datetime import datetime, tzinfo
from itertools import combinations

import numpy as np

from ..errors import CapError
from ..schedules.closure import Closure
from ..schedules.timeline import timeline
from . import _compiled
from ._field_state import WALL, WANT
from .footprint import closed_near, grown_window
from .planner import Point, pad

SAME = 1e-7  # lengths closer than this (cells) are the same route
LABEL_AHEAD = 1  # sets labelled ahead of the one worked out (each is 4 bytes a cell)
#: Pairs of places weighed at once: 100 places make 4,950, answered in seconds; every pair keeps
#: its shortest route, so 500 places (124,750 pairs) took minutes and gigabytes.
MAX_PAIRS = 5_000
WORKERS = 2  # distance fields run in threads (the kernel releases the GIL)
Pair = tuple[str, str]
Answer = tuple[float, np.ndarray]  # a length and one shortest route (flat cell ids)


@dataclass(frozen=True)
class PairChange:
    """The route from ``a`` to ``b``: ``base`` without closures, ``length`` with them (None: none)."""

    a: str
    b: str
    base: float
    length: float | None
    blocking: tuple[str, ...] = ()  # unreachable: closures whose lifting alone restores it; () together


@dataclass(frozen=True)
class CutOff:
    places: tuple[str, ...]
    cells: int
    blocking: tuple[str, ...]  # closures whose lifting alone reconnects it; () only together


@dataclass(frozen=True)
class _Part:
    """A part split off: the places in it, its size, one of its cells and one of the main part's."""

    places: tuple[str, ...]
    cells: int
    cell: int
    main_cell: int


@dataclass(frozen=True, eq=False)
class _Regions:
    labels: np.ndarray
    parts: list[_Part]


@dataclass(frozen=True)
class Findings:
    longer: tuple[PairChange, ...] = ()
    unreachable: tuple[PairChange, ...] = ()
    cut_off: tuple[CutOff, ...] = ()
    inside: tuple[tuple[str, str], ...] = ()  # (place, closure)

    def __bool__(self) -> bool:
        return bool(self.longer or self.unreachable or self.cut_off or self.inside)


@dataclass(frozen=True)
class ImpactStretch:
    start: datetime
    end: datetime
    active: tuple[str, ...]
    findings: Findings


def _sizes(flat: np.ndarray, wanted: list[int]) -> dict[int, int]:
    """How many cells carry each label in ``wanted``: a pass each for a few (a whole bincount
    of the building's labels costs 8 ms), one bincount for many."""
    if len(wanted) > 8:
        counts = np.bincount(flat)
        return {label: int(counts[label]) for label in wanted}
    return {label: int(np.count_nonzero(flat == label)) for label in wanted}


def _labels(free: np.ndarray) -> tuple[np.ndarray, int]:
    from scipy.ndimage import label

    labels, count = label(free)  # the cross: 4-connected
    return labels, count


@dataclass(frozen=True, eq=False)
class _Grid:
    """A blocked grid as the field kernels take it: uint8 (for routes) and padded state bits."""

    blocked: np.ndarray
    state: np.ndarray

    @classmethod
    def of(cls, blocked: np.ndarray) -> _Grid:
        assert WALL == 1  # the planner's padding is the field's state (see _field_state)
        return cls(np.ascontiguousarray(blocked, dtype=np.uint8), pad(blocked).ravel())

    def padded(self, flat: np.ndarray) -> np.ndarray:
        """Flat cell ids of the grid as ids of its padded state."""
        w = self.blocked.shape[1]
        return (flat // w + 1) * (w + 2) + flat % w + 1


@dataclass(frozen=True, eq=False)
class _Job:
    """One distance field: from ``source`` over ``grid``, until ``targets`` are settled."""

    grid: _Grid
    source: Point
    targets: list[Point]
    also: list[Point] = field(default_factory=list)  # answered too if the search settled them


def _answers(jobs: Iterable[_Job]) -> list[list[Answer | None]]:
    """For each job, the length and a shortest route to each target, then to each of ``also``
    (None for those the search had not settled when it stopped). Each
    worker keeps its state and field buffers from one job to the next (15 MB on the building:
    allocating and faulting them in cost a sixth of a field)."""
    settle, descend = _compiled.kernel("settle"), _compiled.kernel("descend")
    local = threading.local()

    def one(job: _Job) -> list[Answer | None]:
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


def square_metre_cells(resolution: float) -> int:
    """The cells of one square metre: a part smaller than that is no room anyone is shut in."""
    return round(1 / resolution**2)


class SiteImpact:
    """The impact of closures on ``places`` over ``base`` (the map already inflated for the
    robot's body); closures grow by ``grow`` cells, as everywhere else."""

    def __init__(
        self,
        base: np.ndarray,
        places: dict[str, Point],
        closures: Sequence[Closure],
        *,
        grow: float = 0.0,
        pairs: Sequence[tuple[str, str]] | None = None,
        min_area_cells: int = 0,
    ) -> None:
        """``min_area_cells``: cut-off parts smaller than this (and holding no place) are not
        reported: :func:`square_metre_cells` for the usual square metre."""
        self.base = base
        self.closures = {c.id: c for c in closures}
        h, w = base.shape
        self.places = {n: p for n, p in places.items() if 0 <= p[0] < w and 0 <= p[1] < h}
        self.usable = {n: p for n, p in self.places.items() if not base[p[1], p[0]]}
        self.grow = grow
        self.min_area_cells = min_area_cells
        names = list(self.usable)  # the schedule's order: S to G, as the operator wrote them
        asked = len(pairs) if pairs is not None else len(names) * (len(names) - 1) // 2
        if asked > MAX_PAIRS:  # counted before any is made: 100,000 places would be 5e9 pairs
            raise CapError(
                f"{len(names):,} places make {asked:,} pairs, more than the {MAX_PAIRS:,} whose routes "
                "tvo weighs at once: name the pairs to weigh (tvo impact --pairs A-B,C-D)"
            )
        wanted = pairs if pairs is not None else list(combinations(names, 2))
        self.pairs = [(a, b) for a, b in wanted if a in self.usable and b in self.usable and a != b]
        self._pair_set = set(self.pairs)
        self._grown: dict[str, tuple[slice, slice, np.ndarray]] = {}
        self._by_set: dict[tuple[str, ...], Findings] = {}
        self._shut: dict[tuple[str, ...], tuple[str, ...]] = {}
        self._base_labels, _ = _labels(~base)
        self._base: dict[Pair, float] | None = None
        self._base_routes = (np.zeros(0, np.int64), np.zeros(0, np.int64))  # cells, their pair (see _prepare)
        self._touched: dict[str, set[Pair]] = {}  # closure -> the pairs it touches (see module)
        self._around: dict[str, tuple[slice, slice, np.ndarray]] = {}  # closure -> see _near_box
        # A pair's answer with the closures of its relevant set (sorted ids) closed.
        self._known: dict[tuple[tuple[str, ...], Pair], Answer] = {}
        self._ahead: dict[tuple[str, ...], Future[_Regions]] = {}  # regions being worked out (see over)

    # -- the base: one field per place ------------------------------------------------------------

    def _grown_cells(self, closure_id: str) -> tuple[slice, slice, np.ndarray]:
        """The closure's grown cells as (rows, columns, mask), in the box that holds them."""
        if closure_id not in self._grown:
            self._grown[closure_id] = grown_window(self.base.shape, self.closures[closure_id].shape, self.grow)
        return self._grown[closure_id]

    def _prepare(self) -> None:
        """Base lengths and one shortest route for every pair, nothing closed: fields from the
        places that cover the pairs, each stopping once its partners are settled."""
        if self._base is not None:
            return
        self._search([((), pair) for pair in self.pairs])
        self._base = {}
        owners, routes = [], []
        for i, (a, b) in enumerate(self.pairs):
            length, route = self._known[((), (a, b))]
            self._base[(a, b)] = self._base[(b, a)] = length
            if np.isfinite(length):
                owners.append(np.full(route.size, i, np.int64))
                routes.append(route)
        # Every pair's one route with nothing closed, flat: a closure that misses a pair's route
        # (and its corners) leaves the pair's length alone, however many routes pass nearby.
        empty = np.zeros(0, np.int64)
        self._base_routes = (np.concatenate([empty, *routes]), np.concatenate([empty, *owners]))

    # -- one active set ---------------------------------------------------------------------------

    def shut_in(self, active: Sequence[str]) -> tuple[str, ...]:
        """The places that ``active`` cuts off or closes over, in the schedule's order: the
        question a timeline asks of every stretch, without the routes or the blame."""
        key = tuple(sorted(active))
        if key in self._by_set:
            found = self._by_set[key]
            names = [p for c in found.cut_off for p in c.places] + [p for p, _ in found.inside]
        else:
            if key not in self._shut:
                self._shut[key] = self._shut_in(key)
            names = list(self._shut[key])
        order = {n: i for i, n in enumerate(self.places)}
        return tuple(sorted(set(names), key=order.__getitem__))

    def _shut_in(self, ids: tuple[str, ...]) -> tuple[str, ...]:
        if not ids:
            return ()
        cut = self._regions(ids).parts
        return tuple(p for c in cut for p in c.places) + tuple(p for p, _ in self._inside(ids))

    def _inside(self, ids: Sequence[str]) -> tuple[tuple[str, str], ...]:
        """(place, closure) for each place that an active closure covers."""
        return tuple(
            (name, cid)
            for name, (x, y) in self.places.items()
            for cid in ids
            if self.closures[cid].shape.contains(x, y)
        )

    def findings(self, active: Sequence[str]) -> Findings:
        """What the closures ``active`` (ids) do, worked out once per set."""
        key = tuple(sorted(active))
        if key not in self._by_set:
            self._by_set[key] = self._work_out(key)
        return self._by_set[key]

    def _newly_around(self, ids: Sequence[str]) -> np.ndarray:
        """The cells that ``ids`` close beyond the base, and their eight neighbours: worked out
        beside each closure, as growing a union grows each part of it."""
        out = np.zeros(self.base.shape, bool)
        for cid in ids:
            rows, cols, mask = self._near_box(cid)
            out[rows, cols] |= mask
        return out

    def _near_box(self, cid: str) -> tuple[slice, slice, np.ndarray]:
        """``cid``'s cells beyond the base and their neighbours, in the box round them (kept)."""
        if cid not in self._around:
            self._around[cid] = closed_near(self.base.shape, self.closures[cid].shape, self.grow, self.base)
        return self._around[cid]

    def _closed(self, ids: Sequence[str]) -> np.ndarray:
        out = self.base.copy()
        for cid in ids:
            rows, cols, mask = self._grown_cells(cid)
            out[rows, cols] |= mask
        return out

    def _lifting(self, cid: str, labels: np.ndarray, cover: np.ndarray) -> Callable[[int, int], bool]:
        """Would lifting ``cid`` alone (the others staying) connect two free cells (flat indices)?

        Worked out beside the closure only: the cells it alone closes are freed, each piece of
        them joins the regions (of ``labels``, 4-connected, as the planner's moves without
        corner cutting are) that it touches, and nothing else changes."""
        from scipy.ndimage import label

        rows, cols, mask = self._grown_cells(cid)
        h, w = self.base.shape
        r0, r1 = max(rows.start - 1, 0), min(rows.stop + 1, h)
        c0, c1 = max(cols.start - 1, 0), min(cols.stop + 1, w)
        freed = np.zeros((r1 - r0, c1 - c0), bool)
        inner = (slice(rows.start - r0, rows.stop - r0), slice(cols.start - c0, cols.stop - c0))
        freed[inner] = mask & ~self.base[rows, cols] & (cover[rows, cols] == 1)
        pieces, _ = label(freed)
        regions = labels[r0:r1, c0:c1]
        offset = int(labels.max(initial=0)) + 1  # node ids: regions as they are, pieces after them
        links = []
        for a, b in (
            (pieces[1:, :], regions[:-1, :]),
            (pieces[:-1, :], regions[1:, :]),
            (pieces[:, 1:], regions[:, :-1]),
            (pieces[:, :-1], regions[:, 1:]),
        ):
            touch = (a > 0) & (b > 0)
            links.append(np.stack([a[touch].astype(np.int64) + offset, b[touch].astype(np.int64)], axis=1))
        parent: dict[int, int] = {}

        def find(node: int) -> int:
            while parent.get(node, node) != node:
                node = parent[node]
            return node

        for piece, region in np.unique(np.concatenate(links), axis=0).tolist():
            parent[find(piece)] = find(region)

        def group(cell: int) -> int:
            y, x = divmod(cell, w)
            if labels[y, x]:
                return find(int(labels[y, x]))
            if r0 <= y < r1 and c0 <= x < c1 and pieces[y - r0, x - c0]:
                return find(int(pieces[y - r0, x - c0]) + offset)
            return 0

        return lambda i, j: group(i) != 0 and group(i) == group(j)

    def _work_out(self, ids: tuple[str, ...]) -> Findings:
        if not ids:
            return Findings()
        self._prepare()
        assert self._base is not None
        ahead = self._ahead.pop(ids, None)
        regions = ahead.result() if ahead is not None else self._regions(ids)
        labels = regions.labels
        inside = self._inside(ids)

        def label_of(lab: np.ndarray, name: str) -> int:
            x, y = self.usable[name]
            return int(lab[y, x])

        lifted: dict[str, Callable[[int, int], bool]] = {}
        cover: np.ndarray | None = None  # how many active closures close each cell: only for blame

        def lifting(cid: str) -> Callable[[int, int], bool]:
            nonlocal cover
            if cover is None:
                cover = np.zeros(self.base.shape, np.int16)
                for other in ids:
                    rows, cols, mask = self._grown_cells(other)
                    cover[rows, cols] += mask
            if cid not in lifted:
                lifted[cid] = self._lifting(cid, labels, cover)
            return lifted[cid]

        w = self.base.shape[1]

        def cell_of(name: str) -> int:
            x, y = self.usable[name]
            return y * w + x

        touched = set().union(*(self._touching(cid) for cid in ids))
        unreachable, again = [], []
        for a, b in self.pairs:
            base_len = self._base.get((a, b), np.inf)
            if not np.isfinite(base_len):
                continue  # not connected even without closures: nothing the closures did
            la, lb = label_of(labels, a), label_of(labels, b)
            if la == 0 or lb == 0 or la != lb:
                blame = tuple(cid for cid in ids if lifting(cid)(cell_of(a), cell_of(b)))
                unreachable.append(PairChange(a, b, base_len, None, blame))
                continue
            if (a, b) in touched:  # the exact skip: no closure near a shortest route, no change
                again.append((a, b, base_len))
        longer = self._longer(ids, again)
        cut = [
            CutOff(p.places, p.cells, tuple(cid for cid in ids if lifting(cid)(p.cell, p.main_cell)))
            for p in regions.parts
        ]
        return Findings(tuple(longer), tuple(unreachable), tuple(cut), inside)

    def _touching(self, cid: str) -> set[Pair]:
        """The pairs whose route with nothing closed comes near ``cid``'s cells (see _prepare)."""
        if cid not in self._touched:
            self._prepare()
            cells, owners = self._base_routes
            self._touched[cid] = {self.pairs[i] for i in np.unique(owners[self._around_cells(cid, cells)]).tolist()}
        return self._touched[cid]

    def _around_cells(self, cid: str, cells: np.ndarray) -> np.ndarray:
        """Which of ``cells`` (flat ids) ``cid`` closes beyond the base, or is next to: looked up
        in the box round the closure, so a hundred closures keep their own areas, not the map's."""
        rows, cols, mask = self._near_box(cid)
        y, x = np.divmod(cells, self.base.shape[1])
        y, x = y - rows.start, x - cols.start
        inside = (y >= 0) & (y < mask.shape[0]) & (x >= 0) & (x < mask.shape[1])
        out = np.zeros(cells.shape, bool)
        out[inside] = mask[y[inside], x[inside]]
        return out

    def _longer(self, ids: tuple[str, ...], again: list[tuple[str, str, float]]) -> list[PairChange]:
        """The pairs that ``ids`` lengthen, of those it touches: each answered with its relevant
        set closed (kept, see the module), that set grown by any closure its route meets."""
        relevant = {(a, b): tuple(c for c in ids if (a, b) in self._touching(c)) for a, b, _ in again}
        lengths: dict[Pair, float] = {}
        while relevant:
            self._search([(key, pair) for pair, key in relevant.items() if (key, pair) not in self._known])
            grown = {}
            for pair, key in relevant.items():
                length, route = self._known[(key, pair)]
                meets = [c for c in ids if c not in key and (not route.size or self._around_cells(c, route).any())]
                if meets:
                    grown[pair] = tuple(c for c in ids if c in key or c in meets)
                else:
                    lengths[pair] = length
            relevant = grown
        order = {n: i for i, n in enumerate(self.usable)}
        out = [PairChange(a, b, base, lengths[(a, b)]) for a, b, base in again if lengths[(a, b)] > base + SAME]
        return sorted(out, key=lambda p: (order[p.a], order[p.b]))

    def _search(self, wanted: list[tuple[tuple[str, ...], Pair]]) -> None:
        """Answer each (relevant set, pair): per set, a field from the place in most of its pairs,
        for all its partners, until every pair is answered."""
        plans: list[tuple[tuple[str, ...], str, list[str]]] = []
        by_set: dict[tuple[str, ...], set[Pair]] = {}
        for key, pair in wanted:
            by_set.setdefault(key, set()).add(pair)

        def jobs() -> Iterator[_Job]:
            """Made as the workers take them: the next set's grid is built while fields run."""
            for key, pairs in by_set.items():
                grid = _Grid.of(self._closed(key))
                left = set(pairs)
                while left:
                    counts: dict[str, int] = {}
                    for a, b in left:
                        counts[a] = counts.get(a, 0) + 1
                        counts[b] = counts.get(b, 0) + 1
                    source = max(sorted(counts), key=lambda n: counts[n])
                    partners = sorted(b if a == source else a for a, b in left if source in (a, b))
                    # The other places this field may answer for too, for the pairs a later set asks.
                    also = [n for n in self.usable if n != source and n not in partners and self._pair_of(source, n)]
                    plans.append((key, source, partners + also))
                    yield _Job(
                        grid,
                        self.usable[source],
                        [self.usable[p] for p in partners],
                        also=[self.usable[n] for n in also],
                    )
                    left = {p for p in left if source not in p}

        for (key, source, names), answers in zip(plans, _answers(jobs())):
            for name, answer in zip(names, answers):
                asked = self._pair_of(source, name)
                if answer is not None and asked is not None:
                    self._known.setdefault((key, asked), answer)

    def _pair_of(self, a: str, b: str) -> Pair | None:
        """The pair of ``a`` and ``b`` the way it is asked, if it is."""
        return (a, b) if (a, b) in self._pair_set else (b, a) if (b, a) in self._pair_set else None

    def _split_off(self, ids: tuple[str, ...], labels: np.ndarray) -> list[_Part]:
        """Parts of a base region that closing ``ids`` splits off from its largest part (with a
        place, or at least ``min_area_cells``), as labelled in ``labels``."""
        flat = labels.ravel()
        # Every part of a region that closing split touches a newly closed cell (the region was
        # connected before), so the free cells beside them name all the parts there are.
        beside = np.flatnonzero(self._newly_around(ids).ravel() & (flat > 0))
        span = int(flat.max(initial=0)) + 1
        regions = self._base_labels.ravel()[beside].astype(np.int64)
        keys, first = np.unique(regions * span + flat[beside], return_index=True)
        parts_of: dict[int, list[tuple[int, int]]] = {}
        for key, cell in zip(keys.tolist(), beside[first].tolist()):
            parts_of.setdefault(key // span, []).append((key % span, cell))
        parts_of = {region: parts for region, parts in parts_of.items() if len(parts) >= 2}
        sizes = _sizes(flat, [part for parts in parts_of.values() for part, _ in parts])
        place_label = {n: int(labels[y, x]) for n, (x, y) in self.usable.items()}
        out = []
        for parts in parts_of.values():
            parts.sort(key=lambda p: -sizes[p[0]])
            _, main_cell = parts[0]
            for part, cell in parts[1:]:
                names = tuple(n for n, lab in place_label.items() if lab == part)
                if names or sizes[part] >= max(1, self.min_area_cells):
                    out.append(_Part(names, sizes[part], cell, main_cell))
        return out

    # -- over time --------------------------------------------------------------------------------

    def over(self, t0: datetime, t1: datetime, tz: tzinfo) -> list[ImpactStretch]:
        segments = timeline(list(self.closures.values()), t0, t1, tz)
        keys = [tuple(sorted(s.active)) for s in segments]
        coming = [k for k in dict.fromkeys(keys) if k and k not in self._by_set]
        # The regions of the next set are labelled in a thread while this one's routes are
        # searched: labelling is serial work that would otherwise leave a core idle.
        for cid in self.closures:  # worked out here, not in the labeller's thread
            self._grown_cells(cid)
            self._near_box(cid)
        with ThreadPoolExecutor(1) as labeller:
            for i, key in enumerate(coming):
                for ahead in coming[i : i + LABEL_AHEAD + 1]:
                    if ahead not in self._ahead:
                        self._ahead[ahead] = labeller.submit(self._regions, ahead)
                self.findings(key)
            self._ahead.clear()
        return [ImpactStretch(s.start, s.end, s.active, self.findings(s.active)) for s in segments]

    def _regions(self, ids: tuple[str, ...]) -> _Regions:
        """The 4-connected regions of the free space with ``ids`` closed, and the parts split off."""
        labels = _labels(~self._closed(ids))[0]
        return _Regions(labels, self._split_off(ids, labels))


@dataclass(frozen=True)
class Effect:
    """One thing a closure would do, from ``start`` to ``end``: ``kind`` is longer, unreachable,
    cut_off or inside; ``places`` the places it concerns; ``words`` says it."""

    start: datetime
    end: datetime
    kind: str
    places: tuple[str, ...]
    words: str


def effects_of(impact: SiteImpact, candidate: str, t0: datetime, t1: datetime, tz: tzinfo) -> list[Effect]:
    """What closing ``candidate`` adds, over ``[t0, t1)``, to what the other closures do then:
    each stretch it is active in compared with the same stretch without it."""
    closures = list(impact.closures.values())
    out: list[Effect] = []
    for segment in timeline(closures, t0, t1, tz):
        if candidate not in segment.active:
            continue
        others = tuple(c for c in segment.active if c != candidate)
        with_it, without = impact.findings(segment.active), impact.findings(others)
        before = {(p.a, p.b): p.length for p in without.longer if p.length is not None}
        gone = {(p.a, p.b) for p in without.unreachable}
        span = (segment.start, segment.end)
        for place, cid in with_it.inside:
            if cid == candidate:
                out.append(Effect(*span, "inside", (place,), f"{place} is inside it"))
        cut_before = {c.places for c in without.cut_off}
        for cut in with_it.cut_off:
            if cut.places and cut.places not in cut_before:
                out.append(Effect(*span, "cut_off", cut.places, f"cuts off {', '.join(cut.places)}"))
        shut = {place for place, cid in with_it.inside if cid == candidate}
        for p in with_it.unreachable:
            if (p.a, p.b) not in gone and not {p.a, p.b} & shut:  # a shut-in place's routes go without saying
                out.append(Effect(*span, "unreachable", (p.a, p.b), f"no route from {p.a} to {p.b}"))
        for p in with_it.longer:
            was = before.get((p.a, p.b), p.base)
            if p.length is not None and p.length > was + SAME:
                out.append(Effect(*span, "longer", (p.a, p.b), f"{p.a} to {p.b} {(p.length / was - 1) * 100:+.1f} %"))
    return out

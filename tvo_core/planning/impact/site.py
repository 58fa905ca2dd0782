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

import copy
import threading
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import Future, ThreadPoolExecutor
from datetime import datetime, tzinfo
from itertools import combinations
from weakref import WeakKeyDictionary

import numpy as np

from ...errors import CapError
from ...schedules.closure import Closure
from ...schedules.timeline import timeline
from ..footprint import BodyGrid, closed_near, grown_window
from ..planner import Point
from . import fields, regions
from .fields import Answer, FieldGrid, FieldJob
from .findings import CutOff, Findings, ImpactStretch, PairChange, square_metre_cells
from .regions import Part, Regions

SAME = 1e-7  # lengths closer than this (cells) are the same route
LABEL_AHEAD = 1  # sets labelled ahead of the one worked out (each is 4 bytes a cell)
#: Pairs of places weighed at once: 100 places make 4,950, answered in seconds; every pair keeps
#: its shortest route, so 500 places (124,750 pairs) took minutes and gigabytes.
MAX_PAIRS = 5_000
Pair = tuple[str, str]
BARE_KEPT = 4  # bare sites kept per body: the places as they were a few edits ago


class SiteImpact:
    """The impact of closures on ``places`` over ``base`` (the map already inflated for the
    robot's body); closures grow by ``grow`` cells, as everywhere else. Slow zones close no
    route and cut nothing off: they are left out (their cost in time is ``tvo forecast``'s)."""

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
        self.closures = {c.id: c for c in closures if c.is_keepout}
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
        # What holds with nothing closed (shared by with_closures' copies) ...
        self._base_labels, _ = regions.labels_of(~base)
        self._base: dict[Pair, float] | None = None
        self._base_routes = (np.zeros(0, np.int64), np.zeros(0, np.int64))  # cells, their pair (see _prepare)
        self._shared = _Base()  # the base once worked out, by whichever copy first needs it
        # A pair's answer with the closures of its relevant set (sorted ids) closed; () is the base.
        self._known: dict[tuple[tuple[str, ...], Pair], Answer] = {}
        self._forget_closures()

    def _forget_closures(self) -> None:
        """... and what names a closure: worked out afresh for other closures (an edited closure
        keeps its id), the base's answers kept."""
        self._grown_boxes: dict[str, tuple[slice, slice, np.ndarray]] = {}
        self._near_boxes: dict[str, tuple[slice, slice, np.ndarray]] = {}  # closure -> see _near_box
        self._touched_pairs: dict[str, set[Pair]] = {}  # closure -> the pairs it touches (see module)
        self._by_set: dict[tuple[str, ...], Findings] = {}
        self._shut: dict[tuple[str, ...], tuple[str, ...]] = {}
        self._ahead: dict[tuple[str, ...], Future[Regions]] = {}  # regions being worked out (see over)
        self._known = {key: answer for key, answer in self._known.items() if not key[0]}

    @classmethod
    def for_body(
        cls,
        body: BodyGrid,
        places: dict[str, Point],
        closures: Sequence[Closure],
        *,
        pairs: Sequence[tuple[str, str]] | None = None,
        min_area_cells: int | None = None,
    ) -> SiteImpact:
        """The impact for a robot's body: its map inflated, closures grown by its radius, and
        parts under a square metre (unless ``min_area_cells`` says otherwise) no room."""
        if min_area_cells is None:
            min_area_cells = square_metre_cells(body.grid.resolution)
        return cls(body.base(), places, closures, grow=body.radius_cells, pairs=pairs, min_area_cells=min_area_cells)

    @classmethod
    def bare(cls, body: BodyGrid, places: dict[str, Point]) -> SiteImpact:
        """The site with nothing closed, made once for ``body`` and ``places`` and shared by all
        who ask (the console's impact panels and its day's lanes): its base is a field per
        place, the costly part, and each :meth:`with_closures` copy shares it. Kept as long as
        the body is, as ``BodyGrid.base`` is: both only ever say the same of the same inputs."""
        key = tuple(places.items())
        with _BARE_LOCK:
            kept = _BARE.setdefault(body, {})
            impact = kept.get(key)
            if impact is None:
                impact = kept[key] = cls.for_body(body, places, ())  # a CapError keeps nothing
                while len(kept) > BARE_KEPT:
                    kept.pop(next(iter(kept)))
        return impact

    def with_closures(self, closures: Sequence[Closure]) -> SiteImpact:
        """The same site (map, body, places, pairs) with other closures: what was worked out
        with nothing closed (each pair's length and route, the regions) is shared, so a closure
        being drawn or edited costs only the searches its own sets need. Everything that names a
        closure starts afresh: an edited closure keeps its id. The base is worked out when one
        of them first needs it (the places shut in need none of it), then shared by all."""
        other = copy.copy(self)
        other.closures = {c.id: c for c in closures if c.is_keepout}
        other._forget_closures()
        return other

    # -- the base: one field per place ------------------------------------------------------------

    def _grown_box(self, closure_id: str) -> tuple[slice, slice, np.ndarray]:
        """The closure's grown cells as (rows, columns, mask), in the box that holds them."""
        if closure_id not in self._grown_boxes:
            self._grown_boxes[closure_id] = grown_window(self.base.shape, self.closures[closure_id].shape, self.grow)
        return self._grown_boxes[closure_id]

    def _prepare(self) -> None:
        """Base lengths and one shortest route for every pair, nothing closed: fields from the
        places that cover the pairs, each stopping once its partners are settled."""
        if self._base is not None:
            return
        shared = self._shared
        with shared.lock:  # one thread (of any copy) works the base out; the others wait for it
            if shared.lengths is None:
                self._prepare_base(shared)
        self._known.update(shared.known)
        self._base, self._base_routes = shared.lengths, shared.routes

    def _prepare_base(self, shared: _Base) -> None:
        self._search([((), pair) for pair in self.pairs])
        lengths: dict[Pair, float] = {}
        owners, routes = [], []
        for i, (a, b) in enumerate(self.pairs):
            length, route = self._known[((), (a, b))]
            lengths[(a, b)] = lengths[(b, a)] = length
            if np.isfinite(length):
                owners.append(np.full(route.size, i, np.int64))
                routes.append(route)
        # Every pair's one route with nothing closed, flat: a closure that misses a pair's route
        # (and its corners) leaves the pair's length alone, however many routes pass nearby.
        empty = np.zeros(0, np.int64)
        shared.routes = (np.concatenate([empty, *routes]), np.concatenate([empty, *owners]))
        shared.known = {key: answer for key, answer in self._known.items() if not key[0]}
        shared.lengths = lengths  # last: it says the rest is there

    # -- one active set ---------------------------------------------------------------------------

    def shut_in(self, active: Sequence[str]) -> tuple[str, ...]:
        """The places that ``active`` cuts off or closes over, in the schedule's order: the
        question a timeline asks of every stretch, without the routes or the blame."""
        key = self._key(active)
        if key in self._by_set:
            found = self._by_set[key]
            names = [p for c in found.cut_off for p in c.places] + [p for p, _ in found.inside]
        else:
            if key not in self._shut:
                self._shut[key] = self._shut_in(key)
            names = list(self._shut[key])
        order = {n: i for i, n in enumerate(self.places)}
        return tuple(sorted(set(names), key=order.__getitem__))

    def _key(self, active: Sequence[str]) -> tuple[str, ...]:
        """The closures of ``active`` (ids) that close, sorted: a set's key (slow zones close nothing)."""
        return tuple(sorted(cid for cid in active if cid in self.closures))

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
        key = self._key(active)
        if key not in self._by_set:
            self._by_set[key] = self._work_out(key)
        return self._by_set[key]

    def _near_mask(self, ids: Sequence[str]) -> np.ndarray:
        """The cells that ``ids`` close beyond the base, and their eight neighbours: worked out
        beside each closure, as growing a union grows each part of it."""
        out = np.zeros(self.base.shape, bool)
        for cid in ids:
            rows, cols, mask = self._near_box(cid)
            out[rows, cols] |= mask
        return out

    def _near_box(self, cid: str) -> tuple[slice, slice, np.ndarray]:
        """``cid``'s cells beyond the base and their neighbours, in the box round them (kept)."""
        if cid not in self._near_boxes:
            self._near_boxes[cid] = closed_near(self.base.shape, self.closures[cid].shape, self.grow, self.base)
        return self._near_boxes[cid]

    def _closed(self, ids: Sequence[str]) -> np.ndarray:
        out = self.base.copy()
        for cid in ids:
            rows, cols, mask = self._grown_box(cid)
            out[rows, cols] |= mask
        return out

    def _work_out(self, ids: tuple[str, ...]) -> Findings:
        if not ids:
            return Findings()
        self._prepare()
        assert self._base is not None
        ahead = self._ahead.pop(ids, None)
        worked = ahead.result() if ahead is not None else self._regions(ids)
        labels = worked.labels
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
                    rows, cols, mask = self._grown_box(other)
                    cover[rows, cols] += mask
            if cid not in lifted:
                lifted[cid] = regions.lifting(self._grown_box(cid), self.base, labels, cover)
            return lifted[cid]

        w = self.base.shape[1]

        def cell_of(name: str) -> int:
            x, y = self.usable[name]
            return int(y * w + x)

        touched = set().union(*(self._pairs_touched(cid) for cid in ids))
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
            for p in worked.parts
        ]
        return Findings(tuple(longer), tuple(unreachable), tuple(cut), inside)

    def _pairs_touched(self, cid: str) -> set[Pair]:
        """The pairs whose route with nothing closed comes near ``cid``'s cells (see _prepare)."""
        if cid not in self._touched_pairs:
            self._prepare()
            cells, owners = self._base_routes
            self._touched_pairs[cid] = {self.pairs[i] for i in np.unique(owners[self._is_near(cid, cells)]).tolist()}
        return self._touched_pairs[cid]

    def _is_near(self, cid: str, cells: np.ndarray) -> np.ndarray:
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
        relevant = {(a, b): tuple(c for c in ids if (a, b) in self._pairs_touched(c)) for a, b, _ in again}
        lengths: dict[Pair, float] = {}
        while relevant:
            self._search([(key, pair) for pair, key in relevant.items() if (key, pair) not in self._known])
            grown = {}
            for pair, key in relevant.items():
                length, route = self._known[(key, pair)]
                meets = [c for c in ids if c not in key and (not route.size or self._is_near(c, route).any())]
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

        def jobs() -> Iterator[FieldJob]:
            """Made as the workers take them: the next set's grid is built while fields run."""
            for key, pairs in by_set.items():
                grid = FieldGrid.of(self._closed(key))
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
                    yield FieldJob(
                        grid,
                        self.usable[source],
                        [self.usable[p] for p in partners],
                        also=[self.usable[n] for n in also],
                    )
                    left = {p for p in left if source not in p}

        for (key, source, names), answers in zip(plans, fields.answers(jobs())):
            for name, answer in zip(names, answers):
                asked = self._pair_of(source, name)
                if answer is not None and asked is not None:
                    self._known.setdefault((key, asked), answer)

    def _pair_of(self, a: str, b: str) -> Pair | None:
        """The pair of ``a`` and ``b`` the way it is asked, if it is."""
        return (a, b) if (a, b) in self._pair_set else (b, a) if (b, a) in self._pair_set else None

    def _split_off(self, ids: tuple[str, ...], labels: np.ndarray) -> list[Part]:
        """Parts of a base region that closing ``ids`` splits off from its largest part (with a
        place, or at least ``min_area_cells``), as labelled in ``labels``."""
        flat = labels.ravel()
        # Every part of a region that closing split touches a newly closed cell (the region was
        # connected before), so the free cells beside them name all the parts there are.
        beside = np.flatnonzero(self._near_mask(ids).ravel() & (flat > 0))
        span = int(flat.max(initial=0)) + 1
        base_regions = self._base_labels.ravel()[beside].astype(np.int64)
        keys, first = np.unique(base_regions * span + flat[beside], return_index=True)
        parts_of: dict[int, list[tuple[int, int]]] = {}
        for key, cell in zip(keys.tolist(), beside[first].tolist()):
            parts_of.setdefault(key // span, []).append((key % span, cell))
        parts_of = {region: parts for region, parts in parts_of.items() if len(parts) >= 2}
        sizes = regions.sizes(flat, [part for parts in parts_of.values() for part, _ in parts])
        place_label = {n: int(labels[y, x]) for n, (x, y) in self.usable.items()}
        out = []
        for parts in parts_of.values():
            parts.sort(key=lambda p: -sizes[p[0]])
            _, main_cell = parts[0]
            for part, cell in parts[1:]:
                names = tuple(n for n, lab in place_label.items() if lab == part)
                if names or sizes[part] >= max(1, self.min_area_cells):
                    out.append(Part(names, sizes[part], cell, main_cell))
        return out

    # -- over time --------------------------------------------------------------------------------

    def over(self, t0: datetime, t1: datetime, tz: tzinfo) -> list[ImpactStretch]:
        segments = timeline(list(self.closures.values()), t0, t1, tz)
        keys = [tuple(sorted(s.active)) for s in segments]
        coming = [k for k in dict.fromkeys(keys) if k and k not in self._by_set]
        # The regions of the next set are labelled in a thread while this one's routes are
        # searched: labelling is serial work that would otherwise leave a core idle.
        for cid in self.closures:  # worked out here, not in the labeller's thread
            self._grown_box(cid)
            self._near_box(cid)
        with ThreadPoolExecutor(1) as labeller:
            for i, key in enumerate(coming):
                for ahead in coming[i : i + LABEL_AHEAD + 1]:
                    if ahead not in self._ahead:
                        self._ahead[ahead] = labeller.submit(self._regions, ahead)
                self.findings(key)
            self._ahead.clear()
        return [ImpactStretch(s.start, s.end, s.active, self.findings(s.active)) for s in segments]

    def _regions(self, ids: tuple[str, ...]) -> Regions:
        """The 4-connected regions of the free space with ``ids`` closed, and the parts split off."""
        labels = regions.labels_of(~self._closed(ids))[0]
        return Regions(labels, self._split_off(ids, labels))


class _Base:
    """What holds with nothing closed, shared by a site and its :meth:`SiteImpact.with_closures`
    copies: each pair's length and route, worked out once, when first needed."""

    def __init__(self) -> None:
        self.lock = threading.Lock()
        self.lengths: dict[Pair, float] | None = None
        self.routes = (np.zeros(0, np.int64), np.zeros(0, np.int64))
        self.known: dict[tuple[tuple[str, ...], Pair], Answer] = {}


_BARE: WeakKeyDictionary[BodyGrid, dict[tuple[tuple[str, Point], ...], SiteImpact]] = WeakKeyDictionary()
_BARE_LOCK = threading.Lock()

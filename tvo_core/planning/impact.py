"""What closures do to a whole site: every route between its places, rooms cut off, places shut in.

The site's places are its stations. For each stretch of time with one set of closures active:
- pairs of places whose shortest route gets longer (lengths without and with the closures);
- pairs that become unreachable, with the closures to blame: those whose lifting alone would
  reconnect them, or none (``blocking == ()``: only together);
- regions cut off: free space that the closures split from the rest (the largest part), holding
  a place or at least ``min_area_cells``;
- places inside an active closure.

Work is shared, so it runs live. One distance field per place (all targets from one search, see
:mod:`._field`) gives every base length. For an active set, a pair is skipped when no shortest
route comes near a closed cell: ``min over c of d(a, c) + d(c, b) > d(a, b)`` over the closed
cells and their neighbours (a diagonal step squeezes past a neighbour's corner), which is exact.
Only the pairs left are searched again, one field per source for all its partners. Reachability
is connected components of the free space (without corner cutting, 8-connected moves connect
exactly what 4-connected ones do), so an unreachable pair costs no search at all.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from datetime import datetime, tzinfo
from itertools import combinations

import numpy as np

from ..schedules.closure import Closure
from ..schedules.timeline import timeline
from . import _compiled
from .footprint import closed_near, grown_window
from .planner import Point

SAME = 1e-7  # lengths closer than this (cells) are the same route
WORKERS = 2  # distance fields run in threads (the kernel releases the GIL)
REUSE_FROM = 4  # smaller sets whose routes a set may reuse (see _reused)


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


def _labels(free: np.ndarray) -> tuple[np.ndarray, int]:
    from scipy.ndimage import label

    labels, count = label(free)  # the cross: 4-connected
    return labels, count


def _fields(blocked: np.ndarray, sources: list[Point], targets: list[list[Point]]) -> list[np.ndarray]:
    distance_field = _compiled.kernel("distance_field")
    u8 = np.ascontiguousarray(blocked, dtype=np.uint8)

    def one(i: int) -> np.ndarray:
        want = np.array(targets[i], np.int64).reshape(-1, 2)
        return distance_field(u8, sources[i][0], sources[i][1], want)

    if len(sources) <= 1:
        return [one(i) for i in range(len(sources))]
    with ThreadPoolExecutor(WORKERS) as pool:
        return list(pool.map(one, range(len(sources))))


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
        self.base = base
        self.closures = {c.id: c for c in closures}
        h, w = base.shape
        self.places = {n: p for n, p in places.items() if 0 <= p[0] < w and 0 <= p[1] < h}
        self.usable = {n: p for n, p in self.places.items() if not base[p[1], p[0]]}
        self.grow = grow
        self.min_area_cells = min_area_cells
        names = list(self.usable)  # the schedule's order: S to G, as the operator wrote them
        wanted = pairs if pairs is not None else list(combinations(names, 2))
        self.pairs = [(a, b) for a, b in wanted if a in self.usable and b in self.usable and a != b]
        self._pair_set = set(self.pairs)
        self._grown: dict[str, tuple[slice, slice, np.ndarray]] = {}
        self._by_set: dict[tuple[str, ...], Findings] = {}
        self._shut: dict[tuple[str, ...], tuple[str, ...]] = {}
        self._base_labels, _ = _labels(~base)
        self._base: dict[tuple[str, str], float] | None = None
        self._near: dict[str, np.ndarray] = {}  # place -> its base field on the cells near closures
        self._near_cells: np.ndarray | None = None
        # For each set worked out, the pairs searched again: their length and route (flat cells),
        # so a larger set whose extra closures miss that route reuses the length.
        self._routes: dict[tuple[str, ...], dict[tuple[str, str], tuple[float, np.ndarray]]] = {}

    # -- the base: one field per place ------------------------------------------------------------

    def _grown_cells(self, closure_id: str) -> tuple[slice, slice, np.ndarray]:
        """The closure's grown cells as (rows, columns, mask), in the box that holds them."""
        if closure_id not in self._grown:
            self._grown[closure_id] = grown_window(self.base.shape, self.closures[closure_id].shape, self.grow)
        return self._grown[closure_id]

    def _prepare(self) -> None:
        """Base lengths for every pair, and each place's base distance to every cell near any
        closure (the closed cells grown by one: what the skip test reads)."""
        if self._base is not None:
            return
        self._near_cells = np.flatnonzero(self._newly_around(list(self.closures), self.base))
        partners: dict[str, set[str]] = {}
        for a, b in self.pairs:
            partners.setdefault(a, set()).add(b)
            partners.setdefault(b, set()).add(a)
        sources = sorted(partners)
        fields = _fields(self.base, [self.usable[s] for s in sources], [[] for _ in sources])
        descend = _compiled.kernel("descend")
        self._base = {}
        u8 = self.base.view(np.uint8)
        routes: dict[tuple[str, str], tuple[float, np.ndarray]] = {}
        for name, field in zip(sources, fields):
            self._near[name] = field.ravel()[self._near_cells]
            for other in partners[name]:
                ox, oy = self.usable[other]
                self._base[(name, other)] = length = float(field[oy, ox])
                if (name, other) in self._pair_set and np.isfinite(length):
                    routes[(name, other)] = (length, descend(field, u8, ox, oy))
        # One shortest route per pair with nothing closed: a set whose closures miss it (and
        # its corners) leaves that pair's length alone, however many routes pass nearby.
        self._routes[()] = routes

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
        labels, _ = _labels(~self._closed(ids))
        cut = self._cut_off(ids, self._newly_around(ids, self.base), labels, None)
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

    def _newly_around(self, ids: Sequence[str], already: np.ndarray) -> np.ndarray:
        """The cells that ``ids`` close beyond ``already`` (a blocked grid), and their eight
        neighbours: worked out beside each closure, as growing a union grows each part of it."""
        out = np.zeros(already.shape, bool)
        for cid in ids:
            rows, cols, mask = closed_near(already.shape, self.closures[cid].shape, self.grow, already)
            out[rows, cols] |= mask
        return out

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
        assert self._base is not None and self._near_cells is not None
        cover = np.zeros(self.base.shape, np.int16)  # how many active closures close each cell
        for cid in ids:
            rows, cols, mask = self._grown_cells(cid)
            cover[rows, cols] += mask
        blocked = self.base | (cover > 0)
        labels, _ = _labels(~blocked)
        inside = self._inside(ids)

        def label_of(lab: np.ndarray, name: str) -> int:
            x, y = self.usable[name]
            return int(lab[y, x])

        lifted: dict[str, Callable[[int, int], bool]] = {}

        def lifting(cid: str) -> Callable[[int, int], bool]:
            if cid not in lifted:
                lifted[cid] = self._lifting(cid, labels, cover)
            return lifted[cid]

        w = self.base.shape[1]

        def cell_of(name: str) -> int:
            x, y = self.usable[name]
            return y * w + x

        # Newly closed cells and their neighbours: a route that passes next to one may have
        # squeezed diagonally past its corner, which the closure now forbids.
        around = self._newly_around(ids, self.base)
        newly = around.ravel()[self._near_cells]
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
            # The exact skip: does any shortest route come near a newly closed cell?
            through = self._near[a][newly] + self._near[b][newly]
            if through.size and through.min() <= base_len + SAME:
                again.append((a, b, base_len))
        longer = self._longer(ids, blocked, again)
        cut = self._cut_off(ids, around, labels, lifting)
        return Findings(tuple(longer), tuple(unreachable), tuple(cut), inside)

    def _sandwiched(self, ids: tuple[str, ...], again: list[tuple[str, str, float]]) -> list[tuple[str, str, float]]:
        """The pairs left once those a larger set already left at their base length are taken
        out: closing less cannot make a route longer than closing more."""
        mine = set(ids)
        larger = [k for k in self._routes if set(k) > mine]
        if not larger:
            return again
        unchanged = {
            pair for k in larger for pair, (n, _) in self._routes[k].items() if n <= self._base_of(pair) + SAME
        }
        return [(a, b, base) for a, b, base in again if (a, b) not in unchanged]

    def _base_of(self, pair: tuple[str, str]) -> float:
        assert self._base is not None
        return self._base.get(pair, np.inf)

    def _reused(
        self, ids: tuple[str, ...], again: list[tuple[str, str, float]]
    ) -> tuple[dict[tuple[str, str], tuple[float, np.ndarray]], list[tuple[str, str, float]]]:
        """Answers from smaller sets already worked out whose route the extra closures miss
        (exact: obstacles added off a shortest route leave it shortest), and the pairs left."""
        mine = set(ids)
        # The largest few: the nearest to this set, and a bound on the work when sets are many.
        known = sorted((k for k in self._routes if k and set(k) < mine), key=len, reverse=True)[:REUSE_FROM]
        known.append(())  # and the routes with nothing closed
        found: dict[tuple[str, str], tuple[float, np.ndarray]] = {}
        left = []
        extra: dict[tuple[str, ...], np.ndarray] = {}
        for a, b, base in again:
            for k in known:
                answer = self._routes[k].get((a, b))
                if answer is None or not answer[1].size:
                    continue
                if k not in extra:
                    extra[k] = self._newly_around([c for c in ids if c not in k], self._closed(k)).ravel()
                if not extra[k][answer[1]].any():
                    found[(a, b)] = answer
                    break
            else:
                left.append((a, b, base))
        return found, left

    def _longer(
        self, ids: tuple[str, ...], blocked: np.ndarray, again: list[tuple[str, str, float]]
    ) -> list[PairChange]:
        """Search the pairs a closure may lengthen again: a field from the place in most of them,
        for all its partners, until every pair is answered. Each route found is kept."""
        descend = _compiled.kernel("descend")
        bases = {(a, b): base for a, b, base in again}
        routes, todo = self._reused(ids, self._sandwiched(ids, again))
        left = {(a, b): base for a, b, base in todo}
        plan: list[tuple[str, list[str]]] = []
        while left:
            counts: dict[str, int] = {}
            for a, b in left:
                counts[a] = counts.get(a, 0) + 1
                counts[b] = counts.get(b, 0) + 1
            source = max(sorted(counts), key=lambda n: counts[n])
            partners = [b if a == source else a for a, b in left if source in (a, b)]
            plan.append((source, partners))
            left = {k: v for k, v in left.items() if source not in k}
        fields = _fields(blocked, [self.usable[s] for s, _ in plan], [[self.usable[p] for p in ps] for _, ps in plan])
        u8 = blocked.view(np.uint8)
        for (source, partners), field in zip(plan, fields):
            for other in partners:
                a, b = (source, other) if (source, other) in bases else (other, source)
                x, y = self.usable[other]
                routes[(a, b)] = (float(field[y, x]), descend(field, u8, x, y))
        self._routes[ids] = routes
        order = {n: i for i, n in enumerate(self.usable)}
        out = [PairChange(a, b, bases[(a, b)], n) for (a, b), (n, _) in routes.items() if n > bases[(a, b)] + SAME]
        return sorted(out, key=lambda p: (order[p.a], order[p.b]))

    def _cut_off(self, ids, around, labels, lifting) -> list[CutOff]:
        """Parts of a base region that the closures split off from its largest part; blame
        from ``lifting`` (None: not wanted, ``blocking`` stays empty)."""
        flat = labels.ravel()
        # Every part of a region that closing split touches a newly closed cell (the region was
        # connected before), so the free cells beside them name all the parts there are.
        beside = np.flatnonzero(around.ravel() & (flat > 0))
        span = int(flat.max(initial=0)) + 1
        regions = self._base_labels.ravel()[beside].astype(np.int64)
        keys, first = np.unique(regions * span + flat[beside], return_index=True)
        parts_of: dict[int, list[tuple[int, int]]] = {}
        for key, cell in zip(keys.tolist(), beside[first].tolist()):
            parts_of.setdefault(key // span, []).append((key % span, cell))
        parts_of = {region: parts for region, parts in parts_of.items() if len(parts) >= 2}
        sizes = np.bincount(labels.ravel())
        place_label = {n: int(labels[y, x]) for n, (x, y) in self.usable.items()}
        out = []
        for parts in parts_of.values():
            parts.sort(key=lambda p: -int(sizes[p[0]]))
            _, main_cell = parts[0]
            for part, cell in parts[1:]:
                names = tuple(n for n, lab in place_label.items() if lab == part)
                cells = int(sizes[part])
                if not names and cells < max(1, self.min_area_cells):
                    continue
                blame = tuple(cid for cid in ids if lifting(cid)(cell, main_cell)) if lifting else ()
                out.append(CutOff(names, cells, blame))
        return out

    # -- over time --------------------------------------------------------------------------------

    def over(self, t0: datetime, t1: datetime, tz: tzinfo) -> list[ImpactStretch]:
        closures = list(self.closures.values())
        return [
            ImpactStretch(s.start, s.end, s.active, self.findings(s.active)) for s in timeline(closures, t0, t1, tz)
        ]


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

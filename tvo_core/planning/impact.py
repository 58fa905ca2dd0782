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

from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from datetime import datetime, tzinfo
from itertools import combinations

import numpy as np

from ..schedules.closure import Closure
from ..schedules.timeline import timeline
from .footprint import grown_mask
from .planner import Point

SAME = 1e-7  # lengths closer than this (cells) are the same route
WORKERS = 2  # distance fields run in threads (the kernel releases the GIL)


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
    from ._field import distance_field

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
        self._grown: dict[str, np.ndarray] = {}
        self._by_set: dict[tuple[str, ...], Findings] = {}
        self._base_labels, _ = _labels(~base)
        self._base: dict[tuple[str, str], float] | None = None
        self._near: dict[str, np.ndarray] = {}  # place -> its base field on the cells near closures
        self._near_cells: np.ndarray | None = None
        # For each set worked out, the pairs searched again: their length and route (flat cells),
        # so a larger set whose extra closures miss that route reuses the length.
        self._routes: dict[tuple[str, ...], dict[tuple[str, str], tuple[float, np.ndarray]]] = {}

    # -- the base: one field per place ------------------------------------------------------------

    def _grown_cells(self, closure_id: str) -> np.ndarray:
        if closure_id not in self._grown:
            self._grown[closure_id] = grown_mask(self.base.shape, [self.closures[closure_id].shape], self.grow)
        return self._grown[closure_id]

    def _prepare(self) -> None:
        """Base lengths for every pair, and each place's base distance to every cell near any
        closure (the closed cells grown by one: what the skip test reads)."""
        if self._base is not None:
            return
        near = np.zeros(self.base.shape, bool)
        for cid in self.closures:
            near |= self._grown_cells(cid)
        near = self._around(near)
        self._near_cells = np.flatnonzero(near)
        partners: dict[str, set[str]] = {}
        for a, b in self.pairs:
            partners.setdefault(a, set()).add(b)
            partners.setdefault(b, set()).add(a)
        sources = sorted(partners)
        fields = _fields(self.base, [self.usable[s] for s in sources], [[] for _ in sources])
        self._base = {}
        for name, field in zip(sources, fields):
            self._near[name] = field.ravel()[self._near_cells]
            for other in partners[name]:
                ox, oy = self.usable[other]
                self._base[(name, other)] = float(field[oy, ox])

    # -- one active set ---------------------------------------------------------------------------

    def findings(self, active: Sequence[str]) -> Findings:
        """What the closures ``active`` (ids) do, worked out once per set."""
        key = tuple(sorted(active))
        if key not in self._by_set:
            self._by_set[key] = self._work_out(key)
        return self._by_set[key]

    @staticmethod
    def _around(cells: np.ndarray) -> np.ndarray:
        """``cells`` and their eight neighbours, worked out in the box that holds them."""
        from scipy.ndimage import binary_dilation

        out = np.zeros_like(cells)
        ys, xs = np.nonzero(cells)
        if ys.size:
            y0, y1 = max(0, ys.min() - 1), ys.max() + 2
            x0, x1 = max(0, xs.min() - 1), xs.max() + 2
            out[y0:y1, x0:x1] = binary_dilation(cells[y0:y1, x0:x1], structure=np.ones((3, 3), bool))
        return out

    def _closed(self, ids: Sequence[str]) -> np.ndarray:
        out = self.base.copy()
        for cid in ids:
            out |= self._grown_cells(cid)
        return out

    def _work_out(self, ids: tuple[str, ...]) -> Findings:
        if not ids:
            return Findings()
        self._prepare()
        assert self._base is not None and self._near_cells is not None
        blocked = self._closed(ids)
        labels, _ = _labels(~blocked)
        inside = tuple(
            (name, cid)
            for name, (x, y) in self.places.items()
            for cid in ids
            if self.closures[cid].shape.contains(x, y)
        )

        def label_of(lab: np.ndarray, name: str) -> int:
            x, y = self.usable[name]
            return int(lab[y, x])

        lifted: dict[str, np.ndarray] = {}

        def lifting(cid: str) -> np.ndarray:
            if cid not in lifted:
                lifted[cid] = _labels(~self._closed([o for o in ids if o != cid]))[0]
            return lifted[cid]

        # Newly closed cells and their neighbours: a route that passes next to one may have
        # squeezed diagonally past its corner, which the closure now forbids.
        newly = self._around(blocked & ~self.base).ravel()[self._near_cells]
        unreachable, again = [], []
        for a, b in self.pairs:
            base_len = self._base.get((a, b), np.inf)
            if not np.isfinite(base_len):
                continue  # not connected even without closures: nothing the closures did
            la, lb = label_of(labels, a), label_of(labels, b)
            if la == 0 or lb == 0 or la != lb:
                blame = tuple(
                    cid
                    for cid in ids
                    if (lab := lifting(cid)) is not None
                    and label_of(lab, a) != 0
                    and label_of(lab, a) == label_of(lab, b)
                )
                unreachable.append(PairChange(a, b, base_len, None, blame))
                continue
            # The exact skip: does any shortest route come near a newly closed cell?
            through = self._near[a][newly] + self._near[b][newly]
            if through.size and through.min() <= base_len + SAME:
                again.append((a, b, base_len))
        longer = self._longer(ids, blocked, again)
        cut = self._cut_off(ids, blocked, labels, lifting)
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
        self, ids: tuple[str, ...], blocked: np.ndarray, again: list[tuple[str, str, float]]
    ) -> tuple[dict[tuple[str, str], tuple[float, np.ndarray]], list[tuple[str, str, float]]]:
        """Answers from smaller sets already worked out whose route the extra closures miss
        (exact: obstacles added off a shortest route leave it shortest), and the pairs left."""
        mine = set(ids)
        known = sorted((k for k in self._routes if k and set(k) < mine), key=len, reverse=True)
        found: dict[tuple[str, str], tuple[float, np.ndarray]] = {}
        left = []
        extra: dict[tuple[str, ...], np.ndarray] = {}
        for a, b, base in again:
            for k in known:
                answer = self._routes[k].get((a, b))
                if answer is None or not answer[1].size:
                    continue
                if k not in extra:
                    extra[k] = self._around(blocked & ~self._closed(k)).ravel()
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
        from ._field import descend

        bases = {(a, b): base for a, b, base in again}
        routes, todo = self._reused(ids, blocked, self._sandwiched(ids, again))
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

    def _cut_off(self, ids, blocked, labels, lifting) -> list[CutOff]:
        """Parts of a base region that the closures split off from its largest part."""
        free_now = (labels > 0).ravel()
        now = labels.ravel()[free_now].astype(np.int64)
        was = self._base_labels.ravel()[free_now].astype(np.int64)
        span = int(now.max(initial=0)) + 1
        pairs, first = np.unique(was * span + now, return_index=True)
        cell_of = np.flatnonzero(free_now)[first]  # a cell of each (base region, part)
        parts_of: dict[int, list[tuple[int, int]]] = {}
        for pair, cell in zip(pairs.tolist(), cell_of.tolist()):
            parts_of.setdefault(pair // span, []).append((pair % span, cell))
        sizes = np.bincount(labels.ravel())
        place_label = {n: int(labels[y, x]) for n, (x, y) in self.usable.items()}
        out = []
        for parts in parts_of.values():
            if len(parts) < 2:
                continue
            parts.sort(key=lambda p: -int(sizes[p[0]]))
            _, main_cell = parts[0]
            for part, cell in parts[1:]:
                names = tuple(n for n, lab in place_label.items() if lab == part)
                cells = int(sizes[part])
                if not names and cells < max(1, self.min_area_cells):
                    continue
                blame = tuple(cid for cid in ids if lifting(cid).ravel()[cell] == lifting(cid).ravel()[main_cell] != 0)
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

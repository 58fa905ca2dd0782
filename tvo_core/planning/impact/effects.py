"""What closing one closure adds to what the others do: the console's impact panel asks it of
the closure being edited."""

from __future__ import annotations

from dataclasses import dataclass
from datetime import datetime, tzinfo
from typing import Literal

from ...schedules.timeline import timeline
from .site import SAME, SiteImpact

EffectKind = Literal["inside", "cut_off", "unreachable", "longer"]


@dataclass(frozen=True)
class Effect:
    """One thing a closure would do, from ``start`` to ``end``: ``kind`` is what, ``places`` the
    places it concerns (a place inside it, the places cut off, or a pair), ``percent`` how much
    longer a pair's route gets (for ``longer``)."""

    start: datetime
    end: datetime
    kind: EffectKind
    places: tuple[str, ...]
    percent: float | None = None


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
                out.append(Effect(*span, "inside", (place,)))
        cut_before = {c.places for c in without.cut_off}
        for cut in with_it.cut_off:
            if cut.places and cut.places not in cut_before:
                out.append(Effect(*span, "cut_off", cut.places))
        shut = {place for place, cid in with_it.inside if cid == candidate}
        for p in with_it.unreachable:
            if (p.a, p.b) not in gone and not {p.a, p.b} & shut:  # a shut-in place's routes go without saying
                out.append(Effect(*span, "unreachable", (p.a, p.b)))
        for p in with_it.longer:
            was = before.get((p.a, p.b), p.base)
            if p.length is not None and p.length > was + SAME:
                out.append(Effect(*span, "longer", (p.a, p.b), (p.length / was - 1) * 100))
    return out

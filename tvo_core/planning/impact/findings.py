"""What a set of closures does to a site, as kinds and numbers (the words are the console's
and the command line's)."""

from __future__ import annotations

from dataclasses import dataclass
from datetime import datetime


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


def square_metre_cells(resolution: float) -> int:
    """The cells of one square metre: a part smaller than that is no room anyone is shut in."""
    return round(1 / resolution**2)

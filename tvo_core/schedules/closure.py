"""A closure: a region of the map closed during its windows (the paper's virtual obstacle)."""

from __future__ import annotations

from dataclasses import dataclass, field
from datetime import datetime, timedelta, tzinfo

from ..errors import HorizonError
from ..maps.polygon import Shape
from .speed_limit import SpeedLimit
from .timeparse import UTC
from .windows import Interval, Window, applies_at, merge_intervals


@dataclass(frozen=True)
class Closure:
    """A region (a rect or a polygon) closed during its windows; without windows it never applies.

    With a ``limit`` it is a slow zone instead: the robot may drive through it during its windows,
    no faster than the limit. Everything that closes cells (planning, Nav2's keepout mask, the
    blame when no way is left) takes :attr:`is_keepout` closures only."""

    id: str
    shape: Shape
    label: str = ""
    windows: tuple[Window, ...] = ()
    enabled: bool = True
    note: str = ""
    line: int | None = field(default=None, compare=False)
    limit: SpeedLimit | None = None

    @property
    def is_keepout(self) -> bool:
        return self.limit is None

    @property
    def title(self) -> str:
        return self.label or self.id

    def occurrences(self, t0: datetime, t1: datetime, tz: tzinfo) -> list[Interval]:
        """The merged intervals within [t0, t1) during which this closure applies."""
        t0, t1 = t0.astimezone(UTC), t1.astimezone(UTC)
        return [(max(s, t0), min(e, t1)) for s, e in self.whole_occurrences(t0, t1, tz)]

    def whole_occurrences(self, t0: datetime, t1: datetime, tz: tzinfo) -> list[Interval]:
        """The merged intervals during which this closure applies that overlap [t0, t1), whole:
        one that began before ``t0`` or runs on past ``t1`` keeps its own ends (a calendar's
        event, an agenda's "from the day before")."""
        if not self.enabled or t1 <= t0:
            return []
        raw = [iv for w in self.windows for iv in w.occurrences(t0, t1, tz)]
        return [(s, e) for s, e in merge_intervals(raw) if s < t1 and e > t0]

    def next_interval(self, after: datetime, tz: tzinfo) -> Interval | None:
        """The first merged occurrence that ends after ``after`` (looking ahead as far as needed)."""
        if not self.enabled or not self.windows:
            return None
        span = timedelta(days=1)
        while span <= timedelta(days=366 * 9):
            found = self.occurrences(after, after + span, tz)
            if found:
                start, end = found[0]
                if end >= after + span:  # it may run on past the look-ahead: see how far
                    try:
                        longer = self.occurrences(after, after + span * 8, tz)
                        end = longer[0][1] if longer else end
                    except HorizonError:
                        pass  # windows back to back for longer than tvo looks: "until at least end"
                return start, end
            span *= 8
        return None

    def active_at(self, at: datetime, tz: tzinfo) -> bool:
        if not self.enabled:
            return False
        return applies_at(self.windows, at, tz)

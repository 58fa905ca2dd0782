"""A crowd: people walking between two places of the site while its windows apply.

Closures say where robots may not go; crowds say where people are, so that ``tvo crowd`` can
measure what a closure buys (the robot meets fewer people) and what it costs (a longer trip),
instead of assuming the detour is empty. People walk through closures: a closure is a rule for
robots, not a wall.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from datetime import datetime, tzinfo

from .windows import Window, applies_at, next_occurrences

#: Weidmann's (1993) free walking speed of pedestrians: mean and standard deviation, m/s.
WALKING_SPEED_MPS = (1.34, 0.26)
#: A person's body as a disc, metres (shoulder width about 0.45 m).
BODY_RADIUS_M = 0.23

#: An end of a flow: a point in map pixels, or a box ``(x1, y1, x2, y2)`` of them.
End = tuple[int, int] | tuple[int, int, int, int]


@dataclass(frozen=True)
class Crowd:
    """People arriving at ``ends[0]`` at ``rate_per_min`` and walking to ``ends[1]`` (and, unless
    ``one_way``, as many the other way), each at a speed drawn from ``speed_mps`` (mean, spread)."""

    id: str
    ends: tuple[End, End]
    rate_per_min: float
    windows: tuple[Window, ...]
    label: str = ""
    one_way: bool = False
    speed_mps: tuple[float, float] = WALKING_SPEED_MPS
    radius_m: float = BODY_RADIUS_M
    line: int | None = None
    #: The names the ends were given by (places), for messages; "" where given as pixels.
    end_names: tuple[str, str] = ("", "")

    def active_at(self, at: datetime, tz: tzinfo) -> bool:
        return applies_at(self.windows, at, tz)

    def scaled(self, factor: float) -> Crowd:
        """The same crowd with ``factor`` times as many people (for a sweep over rates)."""
        return replace(self, rate_per_min=self.rate_per_min * factor)

    def directions(self) -> tuple[tuple[End, End], ...]:
        """The flows as (from, to): one, or both ways."""
        a, b = self.ends
        return ((a, b),) if self.one_way else ((a, b), (b, a))


def next_walking(crowds: tuple[Crowd, ...], after: datetime, tz: tzinfo) -> datetime | None:
    """When the first of ``crowds`` next walks: ``after`` if one is walking then, else the
    earliest start of one of their windows (looking ahead as far as windows are looked at); None
    if none ever does."""
    if any(crowd.active_at(after, tz) for crowd in crowds):
        return after
    starts = [found[0][0] for crowd in crowds for w in crowd.windows if (found := next_occurrences(w, after, tz, 1))]
    return min(starts) if starts else None

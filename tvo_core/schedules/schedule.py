"""The schedule: a site's closures, the zone their times are in, its map and named places."""

from __future__ import annotations

import re
from dataclasses import dataclass, field, replace
from datetime import tzinfo
from pathlib import Path

from ..errors import Problem
from .calendar_in import CalendarFeed, IcalWindow
from .closure import Closure
from .crowd import Crowd

ID_PATTERN = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")
#: A place's name as the console takes it: words of letters, digits, '-', '_' or '.', one space
#: between them ("Mail room"); no comma (``3,4`` is a point) and no spaces at the ends.
PLACE_NAME_PATTERN = re.compile(r"^[\w.\-]+( [\w.\-]+)*$")
DEFAULT_ZONE = "UTC"


@dataclass(frozen=True)
class Schedule:
    """A validated schedule: closures, the zone its times are in, its map and named places."""

    timezone: str
    tz: tzinfo
    closures: tuple[Closure, ...] = ()
    path: Path | None = None
    map_path: Path | None = None
    places: dict[str, tuple[int, int]] = field(default_factory=dict)
    warnings: tuple[Problem, ...] = ()
    #: The Nav2 map rules the site runs (``nav2:``), or None: the default (:mod:`..maps.nav2_rules`).
    nav2: str | None = None
    #: People walking the site (``crowds:``), for ``tvo crowd``; robots never treat them as closures.
    crowds: tuple[Crowd, ...] = ()

    def closure(self, closure_id: str) -> Closure:
        for closure in self.closures:
            if closure.id == closure_id:
                return closure
        raise KeyError(closure_id)

    def calendars(self) -> tuple[CalendarFeed, ...]:
        """The calendars its ``ical:`` windows read, each once (by where it is), in file order."""
        found = {w.feed.location: w.feed for c in self.closures for w in c.windows if isinstance(w, IcalWindow)}
        return tuple(found.values())

    def place_cells(self) -> dict[str, tuple[int, int]]:
        return dict(self.places)

    def with_closures(self, closures: tuple[Closure, ...]) -> "Schedule":
        return replace(self, closures=tuple(closures))

    def with_places(self, places: dict[str, tuple[int, int]]) -> "Schedule":
        return replace(self, places=dict(places))

"""What a closure being drawn or edited would do to the site: routes longer, places cut off.

Set nothing; call :meth:`request` with the site and the candidate closure. The work (one distance
field per place, see :mod:`tvo_core.planning.impact`) runs in a worker; the panel shows the
answer in words and keeps it in ``effects`` (``None`` while it is being worked out), and posts
``Ready``. Answers to superseded requests are dropped.
"""

from __future__ import annotations

from collections.abc import Hashable
from dataclasses import dataclass
from datetime import tzinfo

from rich.text import Text
from textual import work
from textual.message import Message
from textual.reactive import reactive
from textual.widget import Widget

from tvo_core.errors import CapError
from tvo_core.planning.impact import Effect, SiteImpact, effects_of
from tvo_core.schedules.closure import Closure

from ..presenting import impact_summary
from ..views import Site

SHOWN = 6  # lines of effects; the rest are counted


class ImpactPanel(Widget):
    """Call :meth:`request`; read ``effects`` and :meth:`cut_off_places`."""

    DEFAULT_CSS = "ImpactPanel { height: auto; }"

    effects: reactive[tuple[Effect, ...] | None] = reactive((), layout=True)
    tz: tzinfo | None = None

    @dataclass
    class Ready(Message):
        key: Hashable
        effects: tuple[Effect, ...]

    def __init__(self, *, now: bool = False, **kwargs: object) -> None:
        """``now``: the candidate is asked about the present only (a box being drawn has no
        windows yet), so its effects are said without times."""
        super().__init__(**kwargs)  # type: ignore[arg-type]
        self._key: Hashable = None
        self.now = now

    def request(self, key: Hashable, site: Site | None, candidate: Closure | None) -> None:
        """Work out what ``candidate`` adds to ``site`` (nothing to show without places)."""
        if site is None or candidate is None or not site.places:
            self._key, self.effects = None, ()
            return
        if key != self._key:
            self._key, self.effects, self.tz = key, None, site.tz
            self._work(key, site, candidate)

    @work(thread=True, exclusive=True, group="impact")
    def _work(self, key: Hashable, site: Site, candidate: Closure) -> None:
        others = tuple(c for c in site.closures if c.id != candidate.id)
        body = site.body
        try:
            # The site with nothing closed is worked out once for the body and places; each
            # candidate (a box moved by a square, a window changed) shares it, as the day's
            # lanes and the other panels do.
            impact = SiteImpact.bare(body, site.places).with_closures((*others, candidate))
        except CapError as exc:  # too many places to weigh every pair: say so, weigh nothing
            self.app.call_from_thread(self.notify, str(exc), title="Impact not weighed", severity="warning")
            self.post_message(self.Ready(key, ()))
            return
        effects = tuple(effects_of(impact, candidate.id, site.start, site.end, site.tz))
        self.post_message(self.Ready(key, effects))

    def on_impact_panel_ready(self, message: Ready) -> None:
        if message.key != self._key:
            message.stop()
            return
        self.effects = message.effects

    @property
    def working(self) -> bool:
        """Whether an answer is still being worked out (what the panel says will change)."""
        return self._key is not None and self.effects is None

    def cut_off_places(self) -> tuple[str, ...]:
        """The places the candidate would cut off or shut in (empty while unknown)."""
        found: list[str] = []
        for e in self.effects or ():
            if e.kind in ("cut_off", "inside"):
                found.extend(p for p in e.places if p not in found)
        return tuple(found)

    def render(self) -> Text:
        if self._key is None or self.tz is None:
            return Text("")
        heading = "If closed now:" if self.now else "What it would do:"
        if self.effects is None:
            return Text(f"{heading} working it out…", style="dim")
        if not self.effects:
            return Text(f"{heading} no route longer, nothing cut off", style="green")
        lines = impact_summary(self.effects, self.tz, spans=not self.now)
        text = Text(heading, style="bold")
        for style, line in lines[:SHOWN]:
            text.append("\n  " + line, style=style)
        if len(lines) > SHOWN:
            text.append(f"\n  and {len(lines) - SHOWN} more", style="dim")
        return text

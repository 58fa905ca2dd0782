"""The command palette (ctrl+p): every console action, and every named place as start or goal."""

from __future__ import annotations

from collections.abc import Callable
from functools import partial

from textual.command import DiscoveryHit, Hit, Hits, Provider
from textual.content import Content
from textual.fuzzy import Matcher

Entry = tuple[str, Callable[[], object]]


class ConsoleCommands(Provider):
    """Offers each binding of the map and the console screen, and the named places."""

    def _entries(self) -> list[Entry]:
        from . import keys
        from .screens.console import ConsoleScreen

        screen = getattr(self.app, "main_screen", None)  # the app registers this provider: no import back
        if not isinstance(screen, ConsoleScreen):
            return []
        seen: set[str] = set()
        entries: list[Entry] = []
        for binding in [*keys.MAP, *keys.CONSOLE]:
            if binding.description in seen or binding.action.startswith("move_cursor"):
                continue
            seen.add(binding.description)
            target = screen.map_view if binding in keys.MAP else screen
            key = binding.key_display or binding.key
            entries.append((f"{binding.description} ({key})", partial(target.run_action, binding.action)))
        for closure in screen.session.closures:
            entries.append((f"Go to closure {closure.title} ({closure.id})", partial(screen.go_to_closure, closure.id)))
        for name, cell in screen.session.places.items():
            entries.append((f"Go to place {name}", partial(screen.map_view.move_to, cell)))
            entries.append((f"Start at place {name}", partial(screen.set_end, "start", cell)))
            entries.append((f"Goal at place {name}", partial(screen.set_end, "goal", cell)))
        return entries

    async def discover(self) -> Hits:
        for text, callback in self._entries():
            yield DiscoveryHit(Content(text), callback, text=text)  # plain: a place may be named "[/b]"

    async def search(self, query: str) -> Hits:
        matcher = self.matcher(query)
        for text, callback in self._entries():
            score = matcher.match(text)
            if score > 0:
                yield Hit(score, _highlighted(matcher, text), callback, text=text)


def _highlighted(matcher: Matcher, text: str) -> Content:
    """``matcher.highlight`` on plain text: Textual's reads the text as markup, and a place's name
    is the operator's, brackets and all."""
    content = Content(text)
    _, offsets = matcher.fuzzy_search.match(matcher.query, text)
    for offset in offsets:
        if not text[offset].isspace():
            content = content.stylize(matcher.match_style, offset, offset + 1)
    return content

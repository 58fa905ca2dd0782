"""The command palette (ctrl+p): every console action, by name."""

from __future__ import annotations

from functools import partial

from textual.command import DiscoveryHit, Hit, Hits, Provider


class ConsoleCommands(Provider):
    """Offers each of the console screen's bindings, and the named places as start or goal."""

    def _entries(self):
        from .app import TvoApp
        from .screens.console import ConsoleScreen
        from .widgets.map_view import MapView

        if not isinstance(self.app, TvoApp):
            return []
        screen = self.app.main_screen
        seen = set()
        entries = []
        for binding in [*MapView.BINDINGS, *ConsoleScreen.BINDINGS]:
            if binding.description in seen or binding.action.startswith("move_cursor"):
                continue
            seen.add(binding.description)
            key = binding.key_display or binding.key
            target = screen.map_view if binding in MapView.BINDINGS else screen
            entries.append((f"{binding.description} ({key})", partial(target.run_action, binding.action)))
        for name, cell in screen.session.places.items():
            entries.append((f"Start at place {name}", partial(self._place, screen, "start", cell)))
            entries.append((f"Goal at place {name}", partial(self._place, screen, "goal", cell)))
        return entries

    @staticmethod
    def _place(screen, which: str, cell) -> None:
        setattr(screen.session, which, cell)
        screen.update_all()

    async def discover(self) -> Hits:
        for text, callback in self._entries():
            yield DiscoveryHit(text, callback)

    async def search(self, query: str) -> Hits:
        matcher = self.matcher(query)
        for text, callback in self._entries():
            score = matcher.match(text)
            if score > 0:
                yield Hit(score, matcher.highlight(text), callback)

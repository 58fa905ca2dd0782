"""The site's named places, listed under the closures: where each is, in pixels."""

from __future__ import annotations

from rich.text import Text
from textual.reactive import reactive
from textual.widget import Widget


class PlaceList(Widget):
    """Set ``places`` ((name, x, y), ...); ``p`` on the map adds, moves or removes one."""

    DEFAULT_CSS = "PlaceList { height: auto; }"

    places: reactive[tuple[tuple[str, int, int], ...]] = reactive(tuple, layout=True)

    def render(self) -> Text:
        text = Text(" Places", style="bold")
        if not self.places:
            text.append("\n none: p names one at the cursor", style="dim")
            return text
        for name, x, y in self.places:
            text.append(f"\n ◆ {name}", style="bold")
            text.append(f"  ({x}, {y})", style="dim")
        return text

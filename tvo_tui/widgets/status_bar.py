"""One line of facts: the cursor in pixels and metres, the clock, what is closed, the route."""

from __future__ import annotations

from rich.text import Text
from textual.reactive import reactive
from textual.widget import Widget


class StatusBar(Widget):
    cursor: reactive[str] = reactive("")
    clock: reactive[str] = reactive("")
    active: reactive[str] = reactive("")
    route: reactive[str] = reactive("")
    mode: reactive[str] = reactive("")

    def render(self) -> Text:
        text = Text(no_wrap=True, overflow="ellipsis")
        if self.mode:
            text.append(f" {self.mode} ", style="bold reverse")
            text.append(" ")
        narrow = self.size.width < 100
        bar = " │ " if narrow else "  │  "
        text.append(self.clock, style="bold")
        text.append(bar)
        text.append(self.cursor)
        text.append(f"{bar}{'' if narrow else 'closed: '}", style="dim")
        text.append(self.active or ("open" if narrow else "none"), style="bold")
        text.append(bar)
        text.append(self.route)
        return text

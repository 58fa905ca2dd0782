"""One line of facts: the cursor in pixels and metres, the clock, what is closed, the route."""

from __future__ import annotations

from rich.text import Text
from textual.reactive import reactive
from textual.widget import Widget

from ..views import Status

#: Narrower than this, the bar says the same facts in fewer words.
WIDE = 100


class StatusBar(Widget):
    status: reactive[Status] = reactive(Status)

    def render(self) -> Text:
        s = self.status
        narrow = self.size.width < WIDE
        text = Text(no_wrap=True, overflow="ellipsis")
        if s.mode:
            text.append(f" {s.mode} ", style="bold reverse")
            text.append(" ")
        bar = " │ " if narrow else "  │  "
        if s.local is not None:
            clock = f"{s.local:%a %H:%M}" if narrow else f"{s.local:%a %d %b %H:%M:%S}"
            text.append(f"{clock} {s.clock_label}", style="bold")
        text.append(f"{bar}{'' if narrow else 'closed: '}", style="dim")
        text.append(", ".join(s.active) or ("open" if narrow else "none"), style="bold")
        text.append(bar)
        text.append(s.route)
        if s.robot and not narrow:
            text.append(f"{bar}{s.robot}", style="dim")
        x, y = s.cell
        text.append(bar)
        text.append(f"{x},{y}" if narrow else f"x {x} y {y} px · {s.world[0]:.2f} m, {s.world[1]:.2f} m")
        return text

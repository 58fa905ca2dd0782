"""The list of closures: state, name, and when each next opens or closes."""

from __future__ import annotations

from dataclasses import dataclass

from rich.text import Text
from textual import events
from textual.message import Message
from textual.reactive import reactive
from textual.widget import Widget

from .. import palette as P
from ..views import Row

MARK = {
    "active": ("●", P.HEX[P.ACTIVE]),
    "later": ("○", P.HEX[P.LATER]),
    "off": ("◌", P.HEX[P.OFF]),
    "slow": ("◆", P.HEX[P.SLOW]),
    "slow-later": ("◇", P.HEX[P.SLOW_LATER]),
}


def fit(text: str, width: int) -> str:
    """``text`` in ``width`` cells, with an ellipsis where it is cut (so a cut never reads as
    a different word: "once 20…", not "once 20")."""
    return text if len(text) <= width else text[: max(0, width - 1)] + "…"


class ClosureList(Widget):
    """Rows of closures; the selected one is highlighted. Posts ``Selected`` on a click."""

    rows: reactive[tuple[Row, ...]] = reactive(tuple, layout=True)
    selected: reactive[str | None] = reactive(None)
    dirty: reactive[bool] = reactive(False)
    title: reactive[str] = reactive("Closures")
    hidden: reactive[tuple[int, int]] = reactive((0, 0), layout=True)  # closures not shown above, below

    @dataclass
    class Selected(Message):
        closure_id: str

    def render(self) -> Text:
        width = max(10, self.size.width)
        text = Text()
        head = f" {self.title}{' •' if self.dirty else ''}"
        text.append(head[:width] + "\n", style="bold")
        if not self.rows:
            text.append(" none yet: press n to box one\n", style="dim")
        above, below = self.hidden
        if above:
            text.append(f"   ↑ {above:,} more (c selects the next)\n"[: width + 1], style="dim")
        for row in self.rows:
            mark, colour = MARK[row.state]
            chosen = row.id == self.selected
            line_style = "reverse" if chosen else ""
            name = row.title if len(row.title) <= width - 4 else row.title[: width - 5] + "…"
            text.append(f" {mark} ", style=f"{colour} {line_style}".strip())
            text.append(f"{name:<{width - 3}}"[: width - 3] + "\n", style=f"bold {line_style}".strip())
            text.append(fit(f"   {row.when}", width) + "\n", style="dim")
            text.append(fit(f"   {row.window}", width) + "\n", style="dim italic")
        if below:
            text.append(f"   ↓ {below:,} more"[:width] + "\n", style="dim")
        return text

    def get_content_height(self, container, viewport, width: int) -> int:
        return 1 + max(1, 3 * len(self.rows)) + sum(1 for n in self.hidden if n)

    def on_click(self, event: events.Click) -> None:
        offset = event.get_content_offset(self)
        if offset is None or offset.y < 1:
            return
        index = (offset.y - 1 - (1 if self.hidden[0] else 0)) // 3
        if 0 <= index < len(self.rows):
            self.post_message(self.Selected(self.rows[index].id))

"""One line of facts: the cursor in pixels and metres, the clock, what is closed, the route."""

from __future__ import annotations

from rich.text import Text
from textual.reactive import reactive
from textual.widget import Widget

from ..status_words import status_pieces
from ..views import Status


class StatusBar(Widget):
    """Set ``status``; it says as much of it as its width holds (see :mod:`..status_words`)."""

    status: reactive[Status] = reactive(Status)

    def render(self) -> Text:
        text = Text(no_wrap=True, overflow="ellipsis")
        for words, style in status_pieces(self.status, self.size.width):
            text.append(words, style=style)
        return text

"""The footer, fitted to the terminal: keys that do not fit whole are left out, so none shows
half a word beside the command palette's hint on a narrow terminal.

The keys are measured from their words when the footer composes (Textual recomposes it whenever
the bindings change), so the fit is there in the first frame drawn, not one refresh later.
"""

from __future__ import annotations

from rich.text import Text
from textual.app import ComposeResult
from textual.widgets import Footer
from textual.widgets._footer import FooterKey

GAP = 1  # a compact footer's margin after each key
PALETTE_EDGE = 1  # the bar drawn left of the palette's hint


def key_width(key: FooterKey) -> int:
    """Cells a compact key takes: its key, a space, its words, and the gap after it."""
    return Text(key.key_display).cell_len + 1 + Text(key.description).cell_len + GAP


class FittingFooter(Footer):
    """Textual's compact footer, less the keys that would run under the palette's hint."""

    def compose(self) -> ComposeResult:
        widgets = list(super().compose())
        width = self.size.width
        if width:
            keys = [w for w in widgets if isinstance(w, FooterKey)]
            palette = [k for k in keys if k.has_class("-command-palette")]
            used = sum(key_width(k) - GAP + PALETTE_EDGE for k in palette)
            for key in (k for k in keys if not k.has_class("-command-palette")):
                used += key_width(key)
                if used > width:
                    key.display = False
        yield from widgets

    def on_resize(self) -> None:
        self.call_after_refresh(self.recompose)  # measured again at the new width

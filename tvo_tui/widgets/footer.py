"""The footer, fitted to the terminal: keys that do not fit whole are left out, so none shows
half a word beside the command palette's hint on a narrow terminal.

The keys are measured from their words when the footer composes, so the fit is there in the
first frame drawn, not one refresh later. Textual recomposes its footer whenever a screen says
its bindings may have changed (``refresh_bindings``), which the console says on every frame of a
robot's drive and each step of drawing a shape; this one recomposes only when the keys it shows change:
mounting a footer's keys afresh is the most costly thing a frame of the console does.
"""

from __future__ import annotations

from typing import Any

from rich.text import Text
from textual.app import ComposeResult
from textual.screen import Screen
from textual.widgets import Footer
from textual.widgets._footer import FooterKey

GAP = 1  # a compact footer's margin after each key
PALETTE_EDGE = 1  # the bar drawn left of the palette's hint


def key_width(key: FooterKey) -> int:
    """Cells a compact key takes: its key, a space, its words, and the gap after it."""
    return Text(key.key_display).cell_len + 1 + Text(key.description).cell_len + GAP


def shown_keys(screen: Screen[Any]) -> tuple[tuple[object, ...], ...]:
    """What a footer draws of ``screen``'s bindings: each shown key, its words and whether it is enabled."""
    return tuple(
        (binding.key, binding.action, binding.description, enabled, tooltip)
        for (_, binding, enabled, tooltip) in screen.active_bindings.values()
        if binding.show
    )


class FittingFooter(Footer):
    """Textual's compact footer, less the keys that would run under the palette's hint."""

    _composed_for: tuple[tuple[object, ...], ...] | None = None

    def bindings_changed(self, screen: Screen[Any]) -> None:
        keys = shown_keys(screen)
        if self._bindings_ready and keys == self._composed_for:
            return
        if screen.app.app_focus and self.is_attached and screen is self.screen:
            self._composed_for = keys  # what Footer.bindings_changed now recomposes for
        super().bindings_changed(screen)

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

"""The tests' waits hold on a busy machine: ``settle`` returns only once what was started has
been done, a scroll included, so a click aimed after it lands on the widget it names."""

from __future__ import annotations

from textual.app import App, ComposeResult
from textual.containers import VerticalScroll
from textual.widgets import Button, Static

from .console_helpers import click, settle


class TallForm(App[None]):
    """A form taller than the screen, scrolled by an animation as the closure dialog's is when a
    field takes the focus."""

    def __init__(self) -> None:
        super().__init__()
        self.pressed: list[str] = []

    def compose(self) -> ComposeResult:
        with VerticalScroll(id="form"):
            for n in range(12):
                yield Static(f"line {n}")
            yield Button("go", id="go")
            yield Static("below")

    def on_button_pressed(self, event: Button.Pressed) -> None:
        self.pressed.append(str(event.button.id))


async def test_settle_waits_for_a_scroll_still_being_animated():
    app = TallForm()
    async with app.run_test(size=(30, 8)) as pilot:
        await settle(pilot)
        form = app.query_one("#form", VerticalScroll)
        # Slower than any busy machine delays an animator frame: a half second of wall time.
        form.scroll_to(y=6, animate=True, duration=0.5, easing="linear")
        await settle(pilot)
        assert form.scroll_y == 6
        await click(pilot, "#go")
        await settle(pilot)
        assert app.pressed == ["go"]

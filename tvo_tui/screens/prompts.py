"""Small modal questions: a line of text, or a choice between buttons."""

from __future__ import annotations

from collections.abc import Callable
from datetime import datetime, timedelta, tzinfo

from rich.text import Text
from textual import on
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.screen import ModalScreen
from textual.widgets import Button, Input, Label, Static

from tvo_core.errors import TvoError
from tvo_core.schedules.timeparse import parse_when


class AskText(ModalScreen[str | None]):
    """One line of input, checked by ``check`` (returns an error message or None)."""

    BINDINGS = [Binding("escape", "cancel", "Cancel", id="ask_cancel")]

    def __init__(
        self, title: str, value: str = "", check: Callable[[str], str | None] | None = None, hint: str = ""
    ) -> None:
        super().__init__()
        self.title_text = title
        self.value = value
        self.check = check
        self.hint = hint

    def compose(self) -> ComposeResult:
        with Vertical(id="ask", classes="dialog"):
            yield Label(self.title_text, id="ask-title", markup=False)
            if self.hint:
                yield Label(self.hint, classes="hint", markup=False)
            yield Input(value=self.value, id="ask-input")
            yield Static("", id="ask-error")

    def on_mount(self) -> None:
        self.query_one(Input).focus()

    @on(Input.Changed)
    def _changed(self, event: Input.Changed) -> None:
        message = self.check(event.value) if self.check else None
        self.query_one("#ask-error", Static).update(Text(message, style="red") if message else "")

    @on(Input.Submitted)
    def _submitted(self, event: Input.Submitted) -> None:
        message = self.check(event.value) if self.check else None
        if message:
            self.query_one("#ask-error", Static).update(Text(message, style="red"))
            return
        self.dismiss(event.value)

    def action_cancel(self) -> None:
        self.dismiss(None)


class AskTime(AskText):
    """Where to put the clock: ``HH:MM`` today or an ISO time, in the schedule's zone, as ``t`` and
    ``--at`` take it. Dismisses with the text; :func:`parse_when` reads it the same way."""

    def __init__(self, tz: tzinfo, now: datetime) -> None:
        def check(text: str) -> str | None:
            try:
                parse_when(text, tz, now)
            except TvoError as exc:
                return str(exc)
            return None

        tomorrow = (now.astimezone(tz) + timedelta(days=1)).date()
        hint = f"HH:MM today or {tomorrow.isoformat()}T12:00, in the schedule's zone"
        super().__init__("Jump to a time", f"{now.astimezone(tz):%H:%M}", check, hint=hint)


class Choose(ModalScreen[str | None]):
    """A question with buttons; dismisses with the chosen button's id (or None on escape)."""

    BINDINGS = [Binding("escape", "cancel", "Cancel", id="choose_cancel")]

    def __init__(self, question: str, choices: list[tuple[str, str]], detail: str = "") -> None:
        super().__init__()
        self.question = question
        self.choices = choices
        self.detail = detail

    def compose(self) -> ComposeResult:
        with Vertical(id="choose", classes="dialog"):
            yield Label(self.question, id="choose-title", markup=False)
            if self.detail:
                yield Label(self.detail, classes="hint", markup=False)
            with Horizontal(id="choose-buttons"):
                for index, (ident, text) in enumerate(self.choices):
                    yield Button(text, id=ident, variant="primary" if index == 0 else "default")

    def on_mount(self) -> None:
        self.query(Button).first().focus()

    @on(Button.Pressed)
    def _pressed(self, event: Button.Pressed) -> None:
        self.dismiss(event.button.id)

    def action_cancel(self) -> None:
        self.dismiss(None)

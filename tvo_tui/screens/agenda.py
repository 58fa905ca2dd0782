"""The agenda: the next days, day by day, of what closes when (the schedule as it is being edited)."""

from __future__ import annotations

from rich.text import Text
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import VerticalScroll
from textual.screen import ModalScreen
from textual.widgets import Static

from tvo_core.schedules.agenda import AgendaDay, agenda_lines


class AgendaScreen(ModalScreen[None]):
    """Shows ``days`` (worked out by the console from its clock and closures)."""

    BINDINGS = [
        Binding("escape", "dismiss", "Close agenda", id="agenda_close"),
        Binding("A", "dismiss", "Close agenda", show=False, id="agenda_close_a"),
        Binding("q", "dismiss", "Close agenda", show=False, id="agenda_close_quit"),
    ]

    def __init__(self, days: list[AgendaDay], zone: str) -> None:
        super().__init__()
        self.days = days
        self.zone = zone

    def compose(self) -> ComposeResult:
        text = Text(f"What closes when, day by day ({self.zone})\n", style="bold")
        for line in agenda_lines(self.days):
            text.append(line + "\n", style="" if line.startswith(" ") else "bold cyan")  # user text: never markup
        with VerticalScroll(id="agenda", classes="dialog"):
            yield Static(text, id="agenda-days")
            yield Static(Text("escape or A closes the agenda", style="dim"))

"""Every binding of the console, grouped, with what it does."""

from __future__ import annotations

from rich.table import Table
from rich.text import Text
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import VerticalScroll
from textual.screen import ModalScreen
from textual.widgets import Static

from .. import palette as P
from ..keys import GROUPS


class HelpScreen(ModalScreen[None]):
    BINDINGS = [
        Binding("escape", "dismiss", "Close help", id="help_close"),
        Binding("question_mark", "dismiss", "Close help", show=False, id="help_close_q"),
        Binding("q", "dismiss", "Close help", show=False, id="help_close_quit"),
    ]

    def __init__(self, bindings: list[Binding]) -> None:
        super().__init__()
        self.bindings_list = bindings

    def compose(self) -> ComposeResult:
        table = Table(title="tvo console: keys", expand=True, show_edge=False, pad_edge=False)
        table.add_column("Group", style="bold")
        table.add_column("Keys", style="bold cyan", no_wrap=True)
        table.add_column("Action")
        by_group: dict[str, list[Binding]] = {}
        for binding in self.bindings_list:
            for group, names in GROUPS:
                if binding.id and any(binding.id == n or binding.id.startswith(n + "_") for n in names):
                    by_group.setdefault(group, []).append(binding)
                    break
            else:
                by_group.setdefault("Other", []).append(binding)
        for group, _ in GROUPS + [("Other", [])]:
            seen: dict[str, list[str]] = {}
            order: list[str] = []
            for binding in by_group.get(group, []):
                if binding.description not in seen:
                    seen[binding.description] = []
                    order.append(binding.description)
                seen[binding.description].append(binding.key_display or binding.key)
            for index, description in enumerate(order):
                table.add_row(group if index == 0 else "", ", ".join(seen[description]), description)
        legend = Table(title="the map's colours", expand=True, show_edge=False, pad_edge=False, show_header=False)
        legend.add_column("colour", no_wrap=True, width=4)
        legend.add_column("meaning")
        for code, meaning in P.LEGEND:
            legend.add_row(Text(" ██ ", style=f"{P.HEX[code]} on #6a6a6a"), meaning)  # framed: black shows too
        with VerticalScroll(id="help", classes="dialog"):
            yield Static(table)
            yield Static(legend)
            yield Static("[dim]escape or ? closes this help · ctrl+p lists every action[/]")

    async def action_dismiss(self, result=None) -> None:  # noqa: D401 - Textual action
        self.dismiss(None)

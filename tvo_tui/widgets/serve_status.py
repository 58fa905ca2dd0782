"""Whether a ``tvo serve`` is applying the open schedule to the robots, and what it applied last."""

from __future__ import annotations

from datetime import datetime, timezone, tzinfo
from pathlib import Path

from rich.text import Text
from textual.reactive import reactive
from textual.widget import Widget

from tvo_core.serve.status import ServiceState, find_service

from ..formatting import clock_text

POLL_S = 2.0  # how often it looks for the service's state.json


def describe(found: ServiceState | None, tz: tzinfo, now: datetime) -> tuple[str, str]:
    """(style, words) for the panel: running and applied, refused an edit, stopped, or none;
    when it applied is said from ``now`` (``since 09:30``, ``since Fri 18 Dec 09:30``)."""
    if found is None:
        return "dim", "Robots: no tvo serve applies this file"
    state = found.state
    closed = ", ".join(state.get("active") or []) or "nothing"
    since = ""
    if state.get("at"):
        try:
            since = f" since {clock_text(datetime.fromisoformat(state['at']), now, tz, past=True)}"
        except ValueError:
            since = ""
    if not found.running:
        return "yellow", f"Robots: tvo serve stopped; it last applied {closed} closed{since}"
    if state.get("error"):
        return (
            "bold red",
            f"Robots: tvo serve refused the latest edit, the previous one stays in force: {state['error']}",
        )
    hook = state.get("hook")
    told = "" if hook is None or hook.get("exit") == 0 else " (the hook failed; retrying)"
    return "green", f"Robots: tvo serve (pid {state.get('pid')}) applied {closed} closed{since}{told}"


class ServeStatus(Widget):
    """Set ``path`` (None hides it) and ``tz``; it looks for a ``tvo serve`` applying that file
    every couple of seconds and says what the service did, in words."""

    found: reactive[ServiceState | None] = reactive(None, layout=True)
    path: reactive[Path | None] = reactive(None)
    tz: tzinfo | None = None

    def on_mount(self) -> None:
        self.set_interval(POLL_S, self.poll, name="serve")

    def watch_path(self) -> None:
        self.poll()

    def poll(self) -> None:
        self.display = self.path is not None
        if self.path is not None:
            self.found = find_service(self.path)

    def render(self) -> Text:
        now = datetime.now(timezone.utc)  # the service acts in real time, whatever the console's clock says
        style, words = describe(self.found, self.tz, now) if self.tz is not None else ("dim", "")
        return Text(words, style=style)

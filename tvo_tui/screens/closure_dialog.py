"""The closure dialog: a label and a window, validated as typed, with the next occurrences."""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass, replace
from datetime import datetime, timedelta, timezone, tzinfo
from pathlib import Path

from rich.text import Text
from textual import on
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical, VerticalScroll
from textual.screen import ModalScreen
from textual.widgets import Button, Input, Label, Select, Static

from tvo_core.errors import CalendarError, ReadError, TvoError
from tvo_core.maps.polygon import Shape
from tvo_core.schedules.calendar_in import CalendarFeed, is_url, read_calendar
from tvo_core.schedules.closure import Closure
from tvo_core.schedules.exceptions import exceptions_text, parse_exceptions
from tvo_core.schedules.feeds import locate, read_source
from tvo_core.schedules.speed_limit import LimitError, SpeedLimit, parse_limit
from tvo_core.schedules.timeparse import format_duration, parse_between, parse_duration
from tvo_core.schedules.windows import (
    DAY_PRESETS,
    AlwaysWindow,
    BetweenWindow,
    CronWindow,
    IcalWindow,
    OneOffWindow,
    Window,
    check_cron,
    days_to_cron,
    next_occurrences,
)
from tvo_core.serve.loading import stamp_of

from ..formatting import shape_text
from ..views import Site
from ..widgets.impact_panel import ImpactPanel
from .prompts import Choose

KINDS = [
    ("Daily, between two times", "daily"),
    ("Weekdays, between two times", "weekdays"),
    ("Weekends, between two times", "weekends"),
    ("Some days, between two times", "days"),
    ("Once, for N minutes from now", "oneoff"),
    ("Always, until removed", "always"),
    ("Cron expression with a duration", "cron"),
    ("From a calendar (.ics file or URL)", "ical"),
]
#: The days a between window keeps for each preset; "days" takes them from its own field.
PRESET_DAYS = DAY_PRESETS
FIELDS = {
    "daily": ("between", "skip"),
    "weekdays": ("between", "skip"),
    "weekends": ("between", "skip"),
    "days": ("between", "days", "skip"),
    "oneoff": ("minutes",),
    "always": (),
    "cron": ("cron", "duration", "skip"),
    "ical": ("ical", "match", "skip"),
}
SKIPPED_SHOWN = 3  # skipped occurrences the preview lists
TYPED = ("between", "days", "minutes", "cron", "duration", "ical", "match", "skip")  # the fields typed in
#: Reads the calendar a window's ``ical:`` names (as written); TvoError saying why not.
CalendarSource = Callable[[str], CalendarFeed]


@dataclass(frozen=True)
class DialogResult:
    closure: Closure


def slug(text: str) -> str:
    return re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-")[:40]


def unique_id(label: str, taken: set[str]) -> str:
    base = slug(label) or "closure"
    if base not in taken:
        return base
    n = 2
    while f"{base}-{n}" in taken:
        n += 1
    return f"{base}-{n}"


def window_fields(window: Window | None, now: datetime) -> dict[str, str]:
    """The dialog's fields for an existing window."""
    values = {
        "kind": "daily",
        "between": "11:30-13:30",
        "days": "mon,wed,fri",
        "minutes": "20",
        "cron": "30 11 * * 1-5",
        "duration": "2h",
        "ical": "",
        "match": "",
        "skip": exceptions_text(getattr(window, "skip", None)),
    }
    if isinstance(window, BetweenWindow):
        preset = next((kind for kind, days in PRESET_DAYS.items() if days == window.days), None)
        values["kind"] = preset or "days"
        values["between"] = f"{window.start:%H:%M}-{window.end:%H:%M}"
        if preset is None:
            values["days"] = window.days
    elif isinstance(window, CronWindow):
        values.update(kind="cron", cron=window.cron, duration=format_duration(window.duration))
    elif isinstance(window, OneOffWindow):
        values.update(kind="oneoff", minutes=str(max(1, round((window.end - window.start).total_seconds() / 60))))
    elif isinstance(window, AlwaysWindow):
        values["kind"] = "always"
    elif isinstance(window, IcalWindow):
        values.update(kind="ical", ical=window.source, match=window.match or "")
    return values


def build_window(values: dict[str, str], now: datetime, calendar: CalendarSource | None = None) -> Window:
    """The window the fields describe; raises TvoError with what is wrong. ``calendar`` reads
    the calendar a calendar window names (None: such a window cannot be made here)."""
    kind = values["kind"]
    skip = parse_exceptions(values.get("skip", "")) if "skip" in FIELDS.get(kind, ()) else None
    if kind in FIELDS and "between" in FIELDS[kind]:
        start, end = parse_between(values["between"])
        days = days_to_cron(values["days"] if kind == "days" else PRESET_DAYS[kind])
        return BetweenWindow(start, end, days, skip=skip)
    if kind == "oneoff":
        text = values["minutes"].strip()
        if not text.isdigit() or int(text) <= 0:
            raise TvoError(f"minutes {text!r} must be a whole number above zero")
        begin = now.replace(second=0, microsecond=0)
        begin = begin.astimezone(timezone.utc)  # minutes are elapsed time, across DST too
        return OneOffWindow(begin, begin + timedelta(minutes=int(text)))
    if kind == "always":
        return AlwaysWindow()
    if kind == "ical":
        source = values["ical"].strip()
        if not source:
            raise TvoError("name the calendar: an .ics file beside the schedule, or an https:// URL")
        if calendar is None:
            raise TvoError("this console has no schedule file to read a calendar beside")
        return IcalWindow(source, calendar(source), values["match"].strip() or None, skip=skip)
    return CronWindow(check_cron(values["cron"]), parse_duration(values["duration"]), skip=skip)


def _read_feed(source: str, location: str) -> CalendarFeed | str:
    """The calendar at ``location``, or why it cannot be read."""
    try:
        return read_calendar(source, read_source(location), location)
    except ReadError as exc:
        return f"calendar {source}: {exc.reason}"
    except CalendarError as exc:
        return str(exc)


class ClosureDialog(ModalScreen[DialogResult | None]):
    """Asks for a closure's label and window; dismisses with the closure, or None."""

    BINDINGS = [
        Binding("escape", "cancel", "Cancel", id="dialog_cancel"),
        Binding("ctrl+s", "submit", "Save closure", id="dialog_submit"),
        # Priority: the app moves the focus as it reads Tab, before it hands on the keys typed
        # after it. Textual gives each key to the widget focused when the key is read, so on a
        # busy machine a Tab handled later by the field would send what follows to the old field.
        Binding("tab", "next_field", "Next field", show=False, priority=True, id="dialog_next_field"),
        Binding("shift+tab", "previous_field", "Previous field", show=False, priority=True, id="dialog_previous_field"),
    ]

    def __init__(
        self,
        shape: Shape,
        tz: tzinfo,
        now: datetime,
        taken: set[str],
        existing: Closure | None = None,
        *,
        resolution: float = 0.05,
        site: Site | None = None,
        schedule: Path | None = None,
    ) -> None:
        super().__init__()
        self.schedule = schedule  # a calendar's path is read from the schedule's folder
        self._feeds: dict[tuple[str, object], CalendarFeed | str] = {}  # calendars read (or why not)
        self.site = site  # to show what the closure would do, and ask before cutting a place off
        self._confirmed = False
        self._submit_when_known = False
        self.shape = shape
        self.resolution = resolution
        self.tz = tz
        self.now = now
        self.taken = taken
        self.existing = existing
        # Every window of the closure; the fields show ``self.index``'s. None: a new window, not yet set.
        self.windows: list[Window | None] = list(existing.windows) if existing and existing.windows else [None]
        self.index = 0
        self.values = window_fields(self.windows[0], now)
        self.error: str | None = None

    def compose(self) -> ComposeResult:
        title = f"Edit closure '{self.existing.id}'" if self.existing else "New closure"
        with Vertical(id="dialog"):
            yield Label(title, id="dialog-title", markup=False)
            form = VerticalScroll(id="dialog-form")  # scrolls on a small terminal; the buttons stay
            form.can_focus = False  # Tab goes from field to field, never to the form itself
            with form:
                yield from self._form()
            with Horizontal(id="dialog-buttons"):
                yield Button("Save", variant="primary", id="ok")
                yield Button("Cancel", id="cancel")

    def _form(self) -> ComposeResult:
        yield Label(shape_text(self.shape, self.resolution), classes="hint", markup=False)
        yield Label("Label")
        yield Input(
            value=self.existing.label if self.existing else "",
            placeholder="e.g. Cafeteria passage, lunch crowd",
            id="label",
        )
        with Horizontal(id="limit-row"):
            yield Label("Speed limit", id="limit-label")
            yield Input(
                value=self.existing.limit.text() if self.existing and self.existing.limit else "",
                placeholder="none: closed to robots (0.3 m/s or 50%: slowed, driven through)",
                id="limit",
            )
        # The preset comes after the label and the limit, the buttons for more windows after the
        # window's fields: Tab runs down the form in the order an operator fills it.
        yield Label(self._window_title(), id="window-title")
        yield Select(KINDS, value=self.values["kind"], allow_blank=False, id="kind")
        yield Label(
            "Between (HH:MM-HH:MM; an end before the start crosses midnight)",
            id="between-label",
            classes="field between",
        )
        yield Input(value=self.values["between"], id="between", classes="field between")
        yield Label("Days (mon-fri, sat,sun, mon,wed,fri or a cron day field like 1-5)", classes="field days")
        yield Input(value=self.values["days"], id="days", classes="field days")
        yield Label("Minutes from now", classes="field minutes")
        yield Input(value=self.values["minutes"], id="minutes", classes="field minutes")
        yield Label("Cron (minute hour day month weekday, or @daily)", classes="field cron")
        yield Input(value=self.values["cron"], id="cron", classes="field cron")
        yield Label("Duration (2h, 90m, 1h30m, 45s, 1d)", classes="field cron")
        yield Input(value=self.values["duration"], id="duration", classes="field cron")
        yield Label("Calendar (an .ics file beside the schedule, or an https:// URL)", classes="field ical")
        yield Input(value=self.values["ical"], placeholder="cleaning.ics", id="ical", classes="field ical")
        yield Label("Match (words of the events' summary, or a category; empty: every event)", classes="field match")
        yield Input(value=self.values["match"], placeholder="every event", id="match", classes="field match")
        yield Label("Except (JP or DE-BY holidays, 2026-12-25, 2026-12-28..2027-01-03)", classes="field skip")
        yield Input(value=self.values["skip"], placeholder="no day skipped", id="skip", classes="field skip")
        yield Static("", id="preview")  # right under the fields: what is wrong with them, or when they fall
        with Horizontal(id="window-bar"):
            yield Button("◀", id="prev-window", compact=True)
            yield Button("▶", id="next-window", compact=True)
            yield Button("▲ earlier", id="up-window", compact=True)
            yield Button("+ add", id="add-window", compact=True)
            yield Button("− remove", id="remove-window", compact=True)
        yield ImpactPanel(id="dialog-impact")

    def on_mount(self) -> None:
        self._show_fields()
        self._validate()
        self.query_one("#label", Input).focus()

    def _show_fields(self) -> None:
        wanted = FIELDS[self.values["kind"]]
        for widget in self.query(".field"):
            widget.display = any(widget.has_class(name) for name in wanted) or (
                "cron" in wanted and widget.has_class("cron")
            )

    def _limit(self) -> SpeedLimit | None:
        """The speed limit typed (None: a closure that closes); :class:`LimitError` says why not."""
        text = self.query_one("#limit", Input).value.strip()
        limit = parse_limit(text) if text else None
        others = [
            c for c in (self.site.closures if self.site else ()) if c.limit is not None and c is not self.existing
        ]
        if limit is not None and others and others[0].limit is not None and others[0].limit.unit != limit.unit:
            raise LimitError(
                f"this schedule's limits are in {others[0].limit.unit} ('{others[0].id}'): Nav2's speed filter "
                "takes one kind"
            )
        return limit

    def _validate(self) -> bool:
        preview = self.query_one("#preview", Static)
        try:
            window = build_window(self.values, self.now, self._calendar)
            self._limit()
        except (TvoError, LimitError) as exc:
            self.error = str(exc)
            preview.update(Text(f"✕ {self.error}", style="bold red"))  # user text: never markup
            preview.add_class("invalid")
            self.query_one("#ok", Button).disabled = True
            self.query_one(ImpactPanel).request(None, None, None)  # nothing to say of a window that is not one
            return False
        self.error = None
        preview.remove_class("invalid")
        self.query_one("#ok", Button).disabled = False
        occurrences = next_occurrences(window, self.now, self.tz)
        if not occurrences:
            preview.update(Text("No occurrence after now.", style="bold yellow"))
            return True
        zone = getattr(self.tz, "key", str(self.tz))
        lines = [Text(f"Next occurrences ({zone})", style="bold")]
        for start, end in occurrences:
            s, e = start.astimezone(self.tz), end.astimezone(self.tz)
            if isinstance(window, AlwaysWindow):
                lines.append(Text("  from now until removed"))
                break
            lines.append(Text(f"  {s:%a %d %b %H:%M} → {e:%a %d %b %H:%M}"))
        lines += self._skipped_lines(window, occurrences[-1][0])
        if isinstance(window, BetweenWindow) and window.end <= window.start:
            hours = (
                24 * 60 - (window.start.hour * 60 + window.start.minute) + window.end.hour * 60 + window.end.minute
            ) / 60
            lines.append(
                Text(
                    f"Crosses midnight: {window.start:%H:%M} to {window.end:%H:%M} the next day, {hours:g} h",
                    style="bold yellow",
                )
            )
        preview.update(Text("\n").join(lines))
        self._ask_impact(window)
        return True

    def _skipped_lines(self, window: Window, until: datetime) -> list[Text]:
        """The occurrences the window's exceptions skip before ``until`` (the last one shown), with
        why: the operator sees that Christmas is left out before saving."""
        if not isinstance(window, (BetweenWindow, CronWindow, IcalWindow)) or window.skip is None:
            return []
        skip = window.skip
        every = next_occurrences(replace(window, skip=None), self.now, self.tz, count=SKIPPED_SHOWN + 3)
        lines: list[Text] = []
        for start, _ in every:
            s = start.astimezone(self.tz)
            if s > until or len(lines) == SKIPPED_SHOWN:
                break
            if skip.skips(s.date()):  # the rule itself: an occurrence starting on an excepted day
                lines.append(Text(f"  skipped {s:%a %d %b %H:%M}: {skip.why(s.date())}", style="yellow"))
        return lines

    # -- calendars: a file read at once, a feed in a worker (the network never holds up the keys) --

    def _calendar(self, source: str) -> CalendarFeed:
        """The calendar ``source`` names, as :func:`build_window` asks for it."""
        location = locate(source, self.schedule or Path.cwd() / "schedule.yaml")
        url = is_url(location)
        key: tuple[str, object] = (
            location,
            None if url else stamp_of(Path(location)) or "missing",
        )  # read again once edited
        known = self._feeds.get(key)
        if known is None:
            if url:
                known = f"reading the calendar feed {source} …"
                self.run_worker(lambda: self._fetch(key, source), thread=True, group="calendar")
            else:
                known = _read_feed(source, location)
            self._feeds[key] = known
        if isinstance(known, str):
            raise TvoError(known)
        return known

    def _fetch(self, key: tuple[str, object], source: str) -> None:
        """In a worker thread: read the feed, then look at the fields again."""
        found = _read_feed(source, key[0])
        self.app.call_from_thread(self._fetched, key, found)

    def _fetched(self, key: tuple[str, object], found: CalendarFeed | str) -> None:
        self._feeds[key] = found
        if self.is_attached and self.values["kind"] == "ical":
            self._validate()

    def _candidate(self, window: Window) -> Closure:
        ident = self.existing.id if self.existing else "(new)"
        try:
            limit = self._limit()
        except LimitError:
            limit = None
        return Closure(ident, self.shape, windows=self._all_windows(window), limit=limit)

    def _ask_impact(self, window: Window) -> None:
        self._confirmed = False
        candidate = self._candidate(window)
        self.query_one(ImpactPanel).request((self.shape, candidate.windows), self.site, candidate)

    # -- several windows: one shown in the fields, the others kept as they are ------------------

    def _window_title(self) -> str:
        return f"When: window {self.index + 1} of {len(self.windows)}"

    def _current(self) -> Window:
        """The window the fields say; the original when they are untouched (its spelling kept)."""
        window = build_window(self.values, self.now, self._calendar)
        original = self.windows[self.index]
        if original is not None and window_fields(original, self.now) == self.values:
            return original  # untouched fields: keep the window exactly as it was (a one-off's start, say)
        return window

    def _all_windows(self, current: Window) -> tuple[Window, ...]:
        others = list(self.windows)
        others[self.index] = current
        return tuple(w for w in others if w is not None)

    def _show_window(self, index: int) -> None:
        """Store the fields' window and show window ``index``'s fields."""
        self.index = index
        self.values = window_fields(self.windows[index], self.now)
        for name in TYPED:
            self.query_one(f"#{name}", Input).value = self.values[name]
        self.query_one("#kind", Select).value = self.values["kind"]
        self.query_one("#window-title", Label).update(self._window_title())
        self._show_fields()
        self._validate()

    @on(Button.Pressed, "#prev-window, #next-window, #add-window, #remove-window, #up-window")
    def _window_button(self, event: Button.Pressed) -> None:
        n, i, which = len(self.windows), self.index, event.button.id
        if which == "remove-window" and n > 1:  # a window being removed need not be valid
            del self.windows[i]
            self._show_window(min(i, n - 2))
            return
        if not self._validate():
            self.notify(self.error or "invalid window", severity="error", title="Fix this window first", markup=False)
            return
        self.windows[self.index] = self._current()
        if which == "prev-window":
            self._show_window((i - 1) % n)
        elif which == "next-window":
            self._show_window((i + 1) % n)
        elif which == "add-window":
            self.windows.append(None)
            self._show_window(n)
        elif which == "up-window" and i > 0:
            self.windows[i - 1], self.windows[i] = self.windows[i], self.windows[i - 1]
            self._show_window(i - 1)

    @on(ImpactPanel.Ready)
    def _impact_known(self) -> None:
        if self._submit_when_known:
            self._submit_when_known = False
            self.call_after_refresh(self.action_submit)

    @on(Select.Changed, "#kind")
    def _kind_changed(self, event: Select.Changed) -> None:
        self.values["kind"] = str(event.value)
        self._show_fields()
        self._validate()

    @on(Input.Changed)
    def _field_changed(self, event: Input.Changed) -> None:
        if event.input.id in TYPED:
            self.values[event.input.id] = event.value
            self._validate()
        elif event.input.id == "limit":
            self._validate()

    @on(Input.Submitted)
    def _submitted(self) -> None:
        self.action_submit()

    @on(Button.Pressed, "#ok")
    def _ok(self) -> None:
        self.action_submit()

    @on(Button.Pressed, "#cancel")
    def _cancel(self) -> None:
        self.action_cancel()

    def action_cancel(self) -> None:
        self.dismiss(None)

    def action_next_field(self) -> None:
        self.focus_next()

    def action_previous_field(self) -> None:
        self.focus_previous()

    def action_submit(self) -> None:
        if not self._validate():
            self.notify(self.error or "invalid window", severity="error", title="Not saved", markup=False)
            return
        windows = self._all_windows(self._current())
        label = self.query_one("#label", Input).value.strip()
        if not label:
            self.notify(
                "Give the closure a label: it names it in the list, the file and the toasts.",
                severity="error",
                title="Not saved",
                markup=False,
            )
            self.query_one("#label", Input).focus()
            return
        limit = self._limit()
        if self.existing:
            closure = replace(self.existing, label=label, windows=windows, limit=limit)
        else:
            closure = Closure(unique_id(label, self.taken), self.shape, label, windows, limit=limit)
        panel = self.query_one(ImpactPanel)
        if self.site is not None and self.site.places and not self._confirmed:
            if panel.working:  # still working out what it does: save once known
                self._submit_when_known = True
                self.notify("Checking what the closure would cut off…", title="One moment", markup=False)
                return
            shut = panel.cut_off_places()
            if shut:
                self._ask_before_cutting_off(closure, shut)
                return
        self.dismiss(DialogResult(closure))

    def _ask_before_cutting_off(self, closure: Closure, places: tuple[str, ...]) -> None:
        def chosen(answer: str | None) -> None:
            if answer == "save":
                self._confirmed = True
                self.dismiss(DialogResult(closure))

        question = f"This closure cuts off {', '.join(places)}. Save it anyway?"
        detail = "Robots could not reach or leave those places while it applies (see 'What it would do')."
        self.app.push_screen(Choose(question, [("save", "Save anyway"), ("back", "Go back")], detail), chosen)

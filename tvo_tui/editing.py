"""The console's editing state, with no Textual in it: unit tests drive it directly.

It holds what the operator is working on: the schedule document, undo history and whether there
are unsaved changes, the selected closure, the route's two ends and the clock. The screen turns
keys into calls here and pushes the results down to the widgets; nothing here draws.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence
from datetime import datetime, timedelta, tzinfo
from typing import ClassVar

import numpy as np

from tvo_core.maps.polygon import Shape
from tvo_core.planning.gaps import Gap, seal
from tvo_core.schedules.closure import Closure
from tvo_core.schedules.crowd import Crowd
from tvo_core.schedules.document import DocumentState, ScheduleDocument
from tvo_core.schedules.timeline import Ledger

from .clock import SimClock

Cell = tuple[int, int]
#: The ledger spans the console's day (24 hours from two hours before now) and two hours more,
#: so the clock runs a while before it is worked out again.
LEDGER_SPAN = timedelta(hours=26)
DAY = timedelta(hours=24)


@dataclasses.dataclass(frozen=True)
class Step:
    """One edit in the undo history: the document as it was on one side of it, and what the
    edit did, in the words the operator is told when it is undone or redone."""

    state: DocumentState
    what: str


@dataclasses.dataclass(frozen=True)
class Change:
    """What moving the clock did: closures whose windows opened and closed, at ``at``."""

    at: datetime
    opened: tuple[str, ...] = ()
    closed: tuple[str, ...] = ()

    def __bool__(self) -> bool:
        return bool(self.opened or self.closed)


class EditSession:
    """One schedule being edited. Every edit to the closures or places is undoable and redoable,
    the file's comments included; ``dirty`` compares with what was saved."""

    def __init__(self, doc: ScheduleDocument, clock: SimClock, *, demo: bool = False) -> None:
        self.doc = doc
        self.clock = clock
        self.demo = demo
        self.saved: tuple[Closure, ...] = doc.schedule.closures
        self.saved_places: dict[str, Cell] = dict(doc.schedule.places)
        self.history: list[Step] = []  # undo: the document before each edit
        self.undone: list[Step] = []  # redo: the document after each edit undone
        self._saved_at: int | None = 0  # len(history) when saved; None once no undo or redo returns there
        self.selected: str | None = None
        self.reshaping: str | None = None  # the closure whose box is being redrawn
        #: Bumped on every edit, so cached plans, forecasts and the ledger know they are stale.
        self.generation = 0
        self._ledger: Ledger | None = None
        self._ledger_generation = -1
        self.active_ids = self._active_now()

    # -- what is there ------------------------------------------------------------------------

    @property
    def closures(self) -> tuple[Closure, ...]:
        return self.doc.schedule.closures

    @property
    def crowds(self) -> tuple[Crowd, ...]:
        """The people walking the site (``crowds:``): the robot drives among them in their windows."""
        return self.doc.schedule.crowds

    @property
    def tz(self) -> tzinfo:
        return self.doc.schedule.tz

    @property
    def places(self) -> dict[str, Cell]:
        return self.doc.schedule.places

    @property
    def dirty(self) -> bool:
        return self.closures != self.saved or self.places != self.saved_places

    @property
    def unsaved_changes(self) -> int:
        """Edits between what is shown and what was last saved (undone ones count back)."""
        if not self.dirty:
            return 0
        if self._saved_at is None:
            return max(1, len(self.history))
        return max(1, abs(len(self.history) - self._saved_at))

    #: The places that hold the route's ends, so they are kept with the schedule (and are the
    #: ``--start S --goal G`` of the command line).
    ROUTE_ENDS: ClassVar[dict[str, str]] = {"start": "S", "goal": "G"}

    @property
    def start(self) -> Cell | None:
        return self.places.get(self.ROUTE_ENDS["start"])

    @property
    def goal(self) -> Cell | None:
        return self.places.get(self.ROUTE_ENDS["goal"])

    def set_end(self, which: str, cell: Cell) -> None:
        """Put the route's ``start`` or ``goal`` on ``cell``: the place S or G, an undoable edit."""
        name = self.ROUTE_ENDS[which]
        if self.places.get(name) != (int(cell[0]), int(cell[1])):
            self._edit(
                lambda: self.doc.set_place(name, cell), f"put the route's {which} ({name}) at {cell[0]}, {cell[1]}"
            )

    def put_place(self, name: str, cell: Cell) -> None:
        """Add a named place at ``cell``, or move the one of that name there."""
        moved = name in self.places
        self._edit(lambda: self.doc.set_place(name, cell), f"{'move' if moved else 'name'} place {name}")

    def rename_place(self, old: str, new: str) -> None:
        self._edit(lambda: self.doc.rename_place(old, new), f"rename place {old} to {new}")

    def remove_place(self, name: str) -> None:
        self._edit(lambda: self.doc.remove_place(name), f"remove place {name}")

    def closure(self, closure_id: str | None) -> Closure | None:
        return next((c for c in self.closures if c.id == closure_id), None)

    @property
    def selected_closure(self) -> Closure | None:
        return self.closure(self.selected)

    def state_of(self, closure: Closure) -> str:
        """``active``, ``later`` or ``off`` (a slow zone: ``slow`` or ``slow-later``): how the map
        and the list colour it."""
        if not closure.enabled:
            return "off"
        now = closure.id in self._active_set
        if closure.limit is not None:
            return "slow" if now else "slow-later"
        return "active" if now else "later"

    def active_closures(self) -> list[Closure]:
        return [c for c in self.closures if c.id in self._active_set]

    @property
    def active_ids(self) -> tuple[str, ...]:
        """The closures active at the clock's time, in file order."""
        return self._active_ids

    @active_ids.setter
    def active_ids(self, ids: tuple[str, ...]) -> None:
        self._active_ids, self._active_set = ids, frozenset(ids)  # the set: thousands of lookups a repaint

    # -- edits (each undoable) ----------------------------------------------------------------

    def _edit(self, edit: Callable[[], None], what: str) -> None:
        if self._saved_at is not None and len(self.history) < self._saved_at:
            self._saved_at = None  # the saved state was undone and is now overwritten
        self.history.append(Step(self.doc.snapshot(), what))
        self.undone.clear()
        edit()
        self._changed()

    def _changed(self) -> None:
        self.generation += 1
        self.active_ids = self._active_now()
        if self.selected not in {c.id for c in self.closures}:
            self.selected = None

    def put(self, closure: Closure, what: str | None = None) -> None:
        """Add a closure, or replace the one with its id; it becomes the selection."""
        what = what or f"{'change' if self.closure(closure.id) else 'add'} closure '{closure.id}'"
        self._edit(lambda: self.doc.put(closure), what)
        self.selected = closure.id

    def remove(self, closure_id: str) -> None:
        self._edit(lambda: self.doc.remove(closure_id), f"delete closure '{closure_id}'")
        self.selected = None

    def toggle_enabled(self, closure_id: str) -> None:
        closure = self.closure(closure_id)
        if closure is not None:
            what = f"turn closure '{closure_id}' {'off' if closure.enabled else 'on'}"
            self.put(dataclasses.replace(closure, enabled=not closure.enabled), what)

    def reshape(self, closure_id: str, shape: Shape) -> None:
        closure = self.closure(closure_id)
        if closure is not None and closure.shape != shape:
            self.put(dataclasses.replace(closure, shape=shape), f"redraw closure '{closure_id}'")

    def seal(self, gaps: Sequence[Gap], walls: np.ndarray, resolution: float) -> Closure | None:
        """Stretch a leaking closure (the selected one, else the first that leaks) to the walls;
        returns it as it is now, or None when nothing leaks."""
        chosen = next((g for g in gaps if g.closure == self.selected), gaps[0] if gaps else None)
        closure = self.closure(chosen.closure) if chosen is not None else None
        if closure is None:
            return None
        self.reshape(closure.id, seal(walls, closure, resolution))
        return self.closure(closure.id)

    def undo(self) -> str | None:
        """Go back one edit; what it did, or None when there is nothing to undo."""
        return self._step(self.history, self.undone)

    def redo(self) -> str | None:
        """Make the last undone edit again; what it does, or None when there is none."""
        return self._step(self.undone, self.history)

    def _step(self, source: list[Step], target: list[Step]) -> str | None:
        if not source:
            return None
        step = source.pop()
        target.append(Step(self.doc.snapshot(), step.what))
        returning = {c.id for c in step.state.schedule.closures} - {c.id for c in self.closures}
        self.doc.restore(step.state)
        if len(returning) == 1:  # a deleted closure comes back selected, as it left
            self.selected = returning.pop()
        self._changed()
        return step.what

    def mark_saved(self) -> None:
        self.saved = self.closures
        self.saved_places = dict(self.places)
        self._saved_at = len(self.history)
        self.demo = False

    # -- selection and the route's ends ---------------------------------------------------------

    def select(self, closure_id: str | None) -> None:
        self.selected = closure_id if self.closure(closure_id) is not None else None

    def select_next(self) -> Closure | None:
        if not self.closures:
            return None
        ids = [c.id for c in self.closures]
        index = (ids.index(self.selected) + 1) % len(ids) if self.selected in ids else 0
        self.selected = ids[index]
        return self.closures[index]

    def select_under(self, cell: Cell) -> bool:
        """Select the topmost closure under ``cell``; True if the selection changed."""
        under = [c for c in self.closures if c.shape.bounds.contains(*cell) and c.shape.contains(*cell)]
        if under and under[-1].id != self.selected:
            self.selected = under[-1].id
            return True
        return False

    def snap(self, cell: Cell, reach: float) -> tuple[Cell, str | None]:
        """The named place within ``reach`` pixels of ``cell`` (and its name), or ``cell`` itself."""
        best: tuple[float, Cell, str] | None = None
        for name, (px, py) in self.places.items():
            d = math.hypot(px - cell[0], py - cell[1])
            if d <= reach and (best is None or d < best[0]):
                best = (d, (px, py), name)
        return (best[1], best[2]) if best else (cell, None)

    # -- the clock ------------------------------------------------------------------------------

    def day_start(self, at: datetime) -> datetime:
        """Where the console's day begins for ``at``: two hours before it, on the hour."""
        return at.astimezone(self.tz).replace(minute=0, second=0, microsecond=0) - timedelta(hours=2)

    def ledger(self, at: datetime | None = None) -> Ledger:
        """Every closure's intervals over the day around ``at`` (default: the clock), worked out
        once per edit and day: the clock's tick, the timeline and the list read from it."""
        at = at or self.clock.now
        ledger = self._ledger
        if (
            ledger is None
            or self._ledger_generation != self.generation
            or not ledger.covers(at)
            or self.day_start(at) + DAY > ledger.t1
        ):
            start = self.day_start(at)
            ledger = self._ledger = Ledger(self.closures, start, start + LEDGER_SPAN, self.tz)
            self._ledger_generation = self.generation
        return ledger

    def _active_now(self) -> tuple[str, ...]:
        return self.ledger().active_at(self.clock.now)

    def time_moved(self) -> Change:
        """Recompute what is active at the clock's time; says what opened and closed."""
        before = set(self.active_ids)
        self.active_ids = self._active_now()
        after = set(self.active_ids)
        return Change(self.clock.now, tuple(sorted(after - before)), tuple(sorted(before - after)))

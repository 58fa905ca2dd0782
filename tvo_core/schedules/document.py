"""A schedule file being edited (the console's): the YAML tree, changed only where the closures
and places changed, so a save keeps the operator's comments, key order and layout."""

from __future__ import annotations

import codecs
import copy
import io
import os
from dataclasses import dataclass, replace
from datetime import datetime
from pathlib import Path
from typing import Any

from ruamel.yaml.comments import CommentedMap, CommentedSeq

from ..errors import ScheduleError, TvoError
from ..maps.grid import OccupancyGrid
from ..safe_write import Fingerprint, atomic_write, fingerprint_bytes
from .calendar_in import is_url
from .checking import check_text
from .closure import Closure
from .parsing import plain, read_schedule_bytes, round_trip_yaml
from .schedule import Schedule
from .timeparse import zone
from .windows import IcalWindow, Window
from .writing import closure_to_yaml


def _merge_windows(seq: CommentedSeq, old: tuple[Window, ...], new: tuple[Window, ...], fresh: CommentedSeq) -> None:
    """Make ``seq`` say ``new``, keeping the node (its spelling, its comments) of every window that
    did not change: a label edit must not rewrite ``start: 2026-11-01T01:30:00-05:00`` as ``01:30``."""
    for index, window in enumerate(new):
        if index < len(seq) and index < len(old) and old[index] == window:
            continue
        if index < len(seq):
            seq[index] = fresh[index]
        else:
            seq.append(fresh[index])
    del seq[len(new) :]


def _same(a: Any, b: Any) -> bool:
    return bool(plain(a) == plain(b))


@dataclass(frozen=True)
class DocumentState:
    """A document's model and YAML tree at one moment (the tree is a private copy)."""

    schedule: Schedule
    tree: CommentedMap


class ScheduleDocument:
    """A schedule file open for editing: the model, the YAML tree with its comments, and the
    fingerprint of what was read, so a save never silently overwrites someone else's edit."""

    def __init__(self, schedule: Schedule, tree: CommentedMap, path: Path | None, read_as: Fingerprint | None) -> None:
        self.schedule = schedule
        self.tree = tree
        self.path = path
        self.read_as = read_as
        self.bom = False  # the file began with a UTF-8 byte-order mark
        self.crlf = False  # its lines end with CR LF

    @classmethod
    def open(
        cls,
        path: str | os.PathLike[str],
        *,
        map_size: tuple[int, int] | None = None,
        grid: OccupancyGrid | None = None,
        now: datetime | None = None,
    ) -> "ScheduleDocument":
        path = Path(path)
        data = read_schedule_bytes(path)
        schedule, tree, problems = check_text(path, data, map_size=map_size, grid=grid, now=now, comments=True)
        if schedule is None:
            raise ScheduleError([p for p in problems if p.severity == "error"])
        doc = cls(schedule, tree, path, fingerprint_bytes(path, data))
        doc.bom = data.startswith(codecs.BOM_UTF8)
        doc.crlf = b"\r\n" in data
        return doc

    @classmethod
    def new(cls, timezone: str, *, map_path: str | None = None) -> "ScheduleDocument":
        tree = CommentedMap()
        tree["version"] = 1
        tree["timezone"] = timezone
        if map_path:
            tree["map"] = map_path
        tree["closures"] = CommentedSeq()
        return cls(Schedule(timezone, zone(timezone)), tree, None, None)

    # -- edits ---------------------------------------------------------------------------------

    def _items(self) -> CommentedSeq:
        seq = self.tree.get("closures")
        if not isinstance(seq, CommentedSeq):
            seq = CommentedSeq()
            self.tree["closures"] = seq
        return seq

    def put(self, closure: Closure) -> None:
        """Add ``closure`` or replace the one with its id, touching only the keys that changed."""
        fresh = closure_to_yaml(closure, self.schedule.tz)
        before = next((c for c in self.schedule.closures if c.id == closure.id), None)
        items = self._items()
        for node in items:
            if isinstance(node, CommentedMap) and node.get("id") == closure.id:
                for key in [k for k in node if k not in fresh]:
                    del node[key]
                for key, value in fresh.items():
                    if key == "windows" and before is not None and isinstance(node.get(key), CommentedSeq):
                        _merge_windows(node[key], before.windows, closure.windows, value)
                    elif (
                        key in ("rect", "polygon")
                        and key in node
                        and before is not None
                        and before.shape == closure.shape
                    ):
                        pass  # the same shape, as written (vertices in metres stay in metres)
                    elif key == "limit" and key in node and before is not None and before.limit == closure.limit:
                        pass  # the same limit, as written ("0.3 m/s" stays so)
                    elif key not in node or not _same(node[key], value):
                        node[key] = value
                break
        else:
            items.append(fresh)
        closures = [c for c in self.schedule.closures if c.id != closure.id]
        position = next((i for i, c in enumerate(self.schedule.closures) if c.id == closure.id), len(closures))
        closures.insert(position, closure)
        self.schedule = self.schedule.with_closures(tuple(closures))

    def remove(self, closure_id: str) -> None:
        items = self._items()
        for index, node in enumerate(items):
            if isinstance(node, CommentedMap) and node.get("id") == closure_id:
                del items[index]
                break
        self.schedule = self.schedule.with_closures(tuple(c for c in self.schedule.closures if c.id != closure_id))

    def set_place(self, name: str, cell: tuple[int, int]) -> None:
        """Add the named place, or move it, as ``places: {NAME: [x, y]}`` (other places, their
        comments and order untouched)."""
        places = self.tree.get("places")
        if not isinstance(places, CommentedMap):
            places = CommentedMap()
            self.tree["places"] = places
        value = CommentedSeq([int(cell[0]), int(cell[1])])
        value.fa.set_flow_style()
        places[name] = value
        self.schedule = self.schedule.with_places({**self.schedule.places, name: (int(cell[0]), int(cell[1]))})

    def rename_place(self, old: str, new: str) -> None:
        """Give the place ``old`` the name ``new`` (unused), where it stands in the list, its
        comments kept."""
        places = self.tree.get("places")
        if isinstance(places, CommentedMap) and old in places:
            position, value = list(places).index(old), places[old]
            comment = places.ca.items.pop(old, None)
            del places[old]
            places.insert(position, new, value)
            if comment is not None:
                places.ca.items[new] = comment
        self.schedule = self.schedule.with_places(
            {(new if n == old else n): c for n, c in self.schedule.places.items()}
        )

    def remove_place(self, name: str) -> None:
        places = self.tree.get("places")
        if isinstance(places, CommentedMap) and name in places:
            del places[name]
        self.schedule = self.schedule.with_places({n: c for n, c in self.schedule.places.items() if n != name})

    def snapshot(self) -> "DocumentState":
        """What the document holds now, comments and all, to come back to (undo, redo)."""
        return DocumentState(self.schedule, copy.deepcopy(self.tree))

    def restore(self, state: "DocumentState") -> None:
        """Hold exactly what ``state`` held: the YAML tree as it was, so nothing an undo
        brings back loses a comment or a byte of its layout."""
        self.schedule, self.tree = state.schedule, copy.deepcopy(state.tree)

    # -- saving --------------------------------------------------------------------------------

    def dumps(self) -> bytes:
        """The file's bytes, with the line ends and byte-order mark it was read with."""
        buffer = io.StringIO()
        round_trip_yaml().dump(self.tree, buffer)
        text = buffer.getvalue()
        if self.crlf:
            text = text.replace("\r\n", "\n").replace("\n", "\r\n")
        return (codecs.BOM_UTF8 if self.bom else b"") + text.encode("utf-8")

    def save(self, path: str | os.PathLike[str] | None = None, *, overwrite: bool = False) -> Path:
        """Write atomically; refuses (ConflictError) if the file changed since it was read, or if
        saving to a new path where a file already exists, unless ``overwrite``."""
        target = Path(path) if path is not None else self.path
        if target is None:
            raise TvoError("this schedule has no file yet; give a path to save it to")
        expected = self.read_as if target == self.path else None
        old_map = self.tree.get("map")
        moved = target != self.path and self.path is not None
        if target != self.path and old_map is not None and self.schedule.map_path is not None:
            # Saved elsewhere, the file must still find its map.
            # Absolute, not resolved: through a symlinked folder the path stays the one the operator sees.
            self.tree["map"] = _seen_from(self.schedule.map_path, target)
        calendars = self._rebase_calendars(target) if moved else []
        try:
            self.read_as = atomic_write(
                target, self.dumps(), expected=expected, check=not overwrite, through_links=True
            )
        except BaseException:
            if old_map is not None:
                self.tree["map"] = old_map
            for node, source in calendars:
                node["ical"] = source
            raise
        if calendars:
            self.schedule = self.schedule.with_closures(
                tuple(_rebased(c, self.path, target) for c in self.schedule.closures)
            )
        self.path = target
        return target

    def _rebase_calendars(self, target: Path) -> list[tuple[CommentedMap, Any]]:
        """Saved elsewhere, each window's ``ical:`` file must still be found: written again from
        the new folder. Returns the nodes changed, with what they said, to undo a failed save."""
        assert self.path is not None
        changed = []
        for closure in self._items():
            windows = closure.get("windows") if isinstance(closure, CommentedMap) else None
            for entry in windows if isinstance(windows, CommentedSeq) else []:
                source = entry.get("ical") if isinstance(entry, CommentedMap) else None
                if isinstance(source, str) and source.strip() and not is_url(source.strip()):
                    moved = rebase(source.strip(), self.path, target)
                    if moved != source:
                        changed.append((entry, source))
                        entry["ical"] = moved
        return changed


def rebase(source: str, old: Path, new: Path) -> str:
    """``source`` (a path from the folder of the schedule at ``old``) as seen from ``new``'s."""
    path = Path(source).expanduser()
    if path.is_absolute():
        return source
    return _seen_from(old.parent / path, new)


def _seen_from(where: Path, schedule: Path) -> str:
    """``where`` as a path from the folder of the schedule at ``schedule``. Absolute, not
    resolved: through a symlinked folder the path stays the one the operator sees."""
    return os.path.relpath(os.path.abspath(where), os.path.dirname(os.path.abspath(schedule)))


def _rebased(closure: Closure, old: Path | None, new: Path) -> Closure:
    if old is None or not any(isinstance(w, IcalWindow) for w in closure.windows):
        return closure
    windows = tuple(
        replace(w, source=rebase(w.source, old, new)) if isinstance(w, IcalWindow) and not is_url(w.source) else w
        for w in closure.windows
    )
    return replace(closure, windows=windows)

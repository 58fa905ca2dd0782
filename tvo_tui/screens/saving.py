"""Saving and quitting: ask where, never over someone else's edit, and never lose unsaved work.

The flows are a few dialogs long (save as, the file changed on disk, save before quitting), so
they live here rather than in the console screen, which only starts them.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path

from textual.screen import Screen

from tvo_core.errors import ConflictError, TvoError

from ..editing import EditSession
from ..formatting import plural
from .prompts import AskText, Choose

Then = Callable[[], object] | None


def check_path(text: str) -> str | None:
    """Why ``text`` cannot be a schedule's file name, or None."""
    if not text.strip():
        return "give a file name"
    path = Path(text).expanduser()
    if path.is_dir():
        return "that is a folder; add a file name"
    if path.suffix not in (".yaml", ".yml"):
        return "use a .yaml file name"
    return None


NEW_HINT = "A new schedule for this map; it names the map, so 'tvo FILE' opens both."


def new_schedule_path(map_path: Path | None) -> Path:
    """Where a new schedule goes by default: ``MAP.schedule.yaml`` beside its map when that
    folder is writable, else in the working directory."""
    if map_path is None:
        return Path.cwd() / "schedule.yaml"
    name = f"{map_path.stem}.schedule.yaml"
    beside = map_path.parent
    return beside / name if os.access(beside, os.W_OK) else Path.cwd() / name


class SaveFlow:
    """The dialogs around ``ScheduleDocument.save``, run on ``screen``."""

    def __init__(self, screen: Screen, session: EditSession, saved: Callable[[], None]) -> None:
        self.screen = screen
        self.session = session
        self.saved = saved  # called after every successful save, to redraw what depends on it

    def save(self, then: Then = None) -> None:
        doc = self.session.doc
        if self.session.demo:
            name = doc.path.name if doc.path else "schedule.yaml"
            hint = "The bundled demo is never overwritten; choose where to keep your copy."
            self.ask_path(str(Path.cwd() / name), then, hint=hint)
        elif doc.path is None:
            self.ask_path(str(new_schedule_path(doc.schedule.map_path)), then, hint=NEW_HINT)
        else:
            self.save_to(doc.path, then=then)

    def ask_path(self, default: str, then: Then, hint: str = "") -> None:
        def chosen(value: str | None) -> None:
            if value:
                self.save_to(Path(value).expanduser(), then=then)

        self.screen.app.push_screen(AskText("Save schedule as", default, check_path, hint=hint), chosen)

    def save_to(self, path: Path, *, overwrite: bool = False, then: Then = None) -> None:
        try:
            written = self.session.doc.save(path, overwrite=overwrite)
        except ConflictError as exc:
            # Save as… first, the default: overwriting would keep someone's hand edit only in .bak.
            choices = [("saveas", "Save as…"), ("overwrite", "Overwrite it"), ("cancel", "Cancel")]
            self.screen.app.push_screen(
                Choose("Not saved: the file changed on disk", choices, str(exc)),
                lambda choice: self._conflict(choice, path, then),
            )
            return
        except (OSError, TvoError) as exc:
            self.screen.notify(str(exc), title="Not saved", severity="error", markup=False)
            return
        self.session.mark_saved()
        self.saved()
        self.screen.notify(f"{written}", title="Saved", markup=False)
        if then:
            then()

    def _conflict(self, choice: str | None, path: Path, then: Then) -> None:
        if choice == "overwrite":
            self.save_to(path, overwrite=True, then=then)
        elif choice == "saveas":
            self.ask_path(str(path.with_name(path.stem + "-mine.yaml")), then)

    def quit(self) -> None:
        """Quit, asking first if there are unsaved changes."""
        app = self.screen.app
        if not self.session.dirty:
            app.exit()
            return
        choices = [("save", "Save"), ("discard", "Quit without saving"), ("cancel", "Cancel")]
        count = self.session.unsaved_changes
        said = f"{plural(count, 'unsaved change', 'unsaved changes')} to the closures and places since the last save."
        app.push_screen(
            Choose("Save changes before quitting?", choices, said),
            self._quit_choice,
        )

    def _quit_choice(self, choice: str | None) -> None:
        if choice == "save":
            self.save(then=self.screen.app.exit)
        elif choice == "discard":
            self.screen.app.exit()

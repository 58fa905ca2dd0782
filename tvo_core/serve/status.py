"""Finding the ``tvo serve`` that applies a schedule, from what it left on disk (for the console)."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..errors import ReadError
from ..reading import read_regular
from ..safe_write import pid_alive


@dataclass(frozen=True)
class ServiceState:
    """What a ``tvo serve`` applying a schedule last wrote, and whether it still runs."""

    path: Path  # its state.json
    state: dict[str, Any]
    running: bool


#: A state.json is a few hundred bytes; anything past this is not one.
MAX_STATE_BYTES = 1 << 20


def _is_state(data: object) -> bool:
    """Is ``data`` shaped as the state.json ``tvo serve`` writes (the fields the console reads)?"""
    if not isinstance(data, dict):
        return False
    schedule, active, hook = data.get("schedule"), data.get("active", []), data.get("hook")
    return (
        isinstance(schedule, dict)
        and isinstance(schedule.get("path"), str)
        and isinstance(active, list)
        and all(isinstance(a, str) for a in active)
        and all(isinstance(data.get(k), (str, type(None))) for k in ("at", "error", "next_change"))
        and (hook is None or isinstance(hook, dict))
    )


def find_service(schedule: Path) -> ServiceState | None:
    """The ``tvo serve`` applying ``schedule``: its ``state.json`` beside the file or one folder
    down (``--out`` is usually there), the most recently written if several; None if none."""
    target = schedule.resolve()
    folder = target.parent
    found: list[tuple[int, Path, dict[str, Any]]] = []
    for path in [folder / "state.json", *folder.glob("*/state.json")]:
        try:  # a regular file of a state's size: a FIFO of that name must not hang the console
            data = json.loads(read_regular(path, MAX_STATE_BYTES))
            stamp = path.stat().st_mtime_ns
        except (OSError, ValueError, ReadError):
            continue
        if _is_state(data) and data["schedule"]["path"] == str(target):
            found.append((stamp, path, data))
    if not found:
        return None
    _, path, data = max(found, key=lambda item: item[0])
    return ServiceState(path, data, pid_alive(data.get("pid")))

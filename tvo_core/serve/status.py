"""Finding the ``tvo serve`` that applies a schedule, from what it left on disk (for the console)."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..safe_write import pid_alive


@dataclass(frozen=True)
class ServiceState:
    """What a ``tvo serve`` applying a schedule last wrote, and whether it still runs."""

    path: Path  # its state.json
    state: dict[str, Any]
    running: bool


def find_service(schedule: Path) -> ServiceState | None:
    """The ``tvo serve`` applying ``schedule``: its ``state.json`` beside the file or one folder
    down (``--out`` is usually there), the most recently written if several; None if none."""
    target = schedule.resolve()
    folder = target.parent
    found: list[tuple[int, Path, dict[str, Any]]] = []
    for path in [folder / "state.json", *folder.glob("*/state.json")]:
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
            stamp = path.stat().st_mtime_ns
        except (OSError, ValueError):
            continue
        if isinstance(data, dict) and (data.get("schedule") or {}).get("path") == str(target):
            found.append((stamp, path, data))
    if not found:
        return None
    _, path, data = max(found, key=lambda item: item[0])
    return ServiceState(path, data, pid_alive(data.get("pid")))

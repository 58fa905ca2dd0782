"""Building the console for tests: a fixed clock, a copy of the shipped files, no animation."""

from __future__ import annotations

import shutil
from datetime import datetime
from pathlib import Path

from tvo_core.data import MAPS, SCHEDULES
from tvo_core.schedules.timeparse import zone
from tvo_tui.app import TvoApp, make_app

TOKYO = zone("Asia/Tokyo")


def at(hour: int, minute: int = 0) -> datetime:
    return datetime(2026, 12, 14, hour, minute, tzinfo=TOKYO)


def site_copy(tmp: Path) -> Path:
    """The lunch schedule and its map, copied where a test may write."""
    (tmp / "maps").mkdir(exist_ok=True)
    (tmp / "schedules").mkdir(exist_ok=True)
    for name in ("building.yaml", "building.pgm"):
        shutil.copy(MAPS / name, tmp / "maps" / name)
    shutil.copy(SCHEDULES / "lunch.yaml", tmp / "schedules" / "lunch.yaml")
    return tmp / "schedules" / "lunch.yaml"


def demo_app(hour: int = 11, minute: int = 0, *, schedule: Path | None = None) -> TvoApp:
    app = make_app(
        schedule=schedule or SCHEDULES / "lunch.yaml", now=at(hour, minute), running=False, demo=schedule is None
    )
    app.animation_level = "none"
    return app


async def settle(pilot) -> None:
    """Wait until planning workers have answered and the screen is repainted."""
    await pilot.pause()
    await pilot.app.workers.wait_for_complete()
    await pilot.pause()
    await pilot.app.workers.wait_for_complete()
    await pilot.pause()


async def until(pilot, condition, timeout: float = 15.0) -> None:
    """Wait, a frame at a time, until ``condition()`` holds (a worker under load may be slow)."""
    import time

    deadline = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < deadline, "timed out waiting"
        await pilot.pause(0.05)

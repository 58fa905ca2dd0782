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
    record_notifications(app)
    return app


def record_notifications(app: TvoApp) -> list[str]:
    """Keep every notification's message in ``app.notified``: a toast leaves the screen after a
    few seconds of wall time, so counting those still shown fails on a busy machine."""
    notified: list[str] = []
    shown = app.notify

    def notify(message: str, *args, **kwargs) -> None:
        notified.append(str(message))
        shown(message, *args, **kwargs)

    app.notify = notify  # type: ignore[method-assign]
    app.notified = notified  # type: ignore[attr-defined]
    return notified


async def settle(pilot) -> None:
    """Wait until planning workers have answered and the screen is repainted."""
    await pilot.pause()
    await pilot.app.workers.wait_for_complete()
    await pilot.pause()
    await pilot.app.workers.wait_for_complete()
    await pilot.pause()


async def until(pilot, condition, timeout: float = 120.0) -> None:
    """Wait, a frame at a time, until ``condition()`` holds (a worker under load may be slow: the
    limit is only there so a broken build fails instead of hanging)."""
    import time

    deadline = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < deadline, "timed out waiting"
        await pilot.pause(0.05)

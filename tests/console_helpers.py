"""Building the console for tests: a fixed clock, a copy of the shipped files, no animation."""

from __future__ import annotations

import shutil
from datetime import datetime
from pathlib import Path

from textual.worker import WorkerCancelled

from tvo_core.data import MAPS, SCHEDULES
from tvo_core.schedules.timeparse import zone
from tvo_tui.app import TvoApp, make_app
from tvo_tui.widgets.impact_panel import ImpactPanel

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


async def settle(pilot, rounds: int = 200) -> None:
    """Wait until nothing is left to do: no worker running, none that an answer starts (the
    console's first route starts the day's forecast, one worker after another), no callback
    waiting for the next repaint (the console starts planning after its first frame), no
    animation still to run (a scroll that brings the focused field into view is one, even with
    animations off: it is done at the animator's next frame, on a timer), no impact panel whose
    answer is still on its way (it grows and moves what is below it), twice in a row. A fixed
    number of waits left the last of them undone on a busy machine; a click aimed before a scroll
    landed on whatever the scroll brought under it."""
    quiet = 0
    for _ in range(rounds):
        await pilot.pause()
        app = pilot.app
        if app.animator._animations or app.animator._scheduled:
            quiet = 0
            await pilot.wait_for_scheduled_animations()
            continue
        # Screen._callbacks: what call_after_refresh queued for after the next repaint.
        if app.workers or any(screen._callbacks for screen in app.screen_stack) or _weighing(app.screen):
            quiet = 0
            try:
                await app.workers.wait_for_complete()
            except WorkerCancelled:  # an exclusive worker replaced by the next (the robot's drive): done too
                pass
        else:
            quiet += 1
            if quiet == 2:
                return
    raise AssertionError(f"still busy after {rounds} rounds: {list(pilot.app.workers)}")


def _weighing(screen) -> bool:
    return any(panel.working for panel in screen.query(ImpactPanel))


async def click(pilot, selector: str) -> None:
    """Click ``selector`` once the screen has settled, fail saying what was under the pointer if
    the click landed elsewhere (a click that misses changes nothing: the test would only time out
    later), and return once the button no longer looks pressed."""
    await settle(pilot)
    target = pilot.app.screen.query_one(selector)
    region = target.region
    under, _ = pilot.app.get_widget_at(*region.offset)
    assert await pilot.click(selector), f"the click on {selector} at {region} landed on {under!r}"
    # A button shows it was pressed for a fifth of a second of wall time: a screen read sooner
    # would depend on how busy the machine is (a button that closed its screen is done at once).
    await until(pilot, lambda: not (target.is_attached and target.has_class("-active")))


async def until(pilot, condition, timeout: float = 120.0) -> None:
    """Wait, a frame at a time, until ``condition()`` holds (a worker under load may be slow: the
    limit is only there so a broken build fails instead of hanging)."""
    import time

    deadline = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < deadline, "timed out waiting"
        await pilot.pause(0.05)


async def edit_closure(pilot, closure_id: str):
    """Open the closure dialog on ``closure_id`` (as ``e`` on it does) once it has settled."""
    pilot.app.main_screen.go_to_closure(closure_id)
    await pilot.press("e")
    await settle(pilot)
    return pilot.app.screen


class FakeWall:
    """The console's wall clock (``time.monotonic`` in its tick), moved by the test alone: a busy
    machine changes nothing. Put it in with ``monkeypatch.setattr(clock_keys, "time", wall)``."""

    def __init__(self) -> None:
        self.t = 0.0

    def monotonic(self) -> float:
        return self.t


async def set_off(pilot, speed: int = 20):
    """The console settled, its clock at ``speed``, the robot set off (space) and its first frame in."""
    await settle(pilot)
    screen = pilot.app.main_screen
    screen.clock.speed = speed
    await pilot.press("space")
    await until(pilot, lambda: screen.robot_frame is not None)
    return screen


async def drive(pilot, wall: FakeWall, metres: float) -> None:
    """Move the fake wall clock a tenth of a second a tick until the robot has driven ``metres``."""
    screen = pilot.app.main_screen
    while screen.robot_frame.distance_m <= metres:
        wall.t += 0.1
        screen._tick()
        await pilot.pause()

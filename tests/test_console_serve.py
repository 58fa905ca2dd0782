"""The console and a real ``tvo serve`` on the same file: the console says the service applies
it, and a save in the console is an edit the service picks up."""

from __future__ import annotations

import json
import os
import signal
import time
from datetime import datetime
from pathlib import Path

import pytest

from tvo_core.maps.geometry import Rect
from tvo_core.schedules.closure import Closure
from tvo_core.schedules.timeparse import zone
from tvo_core.schedules.windows import AlwaysWindow
from tvo_tui.widgets.serve_status import ServeStatus

from .console_helpers import demo_app, settle, site_copy
from .test_serve import log_lines, tvo_process, wait_for


async def test_the_console_shows_the_service_and_a_save_reaches_it(tmp_path):
    schedule = site_copy(tmp_path)
    out = schedule.parent / "robots"
    proc = tvo_process("serve", str(schedule), "--out", str(out), "--clock-start", "2026-12-14T09:00")
    try:
        wait_for(lambda: log_lines(out), what="the service's start")
        app = demo_app(9, schedule=schedule)
        async with app.run_test(size=(120, 40)) as pilot:
            await settle(pilot)
            panel = app.screen.query_one(ServeStatus)
            words = str(panel.render())
            assert f"tvo serve (pid {proc.pid}) applied nothing closed" in words
            screen = app.main_screen
            screen.session.put(Closure("spill", Rect(10, 10, 30, 30), "Spill", (AlwaysWindow(),)))
            screen.action_save()
            await settle(pilot)
            assert not screen.session.dirty
            applied = wait_for(lambda: [l for l in log_lines(out) if l["reason"] == "edit"], what="the edit")
            assert applied[-1]["active"] == ["spill"]
            deadline = time.monotonic() + 120  # a limit for a broken build, not a speed
            while "spill closed" not in str(panel.render()) and time.monotonic() < deadline:
                panel.poll()
                await pilot.pause(0.1)
            assert "applied spill closed" in str(panel.render())
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(timeout=60)
            panel.poll()
            await pilot.pause()
            assert "tvo serve stopped; it last applied spill closed" in str(panel.render())
            assert json.loads((out / "state.json").read_text())["active"] == ["spill"]
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate(timeout=60)


@pytest.mark.parametrize(
    "content",
    [
        '{"schedule": "a string", "pid": 1}',
        "[]",
        '{"schedule": {"path": 7}}',
        '{"schedule": {"path": "%s"}, "active": "cafeteria"}',
        '{"schedule": {"path": "%s"}, "hook": [1]}',
        '{"schedule": {"path": "%s"}, "at": 12}',
    ],
)
def test_a_state_file_of_another_shape_beside_the_schedule_is_not_a_service(tmp_path, content):
    """The console reads it every two seconds: a hand-made or damaged one must not kill it."""
    from tvo_core.serve.status import find_service

    schedule = tmp_path / "s.yaml"
    schedule.write_text("version: 1\nclosures: []\n")
    (tmp_path / "state.json").write_text(content.replace("%s", str(schedule.resolve())))
    assert find_service(schedule) is None


def test_a_fifo_named_state_json_does_not_hang_the_console(tmp_path):
    import threading

    from tvo_core.serve.status import find_service

    schedule = tmp_path / "s.yaml"
    schedule.write_text("version: 1\nclosures: []\n")
    os.mkfifo(tmp_path / "state.json")
    answer: list = []
    thread = threading.Thread(target=lambda: answer.append(find_service(schedule)), daemon=True)
    thread.start()
    thread.join(60)  # a hang-stopper; it answers at once
    assert not thread.is_alive() and answer == [None]
    (tmp_path / "out").mkdir()
    good = {"schedule": {"path": str(schedule.resolve()), "sha256": "x"}, "active": ["a"], "at": None, "pid": 1}
    (tmp_path / "out" / "state.json").write_text(json.dumps(good))
    found = find_service(schedule)
    assert found is not None and found.state["active"] == ["a"]


def test_what_tvo_serve_applied_is_said_with_its_day_when_not_today():
    from tvo_core.serve.status import ServiceState
    from tvo_tui.widgets.serve_status import describe

    tokyo = zone("Asia/Tokyo")
    state = ServiceState(Path("state.json"), {"at": "2026-12-18T00:30:00+00:00", "active": []}, False)
    now = datetime(2026, 12, 21, 10, 0, tzinfo=tokyo)
    assert (
        describe(state, tokyo, now)[1]
        == "Robots: tvo serve stopped; it last applied nothing closed since Fri 18 Dec 09:30"
    )
    assert describe(state, tokyo, datetime(2026, 12, 19, 8, 0, tzinfo=tokyo))[1].endswith("since yesterday 09:30")
    assert describe(state, tokyo, datetime(2026, 12, 18, 12, 0, tzinfo=tokyo))[1].endswith("since 09:30")

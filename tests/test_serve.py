"""``tvo serve`` as a real process: a day at high clock speed, edits while running, kill -9 and
restart, a reader that never sees a torn or mismatched map, a failing hook, signals, bad input.

Every loop is bounded in time; every process is killed at the end whatever happens.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import signal
import socket
import struct
import subprocess
import sys
import textwrap
import time
import urllib.error
import urllib.request
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import IO

import numpy as np
import pytest

from tvo_core.errors import MapError
from tvo_core.maps.grid import OccupancyGrid
from tvo_core.maps.mapio import load_map, load_map_meta, read_map_yaml, save_map
from tvo_core.nav2.masks import closure_cells
from tvo_core.nav2.publish import published_name
from tvo_core.schedules.checking import load_schedule

from .console_helpers import site_copy
from .helpers import ROOT


def tvo_process(*args: str, stderr: IO[str] | int = subprocess.PIPE, cwd: Path | None = None) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "tvo_tui.launcher", *args],
        stdout=subprocess.PIPE,
        stderr=stderr,
        text=True,
        cwd=cwd,
        start_new_session=True,
    )


@contextlib.contextmanager
def serving(*args: str, stderr: IO[str] | int = subprocess.PIPE) -> Iterator[subprocess.Popen]:
    """``tvo serve`` with ``args``, killed at the end; its stderr piped, or into ``stderr``."""
    proc = tvo_process("serve", *args, stderr=stderr)
    try:
        yield proc
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate(timeout=60)


#: With ``--until`` a second after ``--clock-start``: the service starts, applies, and stops at once.
QUICKLY = ("--clock-speed", "60")


def wait_for(condition: Callable[[], object], timeout: float = 120.0, what: str = "condition") -> object:
    """Poll until ``condition()`` holds; the limit only stops a broken build from hanging."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = condition()
        if value:
            return value
        time.sleep(0.02)
    raise AssertionError(f"timed out after {timeout} s waiting for {what}")


def log_lines(out: Path) -> list[dict]:
    try:
        return [json.loads(line) for line in (out / "applied.jsonl").read_text().splitlines()]
    except FileNotFoundError:
        return []


def state(out: Path) -> dict:
    try:
        return json.loads((out / "state.json").read_text())
    except (FileNotFoundError, ValueError):
        return {}


def write_hook(path: Path, body: str) -> Path:
    path.write_text(f"#!{sys.executable}\n" + textwrap.dedent(body))
    path.chmod(0o755)
    return path


SNAPSHOT_HOOK = """\
import os, shutil, json, pathlib
keepout = pathlib.Path(os.environ["TVO_KEEPOUT"])
image = keepout.read_text().split("image:", 1)[1].split()[0]
folder = pathlib.Path(os.environ["SNAPSHOTS"])
n = len(list(folder.iterdir()))
target = folder / f"{n:03d}"
target.mkdir()
shutil.copy(keepout, target / "keepout.yaml")
shutil.copy(keepout.parent / image, target / image)
(target / "env.json").write_text(json.dumps({k: v for k, v in os.environ.items() if k.startswith("TVO_")}))
"""


def test_a_day_at_high_speed_applies_lunch_at_1130_and_lifts_it_at_1330(tmp_path):
    schedule = site_copy(tmp_path)
    snapshots = tmp_path / "snapshots"
    snapshots.mkdir()
    hook = write_hook(tmp_path / "hook.py", SNAPSHOT_HOOK)
    out = tmp_path / "out"
    os.environ["SNAPSHOTS"] = str(snapshots)
    try:
        proc = tvo_process(
            "serve",
            str(schedule),
            "--out",
            str(out),
            "--hook",
            str(hook),
            "--clock-start",
            "2026-12-14T11:00",
            "--clock-speed",
            "3600",
            "--until",
            "2026-12-14T14:00",
        )
        stdout, stderr = proc.communicate(timeout=60)
    finally:
        del os.environ["SNAPSHOTS"]
    assert proc.returncode == 0, stderr
    runs = sorted(snapshots.iterdir())
    envs = [json.loads((r / "env.json").read_text()) for r in runs]
    assert [(e["TVO_AT"], e["TVO_ACTIVE"]) for e in envs] == [
        ("2026-12-13T13:30:00+09:00", ""),  # at start: open since yesterday's window ended
        ("2026-12-14T11:30:00+09:00", "cafeteria"),
        ("2026-12-14T13:30:00+09:00", ""),
    ]
    assert [e["TVO_NEXT_CHANGE"] for e in envs] == [
        "2026-12-14T11:30:00+09:00",
        "2026-12-14T13:30:00+09:00",
        "2026-12-15T11:30:00+09:00",
    ]
    assert all(e["TVO_KEEPOUT"] == str((out / "keepout.yaml").resolve()) for e in envs)
    assert all(e["TVO_EFFECTIVE"] == "" and e["TVO_SCHEDULE"] == str(schedule.resolve()) for e in envs)
    # What the robots were handed each time is exactly the closure's cells, read back by the loader.
    site = load_schedule(schedule)
    grid = load_map(tmp_path / "maps" / "building.yaml")
    lunch = closure_cells(grid, site.closures)
    for run, expect_closed in zip(runs, (False, True, False)):
        mask = load_map(run / "keepout.yaml").data == 100
        assert np.array_equal(mask, lunch if expect_closed else np.zeros_like(lunch))
    assert [line["reason"] for line in log_lines(out)] == ["start", "schedule", "schedule"]
    assert all(line["hook"]["exit"] == 0 for line in log_lines(out))
    assert state(out)["active"] == [] and state(out)["error"] is None
    assert "11:30:00+09:00  schedule closed: cafeteria" in stdout


LIFT_REPAIR = """\
  - id: lift-repair
    rect: [10, 10, 40, 30]
    windows:
      - always: true
"""


def test_edits_are_applied_refused_when_broken_and_applied_again(tmp_path):
    schedule = site_copy(tmp_path)
    out = tmp_path / "out"
    good = schedule.read_text()
    with serving(str(schedule), "--out", str(out), "--effective", "--clock-start", "2026-12-14T09:00") as proc:
        wait_for(lambda: log_lines(out), what="the start")
        assert (out / "effective.yaml").is_file()
        # An operator adds an always-on closure by hand (written in place, as an editor may).
        schedule.write_text(good.rstrip() + "\n" + LIFT_REPAIR)
        edit = wait_for(lambda: [l for l in log_lines(out) if l["reason"] == "edit"], what="the edit")
        assert edit[-1]["active"] == ["lift-repair"]
        keepout = load_map(out / "keepout.yaml")
        assert keepout.data[10:30, 10:40].min() == 100 and keepout.data[40:, :].max() == -1  # unknown: left alone
        # A broken edit: refused, the last good schedule stays in force, the reason is recorded.
        before = (out / "keepout.yaml").read_text()
        head, closures = good.split("\nclosures:")
        schedule.write_text(head + "\nclosures:" + closures.replace("between:", "betwixt:"))
        line = good.count("\n", 0, good.index("between:", len(head))) + 1  # the closure's window
        error = wait_for(lambda: state(out).get("error"), what="the refusal")
        assert f"lunch.yaml:{line}: error: a window needs exactly one of" in error
        assert state(out)["active"] == ["lift-repair"] and (out / "keepout.yaml").read_text() == before
        assert len([l for l in log_lines(out) if l["reason"] == "edit"]) == 1
        # Fixed by renaming a good file over it (as git and most editors do): applied again.
        fixed = schedule.with_name("fixed.yaml")
        fixed.write_text(good)
        fixed.replace(schedule)
        wait_for(lambda: len([l for l in log_lines(out) if l["reason"] == "edit"]) == 2, what="the fix")
        wait_for(lambda: state(out).get("error") is None and state(out).get("active") == [], what="the state")
        assert proc.poll() is None
        proc.send_signal(signal.SIGTERM)
        assert proc.wait(timeout=60) == 0, "SIGTERM stops cleanly"


def test_kill_9_and_restart_catches_up_and_never_logs_a_state_twice(tmp_path):
    schedule = site_copy(tmp_path)
    out = tmp_path / "out"
    with serving(str(schedule), "--out", str(out), "--clock-start", "2026-12-14T11:20") as proc:
        wait_for(lambda: log_lines(out), what="the start")
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(timeout=60)
    assert [l["active"] for l in log_lines(out)] == [[]]
    # Down through 11:30: restarted at 11:40 it applies the lunch closure at once.
    with serving(str(schedule), "--out", str(out), "--clock-start", "2026-12-14T11:40"):
        wait_for(lambda: len(log_lines(out)) == 2, what="the catch-up")
    last = log_lines(out)[-1]
    assert last["reason"] == "restart" and last["active"] == ["cafeteria"] and last["at"] == "2026-12-14T11:30:00+09:00"
    # Restarted again in the same state: nothing new to tell, nothing new in the log.
    with serving(str(schedule), "--out", str(out), "--clock-start", "2026-12-14T11:45") as proc:
        wait_for(lambda: "resumed" in (proc.stderr.readline() if proc.stderr else ""), what="the resume")
        assert len(log_lines(out)) == 2
        assert state(out)["active"] == ["cafeteria"] and state(out)["pid"] == proc.pid


def _small_site(tmp_path: Path) -> Path:
    data = np.zeros((60, 80), np.int8)
    data[0, :] = data[-1, :] = data[:, 0] = data[:, -1] = 100
    save_map(OccupancyGrid(data, 0.05), tmp_path / "small")
    schedule = tmp_path / "busy.yaml"
    schedule.write_text(
        textwrap.dedent("""\
        version: 1
        timezone: UTC
        map: small.yaml
        closures:
          - id: a
            rect: [10, 10, 30, 30]
            windows:
              - cron: "* * * * *"
                duration: 30s
          - id: b
            rect: [40, 20, 70, 50]
            windows:
              - cron: "*/2 * * * *"
                duration: 90s
        """)
    )
    return schedule


def test_a_reader_never_sees_a_torn_or_mismatched_pair(tmp_path):
    """Read as map_server does (the YAML, then the image it names) hundreds of times while the
    masks change many times a second: every pair loads, and every image holds the cells that its
    content-hashed name promises, so a YAML never points at another state's image."""
    schedule = _small_site(tmp_path)
    out = tmp_path / "out"
    seen: set[str] = set()
    failures: list[str] = []
    reads = 0
    with serving(
        str(schedule), "--out", str(out), "--effective", "--clock-start", "2026-12-14T09:00", "--clock-speed", "600"
    ):
        wait_for(lambda: (out / "effective.yaml").exists(), what="the first maps")
        # Until enough has changed, not for a fixed time: a loaded machine serves fewer changes a second.
        deadline = time.monotonic() + 30.0
        while time.monotonic() < deadline and not (reads >= 200 and len(seen) >= 4 and len(log_lines(out)) >= 20):
            for name in ("keepout", "effective"):
                try:
                    meta = read_map_yaml(out / f"{name}.yaml")
                    grid = load_map_meta(meta)
                except MapError as exc:
                    failures.append(str(exc))
                    continue
                promised = published_name(grid, name)  # the name these cells are published under
                if Path(meta.image).name != promised:
                    failures.append(f"{meta.image} holds the cells of {promised}")
                seen.add(promised)
                reads += 1
    transitions = len(log_lines(out))
    assert failures == []
    assert reads >= 200 and transitions >= 20 and len(seen) >= 4


def test_a_failing_hook_is_retried_and_logged_and_the_service_stays_up(tmp_path):
    schedule = site_copy(tmp_path)
    out = tmp_path / "out"
    counter = tmp_path / "count"
    hook = write_hook(
        tmp_path / "flaky.py",
        f"""\
        import pathlib, sys
        c = pathlib.Path({str(counter)!r})
        n = int(c.read_text()) if c.exists() else 0
        c.write_text(str(n + 1))
        if n < 2:
            print("robot fleet manager unreachable", file=sys.stderr)
            sys.exit(3)
        """,
    )
    with serving(
        str(schedule),
        "--out",
        str(out),
        "--hook",
        str(hook),
        "--hook-retry",
        "0.1",
        "--clock-start",
        "2026-12-14T09:00",
    ) as proc:
        wait_for(lambda: len(log_lines(out)) >= 3, what="the retries")
        lines = log_lines(out)
        assert [l["hook"]["exit"] for l in lines[:3]] == [3, 3, 0]
        assert [l["reason"] for l in lines[:3]] == ["start", "retry", "retry"]
        assert [l["attempt"] for l in lines[:3]] == [1, 2, 3]
        assert "unreachable" in lines[0]["hook"]["stderr"]
        assert proc.poll() is None
        time.sleep(0.5)
        assert len(log_lines(out)) == 3, "no retries after a success"


def test_a_hook_that_hangs_is_killed_at_its_timeout(tmp_path):
    schedule = site_copy(tmp_path)
    out = tmp_path / "out"
    hook = write_hook(tmp_path / "hang.py", "import time\ntime.sleep(60)\n")
    with serving(
        str(schedule),
        "--out",
        str(out),
        "--hook",
        str(hook),
        "--hook-timeout",
        "0.3",
        "--hook-retry",
        "30",
        "--clock-start",
        "2026-12-14T09:00",
    ) as proc:
        line = wait_for(lambda: log_lines(out), what="the timed-out hook")[0]
        assert line["hook"]["timed_out"] is True and line["hook"]["exit"] is None
        assert line["hook"]["seconds"] < 30, "killed at its timeout, not after its minute of sleep"
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=60) == 0, "ctrl+c stops cleanly"


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@contextlib.contextmanager
def serving_http_at_noon(tmp_path, host: str = "127.0.0.1") -> Iterator[tuple[subprocess.Popen, int, Path]]:
    """The lunch schedule served with ``--http`` on ``host`` from 12:00 on the simulated clock:
    (the process, the port, --out), once the server answers."""
    schedule, out, port = site_copy(tmp_path), tmp_path / "out", _free_port()
    with serving(
        str(schedule), "--out", str(out), "--http", f"{host}:{port}", "--clock-start", "2026-12-14T12:00"
    ) as proc:
        wait_for(lambda: _reachable(f"http://127.0.0.1:{port}/healthz"), what="the http server")
        yield proc, port, out


def test_http_serves_read_only_json(tmp_path):
    with serving_http_at_noon(tmp_path) as (_, port, out):
        base = f"http://127.0.0.1:{port}"

        def get(path: str) -> dict:
            with urllib.request.urlopen(base + path, timeout=30) as response:
                return json.loads(response.read())

        wait_for(lambda: state(out).get("active"), what="state.json (written just after the state is applied)")
        assert get("/healthz")["ok"] is True
        current = get("/state")
        assert current["active"] == ["cafeteria"] and current["at"] == "2026-12-14T11:30:00+09:00"
        assert {k: v for k, v in current.items() if k != "now"} == {
            k: v for k, v in state(out).items() if k != "now"
        }  # the same state; "now" is each one's own moment
        assert current["now"].startswith("2026-12-14T12:0")
        intervals = get("/timeline?hours=24")["intervals"]
        assert intervals[0]["active"] == ["cafeteria"] and intervals[1]["active"] == []
        assert intervals[1]["start"] == "2026-12-14T13:30:00+09:00"
        with pytest.raises(urllib.error.HTTPError) as refused:
            urllib.request.urlopen(urllib.request.Request(base + "/state", data=b"{}", method="POST"), timeout=30)
        assert refused.value.code == 405
        with pytest.raises(urllib.error.HTTPError) as bad:
            get("/timeline?hours=-3")
        assert bad.value.code == 400


def test_http_serves_the_closures_as_a_calendar_to_subscribe_to(tmp_path):
    """``/calendar.ics``: what ``tvo timeline --format ics`` writes, from the service's now; the
    same events keep their tag (a calendar polling with If-None-Match hears "not modified"),
    and an edit the service applies shows in the next answer."""
    from icalendar import Calendar

    with serving_http_at_noon(tmp_path) as (_, port, out):
        base = f"http://127.0.0.1:{port}/calendar.ics"

        def fetch(query: str = "?days=1", tag: str = "") -> tuple[int, dict, bytes]:
            request = urllib.request.Request(base + query, headers={"If-None-Match": tag} if tag else {})
            try:
                with urllib.request.urlopen(request, timeout=30) as response:
                    return response.status, dict(response.headers), response.read()
            except urllib.error.HTTPError as exc:
                return exc.code, dict(exc.headers), exc.read()

        def events(body: bytes) -> list[tuple[str, str, str]]:
            return [
                (str(e["uid"]), e.decoded("dtstart").isoformat(), e.decoded("dtend").isoformat())
                for e in Calendar.from_ical(body).walk("VEVENT")
            ]

        status, headers, body = fetch()
        assert status == 200 and headers["Content-Type"] == "text/calendar; charset=utf-8"
        assert events(body) == [
            ("cafeteria-20261214T023000Z@tvo", "2026-12-14T02:30:00+00:00", "2026-12-14T04:30:00+00:00"),
            ("cafeteria-20261215T023000Z@tvo", "2026-12-15T02:30:00+00:00", "2026-12-15T04:30:00+00:00"),
        ], "from noon for a day: today's lunch (under way) and tomorrow's, as instants"
        assert fetch(tag=headers["ETag"])[0] == 304
        with urllib.request.urlopen(urllib.request.Request(base + "?days=1", method="HEAD"), timeout=30) as head:
            assert head.status == 200 and head.headers["ETag"] == headers["ETag"] and head.read() == b""
            assert head.headers["Content-Length"] == str(len(body)), "HEAD says what GET would send"
        assert len(events(fetch("")[2])) == 32, "31 days by default: from today's lunch to the 31st day's"
        assert fetch("?days=0")[0] == 400 and fetch("?days=lots")[0] == 400

        schedule = tmp_path / "schedules" / "lunch.yaml"
        crowds, closures = schedule.read_text().split("\nclosures:")
        schedule.write_text(crowds + "\nclosures:" + closures.replace("11:30-13:30", "11:00-13:30"))
        wait_for(lambda: fetch(tag=headers["ETag"])[0] == 200, what="the edit in the calendar")
        edited = events(fetch()[2])
        assert edited[1] == ("cafeteria-20261215T020000Z@tvo", "2026-12-15T02:00:00+00:00", "2026-12-15T04:30:00+00:00")


def _reachable(url: str) -> bool:
    try:
        urllib.request.urlopen(url, timeout=1).close()
        return True
    except OSError:
        return False


@pytest.mark.parametrize(
    "case", ["missing", "broken", "out-is-a-file", "hook-missing", "hook-not-executable", "bad-http", "bad-speed"]
)
def test_bad_input_is_one_clean_line_and_exit_2(tmp_path, case):
    schedule = site_copy(tmp_path)
    out = tmp_path / "out"
    args = [str(schedule), "--out", str(out), "--until", "2026-12-14T09:00", "--clock-start", "2026-12-14T08:59"]
    if case == "missing":
        args[0] = str(tmp_path / "nope.yaml")
    elif case == "broken":
        schedule.write_text(schedule.read_text().replace("between:", "betwixt:"))
    elif case == "out-is-a-file":
        out.write_text("x")
    elif case == "hook-missing":
        args += ["--hook", str(tmp_path / "nohook")]
    elif case == "hook-not-executable":
        (tmp_path / "hook.sh").write_text("#!/bin/sh\n")
        args += ["--hook", str(tmp_path / "hook.sh")]
    elif case == "bad-http":
        args += ["--http", "localhost:http"]
    elif case == "bad-speed":
        args += ["--clock-speed", "-2"]
    proc = tvo_process("serve", *args)
    _, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 2, stderr
    assert "Traceback" not in stderr and stderr.strip()
    expected = {
        "missing": "nope.yaml: error: file not found",
        "broken": "lunch.yaml:",
        "out-is-a-file": "--out",
        "hook-missing": "no such file",
        "hook-not-executable": "not executable",
        "bad-http": "--http",
        "bad-speed": "--clock-speed",
    }[case]
    assert expected in stderr


def test_serve_is_in_the_command_list():
    help_text = subprocess.run(
        [sys.executable, "-m", "tvo_tui.launcher", "--help"], capture_output=True, text=True, check=True, cwd=ROOT
    ).stdout
    assert "    serve" in help_text


def test_a_port_in_use_is_refused_before_anything_is_applied(tmp_path):
    schedule = site_copy(tmp_path)
    out = tmp_path / "out"
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        proc = tvo_process("serve", str(schedule), "--out", str(out), "--http", f"127.0.0.1:{port}")
        _, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 2 and "cannot listen" in stderr and "Traceback" not in stderr
    assert log_lines(out) == []


def test_an_output_folder_that_goes_away_is_logged_and_retried(tmp_path):
    schedule = site_copy(tmp_path)
    out = tmp_path / "out"
    settle = ("--edit-settle", "0")  # the edit below is applied at once, while the folder is gone
    said = tmp_path / "stderr.txt"
    with (
        said.open("w") as stderr,
        serving(
            str(schedule),
            "--out",
            str(out),
            "--hook-retry",
            "0.2",
            "--clock-start",
            "2026-12-14T09:00",
            *settle,
            stderr=stderr,
        ) as proc,
    ):
        wait_for(lambda: log_lines(out), what="the start")
        # state.json follows the log line: taking the folder away before it lands races the
        # service's own write (which may make the folder again before the file below).
        wait_for(lambda: state(out).get("pid") == proc.pid, what="the start's state")
        blocked = tmp_path / "blocked"
        out.rename(blocked)
        try:
            out.write_text("not a folder any more")  # the next write fails
        except IsADirectoryError:  # the service made its folder again in between: that one goes too
            shutil.rmtree(out)
            out.write_text("not a folder any more")
        schedule.write_text(schedule.read_text().rstrip() + "\n" + LIFT_REPAIR)
        # Not a fixed wait, which a busy machine may outlast before the edit is even seen: the
        # service says it could not write, and goes on.
        wait_for(lambda: "cannot write the maps" in said.read_text(), what="the failed write said")
        assert proc.poll() is None, "the service stays up"
        out.unlink()
        blocked.rename(out)
        wait_for(
            lambda: any(l["reason"] in ("edit", "retry") and l["active"] == ["lift-repair"] for l in log_lines(out)),
            what="the retry once the folder is back",
        )
        # The log line is written just before state.json: wait for the state too.
        wait_for(
            lambda: state(out).get("error") is None and state(out).get("active") == ["lift-repair"],
            what="the state to say so",
        )


def test_a_folder_taken_away_between_the_maps_and_the_state_is_a_retry_not_an_exit(tmp_path, monkeypatch):
    """The race the real-process test above meets now and then, made certain: the maps land,
    then the folder goes before ``state.json`` and the audit line. The service stays up, says
    so, retries, and writes both once the folder is back."""
    from datetime import datetime, timezone

    from tvo_core.cli.clocks import ScaledClock
    from tvo_core.errors import WriteError
    from tvo_core.serve import service as service_module
    from tvo_core.serve.service import ServeOptions, Service

    schedule = site_copy(tmp_path)
    out = tmp_path / "out"
    real_write = service_module.atomic_write
    taken: list[Path] = []

    def write(path: Path, data: bytes, **kwargs: object) -> None:
        if path.name == "state.json" and not taken:
            away = tmp_path / "away"
            out.rename(away)  # the maps are in; the folder goes now, under the write's feet
            taken.append(away)
            raise WriteError(f"{path}: cannot write it there: No such file or directory")
        real_write(path, data, **kwargs)

    monkeypatch.setattr(service_module, "atomic_write", write)
    said: list[str] = []
    clock = ScaledClock(datetime(2026, 12, 14, 12, tzinfo=timezone.utc), 1.0)
    service = Service(ServeOptions(schedule=schedule, out=out, hook_retry_s=0.01), clock, log=said.append)
    service.start()  # raised WriteError (exit 2 from tvo serve) before
    assert service.error is not None and "cannot write" in service.error and service._retry is not None
    assert any("retrying" in line for line in said)
    shutil.rmtree(out, ignore_errors=True)  # what the failed write's record made meanwhile
    taken[0].rename(out)  # the folder is back
    last = service.last
    assert last is not None
    service.apply(last.at, last.active, last.next_change, "retry", attempt=service._retry[1])
    assert service.error is None and state(out)["error"] is None
    assert any(line["reason"] == "retry" for line in log_lines(out))


def test_a_fifo_swapped_in_for_the_schedule_is_refused_not_waited_on(tmp_path):
    schedule = site_copy(tmp_path)
    out = tmp_path / "out"
    with serving(str(schedule), "--out", str(out), "--clock-start", "2026-12-14T09:00") as proc:
        wait_for(lambda: log_lines(out), what="the start")
        schedule.unlink()
        os.mkfifo(schedule)  # reading this would block for ever
        error = wait_for(lambda: state(out).get("error"), what="the refusal")
        assert "FIFO" in error and proc.poll() is None
        assert state(out)["active"] == [], "the last good schedule stays in force"


ORPHAN_HOOK = """\
import os, subprocess, sys
child = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(600)"], stderr=sys.stderr, start_new_session=True)
with open(os.environ["ORPHANS"], "a") as f:
    f.write(f"{child.pid}\\n")
print("left a child behind, holding my stderr", file=sys.stderr)
"""


def _kill_listed(path: Path) -> None:
    for pid in path.read_text().split() if path.exists() else []:
        try:
            os.kill(int(pid), signal.SIGKILL)
        except ProcessLookupError:
            pass


def test_a_hook_that_leaves_a_child_behind_never_holds_up_the_service(tmp_path):
    """``cmd &`` or ``setsid cmd`` in a hook: the child keeps the hook's stderr open for ten minutes.
    The service waits for the hook alone: each application is logged, exit 0, and the day goes on."""
    schedule = site_copy(tmp_path)
    out, orphans = tmp_path / "out", tmp_path / "orphans"
    hook = write_hook(tmp_path / "orphan.py", ORPHAN_HOOK)
    os.environ["ORPHANS"] = str(orphans)
    try:
        proc = tvo_process(
            "serve", str(schedule), "--out", str(out), "--hook", str(hook), "--hook-timeout", "1",
            "--clock-start", "2026-12-14T11:00", "--clock-speed", "3600", "--until", "2026-12-14T14:00",
        )  # fmt: skip
        _, stderr = proc.communicate(timeout=120)
    finally:
        del os.environ["ORPHANS"]
        _kill_listed(orphans)
    assert proc.returncode == 0, stderr
    lines = log_lines(out)
    assert [l["reason"] for l in lines] == ["start", "schedule", "schedule"]
    assert all(l["hook"]["exit"] == 0 and not l["hook"]["timed_out"] for l in lines)
    assert "left a child behind" in lines[0]["hook"]["stderr"]


def test_sigterm_ends_the_service_while_a_hook_runs(tmp_path):
    schedule = site_copy(tmp_path)
    out, started = tmp_path / "out", tmp_path / "started"
    hook = write_hook(
        tmp_path / "slow.py", f"import pathlib, time\npathlib.Path({str(started)!r}).touch()\ntime.sleep(600)\n"
    )
    with serving(str(schedule), "--out", str(out), "--hook", str(hook), "--hook-timeout", "500",
                 "--clock-start", "2026-12-14T09:00") as proc:  # fmt: skip
        wait_for(started.exists, what="the hook to start")
        proc.send_signal(signal.SIGTERM)
        assert proc.wait(timeout=60) == 0, "stopped without waiting out the hook's 500 s"
        line = log_lines(out)[0]
        assert line["hook"]["stopped"] is True and line["hook"]["timed_out"] is False
        assert "runs again at the next start" in proc.stderr.read()
    leftover = subprocess.run(["pgrep", "-f", str(tmp_path / "slow.py")], capture_output=True, text=True)
    assert leftover.stdout.strip() == "", "the hook's process group was ended"


def test_a_hook_named_by_a_relative_path_is_that_file_not_a_program_on_path(tmp_path):
    schedule = site_copy(tmp_path)
    ran = tmp_path / "ran"
    body = f"import pathlib, sys\npathlib.Path({str(ran)!r}).write_text(sys.argv[0])\n"
    write_hook(tmp_path / "hook.py", body)
    write_hook(tmp_path / "true", body)  # ./true, not /usr/bin/true
    for given in ("./hook.py", "true"):
        ran.unlink(missing_ok=True)
        out = tmp_path / f"out-{given.strip('./')}"
        proc = tvo_process(
            "serve", str(schedule), "--out", str(out), "--hook", given,
            "--clock-start", "2026-12-14T09:00", "--until", "2026-12-14T09:00:01", *QUICKLY, cwd=tmp_path,
        )  # fmt: skip
        _, stderr = proc.communicate(timeout=120)
        assert proc.returncode == 0, stderr
        assert log_lines(out)[0]["hook"]["exit"] == 0 and ran.exists(), given


def test_a_hook_that_floods_its_stderr_costs_neither_memory_nor_disk(tmp_path):
    schedule = site_copy(tmp_path)
    out = tmp_path / "out"
    started = tmp_path / "started"
    hook = write_hook(
        tmp_path / "flood.py",
        f"import pathlib, sys\npathlib.Path({str(started)!r}).touch()\nwhile True:\n    sys.stderr.write('x' * 65536)\n",
    )
    # Killed after 6 s: time for a starved machine to start the hook (it once wrote nothing in 3).
    with serving(str(schedule), "--out", str(out), "--hook", str(hook), "--hook-timeout", "6",
                 "--hook-retry", "300", "--clock-start", "2026-12-14T09:00") as proc:  # fmt: skip
        line = wait_for(lambda: log_lines(out), what="the flooding hook's end")[0]
        assert started.exists(), "the hook never started within its timeout"
        assert line["hook"]["timed_out"] and 0 < len(line["hook"]["stderr"]) <= 2000
        rss_kb = int(
            next(l for l in Path(f"/proc/{proc.pid}/status").read_text().splitlines() if l.startswith("VmHWM")).split()[
                1
            ]
        )
        assert rss_kb < 400_000, f"the service peaked at {rss_kb} kB"
        assert proc.poll() is None


def test_the_retry_backoff_never_overflows():
    from tvo_core.serve.service import MAX_BACKOFF_S, Service

    class Options:
        hook_retry_s = 5e-324

    service = Service.__new__(Service)
    service.options = Options()  # type: ignore[assignment]
    assert Service._backoff(service, 2_000) <= MAX_BACKOFF_S
    Options.hook_retry_s = 2.0
    assert Service._backoff(service, 1) == 2.0 and Service._backoff(service, 5_000) == MAX_BACKOFF_S


@pytest.mark.parametrize(
    ("flag", "value"), [("--clock-speed", "1e12"), ("--hook-timeout", "1e300"), ("--hook-retry", "5e-324")]
)
def test_numbers_that_would_overflow_the_waiting_are_refused_with_their_range(tmp_path, flag, value):
    schedule = site_copy(tmp_path)
    proc = tvo_process("serve", str(schedule), "--out", str(tmp_path / "out"), flag, value)
    _, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 2 and flag in stderr and "Traceback" not in stderr


METRE_POLYGON = """\
  - id: lobby
    polygon: [["5m", "5m"], ["8m", "5m"], ["8m", "8m"], ["5m", "8m"]]   # corners in metres
    windows:
      - always: true
"""


def test_a_schedule_with_corners_in_metres_starts_and_its_timeline_reads(tmp_path):
    """The map is loaded before the schedule is checked, so metres can be turned into cells."""
    schedule = site_copy(tmp_path)
    schedule.write_text(schedule.read_text().rstrip() + "\n" + METRE_POLYGON)
    out = tmp_path / "out"
    proc = tvo_process(
        "serve",
        str(schedule),
        "--out",
        str(out),
        "--clock-start",
        "2026-12-14T09:00",
        "--until",
        "2026-12-14T09:00:01",
        *QUICKLY,
    )
    _, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 0, stderr
    assert log_lines(out)[0]["active"] == ["lobby"]
    timeline = subprocess.run(
        [sys.executable, "-m", "tvo_tui.launcher", "timeline", str(schedule), "--from", "2026-12-14T09:00", "--json"],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert timeline.returncode == 0, timeline.stderr
    assert json.loads(timeline.stdout)["intervals"][0]["active"] == ["lobby"]


@pytest.mark.parametrize(
    ("content", "said"),
    [
        ("version: 1\nclosures: [\n", "YAML does not parse"),
        ("- just\n- a list\n", "not a tvo schedule"),
        ("", "not a tvo schedule"),
        ("version: 1\ntimezone: UTC\n\tclosures: []\n", "YAML does not parse"),
    ],
)
def test_a_broken_edit_is_refused_with_what_is_wrong_not_a_missing_map(tmp_path, content, said):
    schedule = site_copy(tmp_path)
    out = tmp_path / "out"
    with serving(str(schedule), "--out", str(out), "--clock-start", "2026-12-14T09:00") as proc:
        wait_for(lambda: state(out).get("pid") == proc.pid, what="the start")
        schedule.write_text(content)
        error = wait_for(lambda: state(out).get("error"), what="the refusal")
        assert said in error and "names no map" not in error, error
        assert proc.poll() is None


def _plain_site(tmp_path: Path, shape: tuple[int, int], resolution: float) -> Path:
    save_map(OccupancyGrid(np.zeros(shape, np.int8), resolution), tmp_path / "site")
    schedule = tmp_path / "site.schedule.yaml"
    if not schedule.exists():
        schedule.write_text("version: 1\ntimezone: UTC\nmap: site.yaml\nclosures: []\n")
    return schedule


def test_a_map_rewritten_in_place_is_read_again_at_the_next_edit(tmp_path):
    schedule = _plain_site(tmp_path, (120, 160), 0.05)
    out = tmp_path / "out"
    with serving(str(schedule), "--out", str(out), "--clock-start", "2026-12-14T09:00") as proc:
        wait_for(lambda: state(out).get("pid") == proc.pid, what="the start")
        _plain_site(tmp_path, (150, 200), 0.025)  # the same file name, another map
        schedule.write_text(schedule.read_text() + "# an edit\n")
        wait_for(lambda: [l for l in log_lines(out) if l["reason"] == "edit"], what="the edit")
        mask = load_map(out / "keepout.yaml")
        assert mask.shape == (150, 200) and mask.resolution == 0.025
        assert proc.poll() is None


def test_a_restart_on_a_map_of_another_shape_names_an_image_of_that_shape(tmp_path):
    """Nothing active on either map: the cells are all unknown, but the images differ in size."""
    schedule = _plain_site(tmp_path, (120, 160), 0.05)
    out = tmp_path / "out"
    until = ("--clock-start", "2026-12-14T09:00", "--until", "2026-12-14T09:00:01", *QUICKLY)
    for shape in ((120, 160), (160, 120)):
        _plain_site(tmp_path, shape, 0.05)
        proc = tvo_process("serve", str(schedule), "--out", str(out), *until)
        _, stderr = proc.communicate(timeout=120)
        assert proc.returncode == 0, stderr
        assert load_map(out / "keepout.yaml").shape == shape


ALWAYS = """\
version: 1
timezone: Europe/Berlin
map: site.yaml
closures:
  - id: ward
    rect: [10, 10, 40, 30]
    windows:
      - always: true
"""


def test_a_state_older_than_any_look_back_is_resumed_not_applied_again(tmp_path):
    schedule = _plain_site(tmp_path, (60, 80), 0.05)
    schedule.write_text(ALWAYS)
    out = tmp_path / "out"
    runs = []
    for start in ("2026-12-14T09:00", "2026-12-20T09:00"):  # a restart a week later: the same state
        proc = tvo_process(
            "serve", str(schedule), "--out", str(out), "--clock-start", start, "--until", start + ":01", *QUICKLY
        )
        _, stderr = proc.communicate(timeout=120)
        assert proc.returncode == 0, stderr
        runs.append(stderr)
    assert [l["reason"] for l in log_lines(out)] == ["start"], "one application, not one per restart"
    assert "resumed" in runs[1] and "+01:00" in runs[1], "said in the schedule's zone"


@pytest.mark.parametrize(("state_text", "log_text"), [("[]", None), ("null", None), (None, "[]\n"), ('"x"', "7\n")])
def test_a_state_file_of_the_wrong_shape_is_applied_afresh(tmp_path, state_text, log_text):
    schedule = site_copy(tmp_path)
    out = tmp_path / "out"
    start = ("--clock-start", "2026-12-14T09:00", "--until", "2026-12-14T09:00:01", *QUICKLY)
    proc = tvo_process("serve", str(schedule), "--out", str(out), *start)
    assert proc.communicate(timeout=120) and proc.returncode == 0
    if state_text is not None:
        (out / "state.json").write_text(state_text)
    if log_text is not None:
        (out / "applied.jsonl").write_text(log_text)
    proc = tvo_process("serve", str(schedule), "--out", str(out), *start)
    _, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 0 and "Traceback" not in stderr, stderr
    assert log_lines(out)[-1]["reason"] == "restart" and state(out)["active"] == []


def test_until_before_the_clock_start_is_refused(tmp_path):
    schedule = site_copy(tmp_path)
    proc = tvo_process("serve", str(schedule), "--out", str(tmp_path / "out"),
                       "--clock-start", "2026-12-14T09:00", "--until", "2026-12-14T08:00")  # fmt: skip
    _, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 2 and "--until" in stderr and "not after" in stderr
    assert not (tmp_path / "out" / "applied.jsonl").exists(), "nothing applied"


def test_clients_that_hang_up_early_leave_no_traceback_and_a_public_address_is_said(tmp_path):
    with serving_http_at_noon(tmp_path, "0.0.0.0") as (proc, port, _):
        base = f"http://127.0.0.1:{port}"
        for _ in range(20):  # ask for a day's timeline, then hang up at once (a reset)
            with socket.create_connection(("127.0.0.1", port)) as conn:
                conn.sendall(b"GET /timeline?hours=24 HTTP/1.1\r\nHost: x\r\n\r\n")
                conn.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))
        wait_for(lambda: _reachable(base + "/healthz"), what="the server, still answering")
        os.killpg(proc.pid, signal.SIGTERM)
        _, stderr = proc.communicate(timeout=60)
    assert "Traceback" not in stderr and "BrokenPipe" not in stderr
    assert "anyone who can reach it" in stderr


def test_a_schedule_written_in_two_chunks_is_applied_once_whole(tmp_path):
    """An editor rewrites the file in two chunks, the first a valid schedule by itself (it ends
    before the lift repair). Applied at once, the robots would be told the lift is open until the
    second chunk comes; the service waits until the file has stayed the same for --edit-settle."""
    schedule = site_copy(tmp_path)
    out = tmp_path / "out"
    before = schedule.read_text().rstrip() + "\n" + LIFT_REPAIR
    schedule.write_text(before)
    after = before + LIFT_REPAIR.replace("lift-repair", "spill").replace("[10, 10, 40, 30]", "[50, 10, 60, 30]")
    cut = after.index("  - id: lift-repair")
    settle = 6.0
    with serving(str(schedule), "--out", str(out), "--clock-start", "2026-12-14T12:00", "--edit-settle", str(settle)):
        wait_for(lambda: log_lines(out), what="the start")
        assert log_lines(out)[-1]["active"] == ["cafeteria", "lift-repair"]
        with schedule.open("w") as f:  # in place, as an editor writing in chunks does
            f.write(after[:cut])
            f.flush()
            wait_for(lambda: state(out).get("edit_settling"), what="the first chunk seen")
            written = time.monotonic()
            f.write(after[cut:])
        gap = time.monotonic() - written
        edit = wait_for(lambda: [l for l in log_lines(out) if l["reason"] == "edit"], what="the edit")
        if gap >= settle:  # the machine stalled longer than the settle time between two writes
            pytest.skip(f"the two chunks were {gap:.1f} s apart, longer than --edit-settle {settle}")
        assert [l["active"] for l in edit] == [["cafeteria", "lift-repair", "spill"]], "no half file applied"
        assert not state(out)["edit_settling"]


def test_healthz_fails_while_the_hook_keeps_failing_and_says_why(tmp_path):
    schedule = site_copy(tmp_path)
    out = tmp_path / "out"
    port = _free_port()
    fixed = tmp_path / "fleet-is-back"
    hook = write_hook(
        tmp_path / "fleet.py",
        f"""\
        import pathlib, sys
        if not pathlib.Path({str(fixed)!r}).exists():
            print("fleet manager unreachable", file=sys.stderr)
            sys.exit(4)
        """,
    )
    args = ["--out", str(out), "--hook", str(hook), "--hook-retry", "0.05", "--http", f"127.0.0.1:{port}"]
    with serving(str(schedule), *args, "--clock-start", "2026-12-14T12:00"):
        base = f"http://127.0.0.1:{port}"
        wait_for(lambda: _reachable(base + "/state"), what="the http server")
        wait_for(lambda: len(log_lines(out)) >= 3, what="three failed attempts")

        def health() -> tuple[int, dict]:
            try:
                with urllib.request.urlopen(base + "/healthz", timeout=30) as response:
                    return response.status, json.loads(response.read())
            except urllib.error.HTTPError as refused:
                return refused.code, json.loads(refused.read())

        status, said = wait_for(lambda: (lambda h: h if h[0] == 503 else None)(health()), what="a failing /healthz")
        assert said["ok"] is False and any("the hook has failed" in w and "exited 4" in w for w in said["why"])
        fixed.touch()
        wait_for(lambda: health()[0] == 200, what="/healthz healthy again once the hook succeeds")
        wait_for(lambda: log_lines(out)[-1]["hook"]["exit"] == 0, what="the success written down")
        lines = log_lines(out)
        assert len({l["seq"] for l in lines}) == 1, "retries of one application keep its TVO_SEQ"
        assert lines[-1]["hook"]["exit"] == 0 and lines[-1]["applied_at"].startswith("2026-12-14T12:0")


def test_hooks_get_a_growing_seq_and_the_log_rotates_and_says_what_passed_unapplied(tmp_path):
    schedule = site_copy(tmp_path)
    out = tmp_path / "out"
    seen = tmp_path / "seen.txt"
    hook = write_hook(
        tmp_path / "seq.py",
        f"""\
        import os, time
        with open({str(seen)!r}, "a") as f:
            f.write(os.environ["TVO_SEQ"] + " " + os.environ["TVO_AT"] + "\\n")
        if os.environ["TVO_AT"].startswith("2026-12-15T11:30"):
            time.sleep(2)  # a slow hook: over a day passes (72000x) while it runs
        """,
    )
    common = ["--out", str(out), "--hook", str(hook), "--log-max-bytes", "1024", "--clock-speed", "72000"]
    with serving(str(schedule), *common, "--clock-start", "2026-12-14T09:00", "--until", "2026-12-20T00:00") as proc:
        assert proc.wait(timeout=600) == 0, proc.stderr.read() if proc.stderr else ""
    numbers = [int(line.split()[0]) for line in seen.read_text().splitlines()]
    assert numbers == list(range(1, len(numbers) + 1)), "TVO_SEQ grows by one with every application"
    rotated = sorted(out.glob("applied.jsonl.*"))
    assert 1 <= len(rotated) <= 5 and all(p.stat().st_size < 2048 for p in [out / "applied.jsonl", *rotated])
    everything = [
        json.loads(l) for p in [*reversed(rotated), out / "applied.jsonl"] for l in p.read_text().splitlines()
    ]
    merged = [l for l in everything if l["reason"] == "merged"]
    assert merged, "a state that passed while the slow hook ran is written down"
    assert all(l["applied_at"] is None and l["until"] > l["at"] for l in merged)
    # A restart carries the numbering on from the log, across its rotation.
    with serving(str(schedule), *common, "--clock-start", "2026-12-18T12:00", "--until", "2026-12-18T12:10") as proc:
        assert proc.wait(timeout=600) == 0
    assert int(seen.read_text().splitlines()[-1].split()[0]) == numbers[-1] + 1


class _SettableClock:
    """The wall clock as an operator (or NTP) may set it: real elapsed time from a settable
    reading, waiting a tick at a time as the wall clock waits its nap."""

    speed = 1.0

    def __init__(self, start) -> None:
        self.set(start)

    def set(self, reading) -> None:
        self._reading, self._since = reading, time.monotonic()

    def now(self):
        from datetime import timedelta

        return self._reading + timedelta(seconds=time.monotonic() - self._since)

    def wait(self, until, wake, timeout_s=None) -> None:
        wake.wait(min(0.05, timeout_s) if timeout_s is not None else 0.05)


@pytest.mark.parametrize("to_hour, closed", [(9, []), (12, ["cafeteria"])])
def test_a_clock_set_back_or_forward_applies_the_state_at_the_new_time(tmp_path, to_hour, closed):
    import threading
    from datetime import datetime

    from tvo_core.schedules.timeparse import zone
    from tvo_core.serve.service import ServeOptions, Service

    tokyo = zone("Asia/Tokyo")
    schedule = site_copy(tmp_path)
    out = tmp_path / "out"
    start = (11, 35) if to_hour == 9 else (10, 0)
    clock = _SettableClock(datetime(2026, 12, 14, *start, tzinfo=tokyo))
    said: list[str] = []
    service = Service(ServeOptions(schedule=schedule, out=out), clock, log=said.append)
    runner = threading.Thread(target=service.run, daemon=True)
    runner.start()
    try:
        wait_for(lambda: service.last is not None, what="the start")
        assert list(service.last.active) == (["cafeteria"] if to_hour == 9 else [])
        clock.set(datetime(2026, 12, 14, to_hour, 0, tzinfo=tokyo))
        applied = wait_for(lambda: service.last if service.last.reason == "clock" else None, what="the jump noticed")
        assert list(applied.active) == closed
        assert any("the clock jumped" in line for line in said)
        wait_for(lambda: log_lines(out)[-1]["reason"] == "clock", what="the jump written down")
    finally:
        service.stop()
        runner.join(timeout=60)


def test_a_simulated_clock_runs_on_elapsed_time_across_a_dst_night():
    """--clock-start on the autumn night in Berlin: an hour of simulated time is an hour,
    the repeated hour included (an aware start plus a timedelta was wall-clock arithmetic)."""
    from datetime import datetime, timedelta

    from tvo_core.cli.clocks import ScaledClock
    from tvo_core.schedules.timeparse import zone

    berlin = zone("Europe/Berlin")
    clock = ScaledClock(datetime(2026, 10, 25, 1, 40, tzinfo=berlin), 1.0)
    clock._t0 -= 3600  # an hour of real time has passed
    elapsed = clock.now() - datetime(2026, 10, 25, 1, 40, tzinfo=berlin)
    assert abs(elapsed - timedelta(hours=1)).total_seconds() < 5
    assert clock.now().astimezone(berlin).strftime("%H:%M%z").startswith("02:4")


def test_idle_clients_hold_no_thread_each_and_are_let_go(tmp_path):
    with serving_http_at_noon(tmp_path) as (proc, port, _):
        base = f"http://127.0.0.1:{port}"

        def threads() -> int:
            return len(os.listdir(f"/proc/{proc.pid}/task"))

        from tvo_core.serve.http import HTTP_THREADS

        # More idle sockets than threads could hold, one each: 24 of them, let go 8 at a time.
        idle = [socket.create_connection(("127.0.0.1", port), timeout=60) for _ in range(24)]
        most, stop = 0, time.monotonic() + 120  # the limit only stops a broken build from hanging
        try:
            for sock in idle:  # each is let go after the client timeout, not held forever
                sock.settimeout(0.05)
                while True:  # the threads counted all the while they are being let go
                    assert time.monotonic() < stop, f"idle sockets held ({most} threads)"
                    most = max(most, threads())
                    try:
                        assert sock.recv(1) == b""
                        break
                    except TimeoutError:
                        continue
            assert most <= 8 + HTTP_THREADS < len(idle), f"{most} threads for {len(idle)} idle sockets"
        finally:
            for sock in idle:
                sock.close()
        with urllib.request.urlopen(base + "/state", timeout=60) as response:
            assert json.loads(response.read())["active"] == ["cafeteria"]


def test_a_schedule_swapped_for_a_link_to_a_private_file_is_not_quoted_into_the_state(tmp_path):
    schedule = site_copy(tmp_path)
    out = tmp_path / "out"
    secret = tmp_path / "secret.yaml"
    secret.write_text("version: 1\ntimezone: UTC\nclosures: []\ndb_password: hunter2\n")
    secret.chmod(0o600)
    with serving(str(schedule), "--out", str(out), "--clock-start", "2026-12-14T12:00", "--edit-settle", "0") as proc:
        wait_for(lambda: log_lines(out), what="the start")
        link = schedule.with_name("link.yaml")
        link.symlink_to(secret)
        link.replace(schedule)  # the schedule is now a link to a file only its owner may read
        error = wait_for(lambda: state(out).get("error"), what="the refusal")
        text = (out / "state.json").read_text()
        assert "hunter2" not in text and "db_password" not in text and "not readable by all" in error
        assert state(out)["active"] == ["cafeteria"], "the last good schedule stays in force"
        proc.send_signal(signal.SIGTERM)
        _, stderr = proc.communicate(timeout=60)
    assert "db_password" in stderr, "the whole reason is in the service's own log"


def test_an_edit_no_watcher_reported_is_still_applied(tmp_path):
    """The watcher's inotify watch is set up in its own thread: an edit made before it is in place
    (or one it missed) is found by the service's own look at the file on every wake-up."""
    import threading
    from datetime import datetime

    from tvo_core.schedules.timeparse import zone
    from tvo_core.serve.service import ServeOptions, Service

    schedule = site_copy(tmp_path)
    out = tmp_path / "out"
    clock = _SettableClock(datetime(2026, 12, 14, 9, 0, tzinfo=zone("Asia/Tokyo")))
    service = Service(ServeOptions(schedule=schedule, out=out, edit_settle_s=0.0), clock)  # no Watcher at all
    runner = threading.Thread(target=service.run, daemon=True)
    runner.start()
    try:
        wait_for(lambda: service.last is not None, what="the start")
        schedule.write_text(schedule.read_text().rstrip() + "\n" + LIFT_REPAIR)
        applied = wait_for(lambda: service.last if service.last.reason == "edit" else None, what="the edit")
        assert list(applied.active) == ["lift-repair"]
    finally:
        service.stop()
        runner.join(timeout=60)

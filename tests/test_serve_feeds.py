"""``tvo serve`` following calendars as a real process: a feed served by a local HTTP server that
answers 304, changes, fails and turns to garbage while the service runs (the last good copy stays
in force, the change is applied once the feed is good), a restart with the feed gone, and an
.ics file beside the schedule edited in place.

Every loop is bounded; every process and server is stopped at the end whatever happens.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import signal
import threading
import urllib.error
import urllib.request
from collections.abc import Iterator
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path

from .console_helpers import site_copy
from .helpers import run_tvo
from .test_calendar_in import ics
from .test_serve import _free_port, log_lines, serving, state, wait_for

ROTA = """\
    UID:rota@site
    SUMMARY:Floor cleaning
    DTSTART;TZID=Europe/Berlin:20261221T060000
    DTEND;TZID=Europe/Berlin:20261221T070000
    RRULE:FREQ=DAILY
"""
V1 = ics(ROTA)
V2 = ics(ROTA.replace("T060000", "T080000").replace("T070000", "T090000"))  # moved to 08:00: not at 06:30

SCHEDULE = """\
version: 1
timezone: Europe/Berlin
map: ../maps/building.yaml
closures:
  - id: mop
    rect: [480, 60, 520, 100]
    windows:
      - ical: {source}
        match: cleaning
"""


MODIFIED = "Mon, 21 Dec 2026 05:00:00 GMT"


class Feed:
    """A calendar server whose answer the test sets: a body with its ETag, 304 on a match, or a failure."""

    def __init__(self) -> None:
        self.body, self.mode = V1, "ok"
        self.conditional: list[tuple[str, str | None]] = []  # If-None-Match and If-Modified-Since asked
        self.lock = threading.Lock()
        feed = self

        class Handler(BaseHTTPRequestHandler):
            def do_GET(self) -> None:  # noqa: N802
                with feed.lock:
                    body, mode = feed.body, feed.mode
                tag = '"' + hashlib.sha256(body).hexdigest()[:12] + '"'
                asked = self.headers.get("If-None-Match")
                if asked:
                    with feed.lock:
                        feed.conditional.append((asked, self.headers.get("If-Modified-Since")))
                if mode == "fail":
                    self.send_response(500)
                    self.end_headers()
                    return
                if mode == "ok" and asked == tag:
                    self.send_response(304)
                    self.end_headers()
                    return
                data = b"this is not a calendar\r\n" if mode == "garbage" else body
                self.send_response(200)
                self.send_header("Content-Type", "text/calendar")
                self.send_header("ETag", tag)
                self.send_header("Last-Modified", MODIFIED)
                self.send_header("Content-Length", str(len(data)))
                self.end_headers()
                self.wfile.write(data)

            def log_message(self, *_: object) -> None:
                pass

        self.server = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.url = f"http://127.0.0.1:{self.server.server_address[1]}/cleaning.ics"

    def set(self, *, body: bytes | None = None, mode: str | None = None) -> None:
        with self.lock:
            self.body = body if body is not None else self.body
            self.mode = mode or self.mode


@contextlib.contextmanager
def feed_server() -> Iterator[Feed]:
    feed = Feed()
    thread = threading.Thread(target=feed.server.serve_forever, daemon=True)
    thread.start()
    try:
        yield feed
    finally:
        feed.server.shutdown()
        feed.server.server_close()


def _healthz(port: int) -> tuple[int, dict]:
    try:
        with urllib.request.urlopen(f"http://127.0.0.1:{port}/healthz", timeout=10) as response:
            return response.status, json.loads(response.read())
    except urllib.error.HTTPError as exc:
        return exc.code, json.loads(exc.read())
    except OSError:
        return 0, {}


def _feed_state(out: Path) -> dict:
    feeds = state(out).get("feeds") or [{}]
    return feeds[0]


def test_a_feed_that_changes_fails_and_breaks_keeps_its_last_good_copy_in_force(tmp_path):
    schedule = site_copy(tmp_path).with_name("cleaning.yaml")
    out, port = tmp_path / "out", _free_port()
    with feed_server() as feed:
        schedule.write_text(SCHEDULE.format(source=feed.url))
        args = (str(schedule), "--out", str(out), "--http", f"127.0.0.1:{port}", "--feed-interval", "0.2")
        with serving(*args, "--clock-start", "2026-12-21T06:30") as proc:
            wait_for(lambda: log_lines(out), what="the start")
            assert log_lines(out)[0]["active"] == ["mop"]  # 06:00-07:00 from the feed
            wait_for(lambda: _feed_state(out).get("copy_sha256") == hashlib.sha256(V1).hexdigest(), what="the copy")
            # Unchanged: read again with If-None-Match and answered 304, nothing applied again.
            wait_for(lambda: len(feed.conditional) >= 2, what="conditional reads")
            assert feed.conditional[0] == ('"' + hashlib.sha256(V1).hexdigest()[:12] + '"', MODIFIED)
            assert _feed_state(out)["error"] is None and len(log_lines(out)) == 1

            feed.set(mode="fail")  # the feed fails: the copy stays in force; after 3 reads /healthz says so
            wait_for(lambda: "HTTP 500" in (_feed_state(out).get("error") or ""), what="the failure")
            assert "the last good copy stays in force" in _feed_state(out)["error"]
            code, health = wait_for(lambda: (h := _healthz(port))[0] == 503 and h, what="unhealthy")
            assert any("calendar feed" in why and "failed" in why for why in health["why"]), health
            assert state(out)["active"] == ["mop"] and len(log_lines(out)) == 1

            feed.set(mode="garbage")  # garbage with a 200: refused as a copy, said, nothing applied
            wait_for(lambda: "does not parse" in (_feed_state(out).get("error") or ""), what="the garbage")
            kept = list((out / "feeds").glob("*.ics"))
            assert len(kept) == 1 and kept[0].read_bytes() == V1
            assert state(out)["active"] == ["mop"] and len(log_lines(out)) == 1

            feed.set(body=V2, mode="ok")  # good again, and changed: applied once
            applied = wait_for(lambda: [l for l in log_lines(out) if l["reason"] == "calendar"], what="the change")
            assert applied[0]["active"] == []
            wait_for(lambda: _healthz(port)[0] == 200, what="healthy again")
            assert _feed_state(out)["error"] is None and kept[0].read_bytes() == V2
            assert len([l for l in log_lines(out) if l["reason"] == "calendar"]) == 1
            proc.send_signal(signal.SIGTERM)
            assert proc.wait(timeout=60) == 0

    # The feed is gone for good: a restart applies the last good copy and says the feed fails.
    with serving(
        str(schedule), "--out", str(out), "--feed-interval", "0.2", "--clock-start", "2026-12-21T08:30"
    ) as proc:
        wait_for(lambda: "cannot fetch" in (_feed_state(out).get("error") or ""), what="the failure said")
        assert state(out)["active"] == ["mop"] and state(out)["error"] is None  # 08:00-09:00 from the copy
        assert proc.poll() is None


def test_a_feed_that_cannot_be_read_and_was_never_kept_is_one_clean_line_and_exit_2(tmp_path):
    schedule = site_copy(tmp_path).with_name("cleaning.yaml")
    url = f"http://127.0.0.1:{_free_port()}/cleaning.ics"  # nobody listens
    schedule.write_text(SCHEDULE.format(source=url))
    result = run_tvo("serve", str(schedule), "--out", str(tmp_path / "out"), "--clock-start", "2026-12-21T06:30")
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert f"cleaning.yaml:8: error: calendar feed {url}: cannot fetch it: Connection refused" in result.stderr


def test_an_ics_file_beside_the_schedule_edited_in_place_is_applied_and_a_broken_one_refused(tmp_path):
    schedule = site_copy(tmp_path).with_name("cleaning.yaml")
    calendar = schedule.with_name("cleaning.ics")
    calendar.write_bytes(V1)
    schedule.write_text(SCHEDULE.format(source="cleaning.ics"))
    out = tmp_path / "out"
    with serving(str(schedule), "--out", str(out), "--edit-settle", "0.2", "--clock-start", "2026-12-21T06:30") as proc:
        wait_for(lambda: log_lines(out), what="the start")
        assert log_lines(out)[0]["active"] == ["mop"]
        calendar.write_bytes(b"BEGIN:VCALENDAR\r\ngarbage\r\n")  # a broken edit: refused, the last good in force
        error = wait_for(lambda: state(out).get("error"), what="the refusal")
        assert "calendar cleaning.ics: does not parse as iCalendar" in error and state(out)["active"] == ["mop"]
        calendar.write_bytes(V2)
        applied = wait_for(lambda: [l for l in log_lines(out) if l["reason"] == "calendar"], what="the edit")
        assert applied[0]["active"] == [] and state(out)["error"] is None
        assert state(out)["schedule"]["calendars"] == [
            {"source": str(calendar), "sha256": hashlib.sha256(V2).hexdigest()}
        ]
        assert proc.poll() is None

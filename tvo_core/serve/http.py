"""The service's read-only answers over HTTP: ``/state``, ``/healthz``, ``/timeline`` (JSON) and
``/calendar.ics`` (the closures in force as an iCalendar feed, for staff calendars to subscribe to)."""

from __future__ import annotations

import hashlib
import json
import math
import sys
import threading
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from datetime import timedelta
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any, TypeVar
from urllib.parse import parse_qs, urlparse

from ..errors import UsageError
from ..schedules.calendar_out import closures_calendar
from ..schedules.timeline import timeline
from ..schedules.timeparse import iso
from .service import Service

Answer = TypeVar("Answer")

#: The longest ``/timeline?hours=`` answered: a month.
MAX_TIMELINE_HOURS = 24 * 31
#: The days ``/calendar.ics?days=`` spans by default (a calendar polls it daily or so), and at most.
CALENDAR_DAYS = 31
MAX_CALENDAR_DAYS = 366
#: Requests answered at once; more wait in the listen backlog (``BACKLOG``) instead of each
#: holding a thread of its own.
HTTP_THREADS = 8
BACKLOG = 128
#: A client gets this long (seconds) to send its request and read the answer: an idle or slow
#: connection cannot hold a worker for long.
CLIENT_TIMEOUT_S = 2.0
#: Timelines answered are kept for the schedule version and the minute they were asked in.
TIMELINE_CACHE = 32


def body_of(payload: Any) -> bytes:
    return json.dumps(payload, indent=2).encode("utf-8") + b"\n"


def serve_http(service: Service, address: tuple[str, int]) -> ThreadingHTTPServer:
    cache: dict[tuple[str, float, str], Any] = {}
    cache_lock = threading.Lock()

    def remembered(key: tuple[str, float, str], make: Callable[[], Answer]) -> Answer:
        """``make()``, worked out once per key (schedule version, span, minute asked in)."""
        with cache_lock:
            found = cache.get(key)
        if found is None:
            found = make()
            with cache_lock:
                if len(cache) >= TIMELINE_CACHE:
                    cache.clear()
                cache[key] = found
        return found

    def calendar_body(days: float) -> tuple[bytes, str]:
        """The closures as they apply from now for ``days``, as an iCalendar file (its UIDs stay
        from one answer to the next, so a subscribed calendar updates rather than doubles), and
        its ETag: the same events give the same tag, whatever minute made them (DTSTAMP)."""
        loaded = service.loaded
        tz, start = loaded.schedule.tz, service.clock.now().replace(second=0, microsecond=0)
        name = str(service.options.schedule)

        def make() -> tuple[bytes, str]:
            body = closures_calendar(loaded.schedule.closures, start, start + timedelta(days=days), tz, name, start)
            return body, '"' + hashlib.sha256(_without_stamps(body)).hexdigest()[:32] + '"'

        return remembered(("ics:" + loaded.sha256, days, start.isoformat()), make)

    def timeline_body(hours: float) -> bytes:
        """The timeline from now for ``hours``, worked out once per schedule version and minute."""
        loaded = service.loaded
        tz, start = loaded.schedule.tz, service.clock.now().replace(second=0, microsecond=0)

        def make() -> bytes:
            segments = timeline(loaded.schedule.closures, start, start + timedelta(hours=hours), tz)
            intervals = [{"start": iso(s.start, tz), "end": iso(s.end, tz), "active": list(s.active)} for s in segments]
            return body_of({"intervals": intervals})

        return remembered((loaded.sha256, hours, start.isoformat()), make)

    class Handler(BaseHTTPRequestHandler):
        timeout = CLIENT_TIMEOUT_S
        # The answer leaves in one segment, headers and body together, at once: written as two
        # unbuffered sends, Nagle's algorithm held the second back for the client's delayed ACK.
        disable_nagle_algorithm = True
        wbufsize = 1 << 16
        head = False  # a HEAD request: the headers a GET would get (its length and tag), no body

        def _send(self, status: int, payload: Any) -> None:
            self._send_body(status, body_of(payload))

        def _send_body(self, status: int, body: bytes, kind: str = "application/json", tag: str = "") -> None:
            try:
                self.send_response(status)
                self.send_header("Content-Type", kind)
                self.send_header("Content-Length", str(len(body)))
                if tag:
                    self.send_header("ETag", tag)
                self.end_headers()
                if not self.head:
                    self.wfile.write(body)
                self.wfile.flush()
            except ConnectionError:
                pass  # the client went away before reading its answer: nothing to say to anyone

        def do_GET(self) -> None:  # noqa: N802 - http.server's name
            url = urlparse(self.path)
            if url.path == "/state":
                self._send(200, service.state())
            elif url.path == "/healthz":
                ok, why = service.health()
                self._send(200 if ok else 503, {"ok": ok, "why": why, "error": service.state()["error"]})
            elif url.path == "/timeline":
                self._timeline(parse_qs(url.query))
            elif url.path == "/calendar.ics":
                self._calendar(parse_qs(url.query))
            else:
                self._send(404, {"error": "not found: try /state, /healthz, /timeline?hours=24 or /calendar.ics"})

        def do_HEAD(self) -> None:  # noqa: N802 - as do_GET; probes and calendars ask this way
            self.head = True
            self.do_GET()

        def _calendar(self, query: dict[str, list[str]]) -> None:
            try:
                days = float(query.get("days", [str(CALENDAR_DAYS)])[0])
            except ValueError:
                days = math.nan
            if not (0 < days <= MAX_CALENDAR_DAYS):
                self._send(400, {"error": f"days must be a number above 0 and at most {MAX_CALENDAR_DAYS}"})
                return
            body, tag = calendar_body(days)
            # A calendar polling with If-None-Match is told "not modified" until a closure, a
            # window or the span's end changes what it holds.
            if tag in (self.headers.get("If-None-Match") or ""):
                self._send_body(304, b"", "text/calendar; charset=utf-8", tag)
                return
            self._send_body(200, body, "text/calendar; charset=utf-8", tag)

        def _timeline(self, query: dict[str, list[str]]) -> None:
            try:
                hours = float(query.get("hours", ["24"])[0])
            except ValueError:
                hours = math.nan
            if not (0 < hours <= MAX_TIMELINE_HOURS):
                self._send(400, {"error": f"hours must be a number above 0 and at most {MAX_TIMELINE_HOURS}"})
                return
            self._send_body(200, timeline_body(hours))

        def _refuse(self) -> None:
            self._send(405, {"error": "read-only: only GET"})

        do_POST = do_PUT = do_DELETE = do_PATCH = _refuse  # noqa: N815

        def log_message(self, format: str, *args: Any) -> None:  # noqa: A002 - quiet; the service logs its own
            pass

    class Server(ThreadingHTTPServer):
        """Requests on a pool of ``HTTP_THREADS`` (not a thread each), a deep backlog."""

        daemon_threads = True
        request_queue_size = BACKLOG
        pool = ThreadPoolExecutor(max_workers=HTTP_THREADS, thread_name_prefix="tvo-http")

        def process_request(self, request: Any, client_address: Any) -> None:
            self.pool.submit(self.process_request_thread, request, client_address)

        def handle_error(self, request: Any, client_address: Any) -> None:
            if not isinstance(sys.exc_info()[1], ConnectionError):  # a client gone is no error of ours
                super().handle_error(request, client_address)

    try:
        server = Server(address, Handler)
    except OSError as exc:
        raise UsageError(f"--http {address[0]}:{address[1]}: cannot listen: {exc.strerror or exc}") from None
    threading.Thread(target=server.serve_forever, name="tvo-http", daemon=True).start()
    return server


def _without_stamps(ics: bytes) -> bytes:
    """The calendar less its DTSTAMP lines (the time it was made, which changes every minute)."""
    return b"\n".join(line for line in ics.splitlines() if not line.startswith(b"DTSTAMP"))

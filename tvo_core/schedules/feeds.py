"""Fetching an iCalendar feed over HTTP: one GET, conditional when the last copy's ETag and
Last-Modified are known (a 304 costs the server nothing), never more than a calendar's cap.

The standard library's ``urllib`` does the HTTP; what this adds is the cap, the time-out and
errors that say what went wrong in a person's words. The one-shot commands and the console read a
feed once a run (:func:`read_source`); ``tvo serve`` re-reads it on its interval (its ``feeds``).
"""

from __future__ import annotations

import functools
import socket
import urllib.error
import urllib.request
from dataclasses import dataclass
from pathlib import Path

from ..errors import CalendarError
from ..reading import MAX_CALENDAR_BYTES, read_regular
from .calendar_in import is_url

#: How long a fetch may take before it is given up (seconds): a feed that hangs never holds up
#: a command for long, nor the service's other work (it fetches in a thread of its own).
FETCH_TIMEOUT_S = 20.0
USER_AGENT = "tvo (Transient Virtual Obstacles; calendar feed reader)"


@dataclass(frozen=True)
class Fetched:
    """What a GET answered: 200 with the body and its validators, or 304 (the copy is current)."""

    status: int
    body: bytes | None
    etag: str | None = None
    last_modified: str | None = None


def fetch(
    url: str,
    *,
    etag: str | None = None,
    last_modified: str | None = None,
    timeout_s: float = FETCH_TIMEOUT_S,
    cap: int = MAX_CALENDAR_BYTES,
) -> Fetched:
    """GET ``url`` (conditional on ``etag`` / ``last_modified``); :class:`CalendarError` saying
    why not: the server's status, a refused or timed-out connection, a body past ``cap``."""
    headers = {"User-Agent": USER_AGENT, "Accept": "text/calendar, */*;q=0.5"}
    if etag:
        headers["If-None-Match"] = etag
    if last_modified:
        headers["If-Modified-Since"] = last_modified
    request = urllib.request.Request(url, headers=headers)
    try:
        with urllib.request.urlopen(request, timeout=timeout_s) as response:  # noqa: S310 - http(s) only
            body = response.read(cap + 1)
            found_etag, found_modified = response.headers.get("ETag"), response.headers.get("Last-Modified")
    except urllib.error.HTTPError as exc:
        if exc.code == 304:
            return Fetched(304, None, etag, last_modified)
        raise CalendarError(f"calendar feed {url}: the server answered HTTP {exc.code} {exc.reason}") from None
    except urllib.error.URLError as exc:
        reason = exc.reason.strerror if isinstance(exc.reason, OSError) and exc.reason.strerror else exc.reason
        raise CalendarError(f"calendar feed {url}: cannot fetch it: {reason}") from None
    except (TimeoutError, socket.timeout):
        raise CalendarError(f"calendar feed {url}: no answer within {timeout_s:g} s") from None
    except (OSError, ValueError) as exc:  # a reset connection, a malformed URL or answer
        raise CalendarError(f"calendar feed {url}: cannot fetch it: {exc}") from None
    if len(body) > cap:
        raise CalendarError(f"calendar feed {url}: more than the {cap:,} bytes tvo reads for a calendar")
    return Fetched(200, body, found_etag, found_modified)


@functools.lru_cache(maxsize=64)
def _fetched_once(url: str) -> bytes:
    found = fetch(url).body
    assert found is not None  # an unconditional GET is never answered 304
    return found


def read_source(location: str) -> bytes:
    """The bytes of a calendar: a file (a regular one, under the cap) or a URL, fetched once a
    run. :class:`CalendarError` or :class:`ReadError` saying why not."""
    if is_url(location):
        return _fetched_once(location)
    return read_regular(Path(location), MAX_CALENDAR_BYTES)


def locate(source: str, schedule: Path) -> str:
    """Where a window's ``ical:`` points: a URL as written, a path from the schedule's folder."""
    if is_url(source):
        return source
    path = Path(source).expanduser()
    return str(path if path.is_absolute() else schedule.parent / path)

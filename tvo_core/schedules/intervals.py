"""Occurrences as intervals: ``[start, end)`` of aware datetimes, and the days a window skips."""

from __future__ import annotations

from datetime import datetime, tzinfo

from .exceptions import Exceptions

Interval = tuple[datetime, datetime]


def without_skipped(found: list[Interval], skip: Exceptions | None, tz: tzinfo) -> list[Interval]:
    """The occurrences that do not start on a day ``skip`` excepts (the day in ``tz``)."""
    if skip is None:
        return found
    return [(s, e) for s, e in found if not skip.skips(s.astimezone(tz).date())]


def skip_words(skip: Exceptions | None) -> str:
    return f", {skip.describe()}" if skip is not None else ""

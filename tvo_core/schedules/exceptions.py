"""The days a recurring window skips: dates, date ranges and public holidays.

    windows:
      - between: "06:00-07:00"
        days: weekdays
        except:
          holidays: JP               # or DE-BY, US-CA, or a list of them
          dates: [2026-12-25, 2026-12-28..2027-01-03]

An occurrence is skipped when it *starts* on an excepted day, the day read in the schedule's
time zone (a night shift from 22:00 on Christmas Eve is Christmas Eve's). Public holidays are the
``holidays`` package's (the Open World Holidays Framework), by country and subdivision; tvo
keeps no calendar of its own.
"""

from __future__ import annotations

import functools
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from datetime import date, timedelta

from ..errors import TimeFormatError, brief

#: Days a window's dates and ranges may except in all: ten years of them.
MAX_EXCEPTED_DAYS = 3660
_CODE = re.compile(r"^([A-Z]{2})(?:-([A-Z0-9]{1,5}))?$")
_RANGE = re.compile(r"^\s*(\d{4}-\d{2}-\d{2})\s*\.\.\s*(\d{4}-\d{2}-\d{2})\s*$")


@dataclass(frozen=True)
class Exceptions:
    """Days skipped: single ``dates``, inclusive ``ranges`` and the ``holidays`` of regions given
    as codes ("JP", "DE-BY")."""

    dates: frozenset[date] = frozenset()
    ranges: tuple[tuple[date, date], ...] = ()
    holidays: tuple[str, ...] = ()
    _days: frozenset[date] = field(init=False, repr=False, compare=False, default=frozenset())

    def __post_init__(self) -> None:
        # Every excepted day in one set, so a minutely cron pays one lookup a start, whatever
        # the ranges (their days together are capped: MAX_EXCEPTED_DAYS).
        days = set(self.dates)
        for first, last in self.ranges:
            days.update(first + timedelta(days=k) for k in range((last - first).days + 1))
        object.__setattr__(self, "_days", frozenset(days))

    def skips(self, day: date) -> bool:
        if day in self._days:
            return True
        return any(day in _holidays_of(code, day.year) for code in self.holidays)

    def why(self, day: date) -> str:
        """Why ``day`` is skipped, in words ("Christmas Day (DE-BY)", "excepted"); "" if it is not."""
        for code in self.holidays:
            name = _holiday_names(code, day.year).get(day)
            if name:
                return f"{name} ({code})"
        if day in self._days:
            return "excepted"
        return ""

    def describe(self) -> str:
        parts = []
        if self.holidays:
            parts.append("public holidays (" + ", ".join(self.holidays) + ")")
        parts += [d.isoformat() for d in sorted(self.dates)]
        parts += [f"{a.isoformat()}..{b.isoformat()}" for a, b in self.ranges]
        return "except " + ", ".join(parts)

    def as_yaml(self) -> dict[str, object]:
        out: dict[str, object] = {}
        if self.holidays:
            out["holidays"] = self.holidays[0] if len(self.holidays) == 1 else list(self.holidays)
        days = [d.isoformat() for d in sorted(self.dates)] + [
            f"{a.isoformat()}..{b.isoformat()}" for a, b in self.ranges
        ]
        if days:
            out["dates"] = days
        return out


@functools.lru_cache(maxsize=256)
def _holiday_names(code: str, year: int) -> dict[date, str]:
    import holidays

    country, _, subdivision = code.partition("-")
    return dict(holidays.country_holidays(country, subdiv=subdivision or None, years=year).items())


@functools.lru_cache(maxsize=256)
def _holidays_of(code: str, year: int) -> frozenset[date]:
    return frozenset(_holiday_names(code, year))


def region(code: object) -> str:
    """A region code as ``holidays`` knows it ("JP", "DE-BY"), else TimeFormatError saying why."""
    import holidays

    text = code.strip().upper() if isinstance(code, str) else ""
    match = _CODE.match(text)
    if match is None:
        raise TimeFormatError(f"holidays {brief(code)} must be a country code like JP, or with a region like DE-BY")
    country, subdivision = match.group(1), match.group(2)
    supported = holidays.list_supported_countries()
    if country not in supported:
        raise TimeFormatError(f"holidays {brief(code)}: no public holidays are known for country {country}")
    if subdivision and subdivision not in supported[country]:
        known = ", ".join(supported[country][:12]) + (", ..." if len(supported[country]) > 12 else "")
        raise TimeFormatError(f"holidays {brief(code)}: {country} has no region {subdivision} (regions: {known})")
    return text


def day_or_range(value: object) -> tuple[date, date]:
    """``2026-12-25`` (as text or as YAML's date) or ``2026-12-28..2027-01-03``, as (first, last)."""
    if isinstance(value, date):
        return value, value
    if not isinstance(value, str):
        raise TimeFormatError(f"date {brief(value)} must be like 2026-12-25 or 2026-12-28..2027-01-03")
    match = _RANGE.match(value)
    try:
        if match:
            first, last = date.fromisoformat(match.group(1)), date.fromisoformat(match.group(2))
        else:
            first = last = date.fromisoformat(value.strip())
    except ValueError:
        raise TimeFormatError(f"date {brief(value)} is not a date like 2026-12-25 or 2026-12-28..2027-01-03") from None
    if last < first:
        raise TimeFormatError(f"date range {brief(value)} ends before it starts")
    return first, last


def excepting(codes: Sequence[str], spans: Sequence[tuple[date, date]]) -> Exceptions:
    """Exceptions from checked region codes and (first, last) days; TimeFormatError when the days
    together pass MAX_EXCEPTED_DAYS (the schedule's ``except:`` and the dialog's line alike)."""
    singles = {first for first, last in spans if first == last}
    ranges = [(first, last) for first, last in spans if first != last]
    total = len(singles) + sum((last - first).days + 1 for first, last in ranges)
    if total > MAX_EXCEPTED_DAYS:
        raise TimeFormatError(f"dates cover {total:,} days, more than {MAX_EXCEPTED_DAYS:,} (ten years)")
    return Exceptions(frozenset(singles), tuple(ranges), tuple(dict.fromkeys(codes)))


def parse_exceptions(text: str) -> Exceptions | None:
    """Exceptions as an operator types them in one line, comma-separated: holiday regions, dates
    and ranges ("JP, 2026-12-25, 2026-12-28..2027-01-03"); None for an empty line. Each item is
    checked as the schedule's ``except:`` is (TimeFormatError names the item that is wrong)."""
    items = [t.strip() for t in text.split(",") if t.strip()]
    if not items:
        return None
    codes: list[str] = []
    spans: list[tuple[date, date]] = []
    for item in items:  # in the order typed: the first that is wrong is the one said
        if item[:1].isdigit():
            spans.append(day_or_range(item))
        else:
            codes.append(region(item))
    return excepting(codes, spans)


def exceptions_text(skip: Exceptions | None) -> str:
    """``skip`` as :func:`parse_exceptions` reads it back: regions, then dates, then ranges."""
    if skip is None:
        return ""
    items = [*skip.holidays, *(d.isoformat() for d in sorted(skip.dates))]
    items += [f"{a.isoformat()}..{b.isoformat()}" for a, b in skip.ranges]
    return ", ".join(items)

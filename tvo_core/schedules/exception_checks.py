"""Checking a window's ``except:`` (see :mod:`.exceptions`), with the line of every problem."""

from __future__ import annotations

from datetime import date
from typing import Any, Protocol

from ruamel.yaml.comments import CommentedMap

from ..errors import TimeFormatError, brief
from .exceptions import Exceptions, day_or_range, excepting, region
from .parsing import line_of

EXCEPT_KEYS = {"holidays", "dates"}


class _Checks(Protocol):
    def error(self, line: int | None, message: str) -> None: ...


def read_exceptions(checks: _Checks, entry: CommentedMap) -> Exceptions | None:
    """The ``except:`` of a window, or None (with the problems said) if it is wrong."""
    raw: Any = entry["except"]
    where = line_of(entry, "except")
    if not isinstance(raw, CommentedMap) or not raw:
        checks.error(where, "except must be a mapping with holidays (like JP or DE-BY) and/or dates")
        return None
    ok = True
    for key in raw:
        if key not in EXCEPT_KEYS:
            checks.error(line_of(raw, key), f"unknown key {brief(key)} in except (expected dates, holidays)")
            ok = False
    codes: list[str] = []
    if "holidays" in raw:
        value = raw["holidays"]
        for code in value if isinstance(value, list) else [value]:
            try:
                codes.append(region(code))
            except TimeFormatError as exc:
                checks.error(line_of(raw, "holidays"), str(exc))
                ok = False
    spans: list[tuple[date, date]] = []
    if "dates" in raw:
        value = raw["dates"]
        items = value if isinstance(value, list) else [value]
        for index, item in enumerate(items):
            at = (line_of(value, index) if isinstance(value, list) else None) or line_of(raw, "dates")
            try:
                spans.append(day_or_range(item))
            except TimeFormatError as exc:
                checks.error(at, str(exc))
                ok = False
    try:
        found = excepting(codes, spans)
    except TimeFormatError as exc:  # the days together: too many
        checks.error(line_of(raw, "dates"), f"except: {exc}")
        return None
    return found if ok else None

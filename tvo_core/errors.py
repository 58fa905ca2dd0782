"""Typed errors: each names what went wrong so a caller can say it to a person."""

from __future__ import annotations


class TvoError(Exception):
    """Base of every error tvo raises on purpose."""


class ReadError(TvoError):
    """A file cannot be read: missing, not a regular file, or larger than tvo reads."""

    def __init__(self, path: object, reason: str) -> None:
        self.path = str(path)
        self.reason = reason
        super().__init__(f"{self.path}: {reason}")


def brief(value: object, limit: int = 80) -> str:
    """``repr(value)`` cut to ``limit`` characters without walking more of it than that needs:
    a value from a file may be an alias bomb whose full repr would not fit in memory."""
    out: list[str] = []
    budget = [limit + 1]

    def walk(v: object) -> None:
        if budget[0] <= 0:
            return
        if isinstance(v, (list, tuple)):
            out.append("[")
            budget[0] -= 1
            for i, item in enumerate(v):
                if budget[0] <= 0:
                    break
                if i:
                    out.append(", ")
                    budget[0] -= 2
                walk(item)
            out.append("]")
        elif isinstance(v, dict):
            out.append("{")
            budget[0] -= 1
            for i, (k, item) in enumerate(v.items()):
                if budget[0] <= 0:
                    break
                if i:
                    out.append(", ")
                walk(k)
                out.append(": ")
                walk(item)
            out.append("}")
        else:
            text = repr(v)[: budget[0]]
            out.append(text)
            budget[0] -= len(text)

    walk(value)
    text = "".join(out)
    return text if len(text) <= limit else text[: limit - 1] + "…"


class MapError(TvoError):
    """A map file (YAML or image) could not be read; the message names the file and why."""

    def __init__(self, path: object, reason: str) -> None:
        self.path = str(path)
        self.reason = reason
        super().__init__(f"{self.path}: {reason}")


class NoPathError(TvoError):
    """The planner found no path; ``reason`` says which end is at fault or that none exists."""

    def __init__(self, reason: str, *, blocking: tuple[str, ...] = ()) -> None:
        self.reason = reason
        self.blocking = blocking
        super().__init__(reason)


class ScheduleError(TvoError):
    """A schedule file is invalid; ``problems`` lists each with its file and line."""

    def __init__(self, problems: list["Problem"]) -> None:
        self.problems = problems
        super().__init__("\n".join(str(p) for p in problems))


class PointError(TvoError):
    """A point argument (pixels, metres or a place name) could not be understood."""


class TimeFormatError(TvoError):
    """A duration, time of day or instant is malformed."""


class WindowError(TvoError):
    """A window's cron expression or days are invalid."""


class HorizonError(WindowError):
    """A question about a window would walk more than its limit of starts (a minutely cron asked
    about a decade): answered as far as tvo looks, or refused, never walked for minutes."""


class CalendarError(TvoError):
    """An iCalendar file or feed that cannot be read, parsed or expanded (the reason names where)."""


class UsageError(TvoError):
    """A command-line argument is malformed."""


class ReadOnlyError(TvoError):
    """A file may not be written: read-only, a folder, or its backup place is not a file."""


class WriteError(TvoError):
    """The system refused to write a file (no such folder, no permission, a full disk)."""


class ExportError(TvoError):
    """What Nav2 would be given cannot say exactly what tvo plans with (so nothing is written)."""


class CapError(TvoError):
    """A request would pass one of tvo's stated caps on work (the message names the cap): it is
    refused at once rather than run for minutes or out of memory."""


class ConflictError(TvoError):
    """A file changed on disk since it was read; saving would lose someone's edits."""


class Problem:
    """One finding of the schedule checker, with where it is."""

    __slots__ = ("path", "line", "message", "severity")

    def __init__(self, path: str, line: int | None, message: str, severity: str = "error") -> None:
        self.path = path
        self.line = line
        self.message = message
        self.severity = severity

    def __str__(self) -> str:
        where = f"{self.path}:{self.line}" if self.line else self.path
        return f"{where}: {self.severity}: {self.message}"

    def __repr__(self) -> str:
        return f"Problem({self!s})"

"""Reading a schedule file's YAML with ruamel.yaml in round-trip mode: every node keeps its line
(so every problem can name one), and a document edited from the tree keeps the operator's
comments, key order and layout."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ruamel.yaml import YAML
from ruamel.yaml.comments import CommentedMap, CommentedSeq
from ruamel.yaml.error import MarkedYAMLError

from ..errors import Problem, ReadError, ScheduleError
from ..reading import MAX_SCHEDULE_BYTES, read_regular
from .quick_yaml import Declined, TooLarge, quick_load

#: Past this size a schedule is read by libyaml alone: ruamel takes about 3 s a megabyte.
RUAMEL_READS_BYTES = 1 << 20


def round_trip_yaml() -> YAML:
    yaml = YAML(typ="rt")
    yaml.preserve_quotes = True
    yaml.width = 100
    yaml.indent(mapping=2, sequence=4, offset=2)
    return yaml


def line_of(node: Any, key: Any = None) -> int | None:
    """1-based line of a mapping key (or sequence item), or of the node itself."""
    lc = getattr(node, "lc", None)
    if lc is None:
        return None
    try:
        if key is not None:
            if isinstance(node, CommentedSeq):
                return int(lc.item(key)[0] + 1)
            return int(lc.key(key)[0] + 1)
        return int(lc.line + 1)
    except (KeyError, IndexError, TypeError, AttributeError):
        return (lc.line + 1) if lc.line is not None else None


def plain(value: Any) -> Any:
    if isinstance(value, CommentedSeq):
        return [plain(v) for v in value]
    if isinstance(value, CommentedMap):
        return {k: plain(v) for k, v in value.items()}
    return value


def parse_text(path: Path, data: bytes, *, comments: bool = False) -> tuple[Any, list[Problem]]:
    """The tree of a schedule's bytes, and the problem if it does not parse. Only a document
    that will be edited and saved needs ``comments`` (ruamel's full round trip); every other
    reader takes libyaml's tree (:mod:`.quick_yaml`), where ruamel alone takes tens of seconds
    on big files."""
    return _parse_uncached(path, data, comments)


def _parse_uncached(path: Path, data: bytes, comments: bool) -> tuple[Any, list[Problem]]:
    try:
        text = data.decode("utf-8-sig")  # a byte-order mark is not part of the YAML
    except UnicodeDecodeError as exc:
        return None, [Problem(str(path), None, f"not UTF-8 text (byte {exc.start})")]
    if "\x00" in text:
        return None, [Problem(str(path), None, "not a text file (it contains NUL bytes)")]
    try:
        quick = quick_load(str(path), text)
    except TooLarge as exc:
        return None, [Problem(str(path), exc.line, exc.reason)]
    except Declined as exc:
        if len(data) > RUAMEL_READS_BYTES:
            return None, [Problem(str(path), exc.line, f"{exc.reason}, in a file too large to read otherwise")]
        # else ruamel reads it, and its answer stands (as its message does)
    else:
        if not comments:
            return quick, []
    try:
        doc = round_trip_yaml().load(text)
    except MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark is not None else None
        reason = exc.problem or exc.context or "YAML does not parse"
        return None, [Problem(str(path), line, f"YAML does not parse: {reason}")]
    except Exception as exc:  # noqa: BLE001 - ruamel raises IndexError etc. on some garbled input
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        return None, [Problem(str(path), None, f"YAML does not parse: {first}")]
    return doc, []


def read_schedule_bytes(path: Path) -> bytes:
    """The schedule's bytes: a regular file of at most MAX_SCHEDULE_BYTES, else ScheduleError."""
    try:
        return read_regular(path, MAX_SCHEDULE_BYTES)
    except ReadError as exc:
        raise ScheduleError([Problem(str(path), None, exc.reason)]) from None

"""What a command returns, and the one place that prints it as text or JSON."""

from __future__ import annotations

import json
import sys
from collections.abc import Callable
from dataclasses import dataclass, field
from json.encoder import encode_basestring_ascii
from typing import Any

EXIT_OK, EXIT_NEGATIVE, EXIT_BAD_INPUT = 0, 1, 2

_PLAIN_KINDS = (str, int, float, bool, type(None))  # and their subclasses (numpy's float64, say)
_PLAIN = frozenset(_PLAIN_KINDS)  # exactly these: one set lookup a value
_STR = frozenset({str})


def _plain_json(value: Any) -> str:
    if type(value) is str:
        return encode_basestring_ascii(value)  # json's own C escaper, as json.dumps uses
    return json.dumps(value)


def _encode(value: Any, depth: int, out: list[str]) -> None:
    """Plain values and lists of them in one C call each (a year's "active" lists hold millions
    of ids); containers of anything else one item per line, indented two spaces a level."""
    if isinstance(value, dict):
        if not value:
            out.append("{}")
            return
        inner = ",\n" + "  " * (depth + 1)
        out.append("{")
        lead = inner[1:]
        for key, item in value.items():
            head = lead + encode_basestring_ascii(str(key)) + ": "
            lead = inner
            kind = type(item)
            if kind is str:
                out.append(head + encode_basestring_ascii(item))
            elif kind in _PLAIN:
                out.append(head + json.dumps(item))
            else:
                out.append(head)
                _encode(item, depth + 1, out)
        out.append("\n" + "  " * depth + "}")
    elif isinstance(value, (list, tuple)):
        kinds = set(map(type, value))
        if kinds <= _STR:  # ids: escaped in C, item by item, with no encoder to set up
            out.append("[" + ", ".join(map(encode_basestring_ascii, value)) + "]")
            return
        if kinds <= _PLAIN or all(isinstance(item, _PLAIN_KINDS) for item in value):  # numpy floats too
            out.append(json.dumps(value))  # the C encoder lays a flat list out as '[a, b]'
            return
        inner = ",\n" + "  " * (depth + 1)
        out.append("[")
        lead = inner[1:]
        for item in value:
            out.append(lead)
            lead = inner
            _encode(item, depth + 1, out)
        out.append("\n" + "  " * depth + "]")
    else:
        out.append(_plain_json(value))


def to_json(payload: Any) -> str:
    """Indented JSON, with lists of plain values (points, ids) kept on one line.

    Written in one walk rather than ``json.dumps(indent=2)`` and a pass that folds the short
    lists back: a year's timeline is tens of megabytes of JSON (benchmarks/bench_tricks.py)."""
    out: list[str] = []
    _encode(payload, 0, out)
    return "".join(out)


@dataclass(frozen=True)
class Outcome:
    """A command's answer: the data, how to say it in words, and the exit code.

    ``text`` is called only when text is wanted, so JSON runs pay nothing for formatting.
    ``notes`` go to stderr in text mode (problems found by ``check``, say); in JSON mode they
    are part of ``payload`` already.
    """

    payload: dict[str, Any] = field(default_factory=dict)
    text: Callable[[], str] | None = None
    code: int = EXIT_OK
    notes: tuple[str, ...] = ()


def emit(outcome: Outcome, *, as_json: bool) -> int:
    """Print ``outcome`` and return its exit code."""
    if as_json:
        print(to_json(outcome.payload))
        return outcome.code
    for line in outcome.notes:
        print(line, file=sys.stderr)
    if outcome.text is not None:
        print(outcome.text())
    return outcome.code

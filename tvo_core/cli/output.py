"""What a command returns, and the one place that prints it as text or JSON."""

from __future__ import annotations

import json
import sys
from collections.abc import Callable
from dataclasses import dataclass, field
from json.encoder import encode_basestring_ascii
from typing import Any

EXIT_OK, EXIT_NEGATIVE, EXIT_BAD_INPUT = 0, 1, 2

_PLAIN = (str, int, float, bool, type(None))


def _plain_json(value: Any) -> str:
    if type(value) is str:
        return encode_basestring_ascii(value)  # json's own C escaper, as json.dumps uses
    return json.dumps(value)


def _encode(value: Any, depth: int, out: list[str]) -> None:
    if isinstance(value, dict):
        if not value:
            out.append("{}")
            return
        inner = "\n" + "  " * (depth + 1)
        out.append("{")
        for i, (key, item) in enumerate(value.items()):
            out.append(("," if i else "") + inner + encode_basestring_ascii(str(key)) + ": ")
            _encode(item, depth + 1, out)
        out.append("\n" + "  " * depth + "}")
    elif isinstance(value, (list, tuple)):
        if all(isinstance(item, _PLAIN) for item in value):
            out.append("[" + ", ".join(map(_plain_json, value)) + "]")
            return
        inner = "\n" + "  " * (depth + 1)
        out.append("[")
        for i, item in enumerate(value):
            out.append(("," if i else "") + inner)
            _encode(item, depth + 1, out)
        out.append("\n" + "  " * depth + "]")
    else:
        out.append(_plain_json(value))


def to_json(payload: Any) -> str:
    """Indented JSON, with lists of plain values (points, ids) kept on one line.

    Written in one walk rather than ``json.dumps(indent=2)`` and a pass that folds the short
    lists back: a year's timeline is 35 MB of JSON, and the fold alone took seconds."""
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

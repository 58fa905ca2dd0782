"""What a command returns, and the one place that prints it as text or JSON."""

from __future__ import annotations

import json
import re
import sys
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

EXIT_OK, EXIT_NEGATIVE, EXIT_BAD_INPUT = 0, 1, 2

_FLAT_LIST = re.compile(r"\[\s+([^\[\]{}]*?)\s+\]")


def to_json(payload: Any) -> str:
    """Indented JSON, with lists of plain values (points, ids) kept on one line."""
    text = json.dumps(payload, indent=2)
    return _FLAT_LIST.sub(lambda m: "[" + re.sub(r",\s+", ", ", m.group(1)) + "]", text)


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

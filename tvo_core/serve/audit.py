"""The service's audit log, ``applied.jsonl``: one JSON line for everything it did (each state
applied, each state that passed while it could not act, each hook result), numbered, fsynced,
and rotated by size so a service that runs for years keeps a bounded folder."""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

#: ``applied.jsonl`` is rotated once it reaches this size (a line is about 300 bytes: some 50,000
#: applications, years of a busy site) ...
MAX_LOG_BYTES = 16 << 20
#: ... into ``applied.jsonl.1`` (the newest) to ``applied.jsonl.N``; older ones are removed.
LOG_KEEP = 5
#: The end of the log read for its last line: a line is far shorter.
TAIL_BYTES = 64 << 10


@dataclass
class AuditLog:
    path: Path
    max_bytes: int = MAX_LOG_BYTES
    keep: int = LOG_KEEP
    _seq: int | None = field(default=None, repr=False)

    def last(self) -> dict[str, Any] | None:
        """The last line written (read from the file's tail), or None when there is none or it
        is not a line this log writes."""
        try:
            with open(self.path, "rb") as handle:
                handle.seek(0, os.SEEK_END)
                size = handle.tell()
                handle.seek(max(0, size - TAIL_BYTES))
                tail = handle.read().decode("utf-8", "replace")
        except OSError:
            return None
        lines = [line for line in tail.splitlines() if line.strip()]
        try:
            last = json.loads(lines[-1]) if lines else None
        except ValueError:
            return None
        return last if isinstance(last, dict) else None

    def next_seq(self) -> int:
        """The number of the next application: one more than the last one logged, across
        restarts and rotations (``TVO_SEQ`` for the hook)."""
        if self._seq is None:
            last = self.last() or self._last_rotated()
            seq = last.get("seq") if last else None
            self._seq = seq if isinstance(seq, int) and not isinstance(seq, bool) and seq >= 0 else 0
        self._seq += 1
        return self._seq

    def _last_rotated(self) -> dict[str, Any] | None:
        return AuditLog(self._rotated(1)).last()

    def _rotated(self, n: int) -> Path:
        return self.path.with_name(f"{self.path.name}.{n}")

    def append(self, line: dict[str, Any]) -> None:
        """Write one line and fsync it, rotating first when the log is full (OSError: the folder
        went away; the caller says so and stays up)."""
        try:
            full = self.path.stat().st_size >= self.max_bytes
        except OSError:
            full = False
        if full:
            self._rotate()
        with open(self.path, "a", encoding="utf-8") as handle:
            handle.write(json.dumps(line) + "\n")
            handle.flush()
            os.fsync(handle.fileno())

    def _rotate(self) -> None:
        self._rotated(self.keep).unlink(missing_ok=True)
        for n in range(self.keep - 1, 0, -1):
            if self._rotated(n).exists():
                os.replace(self._rotated(n), self._rotated(n + 1))
        os.replace(self.path, self._rotated(1))

"""The operator's hook: run after each change so the robots reload the mask, and what it said.

Run without a shell, in its own process group, killed whole when it overstays its timeout.
"""

from __future__ import annotations

import os
import signal
import subprocess
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

#: The end of a hook's standard error kept in the audit log.
STDERR_TAIL = 2000


@dataclass(frozen=True)
class HookResult:
    exit: int | None  # None: it did not finish (timed out, or could not start)
    seconds: float
    stderr: str
    timed_out: bool = False

    @property
    def ok(self) -> bool:
        return self.exit == 0

    def as_json(self) -> dict[str, Any]:
        return {
            "exit": self.exit,
            "seconds": round(self.seconds, 3),
            "stderr": self.stderr,
            "timed_out": self.timed_out,
        }


def system_reason(exc: Exception) -> object:
    """What the system said (``No such file or directory``), or the error itself (ours say it all)."""
    return getattr(exc, "strerror", None) or exc


def run_hook(hook: Path, env: dict[str, str], timeout_s: float) -> HookResult:
    """Run ``hook`` without a shell, in its own process group (killed whole on timeout)."""
    t0 = time.monotonic()
    try:
        proc = subprocess.Popen(
            [str(hook)],
            env={**os.environ, **env},
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
            start_new_session=True,
        )
    except OSError as exc:
        return HookResult(None, time.monotonic() - t0, f"cannot run the hook: {system_reason(exc)}")
    try:
        _, err = proc.communicate(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        _, err = proc.communicate()
        tail = err.decode("utf-8", "replace")[-STDERR_TAIL:]
        return HookResult(None, time.monotonic() - t0, tail, timed_out=True)
    return HookResult(proc.returncode, time.monotonic() - t0, err.decode("utf-8", "replace")[-STDERR_TAIL:])

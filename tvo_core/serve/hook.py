"""The operator's hook: run after each change so the robots reload the mask, and what it said.

Run without a shell, in its own process group, killed whole when it overstays its timeout.
"""

from __future__ import annotations

import fcntl
import os
import signal
import subprocess
import tempfile
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

#: The end of a hook's standard error kept in the audit log.
STDERR_TAIL = 2000
#: What a running hook's standard error may grow to before it is cut back to its end.
MAX_STDERR_BYTES = 1 << 20


@dataclass(frozen=True)
class HookResult:
    exit: int | None  # None: it did not finish (timed out, or could not start)
    seconds: float
    stderr: str
    timed_out: bool = False
    stopped: bool = False  # ended because the service was stopping (it runs again at the next start)

    @property
    def ok(self) -> bool:
        return self.exit == 0

    def as_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {
            "exit": self.exit,
            "seconds": round(self.seconds, 3),
            "stderr": self.stderr,
            "timed_out": self.timed_out,
        }
        if self.stopped:
            out["stopped"] = True
        return out


def system_reason(exc: Exception) -> object:
    """What the system said (``No such file or directory``), or the error itself (ours say it all)."""
    return getattr(exc, "strerror", None) or exc


#: How often a running hook is looked at: how soon a stop (SIGTERM) is noticed while it runs.
POLL_S = 0.1


def run_hook(hook: Path, env: dict[str, str], timeout_s: float, stop: threading.Event | None = None) -> HookResult:
    """Run ``hook`` without a shell, in its own process group, and wait for it alone.

    Its standard error goes to a temporary file, not a pipe: a child it leaves behind (``cmd &``,
    ``setsid cmd``) may hold the pipe open for ever, and the service must never wait on that. At
    the timeout, or when ``stop`` is set, the hook's whole process group is killed; only the end
    of what it wrote (:data:`STDERR_TAIL`) is read back, so a hook that writes without end costs
    no memory."""
    t0 = time.monotonic()
    command = os.fspath(hook)
    if os.sep not in command:  # "hook.sh" in the current folder, never a program found on PATH
        command = os.path.join(os.curdir, command)
    with tempfile.TemporaryFile(prefix="tvo-hook-") as err:
        # Appended to, so the file can be cut back to its end while the hook writes on.
        fcntl.fcntl(err.fileno(), fcntl.F_SETFL, fcntl.fcntl(err.fileno(), fcntl.F_GETFL) | os.O_APPEND)
        try:
            proc = subprocess.Popen(
                [command],
                env={**os.environ, **env},
                stdin=subprocess.DEVNULL,
                stdout=subprocess.DEVNULL,
                stderr=err,
                start_new_session=True,
                close_fds=True,
            )
        except OSError as exc:
            return HookResult(None, time.monotonic() - t0, f"cannot run the hook: {system_reason(exc)}")
        deadline = t0 + timeout_s
        code = None
        while code is None:
            left = deadline - time.monotonic()
            if left <= 0 or (stop is not None and stop.is_set()):
                break
            try:
                code = proc.wait(min(POLL_S, left))
            except subprocess.TimeoutExpired:
                _keep_tail(err)
                continue
        if code is None:  # timed out or stopped: the whole group goes, the hook is reaped
            try:
                os.killpg(proc.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            proc.wait()
        tail = _tail(err)
    if code is None:
        stopped = stop is not None and stop.is_set() and time.monotonic() < deadline
        return HookResult(None, time.monotonic() - t0, tail, timed_out=not stopped, stopped=stopped)
    return HookResult(code, time.monotonic() - t0, tail)


def _keep_tail(handle: IO[bytes]) -> None:
    """Cut the file back to its last few kilobytes once it passes :data:`MAX_STDERR_BYTES`: a hook
    that writes without end fills neither memory nor the disk."""
    size = os.fstat(handle.fileno()).st_size
    if size <= MAX_STDERR_BYTES:
        return
    end = _last_bytes(handle, size)
    handle.truncate(0)
    handle.write(end)
    handle.flush()


def _tail(handle: IO[bytes]) -> str:
    return _last_bytes(handle, handle.seek(0, os.SEEK_END)).decode("utf-8", "replace")[-STDERR_TAIL:]


def _last_bytes(handle: IO[bytes], size: int) -> bytes:
    """The bytes that hold the last :data:`STDERR_TAIL` characters (UTF-8: at most 4 bytes each);
    a bounded read, as the hook may go on appending while we read."""
    handle.seek(max(0, size - STDERR_TAIL * 4))
    return handle.read(STDERR_TAIL * 4)

"""``tvo serve --http`` under load: 50 clients at once, each asking /state, /healthz and
/timeline?hours=744 (a month), as a fleet dashboard and a monitoring system would, while the
schedule changes every two seconds on the wall clock (speed 1).

    python benchmarks/bench_serve_http.py [--seconds 60] [--clients 50] [--json FILE]

Reports latency percentiles, errors, and how late each scheduled change reached the hook (the
goals of issue #26: p99 under 100 ms, no error, no change later than 1 s). The clients are
ApacheBench (``ab``, Debian's apache2-utils: a C client that costs the shared cores little) when
it is installed, else Python threads (which compete with the server for the cores and so
measure high). Peer in the same run: Python's own ``http.server`` serving a copy of state.json
from a folder (no work behind it: the cost of HTTP alone).
"""

from __future__ import annotations

import argparse
import json
import shutil
import socket
import statistics
import subprocess
import sys
import tempfile
import threading
import time
import urllib.request
from datetime import datetime, timedelta, timezone
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from benchmarks._common import ROOT, table  # noqa: E402

PATHS = ["/state", "/healthz", "/timeline?hours=744"]
HOOK = '#!/bin/sh\necho "$(date +%s.%N) $TVO_AT" >> {log}\n'


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def wait_up(url: str) -> None:
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        try:
            urllib.request.urlopen(url, timeout=5).read()
            return
        except OSError:
            time.sleep(0.1)
    raise SystemExit(f"{url} did not come up")


def summary(latencies: list[float], errors: int) -> dict[str, float]:
    latencies.sort()
    q = statistics.quantiles(latencies, n=100) if len(latencies) > 100 else [max(latencies or [0])] * 99
    top = latencies[-1] if latencies else 0.0
    return {"requests": len(latencies), "errors": errors, "p50_ms": q[49], "p99_ms": q[98], "max_ms": top}


def hammer_ab(base: str, paths: list[str], clients: int, seconds: float, folder: Path) -> dict[str, float]:
    """One ``ab`` per path, the clients shared out; every request's time read from its -g file."""
    runs = []
    for i, path in enumerate(paths):
        share = clients // len(paths) + (1 if i < clients % len(paths) else 0)
        plot = folder / f"ab{i}.tsv"
        command = ["ab", "-q", "-r", "-l", "-s", "30", "-t", f"{seconds:g}", "-n", "100000000", "-c", str(share)]
        runs.append(
            (plot, subprocess.Popen([*command, "-g", str(plot), base + path], stdout=subprocess.PIPE, text=True))
        )
    latencies: list[float] = []
    errors = 0
    for plot, proc in runs:
        out, _ = proc.communicate()
        for line in out.splitlines():
            if line.startswith(("Failed requests:", "Non-2xx responses:")):
                errors += int(line.split(":")[1])
        rows = plot.read_text().splitlines()[1:]
        latencies += [float(row.split("\t")[4]) for row in rows]  # ttime, ms
    return summary(latencies, errors)


def hammer_threads(base: str, paths: list[str], clients: int, seconds: float) -> dict[str, float]:
    latencies: list[float] = []
    errors = [0]
    lock = threading.Lock()
    stop = time.monotonic() + seconds

    def client(offset: int) -> None:
        n = offset
        while time.monotonic() < stop:
            path = paths[n % len(paths)]
            n += 1
            t0 = time.perf_counter()
            try:
                urllib.request.urlopen(base + path, timeout=30).read()
            except OSError:
                with lock:
                    errors[0] += 1
                continue
            with lock:
                latencies.append((time.perf_counter() - t0) * 1000)

    threads = [threading.Thread(target=client, args=(i,)) for i in range(clients)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    return summary(latencies, errors[0])


def hammer(base: str, paths: list[str], clients: int, seconds: float, folder: Path) -> dict[str, float]:
    if shutil.which("ab"):
        return hammer_ab(base, paths, clients, seconds, folder)
    return hammer_threads(base, paths, clients, seconds)


def pulsing_schedule(folder: Path, start: datetime, seconds: float) -> Path:
    """The lunch schedule (its map by absolute path) and one more closure, on for a second every
    two seconds of the run: a change every second for the hook to be told of."""
    text = (ROOT / "schedules" / "lunch.yaml").read_text()
    text = text.replace("map: ../maps/building.yaml", f"map: {ROOT / 'maps' / 'building.yaml'}")
    windows = "".join(
        f'      - start: "{(start + timedelta(seconds=2 * i)).isoformat()}"\n        duration: 1s\n'
        for i in range(int(seconds // 2))
    )
    text += "  - id: pulse\n    rect: [140, 600, 160, 620]\n    windows:\n" + windows
    schedule = folder / "pulse.yaml"
    schedule.write_text(text)
    return schedule


def lateness(log: Path, since: datetime, until: datetime) -> list[float]:
    """Seconds from each scheduled instant in ``[since, until)`` to its hook's start."""
    late = []
    for line in log.read_text().splitlines():
        t, at = line.split(" ", 1)
        due = datetime.fromisoformat(at.strip())
        if since <= due < until:
            late.append(float(t) - due.timestamp())
    return late


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--seconds", type=float, default=60.0)
    parser.add_argument("--clients", type=int, default=50)
    parser.add_argument("--json", metavar="FILE")
    args = parser.parse_args()
    results: dict[str, dict[str, float]] = {}
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        out, port = folder / "out", free_port()
        log, hook = folder / "hook.log", folder / "hook.sh"
        hook.write_text(HOOK.format(log=log))
        hook.chmod(0o755)
        start = datetime.now(timezone.utc).replace(microsecond=0) + timedelta(seconds=20)
        schedule = pulsing_schedule(folder, start, args.seconds + 20)
        proc = subprocess.Popen(
            [sys.executable, "-m", "tvo_tui.launcher", "serve", str(schedule), "--out", str(out),
             "--http", f"127.0.0.1:{port}", "--hook", str(hook)],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
        )  # fmt: skip
        try:
            wait_up(f"http://127.0.0.1:{port}/healthz")  # 503 until the first state is applied
            time.sleep(max(0.0, (start - datetime.now(timezone.utc)).total_seconds()))
            began = datetime.now(timezone.utc)
            results["tvo serve"] = hammer(f"http://127.0.0.1:{port}", PATHS, args.clients, args.seconds, folder)
            ended = datetime.now(timezone.utc)
            late = lateness(log, began, ended)
            static = folder / "static"
            static.mkdir()
            shutil.copy(out / "state.json", static / "state.json")
        finally:
            proc.terminate()
            proc.wait(timeout=60)
        peer_port = free_port()
        peer = subprocess.Popen(
            [sys.executable, "-m", "http.server", str(peer_port), "--bind", "127.0.0.1", "--directory", str(static)],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
        )  # fmt: skip
        try:
            wait_up(f"http://127.0.0.1:{peer_port}/state.json")
            results["http.server, a static file"] = hammer(
                f"http://127.0.0.1:{peer_port}", ["/state.json"], args.clients, args.seconds, folder
            )
        finally:
            peer.terminate()
            peer.wait(timeout=60)
    # A change every whole second from ``start`` (a pulse on, a pulse off), the ones due in the load:
    due = sum(1 for k in range(int(args.seconds) + 40) if began <= start + timedelta(seconds=k) < ended)
    results["tvo serve"] |= {
        "changes_due": due,
        "changes_told": len(late),
        "late_median_ms": statistics.median(late) * 1000 if late else float("nan"),
        "late_max_ms": max(late) * 1000 if late else float("nan"),
    }
    rows = [
        [
            name,
            f"{r['requests']:.0f}",
            f"{r['errors']:.0f}",
            f"{r['p50_ms']:.1f}",
            f"{r['p99_ms']:.1f}",
            f"{r['max_ms']:.1f}",
        ]
        for name, r in results.items()
    ]
    client = "ab" if shutil.which("ab") else "Python threads"
    print(f"{args.clients} clients ({client}) for {args.seconds:g} s")
    print(table(rows, ["server", "requests", "errors", "p50 ms", "p99 ms", "max ms"]))
    r = results["tvo serve"]
    print(
        f"scheduled changes during the load: {r['changes_told']} of {due} told to the hook; "
        f"instant -> hook start median {r['late_median_ms']:.0f} ms, worst {r['late_max_ms']:.0f} ms"
    )
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=1) + "\n")


if __name__ == "__main__":
    main()

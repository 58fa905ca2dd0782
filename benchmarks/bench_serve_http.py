"""``tvo serve --http`` under load: 50 clients at once for a while, each asking /state, /healthz
and /timeline?hours=744 (a month) in turn, as a fleet dashboard and a monitoring system would.

    python benchmarks/bench_serve_http.py [--seconds 20] [--clients 50] [--json FILE]

Reports latency percentiles and errors. Peer in the same run: Python's own ``http.server``
serving a copy of state.json from a folder (no work behind it: the cost of HTTP alone).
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
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from benchmarks._common import ROOT, table  # noqa: E402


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


def hammer(base: str, paths: list[str], clients: int, seconds: float) -> dict[str, float]:
    latencies: list[float] = []
    errors = [0]
    kinds: dict[str, int] = {}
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
            except OSError as exc:
                with lock:
                    errors[0] += 1
                    kind = f"{path} {type(exc).__name__}: {str(exc)[:50]}"
                    kinds[kind] = kinds.get(kind, 0) + 1
                continue
            with lock:
                latencies.append((time.perf_counter() - t0) * 1000)

    threads = [threading.Thread(target=client, args=(i,)) for i in range(clients)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    for kind, count in sorted(kinds.items(), key=lambda kv: -kv[1])[:3]:
        print(f"  {count} x {kind}", file=sys.stderr)
    latencies.sort()
    q = statistics.quantiles(latencies, n=100) if len(latencies) > 100 else [max(latencies or [0])] * 99
    return {"requests": len(latencies), "errors": errors[0], "p50_ms": q[49], "p99_ms": q[98], "max_ms": latencies[-1]}


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--seconds", type=float, default=20.0)
    parser.add_argument("--clients", type=int, default=50)
    parser.add_argument("--json", metavar="FILE")
    args = parser.parse_args()
    results: dict[str, dict[str, float]] = {}
    with tempfile.TemporaryDirectory() as folder:
        out, port = Path(folder) / "out", free_port()
        proc = subprocess.Popen(
            [sys.executable, "-m", "tvo_tui.launcher", "serve", str(ROOT / "schedules" / "lunch.yaml"), "--out", str(out),
             "--http", f"127.0.0.1:{port}"],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
        )  # fmt: skip
        try:
            wait_up(f"http://127.0.0.1:{port}/healthz")  # 503 until the first state is applied
            paths = ["/state", "/healthz", "/timeline?hours=744"]
            results["tvo serve"] = hammer(f"http://127.0.0.1:{port}", paths, args.clients, args.seconds)
            static = Path(folder) / "static"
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
                f"http://127.0.0.1:{peer_port}", ["/state.json"], args.clients, args.seconds
            )
        finally:
            peer.terminate()
            peer.wait(timeout=60)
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
    print(f"{args.clients} clients for {args.seconds:g} s")
    print(table(rows, ["server", "requests", "errors", "p50 ms", "p99 ms", "max ms"]))
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=1) + "\n")


if __name__ == "__main__":
    main()

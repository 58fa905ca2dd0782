"""``tvo serve`` for a simulated month: the lunch schedule at 21600x (a month in two minutes),
with a hook, the HTTP endpoints asked now and then, and the log rotating. Says whether its
memory stays flat (RSS sampled from /proc) and that it applied every transition once.

    python benchmarks/bench_serve_month.py [--days 30] [--json FILE]

Peer in the same run: none but itself; the figure is the RSS drift between the first and last
quarter of the run, against the target of 5 MB.
"""

from __future__ import annotations

import argparse
import json
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from benchmarks._common import ROOT  # noqa: E402

SPEED = 21600.0


def rss_kib(pid: int) -> int:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1])
    return 0


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--days", type=int, default=30)
    parser.add_argument("--json", metavar="FILE")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        out = Path(folder) / "out"
        hook = Path(folder) / "hook.sh"
        hook.write_text("#!/bin/sh\nexit 0\n")
        hook.chmod(0o755)
        with socket.socket() as sock:
            sock.bind(("127.0.0.1", 0))
            port = sock.getsockname()[1]
        until = f"2026-12-{1 + args.days:02d}T00:00" if args.days < 31 else "2027-01-01T00:00"
        argv = [sys.executable, "-m", "tvo_tui.launcher", "serve", str(ROOT / "schedules" / "lunch.yaml"),
                "--out", str(out), "--hook", str(hook), "--http", f"127.0.0.1:{port}", "--log-max-bytes", "65536",
                "--clock-start", "2026-12-01T00:00", "--clock-speed", str(SPEED), "--until", until]  # fmt: skip
        proc = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        samples: list[int] = []
        while proc.poll() is None:
            try:
                samples.append(rss_kib(proc.pid))
                urllib.request.urlopen(f"http://127.0.0.1:{port}/timeline?hours=168", timeout=10).read()
            except OSError:
                pass
            time.sleep(1.0)
        code = proc.wait()
        lines = [json.loads(l) for p in sorted(out.glob("applied.jsonl*")) for l in p.read_text().splitlines()]
    applied = [l for l in lines if l["reason"] in ("start", "schedule")]
    quarter = max(1, len(samples) // 4)
    first, last = sorted(samples[:quarter])[quarter // 2], sorted(samples[-quarter:])[quarter // 2]
    figures = {
        "days": args.days,
        "exit": code,
        "applications": len(applied),
        "expected_applications": 1 + 2 * args.days,
        "rss_first_quarter_kib": first,
        "rss_last_quarter_kib": last,
        "rss_drift_kib": last - first,
    }
    print(f"{args.days} days at {SPEED:g}x: exit {code}, {len(applied)} applications (about {1 + 2 * args.days} due)")
    print(
        f"RSS: {first / 1024:.1f} MiB in the first quarter, {last / 1024:.1f} MiB in the last ({(last - first) / 1024:+.1f} MiB)"
    )
    if args.json:
        Path(args.json).write_text(json.dumps(figures, indent=1) + "\n")


if __name__ == "__main__":
    main()

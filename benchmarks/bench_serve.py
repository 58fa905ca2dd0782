"""``tvo serve`` on the wall clock, at speed 1: how late the robots hear of a change, and what it
costs to wait.

* scheduled instant -> hook start: one-off windows a second or two apart; the hook notes when it
  started and ``TVO_AT`` (the scheduled instant);
* file edit -> new mask on disk: the schedule is rewritten and ``keepout.yaml`` watched;
* CPU used while idle: the service with nothing due for a while, from /proc.

Peer in the same run: the obvious alternative, a loop that wakes every second, re-reads the file
if it changed and exports when the active set differs (what a cron job or a systemd timer does,
only faster).
"""

from __future__ import annotations

import json
import os
import signal
import statistics
import subprocess
import sys
import tempfile
import textwrap
import time
from datetime import datetime, timedelta, timezone
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from benchmarks._common import table, write_json_if_asked  # noqa: E402

PEER = """\
import sys, time, pathlib
from datetime import datetime, timezone
from tvo_core.maps.mapio import load_map
from tvo_core.nav2.masks import export_at
from tvo_core.schedules.checking import load_schedule
from tvo_core.schedules.timeline import active
path, out = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2])
schedule, stamp, last = None, None, None
while True:
    now = datetime.now(timezone.utc)
    mtime = path.stat().st_mtime_ns
    if mtime != stamp:
        schedule, stamp = load_schedule(path), mtime
        grid = load_map(schedule.map_path)
        last = None
    ids = tuple(c.id for c in active(schedule.closures, now, schedule.tz))
    if ids != last:
        export_at(grid, schedule.closures, now, schedule.tz, out / "keepout")
        last = ids
    time.sleep(1.0)
"""

HOOK = """\
#!{python}
import os, time, json
with open({log!r}, "a") as f:
    f.write(json.dumps({{"t": time.time(), "at": os.environ["TVO_AT"], "active": os.environ["TVO_ACTIVE"]}}) + "\\n")
"""


def site(folder: Path, windows: list[tuple[datetime, float]]) -> Path:
    import numpy as np

    from tvo_core.maps.grid import OccupancyGrid
    from tvo_core.maps.mapio import save_map

    save_map(OccupancyGrid(np.zeros((100, 100), np.int8), 0.05), folder / "site")
    lines = "".join(f'      - start: "{s.isoformat()}"\n        duration: {int(d)}s\n' for s, d in windows)
    schedule = folder / "site.schedule.yaml"
    schedule.write_text(
        textwrap.dedent("""\
        version: 1
        timezone: UTC
        map: site.yaml
        closures:
          - id: a
            rect: [10, 10, 30, 30]
            windows:
        """)
        + lines
    )
    return schedule


def cpu_seconds(pid: int) -> float:
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def scheduled_latency(folder: Path, count: int) -> list[float]:
    log = folder / "hook.log"
    hook = folder / "hook.py"
    hook.write_text(HOOK.format(python=sys.executable, log=str(log)))
    hook.chmod(0o755)
    t0 = datetime.now(timezone.utc).replace(microsecond=0) + timedelta(seconds=3)
    windows = [(t0 + timedelta(seconds=2 * i), 1.0) for i in range(count)]
    schedule = site(folder, windows)
    end = windows[-1][0] + timedelta(seconds=2)
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "tvo_tui.launcher",
            "serve",
            str(schedule),
            "--out",
            str(folder / "out"),
            "--hook",
            str(hook),
            "--until",
            end.isoformat(),
        ],
        capture_output=True,
        text=True,
        timeout=count * 2 + 60,
    )
    if proc.returncode:
        raise SystemExit(proc.stderr)
    rows = [json.loads(line) for line in log.read_text().splitlines()][1:]  # the first is the start
    return [r["t"] - datetime.fromisoformat(r["at"]).timestamp() for r in rows]


def edit_latency(folder: Path, command: list[str], out: Path, repeat: int) -> list[float]:
    schedule = folder / "site.schedule.yaml"
    proc = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        mask = out / "keepout.yaml"
        deadline = time.monotonic() + 30
        while not mask.exists() and time.monotonic() < deadline:
            time.sleep(0.01)
        time.sleep(1.5)
        delays = []
        base = schedule.read_text()
        for i in range(repeat):
            before = mask.stat().st_mtime_ns
            text = base.replace("rect: [10, 10, 30, 30]", f"rect: [10, 10, {31 + i}, 30]")
            text += "      - always: true\n"
            t0 = time.monotonic()
            schedule.write_text(text)
            while mask.stat().st_mtime_ns == before and time.monotonic() - t0 < 10:
                time.sleep(0.001)
            delays.append(time.monotonic() - t0)
            time.sleep(0.3)
        cpu0 = cpu_seconds(proc.pid)
        time.sleep(10.0)
        idle = (cpu_seconds(proc.pid) - cpu0) / 10.0
        return delays + [idle]
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        (folder / "a").mkdir()
        late = scheduled_latency(folder / "a", 10)
        rows = [
            [
                "scheduled instant -> hook start (20 changes)",
                f"{statistics.median(late) * 1000:.1f} ms",
                f"{max(late) * 1000:.1f} ms",
                "-",
                "-",
            ]
        ]
        far = datetime.now(timezone.utc) + timedelta(days=1)
        b = folder / "b"
        b.mkdir()
        schedule = site(b, [(far, 60.0)])
        tvo = [sys.executable, "-m", "tvo_tui.launcher", "serve", str(schedule), "--out", str(b / "out")]
        *edits, idle = edit_latency(b, tvo, b / "out", 10)
        c = folder / "c"
        c.mkdir()
        site(c, [(far, 60.0)])
        (c / "out").mkdir()
        peer = [sys.executable, "-c", PEER, str(c / "site.schedule.yaml"), str(c / "out")]
        *peer_edits, peer_idle = edit_latency(c, peer, c / "out", 10)
        rows.append(
            [
                "file edit -> new keepout.yaml (10 edits)",
                f"{statistics.median(edits) * 1000:.0f} ms",
                f"{max(edits) * 1000:.0f} ms",
                f"{statistics.median(peer_edits) * 1000:.0f} ms",
                f"{max(peer_edits) * 1000:.0f} ms",
            ]
        )
        rows.append(["CPU while idle (10 s)", f"{idle * 100:.3f} %", "-", f"{peer_idle * 100:.3f} %", "-"])
    print(table(rows, ["tvo serve, wall clock", "median", "worst", "peer: 1 s poll, median", "peer worst"]))


if __name__ == "__main__":
    main()
    write_json_if_asked()

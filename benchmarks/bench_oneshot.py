"""One-shot planning, as ``tvo plan`` does it, against a plain numba A* on every real map.

    python benchmarks/bench_oneshot.py          # the real maps, the 8000 x 8000 map, cold starts
    python benchmarks/bench_oneshot.py --json

For each map: two far-apart cells of its largest free region and a schedule with one closure
on the route between them (an always-on 3 x 3 box at the route's middle, dropped if it would
cut the route). tvo's figure is ``plan_ms`` from ``tvo plan --json`` run in this process: all
planning work once the map is loaded (the blocked grid, closures, search, trace). The peer
(benchmarks/peers.py) gets the blocked grid with the closure already applied and is timed on
its search alone. Lengths must agree.

Also: ``tvo plan`` in a fresh process against ``python -c "import numpy"`` (bytecode compiled,
as installed; the map's cells cached after the first run, which is reported too), and one-shot
planning on a 64 M-cell map (the warehouse scaled up 2x) with its peak memory per cell.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from benchmarks._common import ROOT, SHARED, best_of, table  # noqa: E402
from benchmarks.peers import far_pair, numba_astar  # noqa: E402
from tvo_core.cli.main import main as tvo  # noqa: E402
from tvo_core.maps.mapio import load_map  # noqa: E402
from tvo_core.planning import _compiled  # noqa: E402
from tvo_core.planning.planner import plan  # noqa: E402


def maps() -> list[tuple[str, Path]]:
    found = [("building (bundled demo)", ROOT / "maps" / "building.yaml")]
    if SHARED.is_dir():
        found += [(f"{p.parent.name}/{p.stem}", p) for p in sorted(SHARED.glob("*/*.yaml"))]
    return found


def schedule_for(map_path: Path, blocked: np.ndarray, start, goal, folder: Path) -> tuple[Path, np.ndarray]:
    """A schedule whose one closure sits on the route's middle, and the blocked grid it makes."""
    middle = plan(blocked, start, goal).cells
    x, y = (int(v) for v in middle[len(middle) // 2])
    x1, y1, x2, y2 = max(x - 1, 0), max(y - 1, 0), min(x + 2, blocked.shape[1]), min(y + 2, blocked.shape[0])
    closed = blocked.copy()
    closed[y1:y2, x1:x2] = True
    rect = f"[{x1}, {y1}, {x2}, {y2}]"
    closures = f"  - id: box\n    rect: {rect}\n    windows:\n      - always: true\n"
    if numba_astar(closed, *start, *goal) < 0 or closed[start[1], start[0]] or closed[goal[1], goal[0]]:
        closed, closures = blocked, ""
    path = folder / f"{abs(hash(str(map_path)))}.yaml"
    path.write_text(f"version: 1\ntimezone: UTC\nmap: {map_path}\nclosures:\n{closures or '  []'}\n")
    return path, closed


def tvo_plan_ms(argv: list[str]) -> tuple[float, float]:
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        code = tvo(argv)
    assert code == 0, out.getvalue()
    reply = json.loads(out.getvalue())
    return reply["plan_ms"], reply["length"]


TVO = str(Path(sys.executable).with_name("tvo"))  # the installed command, as a user runs it


def fresh(command: list[str], repeat: int = 5, env: dict[str, str] | None = None) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        subprocess.run(command, cwd=ROOT, check=True, capture_output=True, env=env)
        best = min(best, (time.perf_counter() - t0) * 1000)
    return best


def with_cache(folder: str) -> dict[str, str]:
    """The environment for a fresh process whose cache of decoded maps is ``folder`` (or off)."""
    return {**os.environ, "TVO_CACHE_DIR": folder}


def compile_bytecode() -> None:
    """Bytecode for tvo's modules, as an install has it: with PYTHONDONTWRITEBYTECODE set (as
    on this machine) a fresh process would otherwise compile every module from source, each run."""
    subprocess.run([sys.executable, "-m", "compileall", "-q", "tvo_core", "tvo_tui"], cwd=ROOT, check=True)


SCALE = r"""
import json, sys, time
import numpy as np
def rss(field):
    return int(open('/proc/self/status').read().split(field + ':')[1].split()[0]) * 1024
from tvo_core.maps.grid import OccupancyGrid
from tvo_core.maps.mapio import load_map
from tvo_core.planning.planner import blocked_for, plan, warm_up
from benchmarks.peers import far_pair
warm_up()
small = load_map(sys.argv[1])
data = np.repeat(np.repeat(small.data, 2, axis=0), 2, axis=1)
start, goal = far_pair(data != 0)
grid = OccupancyGrid(np.ascontiguousarray(data), small.resolution / 2)
del data, small
import gc; gc.collect()
before = rss('VmRSS') - grid.data.nbytes  # the map's own cells count as planning memory too
open('/proc/self/clear_refs', 'w').write('5')  # the high-water mark starts again from here
t0 = time.perf_counter()
path = plan(blocked_for(grid), start, goal)
ms = (time.perf_counter() - t0) * 1000
figures = {"cells": grid.data.size, "plan_ms": ms, "length": path.length,
           "bytes_per_cell": (rss('VmHWM') - before) / grid.data.size}
if sys.argv[2:] == ["peer"]:  # the plain A* on the same cells, after tvo's memory is measured
    from benchmarks.peers import numba_astar
    blocked = blocked_for(grid)
    numba_astar(blocked[:2, :2], 0, 0, 0, 0)
    t0 = time.perf_counter()
    figures["peer_length"] = numba_astar(blocked, *start, *goal)
    figures["peer_ms"] = (time.perf_counter() - t0) * 1000
print(json.dumps(figures))
"""


def scale() -> dict | None:
    source = SHARED / "robotnik_rbk_warehouse" / "rbk_warehouse.yaml"
    if not source.is_file():
        return None
    runs = [
        json.loads(
            subprocess.run(
                [sys.executable, "-c", SCALE, str(source)], cwd=ROOT, check=True, capture_output=True, text=True
            ).stdout
        )
        for _ in range(3)
    ]
    best = min(runs, key=lambda r: r["plan_ms"])
    peer = json.loads(
        subprocess.run(
            [sys.executable, "-c", SCALE, str(source), "peer"], cwd=ROOT, check=True, capture_output=True, text=True
        ).stdout
    )
    assert abs(peer["peer_length"] - best["length"]) < 1e-6, (peer, best)
    return {**best, "peer_ms": peer["peer_ms"]}


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--json", action="store_true")
    parser.add_argument("--cold", action="store_true", help="only the fresh-process figures")
    args = parser.parse_args()
    numba_astar(np.zeros((2, 2), bool), 0, 0, 1, 1)  # compile (or load) the peer before timing it
    rows, report = [], []
    with tempfile.TemporaryDirectory() as folder:
        for name, map_path in [] if args.cold else maps():
            blocked = load_map(map_path).blocked()
            start, goal = far_pair(blocked)
            schedule, closed = schedule_for(map_path, blocked, start, goal, Path(folder))
            argv = ["plan", str(map_path), "--schedule", str(schedule), "--at", "2026-12-16T12:00",
                    "--start", f"{start[0]},{start[1]}", "--goal", f"{goal[0]},{goal[1]}", "--radius", "0", "--json"]  # fmt: skip
            tvo_plan_ms(argv)
            tvo_ms = min(tvo_plan_ms(argv)[0] for _ in range(3))
            length = tvo_plan_ms(argv)[1]
            peer_ms, peer_length = best_of(lambda: numba_astar(closed, *start, *goal), 3)
            exact = abs(float(peer_length) - length) < 1e-6
            report.append({"map": name, "cells": blocked.size, "tvo_plan_ms": round(tvo_ms, 1),
                           "numba_astar_ms": round(peer_ms, 1), "speedup": round(peer_ms / tvo_ms, 1), "exact": exact})  # fmt: skip
            rows.append([name, f"{blocked.shape[1]}x{blocked.shape[0]}", f"{length:.1f}", f"{tvo_ms:.1f}",
                         f"{peer_ms:.1f}", f"{peer_ms / tvo_ms:.1f}x", "yes" if exact else "NO"])  # fmt: skip
            print(f"  done: {name}", file=sys.stderr, flush=True)
    demo_robot = ["plan", "maps/building.yaml", "--schedule", "schedules/lunch.yaml", "--start", "S", "--goal", "G",
                  "--at", "2026-12-16T12:00", "--robot", "turtlebot"]  # fmt: skip
    demo = [*demo_robot[:-2], "--radius", "0"]  # a point robot (--robot and --radius exclude each other)
    compile_bytecode()
    with tempfile.TemporaryDirectory() as cache:
        cached, off = with_cache(cache), with_cache("off")
        cold = {
            "python_import_numpy_ms": fresh([sys.executable, "-c", "import numpy"]),
            "tvo_plan_demo_first_ms": fresh([TVO, *demo], 1, cached),  # decodes the map, fills the cache
            "tvo_plan_demo_ms": fresh([TVO, *demo], env=cached),
            "tvo_plan_demo_robot_ms": fresh([TVO, *demo_robot], env=cached),
            "tvo_plan_demo_no_cache_ms": fresh([TVO, *demo], env=off),
            "tvo_check_demo_ms": fresh([TVO, "check", "schedules/lunch.yaml"], env=cached),
            "compiled_ahead": _compiled.load() is not None,
        }
    big = None if args.cold else scale()
    if args.json:
        print(json.dumps({"maps": report, "cold_start": cold, "scale": big}, indent=2))
        return
    print(table(rows, ["map", "size", "length", "tvo plan_ms", "numba A* ms", "speed-up", "same length"]))
    print(
        f"\nfresh process (best of 5): python -c 'import numpy' {cold['python_import_numpy_ms']:.0f} ms, "
        f"tvo plan on the demo {cold['tvo_plan_demo_ms']:.0f} ms "
        f"({cold['tvo_plan_demo_ms'] / cold['python_import_numpy_ms']:.1f}x), "
        f"with --robot turtlebot {cold['tvo_plan_demo_robot_ms']:.0f} ms, "
        f"tvo check {cold['tvo_check_demo_ms']:.0f} ms; the very first run (map not yet cached) "
        f"{cold['tvo_plan_demo_first_ms']:.0f} ms, with the cache off "
        f"{cold['tvo_plan_demo_no_cache_ms']:.0f} ms; search compiled ahead of time: "
        f"{'yes' if cold['compiled_ahead'] else 'no (numba at run time)'}"
    )
    if big:
        print(
            f"8000 x 8000 (warehouse x 2), one-shot after loading: {big['plan_ms']:.0f} ms "
            f"(the plain numba A* {big['peer_ms']:.0f} ms, {big['peer_ms'] / big['plan_ms']:.1f}x; same length), "
            f"peak {big['bytes_per_cell']:.1f} bytes per cell (the map's own byte included)"
        )


if __name__ == "__main__":
    main()

"""The planner against its peers, side by side in one run, and the map loader's speed and memory.

    python benchmarks/bench_planner.py            # everything (a few minutes)
    python benchmarks/bench_planner.py --quick    # skip the slow pure-Python peers on big maps

Peers: networkx ``astar_path`` (graph built beforehand), the ``pathfinding`` package's A*
(no corner cutting), ``scipy.sparse.csgraph.dijkstra`` (solve only, graph built beforehand) and
a plain heapq A* in pure Python. Every peer uses the same moves and costs; lengths must agree.
"""

from __future__ import annotations

import argparse
import heapq
import json
import math
import subprocess
import sys
import time

import numpy as np

sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parent.parent))

from benchmarks._common import ROOT, SHARED, best_of, table  # noqa: E402
from benchmarks.peers import far_pair  # noqa: E402
from tests.references import MOVES, SQ2, csr_graph, grid_edges, scipy_solve  # noqa: E402
from tvo_core.maps.mapio import load_map  # noqa: E402
from tvo_core.planning.planner import Planner, plan  # noqa: E402
from tvo_core.planning.with_closures import closed  # noqa: E402
from tvo_core.schedules.checking import load_schedule  # noqa: E402


def python_astar(blocked: np.ndarray, start, goal) -> float:
    """A plain heapq A* in pure Python, octile heuristic, no corner cutting."""
    h, w = blocked.shape
    grid = blocked.tolist()
    gx, gy = goal

    def octile(x, y):
        dx, dy = abs(x - gx), abs(y - gy)
        return max(dx, dy) + (SQ2 - 1) * min(dx, dy)

    g = {start: 0.0}
    heap = [(octile(*start), 0.0, start)]
    closed = set()
    while heap:
        _, cost, node = heapq.heappop(heap)
        if node in closed:
            continue
        if node == goal:
            return cost
        closed.add(node)
        x, y = node
        for dx, dy, step in MOVES:
            nx, ny = x + dx, y + dy
            if not (0 <= nx < w and 0 <= ny < h) or grid[ny][nx]:
                continue
            if dx and dy and (grid[y][nx] or grid[ny][x]):
                continue
            nc = cost + step
            if nc < g.get((nx, ny), math.inf):
                g[(nx, ny)] = nc
                heapq.heappush(heap, (nc + octile(nx, ny), nc, (nx, ny)))
    return math.inf


def networkx_graph(blocked: np.ndarray):
    """The same graph for networkx, nodes as (x, y), each undirected edge once."""
    import networkx as nx

    graph = nx.Graph()
    for xs, ys, nx_, ny_, step in grid_edges(blocked, MOVES[:4:2] + MOVES[4:6]):
        graph.add_weighted_edges_from(
            zip(zip(xs.tolist(), ys.tolist()), zip(nx_.tolist(), ny_.tolist()), [step] * len(xs))
        )
    return graph


def networkx_solve(graph, start, goal) -> float:
    import networkx as nx

    def octile(a, b):
        dx, dy = abs(a[0] - b[0]), abs(a[1] - b[1])
        return max(dx, dy) + (SQ2 - 1) * min(dx, dy)

    return float(nx.astar_path_length(graph, start, goal, heuristic=octile, weight="weight"))


def pathfinding_solve(blocked, start, goal) -> float:
    from pathfinding.core.diagonal_movement import DiagonalMovement
    from pathfinding.core.grid import Grid
    from pathfinding.finder.a_star import AStarFinder

    grid = Grid(matrix=(~blocked).astype(int).tolist())
    finder = AStarFinder(diagonal_movement=DiagonalMovement.only_when_no_obstacle)
    path, _ = finder.find_path(grid.node(*start), grid.node(*goal), grid)
    cells = [(p.x, p.y) for p in path]
    return sum(SQ2 if a[0] != b[0] and a[1] != b[1] else 1.0 for a, b in zip(cells, cells[1:]))


def cases(quick: bool):
    schedule = load_schedule(ROOT / "schedules" / "lunch.yaml")
    building = load_map(schedule.map_path)
    blocked = closed(building.blocked(), schedule.closures)
    yield "building 1279x1327, lunch closure (S->G detour)", blocked, schedule.places["S"], schedule.places["G"]
    rng = np.random.default_rng(30)
    random = rng.random((1327, 1279)) < 0.30
    random[0, 0] = random[-1, -1] = False
    yield "random 30 % 1279x1327, corner to corner", random, (0, 0), (1278, 1326)
    if SHARED.is_dir():
        for name, start, goal in (
            ("strands_uol_mht/uol_mht.yaml", (190, 2), (1817, 1033)),
            ("nav2_random_2000/100by100_15.yaml", None, None),
            ("robotnik_rbk_warehouse/rbk_warehouse.yaml", None, None),
        ):
            grid = load_map(SHARED / name)
            b = grid.blocked()
            if start is None:
                start, goal = far_pair(b)
            yield f"{name.split('/')[0]} {grid.width}x{grid.height}", b, start, goal


def first_search_fresh_process() -> float:
    code = (
        "import time; t0 = time.perf_counter()\n"
        "import numpy as np\n"
        "from tvo_core.planning.planner import plan\n"
        "b = np.zeros((200, 200), bool); b[50:150, 100] = True\n"
        "plan(b, (0, 100), (199, 100))\n"
        "print((time.perf_counter() - t0) * 1000)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT)
    return float(out.stdout.strip())


def load_memory(path) -> tuple[float, float]:
    code = (
        "import time\n"
        "def peak():  # the process's high-water mark of resident memory, in kB\n"
        "    return int(open('/proc/self/status').read().split('VmHWM:')[1].split()[0])\n"
        "from tvo_core.maps.mapio import load_map\n"
        "import numpy, PIL.Image\n"
        "before = peak()\n"
        "t0 = time.perf_counter()\n"
        f"g = load_map({str(path)!r})\n"
        "ms = (time.perf_counter() - t0) * 1000\n"
        "print(ms, (peak() - before) * 1024 / (g.width * g.height))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT)
    ms, per_cell = out.stdout.split()
    return float(ms), float(per_cell)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--quick", action="store_true", help="skip the slow pure-Python peers")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    rows, report = [], []
    for name, blocked, start, goal in cases(args.quick):
        planner = Planner(blocked)  # jump tables built once per grid, as scipy's graph is
        prep_ms = min(Planner(blocked).prepare_ms for _ in range(3))
        tvo_ms, path = best_of(lambda: planner.plan(start, goal), 5)
        astar_ms, astar_path = best_of(lambda: plan(blocked, start, goal, algorithm="astar"), 3)
        t0 = time.perf_counter()
        graph = csr_graph(blocked)
        build_ms = (time.perf_counter() - t0) * 1000
        scipy_ms, scipy_len = best_of(lambda: scipy_solve(graph, blocked, start, goal), 2)
        graph = None  # free it before the next peer builds its own
        big = blocked.size > 5_000_000
        py_ms, py_len = (
            best_of(lambda: python_astar(blocked, start, goal), 1) if not (args.quick and big) else (math.nan, math.nan)
        )
        if not args.quick:
            nxg = networkx_graph(blocked)
            nx_ms, nx_len = best_of(lambda: networkx_solve(nxg, start, goal), 1)
            nxg = None
            pf_ms, pf_len = best_of(lambda: pathfinding_solve(blocked, start, goal), 1)
        else:
            nx_ms = nx_len = pf_ms = pf_len = math.nan
        lengths = [path.length, astar_path.length, scipy_len, py_len, nx_len, pf_len]
        exact = all(math.isnan(v) or abs(v - path.length) < 1e-6 for v in lengths)
        entry = {
            "map": name,
            "length": round(path.length, 3),
            "expanded": path.expanded,
            "tvo_ms": round(tvo_ms, 1),
            "tvo_tables_ms": round(prep_ms, 1),
            "tvo_astar_ms": round(astar_ms, 1),
            "tvo_astar_expanded": astar_path.expanded,
            "python_astar_ms": round(py_ms, 1),
            "scipy_solve_ms": round(scipy_ms, 1),
            "scipy_build_ms": round(build_ms),
            "networkx_ms": round(nx_ms, 1),
            "pathfinding_ms": round(pf_ms, 1),
            "exact": exact,
        }
        report.append(entry)
        rows.append(
            [
                name,
                f"{path.length:.1f}",
                f"{path.expanded:,}",
                f"{tvo_ms:.1f}",
                f"{prep_ms:.1f}",
                f"{astar_ms:.0f}",
                f"{py_ms:.0f}",
                f"{py_ms / tvo_ms:.0f}x",
                f"{scipy_ms:.0f}",
                f"{scipy_ms / tvo_ms:.1f}x",
                f"{nx_ms:.0f}",
                f"{pf_ms:.0f}",
                "yes" if exact else "NO",
            ]
        )
        print(f"  done: {name}", file=sys.stderr, flush=True)
    first = first_search_fresh_process()
    memory = None
    if SHARED.is_dir():
        memory = load_memory(SHARED / "robotnik_rbk_warehouse" / "rbk_warehouse.yaml")
    if args.json:
        print(json.dumps({"searches": report, "first_search_ms": first, "warehouse_load": memory}, indent=2))
        return
    print(
        table(
            rows,
            [
                "map",
                "length",
                "JPS expanded",
                "tvo JPS ms",
                "tables ms",
                "tvo A* ms",
                "heapq A* ms",
                "vs heapq",
                "scipy solve ms",
                "vs scipy",
                "networkx ms",
                "pathfinding ms",
                "same length",
            ],
        )
    )
    print(
        f"\nfirst search in a fresh process, imports included (and numba's cache load without an ahead-of-time build): {first:.0f} ms"
    )
    if memory:
        print(
            f"4000 x 4000 warehouse PNG: loads in {memory[0]:.0f} ms, peak {memory[1]:.2f} bytes per cell above the baseline"
        )


if __name__ == "__main__":
    main()

"""Shared bits for the benchmark scripts: timing, tables, the maps."""

from __future__ import annotations

import os
import statistics
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SHARED = Path(os.environ.get("TVO_SHARED", ROOT.parent / "shared")) / "maps-real"


def best_of(fn, repeat: int = 5) -> tuple[float, object]:
    """Best wall time of ``repeat`` runs in milliseconds, and the last result."""
    times = []
    result = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        result = fn()
        times.append((time.perf_counter() - t0) * 1000.0)
    return min(times), result


def median_of(fn, repeat: int = 5) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append((time.perf_counter() - t0) * 1000.0)
    return statistics.median(times)


#: Every table printed in this run, for ``write_json_if_asked``.
TABLES: list[dict[str, object]] = []


def table(rows: list[list[str]], head: list[str]) -> str:
    """A Markdown table (and, kept in ``TABLES``, the same rows for the run's JSON)."""
    TABLES.append({"head": [str(h) for h in head], "rows": [[str(c) for c in r] for r in rows]})
    widths = [max(len(str(r[i])) for r in rows + [head]) for i in range(len(head))]
    line = lambda r: "| " + " | ".join(str(c).ljust(w) for c, w in zip(r, widths)) + " |"  # noqa: E731
    return "\n".join([line(head), "|" + "|".join("-" * (w + 2) for w in widths) + "|"] + [line(r) for r in rows])


def write_json_if_asked(argv: list[str] | None = None) -> None:
    """``--json FILE`` on the command line: write every table of the run there, so a later run
    can be compared with this one (scripts with figures of their own write those instead)."""
    import json
    import sys

    argv = sys.argv[1:] if argv is None else argv
    if "--json" in argv:
        index = argv.index("--json")
        if index + 1 >= len(argv):
            raise SystemExit("--json needs a file name")
        script = Path(sys.argv[0]).name
        Path(argv[index + 1]).write_text(json.dumps({"script": script, "tables": TABLES}, indent=1) + "\n")

"""Reading big schedules, and how soon the work caps refuse: libyaml's tree (what ``tvo check``,
``tvo timeline`` and ``tvo serve`` read with) against ruamel's round trip (the peer in the same
run: what they all read with before, and what the console's document still uses), then whole
commands on the hostile sizes of issue #27.

    python benchmarks/bench_schedule_parse.py [--json FILE]

Figures are wall seconds, best of three (one for the slow peer on the big file).
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from benchmarks._common import ROOT, table  # noqa: E402
from tvo_core.cli.main import main as tvo  # noqa: E402
from tvo_core.schedules.parsing import round_trip_yaml  # noqa: E402
from tvo_core.schedules.quick_yaml import quick_load  # noqa: E402

BUILDING = ROOT / "maps" / "building.yaml"
HEAD = f"version: 1\ntimezone: UTC\nmap: {BUILDING}\n"


def closures(count: int) -> str:
    return (
        HEAD
        + "closures:\n"
        + "".join(
            f"  - id: c{k}\n    rect: [{k % 1000}, {k % 1200}, {k % 1000 + 9}, {k % 1200 + 9}]\n"
            f'    windows:\n      - between: "{k % 24:02d}:00-{k % 24:02d}:30"\n'
            for k in range(count)
        )
    )


def polygon(count: int) -> str:
    vertices = ", ".join(f"[{500 + (i * 37) % 300}, {600 + (i * 91) % 400}]" for i in range(count))
    return HEAD + f"closures:\n  - id: p\n    polygon: [{vertices}]\n    windows: [{{always: true}}]\n"


def seconds(fn, repeat: int = 3) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def command(argv: list[str]) -> tuple[float, int]:
    code = [0]

    def once() -> None:
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
            code[0] = tvo(argv)

    return seconds(once), code[0]


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--json", metavar="FILE", help="also write the figures as JSON")
    args = parser.parse_args()
    figures: dict[str, float] = {}
    rows = []
    for count in (1_000, 10_000):
        text = closures(count)
        quick = seconds(lambda: quick_load("f.yaml", text))
        ruamel = seconds(lambda: round_trip_yaml().load(text), 1 if count > 1000 else 3)
        figures[f"read_{count}_closures_s"], figures[f"ruamel_{count}_closures_s"] = quick, ruamel
        rows.append(
            [
                f"{count:,} closures ({len(text) / 1e6:.1f} MB)",
                f"{quick:.2f}",
                f"{ruamel:.2f}",
                f"{ruamel / quick:.0f}x",
            ]
        )
    print(table(rows, ["read", "libyaml tree s", "ruamel round trip s", "ratio"]))
    print()
    with tempfile.TemporaryDirectory() as folder:
        many = Path(folder) / "many.yaml"
        many.write_text(closures(10_000))
        big = Path(folder) / "polygon.yaml"
        big.write_text(polygon(100_000))
        cases = {
            "check_10000_closures_s": ["check", str(many)],
            "timeline_10000_closures_s": [
                "timeline",
                str(many),
                "--from",
                "2026-12-14T00:00",
                "--to",
                "2026-12-15T00:00",
            ],
            "refuse_100000_vertex_polygon_s": ["check", str(big)],
        }
        rows = []
        for name, argv in cases.items():
            took, code = command(argv)
            figures[name] = took
            rows.append([" ".join(["tvo", argv[0], Path(argv[1]).name, *argv[2:]]), f"{took:.2f}", str(code)])
    print(table(rows, ["command", "s", "exit"]))
    if args.json:
        Path(args.json).write_text(json.dumps(figures, indent=1) + "\n")


if __name__ == "__main__":
    main()

"""Each speed trick tvo keeps, against the same work without it, so a later run shows whether it
still pays (and one that no longer does can be dropped). Fresh processes where the trick is
about a fresh process.

    python benchmarks/bench_tricks.py [--repeat 5] [--json FILE]

* ahead-of-time kernels (``planning/_compiled.py``, built at install): a fresh ``tvo plan`` on
  the building, against the same with the compiled module hidden (numba's cached JIT kernels);
* numba's BLAS probe skipped (``jit_cache._load_array_support_without_blas``): loading numba's
  array support in a fresh process, against a plain import (which imports ``scipy.linalg``);
* fewer young collections for one-shot commands (``cli/main.py``, ``ONE_SHOT_GC_THRESHOLD``):
  ``tvo timeline`` over a year of a schedule with a closure every quarter hour, against the
  same with Python's default threshold;
* JSON written in one walk (``cli/output.py``, ``to_json``): that year's timeline as JSON,
  against ``json.dumps(indent=2)`` and a pass that folds the short lists back onto one line;
* a schedule parsed once from its map to its check (``checking.Declared.parsed``): ``tvo
  check`` on 2,000 closures, against checking with the tree not handed over.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from benchmarks._common import ROOT, median_of, table, write_json_if_asked  # noqa: E402
from tests.references import folded_json  # noqa: E402


def fresh(code: str, repeat: int, env: dict[str, str] | None = None) -> float:
    """The median wall time (ms) of a fresh Python running ``code``, start-up included."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-c", code], check=True, cwd=ROOT, env=env, capture_output=True)
        times.append((time.perf_counter() - t0) * 1000)
    return statistics.median(times)


PLAN = (
    "from tvo_tui.launcher import main; "
    "main(['plan', 'schedules/lunch.yaml', '--start', 'S', '--goal', 'G', '--at', '2026-12-14T12:00', '--json'])"
)
NO_AOT = "from tvo_core.planning import _compiled; _compiled.load = lambda: None; " + PLAN

BLAS_SKIPPED = "from tvo_core import jit_cache; jit_cache.ensure(); jit_cache._load_array_support_without_blas()"
BLAS_PROBED = "from tvo_core import jit_cache; jit_cache.ensure(); import numba.np.arraymath"

QUARTERLY = """\
version: 1
timezone: Europe/Berlin
closures:
""" + "".join(
    f"  - id: c{i}\n    rect: [{i}, 0, {i + 1}, 1]\n    windows:\n      - cron: '{i % 4 * 15} * * * *'\n        duration: 5m\n"
    for i in range(8)
)


def timeline_code(folder: Path, gc_default: bool) -> str:
    keep = "import gc; gc.set_threshold = lambda *a: None; " if gc_default else ""
    return (
        f"{keep}import sys; sys.stdout = open('/dev/null', 'w'); from tvo_tui.launcher import main; "
        f"main(['timeline', {str(folder / 'quarterly.yaml')!r}, '--from', '2026-01-01T00:00', '--to', '2027-01-01T00:00'])"
    )


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--json", metavar="FILE")
    args = parser.parse_args()
    n = args.repeat
    rows = []
    with_aot, without_aot = fresh(PLAN, n), fresh(NO_AOT, n)
    rows.append(
        ["ahead-of-time kernels: a fresh tvo plan", f"{with_aot:.0f} ms", f"{without_aot:.0f} ms (numba's cached JIT)"]
    )
    skipped, probed = fresh(BLAS_SKIPPED, n), fresh(BLAS_PROBED, n)
    rows.append(
        ["BLAS probe skipped: numba's array support, fresh", f"{skipped:.0f} ms", f"{probed:.0f} ms (plain import)"]
    )
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        (folder / "quarterly.yaml").write_text(QUARTERLY)
        ours, default = fresh(timeline_code(folder, False), n), fresh(timeline_code(folder, True), n)
        rows.append(
            [
                "one-shot GC threshold: tvo timeline, a year of 8 quarter-hourly closures",
                f"{ours:.0f} ms",
                f"{default:.0f} ms (Python's default)",
            ]
        )

        from tvo_core.cli.output import to_json
        from tvo_core.schedules.checking import load_schedule
        from tvo_core.schedules.timeline import timeline
        from tvo_core.schedules.timeparse import iso, parse_instant

        schedule = load_schedule(folder / "quarterly.yaml")
        tz = schedule.tz
        t0, t1 = parse_instant("2026-01-01T00:00", tz), parse_instant("2027-01-01T00:00", tz)
        segments = timeline(schedule.closures, t0, t1, tz)
        payload = {
            "intervals": [
                {"start": iso(s.start, tz), "end": iso(s.end, tz), "active": list(s.active)} for s in segments
            ]
        }
        walk, peer = median_of(lambda: to_json(payload), n), median_of(lambda: folded_json(payload), n)
        assert to_json(payload) == folded_json(payload)  # the same text, byte for byte
        rows.append(
            [
                f"JSON in one walk: that year, {len(segments):,} intervals",
                f"{walk:.0f} ms",
                f"{peer:.0f} ms (json.dumps + fold)",
            ]
        )

        closures = "".join(
            f"  - id: c{i}\n    rect: [{i % 1000}, {i // 1000}, {i % 1000 + 1}, {i // 1000 + 1}]\n    windows:\n      - between: '09:00-10:00'\n"
            for i in range(2000)
        )
        big = folder / "big.yaml"
        big.write_text(f"version: 1\ntimezone: UTC\nmap: {ROOT / 'maps' / 'building.yaml'}\nclosures:\n{closures}")
        check = f"from tvo_tui.launcher import main; main(['check', {str(big)!r}])"
        no_hand_over = (
            "from tvo_core.schedules import checking; real = checking.check_schedule; "
            "checking.check_schedule = lambda *a, parsed=None, **k: real(*a, **k); "
            "import tvo_core.cli.commands.check as c; c.check_schedule = checking.check_schedule; " + check
        )
        once, twice = fresh(check, n), fresh(no_hand_over, n)
        rows.append(["parsed once: tvo check, 2,000 closures", f"{once:.0f} ms", f"{twice:.0f} ms (parsed again)"])
    print(table(rows, ["trick", "with it", "without it"]))
    if os.environ.get("TVO_BENCH_QUIET") is None:
        print("(medians of", n, "runs)")


if __name__ == "__main__":
    main()
    write_json_if_asked()

"""Schedule engine speed: merging 100 active closures; a week's timeline for 200 closures;
``tvo timeline --json`` over a year for 100 closures.

    python benchmarks/bench_schedules.py

Peers in the same run: the paper's way (write the closures into a copy of the map with Python
loops, as Algorithm 2 does) for the merge, and one ``active_at`` call per minute of the week
(what a naive poller would do) for the timeline; for the year, the same command with croniter
walked start by start and the JSON laid out by ``json.dumps(indent=2)`` and a folding pass
(tvo's own way until 2026-12).
"""

from __future__ import annotations

import contextlib
import io
import os
import statistics
import subprocess
import sys
import tempfile
import time
from datetime import timedelta
from pathlib import Path
from unittest import mock

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from ruamel.yaml import YAML  # noqa: E402

from benchmarks._common import ROOT, best_of, table  # noqa: E402
from tests.references import T0, TZ, folded_json, paper_merge, random_closures  # noqa: E402
from tvo_core.cli.main import main as tvo  # noqa: E402
from tvo_core.maps.mapio import load_map  # noqa: E402
from tvo_core.planning.with_closures import closed  # noqa: E402
from tvo_core.schedules.closure import Closure  # noqa: E402
from tvo_core.schedules.timeline import active, timeline  # noqa: E402
from tvo_core.schedules.windows import AlwaysWindow, _croniter_starts  # noqa: E402
from tvo_core.schedules.writing import closure_to_yaml  # noqa: E402


def year_of_timeline(closures: list[Closure], naive: bool) -> tuple[float, int]:
    """``tvo timeline FILE --json`` over a year, in this process: milliseconds and bytes."""
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "year.yaml"
        with path.open("w") as handle:
            YAML().dump(
                {"version": 1, "timezone": "UTC", "closures": [closure_to_yaml(c, TZ) for c in closures]}, handle
            )
        argv = ["timeline", str(path), "--from", "2026-12-14T00:00", "--to", "2027-12-14T00:00", "--json"]
        with contextlib.ExitStack() as stack:
            if naive:
                stack.enter_context(mock.patch("tvo_core.schedules.windows._cron_starts", _croniter_starts))
                stack.enter_context(mock.patch("tvo_core.cli.output.to_json", folded_json))
            out = io.StringIO()

            def once() -> None:
                out.seek(0)
                out.truncate()
                with contextlib.redirect_stdout(out):
                    tvo(argv)

            ms, _ = best_of(once, 1)
        return ms, len(out.getvalue())


FILED_AT = "96940d9"  # main when #14 ("a year's timeline ... at least 5x faster") was filed


def year_against_filed(closures: list[Closure]) -> tuple[float, float] | None:
    """``tvo timeline --json`` over a year in fresh processes: this tree and the tree at
    :data:`FILED_AT` (a git worktree), alternately, median of three; same bytes checked. None
    without git history."""
    with tempfile.TemporaryDirectory() as folder:
        old = Path(folder) / "old"
        made = subprocess.run(
            ["git", "-C", str(ROOT), "worktree", "add", "--detach", str(old), FILED_AT], capture_output=True
        )
        if made.returncode:
            return None
        try:
            path = Path(folder) / "year.yaml"
            with path.open("w") as handle:
                yaml = {"version": 1, "timezone": "UTC", "closures": [closure_to_yaml(c, TZ) for c in closures]}
                YAML().dump(yaml, handle)
            code = (
                "import sys; from tvo_core.cli.main import main; sys.exit(main(['timeline', sys.argv[1], "
                "'--from', '2026-12-14T00:00', '--to', '2027-12-14T00:00', '--json']))"
            )
            times: dict[Path, list[float]] = {ROOT: [], old: []}
            outputs: dict[Path, bytes] = {}
            for _ in range(3):
                for tree in (ROOT, old):
                    start = time.perf_counter()
                    run = subprocess.run(
                        [sys.executable, "-c", code, str(path)],
                        capture_output=True,
                        check=True,
                        env={**os.environ, "PYTHONPATH": str(tree)},
                        cwd=folder,
                    )
                    times[tree].append((time.perf_counter() - start) * 1000)
                    outputs[tree] = run.stdout
            assert outputs[ROOT] == outputs[old], "the same JSON, byte for byte"
            return statistics.median(times[ROOT]), statistics.median(times[old])
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(old)], capture_output=True)


def main() -> None:
    rng = np.random.default_rng(1)
    base = load_map(ROOT / "maps" / "building.yaml").blocked()
    hundred = [Closure(f"a{i}", c.shape, windows=(AlwaysWindow(),)) for i, c in enumerate(random_closures(100, rng))]
    merge_ms, merged = best_of(lambda: closed(base, hundred), 20)
    paper_ms, reference = best_of(lambda: paper_merge(base, [c.shape for c in hundred]), 3)
    assert np.array_equal(merged, reference)
    two_hundred = random_closures(200, rng)
    week_ms, segments = best_of(lambda: timeline(two_hundred, T0, T0 + timedelta(days=7), TZ), 3)
    minutes = [T0 + timedelta(minutes=m) for m in range(0, 7 * 24 * 60, 60)]  # hourly, then scaled
    poll_ms, _ = best_of(lambda: [active(two_hundred, t, TZ) for t in minutes], 1)
    year = random_closures(100, np.random.default_rng(1))
    year_ms, year_bytes = year_of_timeline(year, naive=False)
    naive_ms, naive_bytes = year_of_timeline(year, naive=True)
    assert year_bytes == naive_bytes
    filed = year_against_filed(year)
    rows = [
        [
            "effective grid, 100 active closures, 1279x1327",
            f"{merge_ms:.2f} ms",
            f"{paper_ms:.0f} ms (the paper's Algorithm 2 loops, fixed: j reset for every row)",
            "< 5 ms",
        ],
        [
            "timeline, 200 closures, one week",
            f"{week_ms:.0f} ms ({len(segments)} segments)",
            f"{poll_ms * 60:.0f} ms (active_at every minute, extrapolated from hourly)",
            "< 200 ms",
        ],
        [
            f"tvo timeline --json, 100 closures, one year ({year_bytes / 1e6:.0f} MB)",
            f"{year_ms:.0f} ms",
            f"{naive_ms:.0f} ms (croniter walked start by start; json indent + fold), {naive_ms / year_ms:.1f}x",
            ">= 5x",
        ],
    ]
    if filed is not None:
        rows.append(
            [
                "the same, each in a fresh process (median of 3)",
                f"{filed[0]:.0f} ms",
                f"{filed[1]:.0f} ms (tvo at {FILED_AT}, when #14 was filed), {filed[1] / filed[0]:.1f}x",
                ">= 5x",
            ]
        )
    print(table(rows, ["what", "tvo", "peer in the same run", "target"]))


if __name__ == "__main__":
    main()

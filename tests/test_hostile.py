"""The hostile corpus (tests/hostile.py), in parts that spread over the workers, each part one
process under a memory limit and each case under a CPU-time limit: every case ends cleanly (exit
0, 1 or 2 as expected, the error naming what is wrong), none escapes with a traceback, none runs
past its CPU limit or out of memory. CPU time, not wall time: a busy machine fails no case."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from .helpers import ROOT

MANY = int(os.environ.get("TVO_HOSTILE_MANY") or 2000)  # closures in the big-file case (10,000 locally)
PARTS = 4


@pytest.mark.parametrize("part", range(PARTS))
def test_every_hostile_case_ends_cleanly(tmp_path, part):
    out = subprocess.run(
        [
            sys.executable,
            str(ROOT / "tests" / "hostile.py"),
            str(tmp_path / "corpus"),
            str(MANY),
            str(part),
            str(PARTS),
        ],
        capture_output=True,
        text=True,
        timeout=1800,  # a hang-stopper for a broken build; each case has its own CPU limit
        cwd=ROOT,
    )
    assert out.returncode == 0, out.stderr[-2000:]
    rows = [json.loads(line) for line in out.stdout.splitlines()]
    assert len(rows) >= 12
    unclean = [
        f"{r['name']}: exit {r['code']} (expected {r['expected']}); {r['escaped'] or r['stderr'][-200:]}"
        for r in rows
        if r["escaped"] or r["code"] not in r["expected"] or (r["phrase"] and r["phrase"] not in r["stderr"])
    ]
    assert unclean == []
    assert all("Traceback" not in r["stderr"] for r in rows)


def test_the_parts_cover_the_whole_corpus(tmp_path):
    sys.path.insert(0, str(ROOT / "tests"))
    try:
        import hostile
    finally:
        sys.path.remove(str(ROOT / "tests"))
    total = len(hostile.cases(tmp_path, many=10))
    assert total >= 50 and sum(len(range(p, total, PARTS)) for p in range(PARTS)) == total

"""The hostile corpus (tests/hostile.py), run in one worker under a memory limit, each case
under an alarm: every case ends cleanly (exit 0, 1 or 2 as expected, the error naming what is
wrong), none escapes with a traceback, none hangs or runs out of memory."""

from __future__ import annotations

import json
import os
import subprocess
import sys

from .helpers import ROOT

MANY = int(os.environ.get("TVO_HOSTILE_MANY") or 2000)  # closures in the big-file case (10,000 locally)


def test_every_hostile_case_ends_cleanly(tmp_path):
    out = subprocess.run(
        [sys.executable, str(ROOT / "tests" / "hostile.py"), str(tmp_path / "corpus"), str(MANY)],
        capture_output=True,
        text=True,
        timeout=600,
        cwd=ROOT,
    )
    assert out.returncode == 0, out.stderr[-2000:]
    rows = [json.loads(line) for line in out.stdout.splitlines()]
    assert len(rows) >= 50
    unclean = [
        f"{r['name']}: exit {r['code']} (expected {r['expected']}); {r['escaped'] or r['stderr'][-200:]}"
        for r in rows
        if r["escaped"] or r["code"] not in r["expected"] or (r["phrase"] and r["phrase"] not in r["stderr"])
    ]
    assert unclean == []
    assert all("Traceback" not in r["stderr"] for r in rows)
    assert max(r["seconds"] for r in rows) < 30

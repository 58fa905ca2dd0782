"""A read-only install with a read-only HOME still plans: numba gets a cache folder it can write."""

from __future__ import annotations

import os
import subprocess
import sys

from .helpers import ROOT


def test_a_writable_install_keeps_numbas_own_cache(monkeypatch, tmp_path):
    from tvo_core import jit_cache

    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    monkeypatch.setattr(jit_cache, "_done", False)
    assert jit_cache.ensure(tmp_path / "pkg" / "__pycache__") is None
    assert "NUMBA_CACHE_DIR" not in os.environ


def test_nothing_writable_falls_back_to_a_folder_of_its_own_and_says_so(monkeypatch, tmp_path, capsys):
    from tvo_core import jit_cache

    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    monkeypatch.setattr(jit_cache, "_done", False)
    monkeypatch.setattr(jit_cache, "_writable", lambda folder: False)
    monkeypatch.setattr(jit_cache.tempfile, "gettempdir", lambda: str(tmp_path))
    chosen = jit_cache.ensure()
    assert chosen is not None and os.environ["NUMBA_CACHE_DIR"] == chosen and os.path.isdir(chosen)
    assert "read-only" in capsys.readouterr().err
    monkeypatch.setattr(jit_cache, "_done", False)
    assert jit_cache.ensure() is None  # a cache folder is set now: left alone


def test_plan_runs_in_a_fresh_process_with_numba_pointed_at_its_own_folder(tmp_path):
    """The fallback's folder works for a real compile and search (a fresh cache there). The A*
    kernel is always numba's (the install may have compiled the jump point search ahead of time)."""
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"), HOME=str(tmp_path / "no-home"))
    code = (
        "from tvo_core.planning.planner import plan; import numpy as np; "
        "print(plan(np.zeros((5, 5), bool), (0, 0), (4, 4), algorithm='astar').length)"
    )
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert abs(float(out.stdout) - 4 * 2**0.5) < 1e-9
    assert any((tmp_path / "cache").rglob("*.nbi")), "the kernels were cached in the folder given"

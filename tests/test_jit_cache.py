"""A read-only install with a read-only HOME still plans: numba gets a cache folder it can write."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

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


@pytest.mark.parametrize("planted", ["open to all", "another owner", "a symlink"])
def test_a_folder_someone_else_made_first_is_never_given_to_numba(monkeypatch, tmp_path, capsys, planted):
    """numba unpickles the index files in its cache folder: a folder another user created at the
    fixed name (with their pickles in it) would run their code as ours."""
    import stat

    from tvo_core import jit_cache

    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    monkeypatch.setattr(jit_cache, "_done", False)
    monkeypatch.setattr(jit_cache, "_writable", lambda folder: False)
    monkeypatch.setattr(jit_cache.tempfile, "gettempdir", lambda: str(tmp_path))
    monkeypatch.setattr(jit_cache.tempfile, "tempdir", str(tmp_path))
    fixed = tmp_path / f"tvo-numba-{os.getuid()}"
    if planted == "a symlink":
        (tmp_path / "theirs").mkdir(mode=0o700)
        fixed.symlink_to(tmp_path / "theirs")
    else:
        fixed.mkdir()
        (fixed / "planning_0123").mkdir()
        (fixed / "planning_0123" / "_sight.pull-62.py311.nbi").write_bytes(b"a pickle of theirs")
        fixed.chmod(0o777)
        if planted == "another owner":
            if os.geteuid() != 0:
                pytest.skip("making a folder another user's needs root")
            fixed.chmod(0o700)
            os.chown(fixed, 23456, 23456)
    chosen = jit_cache.ensure()
    assert chosen is not None and os.environ["NUMBA_CACHE_DIR"] == chosen
    assert os.path.realpath(chosen) != os.path.realpath(fixed), "never the planted folder"
    info = os.lstat(chosen)
    assert stat.S_ISDIR(info.st_mode) and info.st_uid == os.getuid() and not info.st_mode & 0o077
    assert "not this user's alone" in capsys.readouterr().err


def test_a_private_folder_of_ours_at_the_fixed_name_is_used_again(monkeypatch, tmp_path):
    from tvo_core import jit_cache

    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    monkeypatch.setattr(jit_cache, "_writable", lambda folder: False)
    monkeypatch.setattr(jit_cache.tempfile, "gettempdir", lambda: str(tmp_path))
    chosen = []
    for _ in range(2):
        monkeypatch.setattr(jit_cache, "_done", False)
        monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
        chosen.append(jit_cache.ensure())
    assert chosen[0] == chosen[1] == str(tmp_path / f"tvo-numba-{os.getuid()}"), "kernels cached across runs"


def test_writability_is_tried_not_asked(tmp_path):
    from tvo_core import jit_cache

    assert jit_cache._writable(tmp_path / "missing" / "deeper")
    locked = tmp_path / "locked"
    locked.mkdir()
    if os.geteuid() == 0:  # root may write anywhere a permission bit forbids; a full file system is the real test
        return
    locked.chmod(0o500)
    assert not jit_cache._writable(locked)

"""Shared test helpers: hand-drawn grids, the real maps folder, running the CLI."""

from __future__ import annotations

import gc
import heapq
import io
import math
import os
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
SHARED = Path(os.environ.get("TVO_SHARED", ROOT.parent / "shared"))
MAPS_REAL = SHARED / "maps-real"

needs_real_maps = pytest.mark.skipif(not MAPS_REAL.is_dir(), reason="../shared/maps-real is not present")


def blocked_from(rows: str) -> np.ndarray:
    """A boolean grid from lines of '#' (blocked) and '.' (free); blank lines are ignored."""
    lines = [line.strip() for line in rows.strip().splitlines() if line.strip()]
    return np.array([[c == "#" for c in line] for line in lines], dtype=bool)


def find(rows: str, mark: str) -> tuple[int, int]:
    lines = [line.strip() for line in rows.strip().splitlines() if line.strip()]
    for y, line in enumerate(lines):
        if mark in line:
            return line.index(mark), y
    raise KeyError(mark)


def steps(blocked: np.ndarray, x: int, y: int) -> Iterator[tuple[int, int, float]]:
    """The planner's moves from (x, y): the eight neighbours free in ``blocked``, a diagonal only
    with both cells beside it free (no corner cutting), each with its cost."""
    h, w = blocked.shape
    for dx in (-1, 0, 1):
        for dy in (-1, 0, 1):
            if dx == dy == 0:
                continue
            nx, ny = x + dx, y + dy
            if not (0 <= nx < w and 0 <= ny < h) or blocked[ny, nx]:
                continue
            if dx and dy and (blocked[y, nx] or blocked[ny, x]):
                continue
            yield nx, ny, (math.sqrt(2) if dx and dy else 1.0)


def brute_dijkstra(blocked: np.ndarray, start: tuple[int, int], goal: tuple[int, int]) -> float:
    """Reference shortest length: plain Dijkstra over every cell, same moves as the planner."""
    dist = {start: 0.0}
    heap = [(0.0, start)]
    while heap:
        d, (x, y) = heapq.heappop(heap)
        if (x, y) == goal:
            return d
        if d > dist[(x, y)]:
            continue
        for nx, ny, cost in steps(blocked, x, y):
            if d + cost < dist.get((nx, ny), math.inf):
                dist[(nx, ny)] = d + cost
                heapq.heappush(heap, (d + cost, (nx, ny)))
    return math.inf


def run_tvo(*args: str, cwd: Path | None = None, stdin: str | None = None) -> subprocess.CompletedProcess:
    """``tvo ARGS`` through the installed entry point's ``main``, in this process: its exit code,
    output and errors as a process would give them. A fresh process costs a second of imports
    (numpy, numba) and most of the CLI tests' time; what is about the process itself (the
    launcher, a closed pipe, signals, the service) uses :func:`run_tvo_process`."""
    from tvo_tui.launcher import main

    out, err = (io.TextIOWrapper(io.BytesIO(), encoding="utf-8", newline="") for _ in "oe")
    saved = sys.stdin, sys.stdout, sys.stderr
    here, collecting = os.getcwd(), gc.get_threshold()  # main tunes the collector for one-shot runs
    sys.stdin, sys.stdout, sys.stderr = io.StringIO(stdin or ""), out, err
    widthless = "COLUMNS" not in os.environ
    os.environ.setdefault("COLUMNS", "80")  # argparse's width for a process writing to a pipe
    try:
        if cwd is not None:
            os.chdir(cwd)
        try:
            code = main(list(args))
        except SystemExit as exc:  # argparse's errors and --help, as the process would exit
            code = exc.code if isinstance(exc.code, int) else int(exc.code is not None)
    finally:
        sys.stdin, sys.stdout, sys.stderr = saved
        os.chdir(here)
        if widthless:
            os.environ.pop("COLUMNS", None)
        gc.set_threshold(*collecting)
    out.flush()
    err.flush()
    text = [stream.buffer.getvalue().decode() for stream in (out, err)]  # type: ignore[attr-defined]
    return subprocess.CompletedProcess(["tvo", *args], code, *text)


def run_tvo_process(*args: str, cwd: Path | None = None, stdin: str | None = None) -> subprocess.CompletedProcess:
    """Run the installed entry point in a subprocess, as a user would."""
    return subprocess.run(
        [sys.executable, "-m", "tvo_tui.launcher", *args],
        capture_output=True,
        text=True,
        cwd=cwd,
        input=stdin,
        timeout=300,
    )


def fuzz_examples(default: int) -> int:
    """Examples per property: ``default``, or TVO_FUZZ for a long local hunt."""
    return int(os.environ.get("TVO_FUZZ") or default)

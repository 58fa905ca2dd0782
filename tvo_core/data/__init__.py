"""The files that ship with tvo: the paper's two maps and their schedules.

``maps/`` and ``schedules/`` here are the repository's top-level folders (linked), so the demo
opens from any directory after ``pip install .``.
"""

from __future__ import annotations

from pathlib import Path

DATA = Path(__file__).resolve().parent
MAPS = DATA / "maps"
SCHEDULES = DATA / "schedules"


def demo_schedule() -> Path:
    """The console's demo: Experiment 2's building with its lunch closure."""
    return SCHEDULES / "lunch.yaml"

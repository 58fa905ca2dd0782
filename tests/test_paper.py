"""The paper's results come out of the shipped files."""

from __future__ import annotations

import json

import numpy as np
import pytest

from tvo_core.data import MAPS, SCHEDULES, demo_schedule
from tvo_core.maps.mapio import load_map
from tvo_core.paper import reproduce
from tvo_core.planning.with_closures import closed
from tvo_core.schedules.checking import load_schedule

from .helpers import ROOT, run_tvo


@pytest.fixture(scope="module")
def result():
    return reproduce()


def test_maps_have_the_paper_sizes():
    lab = load_map(MAPS / "lab.yaml")
    building = load_map(MAPS / "building.yaml")
    assert (lab.width, lab.height) == (444, 490)
    assert (building.width, building.height) == (1279, 1327)
    for grid in (lab, building):
        counts = grid.counts()
        assert grid.resolution == 0.05
        assert counts["free"] and counts["occupied"] and counts["unknown"], "walls, floor and unknown outside"


def test_experiment2_table1_within_one_percent(result):
    e2 = result["experiment2"]
    assert e2["start"] == [499, 82] and e2["goal"] == [760, 1255]
    assert e2["without"]["nodes"] == ["S", "n5", "n1", "n2", "G"]
    assert e2["with"]["nodes"] == ["S", "n5", "n4", "n3", "n2", "G"]
    assert e2["without"]["length"] == pytest.approx(2038, rel=0.01)
    assert e2["with"]["length"] == pytest.approx(2450, rel=0.01)
    assert e2["with"]["active"] == ["cafeteria"]


def test_experiment1_active_at_5_gone_at_25(result):
    e1 = result["experiment1"]
    assert e1["t5"]["active"] == ["left-corridor"] and e1["t25"]["active"] == []
    assert e1["t5"]["nodes"] == ["S", "right", "G"]
    assert e1["t25"]["nodes"] == ["S", "left", "G"]
    assert e1["t25"]["length"] < e1["t5"]["length"] / 3


def test_the_cafeteria_closure_spans_its_passage_and_covers_real_walls():
    schedule = load_schedule(SCHEDULES / "lunch.yaml")
    grid = load_map(schedule.map_path)
    rect = schedule.closure("cafeteria").shape
    assert rect.as_list() == [576, 1161, 596, 1214] and (rect.width, rect.height) == (20, 53)
    under = grid.data[rect.slices()]
    assert (under == 100).any(), "the box overlaps the passage's walls"
    base = grid.blocked()
    merged = closed(base, schedule.closures)
    assert merged[rect.slices()].all()
    assert np.array_equal(base, grid.blocked()), "lifting it leaves the walls"


def test_packaged_data_is_the_repository_folders():
    assert (ROOT / "maps").resolve() == MAPS.resolve()
    assert (ROOT / "schedules").resolve() == SCHEDULES.resolve()
    assert demo_schedule().exists()


def test_reproduce_cli_json():
    out = run_tvo("reproduce", "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert set(data["experiment2"]) >= {"start", "goal", "without", "with"}
    assert set(data["experiment2"]["without"]) >= {"length", "nodes"}
    text = run_tvo("reproduce").stdout
    assert "2038" in text and "2450" in text and "S -> n5 -> n4 -> n3 -> n2 -> G" in text


def test_shipped_schedules_check_clean():
    for name in ("lunch.yaml", "experiment1.yaml"):
        out = run_tvo("check", str(SCHEDULES / name))
        assert out.returncode == 0, out.stderr


def test_algorithm_2_as_printed_fills_one_row_and_ours_fills_the_rectangle():
    """The paper's Algorithm 2 never resets j <- x1 for each row: only row y1 is set."""
    import numpy as np

    from tvo_core.maps.geometry import Rect
    from tvo_core.schedules.closure import Closure

    from .references import paper_merge

    def as_printed(base, r):
        grid = base.copy()
        i, j = r.y1, r.x1
        while i < r.y2:
            while j < r.x2:
                grid[i, j] = True
                j += 1
            i += 1
        return grid

    rect = Rect(576, 1161, 596, 1214)  # Experiment 2's obstacle
    base = np.zeros((1327, 1279), bool)
    assert as_printed(base, rect).sum() == 20, "one row of 20 cells: the passage stays open"
    ours = closed(base, [Closure("cafeteria", rect)])
    assert ours.sum() == 20 * 53 and np.array_equal(ours, paper_merge(base, [rect]))

"""The simulated laser and Algorithm 1: ranges, noise, the inverse model, a mapped site."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tvo_core.data import MAPS
from tvo_core.maps.grid import FREE, OCCUPIED, UNKNOWN, OccupancyGrid
from tvo_core.maps.mapio import load_map
from tvo_core.robot.model import PRESETS
from tvo_core.sensing.laser import UHG_08LX, LaserModel, scan
from tvo_core.sensing.mapping import LogOddsMap
from tvo_core.sensing.survey import agreement, survey

from .helpers import MAPS_REAL, needs_real_maps, run_tvo

RES = 0.05


def room(size=80):
    """A square room: walls on the border, free inside (0.05 m cells, 4 m across)."""
    data = np.zeros((size, size), np.int8)
    data[0, :] = data[-1, :] = data[:, 0] = data[:, -1] = OCCUPIED
    return OccupancyGrid(data, RES)


def test_uhg08lx_geometry():
    assert UHG_08LX.beams == 751  # 270 degrees every 0.36 degrees, both ends included
    angles = UHG_08LX.angles()
    assert angles[0] == pytest.approx(-math.radians(135)) and angles[-1] == pytest.approx(math.radians(135))
    assert UHG_08LX.max_range == 8.0


def test_ranges_to_the_walls_are_exact_without_noise():
    grid = room()
    # The robot at the room's centre (2 m, 2 m); walls' inner faces at 0.05 m and 3.95 m.
    s = scan(grid, 2.0, 2.0, 0.0, model=LaserModel(fov=math.radians(180), increment=math.radians(90)))
    right, ahead, left = s.ranges  # -90, 0, +90 degrees
    assert ahead == pytest.approx(1.95, abs=1e-9)  # to x = 3.95
    assert left == pytest.approx(1.95, abs=1e-9) and right == pytest.approx(1.95, abs=1e-9)
    diagonal = scan(grid, 2.0, 2.0, math.radians(45), model=LaserModel(fov=0.0, increment=1.0)).ranges[0]
    assert diagonal == pytest.approx(1.95 * math.sqrt(2), abs=1e-9)


def test_nothing_in_range_reads_max_range():
    data = np.zeros((400, 400), np.int8)
    s = scan(OccupancyGrid(data, RES), 1.0, 10.0, 0.0, model=LaserModel(fov=0.0, increment=1.0))
    assert s.ranges[0] == 8.0 and len(s.hits()) == 0


def test_noise_is_seeded_and_within_the_datasheet_bounds():
    grid = load_map(MAPS / "lab.yaml")
    x, y = 64.5 * RES, (490 - 435.5) * RES
    exact = scan(grid, x, y, math.pi / 2)
    a = scan(grid, x, y, math.pi / 2, rng=np.random.default_rng(5))
    b = scan(grid, x, y, math.pi / 2, rng=np.random.default_rng(5))
    assert np.array_equal(a.ranges, b.ranges)
    hit = exact.ranges < 8.0
    error = np.abs(a.ranges - exact.ranges)[hit]
    bound = np.where(exact.ranges[hit] <= 1.0, 0.030, 0.03 * exact.ranges[hit])
    assert (error <= bound + 1e-12).all() and error.max() > 0


def test_inverse_model_marks_free_before_the_hit_occupied_at_it_prior_behind():
    grid = room()
    laser = LaserModel(fov=math.radians(359.64), increment=math.radians(0.36))
    m = LogOddsMap(grid)
    s = scan(grid, 2.0, 2.0, 0.0, model=laser)
    m.integrate(s, laser)
    row = 40  # the robot's row (y = 2 m)
    assert m.log_odds[row, 60] < 0, "free along the beam"
    assert m.log_odds[row, 79] > 0, "occupied at the wall the beam hit"
    outside = OccupancyGrid(np.zeros((80, 200), np.int8), RES)
    beyond = LogOddsMap(outside)
    wall = np.zeros((80, 200), np.int8)
    wall[:, 100] = OCCUPIED
    s2 = scan(OccupancyGrid(wall, RES), 2.0, 2.0, 0.0, model=laser)
    beyond.integrate(s2, laser)
    assert beyond.log_odds[40, 120] == 0, "cells behind the obstacle keep the prior"
    built = beyond.to_grid()
    assert built.data[40, 120] == UNKNOWN


def test_surveyed_lab_agrees_with_the_ground_truth_and_knows_the_route():
    truth = load_map(MAPS / "lab.yaml")
    result = survey(truth, [(64, 435), (397, 336), (66, 240)], PRESETS["turtlebot"], seed=2)
    assert agreement(result.built, truth) >= 0.95
    on_route = result.built.data[result.route[:, 1], result.route[:, 0]]
    assert np.mean(on_route == FREE) > 0.9, "most of the free space along the route is known"
    truth_free = truth.data == FREE
    assert np.mean(result.built.data[truth_free] == FREE) > 0.3
    assert result.scans > 100


def test_map_build_cli_writes_a_loadable_map(tmp_path):
    out = run_tvo(
        "map",
        "build",
        str(MAPS / "lab.yaml"),
        "--waypoints",
        "64,435",
        "66,240",
        "-o",
        str(tmp_path / "built"),
        "--seed",
        "1",
        "--json",
    )
    assert out.returncode == 0, out.stderr
    built = load_map(tmp_path / "built.yaml")
    truth = load_map(MAPS / "lab.yaml")
    assert (built.width, built.height, built.resolution, built.origin) == (
        truth.width,
        truth.height,
        truth.resolution,
        truth.origin,
    )
    import json

    report = json.loads(out.stdout)
    assert report["agreement"] >= 0.95 and report["scans"] > 10
    bad = run_tvo("map", "build", str(MAPS / "lab.yaml"), "--waypoints", "0,0", "66,240", "-o", str(tmp_path / "x"))
    assert bad.returncode == 1 and "Traceback" not in bad.stderr


@needs_real_maps
@pytest.mark.parametrize(
    "folder, waypoints",
    [
        ("nav2_depot/depot.yaml", ["50,150", "300,40", "560,100", "420,280", "100,280"]),
        ("tum_kitchen/tum_kitchen.yaml", ["30,60", "100,60", "100,180", "40,200"]),
    ],
)
def test_built_walls_are_where_the_walls_are(tmp_path, folder, waypoints):
    """The issue's figures, through the command a user runs: precision at least 85 % exactly and
    98 % within a cell, recall within a cell at least 90 %, agreement at least 97 %."""
    import json

    truth = MAPS_REAL / folder
    out = run_tvo(
        "map",
        "build",
        str(truth),
        "--waypoints",
        *waypoints,
        "-o",
        str(tmp_path / "built"),
        "--seed",
        "3",
        "--truth",
        str(truth),
        "--json",
    )
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    assert report["precision"] >= 0.85 and report["precision_within_1"] >= 0.98
    assert report["recall_within_1"] >= 0.90 and report["agreement"] >= 0.97

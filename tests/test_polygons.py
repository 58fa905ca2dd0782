"""Closures of any shape: one coverage rule, checked polygons, the robot's body clear of them,
and the Vector Object export that Nav2 reads."""

from __future__ import annotations

import json
import math

import numpy as np
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from tvo_core.maps.geometry import Rect
from tvo_core.maps.grid import OccupancyGrid
from tvo_core.maps.polygon import Polygon, problem, shape_mask
from tvo_core.nav2.masks import closure_cells
from tvo_core.nav2.vector_objects import read_vector_objects, vector_objects, write_vector_objects
from tvo_core.planning.footprint import blocks, grown_mask, square_distance
from tvo_core.planning.planner import plan
from tvo_core.planning.with_closures import plan_with
from tvo_core.schedules.checking import check_schedule, load_schedule
from tvo_core.schedules.closure import Closure
from tvo_core.schedules.document import ScheduleDocument
from tvo_core.schedules.windows import AlwaysWindow

from .helpers import fuzz_examples, run_tvo
from .references import polygon_cells_brute

N = 16  # the little map the property tests draw on


@st.composite
def star_polygons(draw):
    """Simple polygons (vertices sorted by angle round a centre), on the half-pixel grid, so
    vertices and edges often pass exactly through cell centres: the boundary cases."""
    n = draw(st.integers(3, 9))
    angles = sorted(draw(st.lists(st.floats(0, 2 * math.pi, exclude_max=True), min_size=n, max_size=n, unique=True)))
    radii = draw(st.lists(st.floats(1, 7), min_size=n, max_size=n))
    cx, cy = draw(st.floats(4, 12)), draw(st.floats(4, 12))
    return tuple(
        (round((cx + r * math.cos(a)) * 2) / 2, round((cy + r * math.sin(a)) * 2) / 2) for a, r in zip(angles, radii)
    )


@settings(max_examples=fuzz_examples(60), deadline=None)
@given(star_polygons())
def test_a_polygon_covers_exactly_the_cells_whose_centres_it_holds(vertices):
    polygon = Polygon(vertices)
    why = problem(polygon)
    if why is not None and "covers no cell" not in why:
        return  # a star with repeated or collinear vertices: refused, tested below
    assert np.array_equal(shape_mask(polygon, N, N), polygon_cells_brute(vertices, N, N))


@settings(max_examples=fuzz_examples(40), deadline=None)
@given(st.integers(-3, 14), st.integers(-3, 14), st.integers(1, 10), st.integers(1, 10))
def test_a_rect_and_the_polygon_of_its_corners_cover_the_same_cells(x, y, w, h):
    rect = Rect(x, y, x + w, y + h)
    corners = Polygon(((x, y), (x + w, y), (x + w, y + h), (x, y + h)))
    assert np.array_equal(shape_mask(rect, N, N), shape_mask(corners, N, N))
    assert rect.area == corners.area


def test_rotating_a_square_by_a_quarter_turn_about_a_cell_centre_rotates_its_coverage():
    # A square tilted by 30 degrees, so its edges cut cells at all sorts of places.
    c = (8.5, 8.5)
    square = [(c[0] + 5 * math.cos(a), c[1] + 5 * math.sin(a)) for a in np.radians([30, 120, 210, 300])]
    turned = [(c[0] - (y - c[1]), c[1] + (x - c[0])) for x, y in square]  # 90 degrees about the centre
    a, b = shape_mask(Polygon(tuple(square)), 17, 17), shape_mask(Polygon(tuple(turned)), 17, 17)
    assert a.sum() > 40 and np.array_equal(np.rot90(a, k=-1), b)


def test_bad_polygons_are_refused_with_a_reason():
    assert "at least three" in problem(Polygon(((0, 0), (4, 0))))
    assert "repeats vertex 1" in problem(Polygon(((0, 0), (4, 0), (4, 4), (0, 0))))
    assert "one line" in problem(Polygon(((0, 0), (2, 2), (5, 5))))
    assert "crosses itself" in problem(Polygon(((0, 0), (4, 4), (4, 0), (0, 4))))  # a bow tie
    assert "crosses itself" in problem(Polygon(((0, 0), (6, 0), (6, 6), (3, 0), (0, 6))))  # touches its own edge
    assert "covers no cell" in problem(Polygon(((0.6, 0.6), (0.9, 0.6), (0.9, 0.9))))
    assert problem(Polygon(((0, 0), (6, 0), (6, 6), (3, 2), (0, 6)))) is None  # concave is fine


def test_the_robots_disc_stays_as_clear_of_a_polygon_as_of_a_rect():
    """Grown by the robot's radius, a polygon closes every cell within that distance of a cell
    it covers (squares), as walls and rects do; checked cell by cell."""
    diamond = Polygon(((20, 8), (32, 20), (20, 32), (8, 20)))
    covered = np.argwhere(shape_mask(diamond, 40, 40))
    radius = 3.4
    grown = grown_mask((40, 40), [diamond], radius)
    for y in range(40):
        for x in range(40):
            near = min(square_distance((x, y), (cx, cy)) for cy, cx in covered) <= radius
            assert grown[y, x] == near
            if (x + y) % 7 == 0:
                assert blocks(diamond, (x, y), radius) == near
    rect = Rect(10, 10, 20, 14)
    as_polygon = Polygon(((10, 10), (20, 10), (20, 14), (10, 14)))
    assert np.array_equal(grown_mask((40, 40), [rect], radius), grown_mask((40, 40), [as_polygon], radius))


def test_a_diagonal_polygon_closes_a_diagonal_hall_that_a_rect_cannot():
    # A hall running corner to corner; a thin slanted band across it closes it.
    free = np.ones((60, 60), bool)
    yy, xx = np.mgrid[0:60, 0:60]
    hall = np.abs(xx - yy) <= 6
    blocked = ~hall & free
    start, goal = (3, 3), (56, 56)
    assert plan(blocked, start, goal).length > 0
    band = Closure("band", Polygon(((22, 36), (36, 22), (40, 26), (26, 40))), windows=(AlwaysWindow(),))
    try:
        plan_with(blocked, [band], start, goal, grow=1.5)
        raise AssertionError("the band should close the hall")
    except Exception as exc:  # NoPathError names the band
        assert "band" in str(exc)


def _site(tmp_path, closures_yaml: str) -> tuple:
    pixels = np.full((40, 60), 254, np.uint8)
    from PIL import Image

    Image.fromarray(pixels).save(tmp_path / "m.pgm")
    (tmp_path / "m.yaml").write_text(
        "image: m.pgm\nresolution: 0.5\norigin: [-10.0, 5.0, 0.5235987755982988]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n"
    )
    path = tmp_path / "s.yaml"
    path.write_text(f"version: 1\ntimezone: UTC\nmap: m.yaml\nclosures:\n{closures_yaml}")
    return path, tmp_path / "m.yaml"


def test_tvo_check_names_each_bad_polygon_with_its_line(tmp_path):
    closures = """\
  - id: two
    polygon: [[1, 1], [5, 5]]
    windows: [{always: true}]
  - id: bowtie
    polygon: [[0, 0], [8, 8], [8, 0], [0, 8]]
    windows: [{always: true}]
  - id: flat
    polygon: [[0, 0], [2, 2], [4, 4]]
    windows: [{always: true}]
  - id: again
    polygon: [[0, 0], [4, 0], [4, 4], [0, 0]]
    windows: [{always: true}]
  - id: tiny
    polygon: [[3.6, 3.6], [3.9, 3.6], [3.9, 3.9]]
    windows: [{always: true}]
  - id: away
    polygon: [[100, 100], [110, 100], [110, 110]]
    windows: [{always: true}]
  - id: both
    rect: [1, 1, 4, 4]
    polygon: [[1, 1], [4, 1], [4, 4]]
    windows: [{always: true}]
  - id: words
    polygon: [[1, 1], [nine, 1], [4, 4]]
    windows: [{always: true}]
  - id: edge
    polygon: [[50, 30], [70, 30], [70, 50], [50, 50]]
    windows: [{always: true}]
"""
    path, _ = _site(tmp_path, closures)
    out = run_tvo("check", str(path), "--json")
    assert out.returncode == 2 and "Traceback" not in out.stderr
    found = {(p["line"], p["severity"]): p["message"] for p in json.loads(out.stdout)["problems"]}
    assert "at least three vertices" in found[(6, "error")]
    assert "crosses itself" in found[(9, "error")]
    assert "one line" in found[(12, "error")]
    assert "repeats vertex 1" in found[(15, "error")]
    assert "covers no cell" in found[(18, "error")]
    assert "outside the map" in found[(21, "error")]
    assert "one shape" in found[(25, "error")]
    assert "vertex 2" in found[(28, "error")]
    assert "partly outside the map" in found[(31, "warning")]


def test_vertices_in_metres_use_the_maps_origin_and_yaw_and_survive_an_edit(tmp_path):
    closures = """\
  - id: lobby
    polygon: [["-5m", "9m"], ["-2m", "9m"], ["-2m", "12m"]]   # metres, through the map's yaw
    windows: [{always: true}]
"""
    path, map_path = _site(tmp_path, closures)
    from tvo_core.maps.mapio import load_map

    grid = load_map(map_path)
    schedule = load_schedule(path, grid=grid)
    lobby = schedule.closure("lobby").shape
    assert isinstance(lobby, Polygon)
    for (px, py), world in zip(lobby.vertices, [(-5, 9), (-2, 9), (-2, 12)]):
        wx, wy = grid.pixel_to_world(px, py)
        assert math.isclose(wx, world[0], abs_tol=1e-9) and math.isclose(wy, world[1], abs_tol=1e-9)
    # An edit of the label leaves the vertices as the operator wrote them, in metres.
    doc = ScheduleDocument.open(path, grid=grid)
    doc.put(Closure("lobby", lobby, "Lobby", schedule.closure("lobby").windows))
    doc.save(overwrite=True)
    text = path.read_text()
    assert '["-5m", "9m"]' in text and "label: Lobby" in text
    # A moved polygon is written in pixels.
    doc.put(Closure("lobby", lobby.translated(1, 0), "Lobby", schedule.closure("lobby").windows))
    doc.save(overwrite=True)
    again = load_schedule(path, grid=grid).closure("lobby").shape
    assert again == lobby.translated(1, 0)
    # Without a map, metres cannot be read: said, with the line.
    (tmp_path / "nomap.yaml").write_text(path.read_text().replace("map: m.yaml\n", "") + "\n")
    _, problems = check_schedule(tmp_path / "nomap.yaml")
    assert not [p for p in problems if p.severity == "error"]  # it was saved in pixels
    (tmp_path / "nomap2.yaml").write_text(
        "version: 1\ntimezone: UTC\nclosures:\n" + closures.replace("id: lobby", "id: lobby2")
    )
    _, problems = check_schedule(tmp_path / "nomap2.yaml")
    assert any(p.line == 5 and "needs the map" in p.message for p in problems)


def test_vector_object_export_round_trips_to_the_same_cells(tmp_path):
    closures = """\
  - id: slant
    polygon: [[10.5, 4], [30, 10.5], [26.5, 30], [8, 20.5]]
    windows: [{always: true}]
  - id: box-1
    rect: [40, 5, 52, 17]
    windows: [{always: true}]
  - id: later
    rect: [1, 30, 5, 35]
    windows: [{between: "23:00-23:30"}]
"""
    path, map_path = _site(tmp_path, closures)
    out = run_tvo(
        "export", str(map_path), "--schedule", str(path), "--at", "2026-12-14T12:00:00Z",
        "--format", "nav2-vo", "-o", str(tmp_path / "out"), "--json",
    )  # fmt: skip
    assert out.returncode == 0, out.stderr
    result = json.loads(out.stdout)
    assert result["active"] == ["slant", "box-1"] and result["vector_objects"].endswith("out.vo.yaml")
    params = yaml.safe_load((tmp_path / "out.vo.yaml").read_text())["vector_object_server"]["ros__parameters"]
    assert params["shapes"] == ["closure_slant", "closure_box_1"]
    assert params["closure_slant"]["type"] == "polygon" and params["closure_slant"]["value"] == 100
    assert len(params["closure_slant"]["points"]) > 8, "the outline of the covered cells, on their corners"
    from tvo_core.maps.mapio import load_map

    grid = load_map(map_path)
    polygons = read_vector_objects(tmp_path / "out.vo.yaml", grid)
    schedule = load_schedule(path, grid=grid)
    want = closure_cells(grid, [schedule.closure("slant"), schedule.closure("box-1")])
    got = np.zeros(grid.shape, bool)
    for polygon in polygons:
        got |= shape_mask(polygon, grid.width, grid.height)
    assert want.sum() > 300 and np.array_equal(got, want)
    # The raster keepout mask is written beside it, as before.
    assert (tmp_path / "out.yaml").exists() and (tmp_path / "out.pgm").exists()


def test_an_empty_export_is_a_valid_file(tmp_path):
    grid = OccupancyGrid(np.zeros((10, 10), np.int8), 0.1, (0.0, 0.0, 0.0))
    assert "shapes" not in vector_objects(grid, [])["vector_object_server"]["ros__parameters"]
    path = write_vector_objects(grid, [], tmp_path / "none.vo.yaml")
    assert read_vector_objects(path, grid) == []
    # Exported again at the next change: replaced, as the mask is.
    box = Closure("box", Rect(1, 1, 4, 4), windows=(AlwaysWindow(),))
    write_vector_objects(grid, [box], path)
    assert read_vector_objects(path, grid) == [Polygon(((1, 1), (4, 1), (4, 4), (1, 4)))]


def test_hostile_polygons_are_refused_quickly_and_big_ones_rasterise_in_blocks(monkeypatch):
    assert "beyond any map" in problem(Polygon(((0, 0), (1e300, 0), (0, 1e300))))
    assert "more than any map" in problem(Polygon(((0, 0), (2e9, 0), (0, 2e9))))  # near enough, too big
    assert "at most 10,000" in problem(Polygon(tuple((float(i), float(i * i % 7)) for i in range(10_001))))
    # Rows in blocks give the same cells as all at once.
    from tvo_core.maps import polygon as module

    ring = Polygon(((3.2, 1.5), (40.5, 9.9), (30.1, 44.5), (2.5, 30.5), (12.5, 20.5)))
    whole = shape_mask(ring, 48, 48)
    monkeypatch.setattr(module, "CHUNK_CELLS", 100)
    assert np.array_equal(shape_mask(ring, 48, 48), whole) and ring.area == int(whole.sum())

"""What the robots get is what tvo plans with, held against emulations of Nav2's own code
(tests/nav2_emulation.py, written from its sources) and, where it builds, the real GraphicsMagick."""

from __future__ import annotations

import json
import os
import shutil
import struct
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st
from PIL import Image

from tvo_core.maps.geometry import Rect
from tvo_core.maps.grid import OCCUPIED, UNKNOWN, OccupancyGrid
from tvo_core.maps.mapio import load_map
from tvo_core.maps.nav2_rules import grey_of_rgb
from tvo_core.maps.polygon import Polygon
from tvo_core.nav2.masks import closure_cells, keepout_mask
from tvo_core.nav2.outline import outline
from tvo_core.nav2.params import RELEASES, keepout_params
from tvo_core.nav2.vector_objects import vector_objects
from tvo_core.planning.footprint import grown_mask
from tvo_core.robot.model import PRESETS
from tvo_core.schedules.closure import Closure
from tvo_core.schedules.windows import AlwaysWindow

from . import nav2_emulation as nav2
from .helpers import MAPS_REAL, ROOT, fuzz_examples, needs_real_maps, run_tvo

RULES = ("current", "humble")
FIXTURE = json.loads((ROOT / "tests" / "fixtures" / "nav2_parameters.json").read_text())


def write_map(folder: Path, pixels: np.ndarray, *, name: str = "m", image_mode: str | None = None, **fields) -> Path:
    suffix = ".pgm" if pixels.ndim == 2 and pixels.dtype == np.uint8 and image_mode is None else ".png"
    image = Image.fromarray(pixels, image_mode) if image_mode else Image.fromarray(pixels)
    image.save(folder / f"{name}{suffix}")
    doc = {"image": f"{name}{suffix}", "resolution": 0.05, "origin": [0.0, 0.0, 0.0], "negate": 0}
    doc.update({"occupied_thresh": 0.65, "free_thresh": 0.196}, **fields)
    path = folder / f"{name}.yaml"
    path.write_text(yaml.safe_dump(doc))
    return path


# --- both loaders, exactly --------------------------------------------------------------------


REAL_MAPS = (
    sorted(p.relative_to(MAPS_REAL).as_posix() for p in MAPS_REAL.glob("*/*.yaml")) if MAPS_REAL.is_dir() else []
)


@needs_real_maps
def test_the_real_maps_are_all_there():
    assert len(REAL_MAPS) == 11


@needs_real_maps
@pytest.mark.parametrize("name", REAL_MAPS)
def test_every_real_map_reads_as_nav2_reads_it(name):
    path = MAPS_REAL / name
    image = nav2.read_magick(path.parent / yaml.safe_load(path.read_text())["image"])
    for rules in RULES:
        ours = load_map(path, rules=rules).data
        theirs = nav2.load_map_server(path, rules, image)
        assert np.array_equal(ours, theirs), f"{rules}: {int((ours != theirs).sum())} cells differ"


@needs_real_maps
def test_uos_cic_is_read_as_current_nav2_reads_it_and_planned_on_those_cells():
    path = MAPS_REAL / "uos_cic" / "cic.yaml"
    current, humble = load_map(path, rules="current").counts(), load_map(path, rules="humble").counts()
    # Counted from the real GraphicsMagick's grey (tests/oracles/gm_grey.cpp): RGBA, alpha 255 throughout.
    assert (current["free"], current["unknown"]) == (525_910, 896_284)
    assert (humble["free"], humble["unknown"]) == (1_421_455, 1_147)
    now = run_tvo("plan", "--radius", "0", str(path), "--start", "603,193", "--goal", "56,1325", "--json")
    before = run_tvo(
        "plan", "--radius", "0", str(path), "--start", "603,193", "--goal", "56,1325", "--json", "--nav2", "humble"
    )
    assert json.loads(now.stdout)["length"] == pytest.approx(1520.0, abs=0.05)
    assert json.loads(before.stdout)["length"] == pytest.approx(1368.9, abs=0.05)
    info = run_tvo("map", "info", str(path))
    assert "read as     Nav2 current" in info.stdout and "humble" in info.stdout and "895,953" in info.stdout


SYNTHETIC_THRESHOLDS = [
    (0.65, 0.196),
    (1.0, 0.0),  # depot_speed's: the ends sit on the thresholds
    (1 - 90 / 255, 1 - 205 / 255),  # exactly at pixel values: inclusive against strict
    (0.5, 0.25),
]


@pytest.mark.parametrize("mode", ["trinary", "scale", "raw"])
@pytest.mark.parametrize("negate", [0, 1])
@pytest.mark.parametrize("thresholds", SYNTHETIC_THRESHOLDS)
def test_synthetic_images_in_every_mode_read_as_nav2_reads_them(tmp_path, mode, negate, thresholds):
    rng = np.random.default_rng(7)
    grey = np.arange(256, dtype=np.uint8).reshape(16, 16)
    rgb = rng.integers(0, 256, (16, 16, 3), dtype=np.uint8)
    rgba = np.dstack([rgb, rng.choice(np.array([0, 1, 128, 254, 255], np.uint8), (16, 16))])
    la = np.dstack([grey, rgba[..., 3]])
    palette = Image.fromarray(rgb).quantize(64)
    palette_t = palette.copy()
    palette_t.info["transparency"] = 3
    occ, free = thresholds
    fields = {"mode": mode, "negate": negate, "occupied_thresh": occ, "free_thresh": free}
    images = {
        "grey": write_map(tmp_path, grey, name="grey", **fields),
        "grey16": write_map(tmp_path, (grey.astype(np.uint16) * 257 + 100).astype(np.uint16), name="g16", **fields),
        "rgb": write_map(tmp_path, rgb, name="rgb", **fields),
        "rgba": write_map(tmp_path, rgba, name="rgba", **fields),
        "la": write_map(tmp_path, la, name="la", image_mode="LA", **fields),
    }
    for name, image in (("pal", palette), ("palt", palette_t)):
        image.save(tmp_path / f"{name}.png", transparency=3) if name == "palt" else image.save(tmp_path / f"{name}.png")
        doc = {"image": f"{name}.png", "resolution": 0.05, "origin": [0, 0, 0], **fields}
        (tmp_path / f"{name}.yaml").write_text(yaml.safe_dump(doc))
        images[name] = tmp_path / f"{name}.yaml"
    for name, path in images.items():
        for rules in RULES:
            ours = load_map(path, rules=rules).data
            theirs = nav2.load_map_server(path, rules)
            assert np.array_equal(ours, theirs), f"{name}, {rules}: {int((ours != theirs).sum())} cells differ"


def test_the_two_rule_sets_differ_where_the_sources_say():
    """Inclusive thresholds (current) against strict (humble), on a pixel exactly at free_thresh;
    alpha below 255 unknown (current) against averaged into the shade (humble, trinary)."""
    from tvo_core.maps.nav2_rules import current_table, humble_table

    free_exact = 1 - 205 / 255
    assert current_table("trinary", False, 0.65, free_exact)[205] == 0  # occ <= free: free
    assert humble_table(1, 255, "trinary", False, 0.65, free_exact)[205] == UNKNOWN  # not occ < free
    assert current_table("trinary", False, 1 - 90 / 255, 0.196)[90] == OCCUPIED  # occ >= occupied_thresh
    assert humble_table(1, 255, "trinary", False, 1 - 90 / 255, 0.196)[90] == UNKNOWN


@settings(max_examples=fuzz_examples(40), deadline=None)
@given(
    st.integers(0, 2**32 - 1),
    st.sampled_from(["trinary", "scale", "raw"]),
    st.booleans(),
    st.floats(0.0, 1.0),
    st.floats(0.0, 1.0),
    st.sampled_from(["L", "RGB", "RGBA", "LA"]),
)
def test_random_images_and_thresholds_read_as_nav2_reads_them(tmp_path_factory, seed, mode, negate, a, b, kind):
    occ, free = max(a, b), min(a, b)
    if not free < occ:
        return
    folder = tmp_path_factory.mktemp("img")
    rng = np.random.default_rng(seed)
    shape = {"L": (6, 7), "RGB": (6, 7, 3), "RGBA": (6, 7, 4), "LA": (6, 7, 2)}[kind]
    pixels = rng.integers(0, 256, shape, dtype=np.uint8)
    path = write_map(
        folder, pixels, image_mode="LA" if kind == "LA" else None,
        mode=mode, negate=int(negate), occupied_thresh=occ, free_thresh=free,
    )  # fmt: skip
    for rules in RULES:
        assert np.array_equal(load_map(path, rules=rules).data, nav2.load_map_server(path, rules))


def _gm_oracle(tmp_path: Path) -> Path:
    """tests/oracles/gm_grey.cpp built against the machine's Magick++, or a skip."""
    config = shutil.which("GraphicsMagick++-config")
    compiler = shutil.which("g++")
    if not (config and compiler):
        pytest.skip("GraphicsMagick++ (libgraphicsmagick++1-dev) or g++ is not installed")
    flags = subprocess.run([config, "--cppflags", "--cxxflags", "--ldflags", "--libs"], capture_output=True, text=True)
    binary = tmp_path / "gm_grey"
    built = subprocess.run(
        [compiler, "-O1", "-o", str(binary), str(ROOT / "tests" / "oracles" / "gm_grey.cpp"), *flags.stdout.split()],
        capture_output=True,
        text=True,
    )
    assert built.returncode == 0, built.stderr[-2000:]
    return binary


def _gm_grey(binary: Path, image: Path, tmp_path: Path) -> tuple[np.ndarray, np.ndarray | None]:
    out = tmp_path / "out.raw"
    subprocess.run([str(binary), str(image), str(out)], check=True, timeout=120)
    raw = out.read_bytes()
    width, height, matte = struct.unpack("<3I", raw[:12])
    n = width * height
    grey = np.frombuffer(raw[12 : 12 + n], np.uint8).reshape(height, width)
    alpha = np.frombuffer(raw[12 + n : 12 + 2 * n], np.uint8).reshape(height, width) if matte else None
    return grey, alpha


def test_graphicsmagick_itself_makes_the_grey_tvo_computes(tmp_path):
    """The real library (Debian's GraphicsMagick, Q16, as Ubuntu's ROS packages link): every
    8-bit RGB colour's grey in one 4096 x 4096 image, alpha channels, palettes and the real RGB
    and RGBA maps (a grey image GraphicsMagick leaves as it is)."""
    binary = _gm_oracle(tmp_path)
    values = np.arange(256, dtype=np.uint8)
    rgb = np.empty((1 << 24, 3), np.uint8)
    rgb[:, 0], rgb[:, 1], rgb[:, 2] = (
        np.repeat(values, 1 << 16),
        np.tile(np.repeat(values, 256), 256),
        np.tile(values, 1 << 16),
    )
    rgb = rgb.reshape(4096, 4096, 3)
    Image.fromarray(rgb).save(tmp_path / "every.ppm")  # an RGB file that is quick to write and read
    grey, alpha = _gm_grey(binary, tmp_path / "every.ppm", tmp_path)
    assert alpha is None and np.array_equal(grey_of_rgb(rgb), grey)
    rng = np.random.default_rng(3)
    rgba = rng.integers(0, 256, (64, 64, 4), dtype=np.uint8)
    Image.fromarray(rgba).save(tmp_path / "rgba.png")
    grey, alpha = _gm_grey(binary, tmp_path / "rgba.png", tmp_path)
    magick = nav2.read_magick(tmp_path / "rgba.png")
    assert np.array_equal(nav2.gm_grayscale_char(magick), grey) and np.array_equal(alpha, rgba[..., 3])
    Image.fromarray(rgba[..., :3]).quantize(32).save(tmp_path / "pal.png", transparency=5)
    grey, alpha = _gm_grey(binary, tmp_path / "pal.png", tmp_path)
    magick = nav2.read_magick(tmp_path / "pal.png")
    assert np.array_equal(nav2.gm_grayscale_char(magick), grey) and np.array_equal(magick.alpha // 257, alpha)
    colour_maps = ("racecar_stata_basement/stata_basement.png", "uos_cic/cic.png")  # RGB, RGBA
    for image in [MAPS_REAL / name for name in colour_maps] if MAPS_REAL.is_dir() else []:
        grey, alpha = _gm_grey(binary, image, tmp_path)
        magick = nav2.read_magick(image)
        assert np.array_equal(nav2.gm_grayscale_char(magick), grey), image.name
        assert (alpha is None) == (not magick.matte), image.name


def test_a_schedule_names_the_nav2_rules_of_its_site(tmp_path):
    pixels = np.full((20, 30), 254, np.uint8)
    pixels[:, 14] = 205  # exactly at free_thresh below: free by the current rules, unknown by Humble's
    write_map(tmp_path, pixels, free_thresh=1 - 205 / 255)
    body = "version: 1\ntimezone: UTC\nmap: m.yaml\n{nav2}closures: []\n"
    schedule = tmp_path / "s.yaml"
    schedule.write_text(body.format(nav2="nav2: humble\n"))
    plan = (
        "plan",
        "--radius",
        "0",
        str(tmp_path / "m.yaml"),
        "--start",
        "2,10",
        "--goal",
        "27,10",
        "--schedule",
        str(schedule),
    )
    assert run_tvo(*plan).returncode == 1  # Humble: the grey wall is unknown, no way across
    assert run_tvo(*plan, "--nav2", "current").returncode == 0  # the flag wins over the file
    schedule.write_text(body.format(nav2=""))
    assert run_tvo(*plan).returncode == 0  # current by default
    schedule.write_text(body.format(nav2="nav2: iron\n"))
    out = run_tvo("check", str(schedule))
    said = out.stdout + out.stderr
    assert out.returncode == 2 and "s.yaml:4: error: nav2 'iron'" in said and "current or humble" in said


# --- masks that change only the closure cells -------------------------------------------------


def _site_with_unknown() -> OccupancyGrid:
    data = np.zeros((40, 60), np.int8)
    data[:, :3] = UNKNOWN
    data[10:30, 40:55] = UNKNOWN  # an unmapped room, partly under a closure
    data[0, :] = OCCUPIED
    data[20, 10:30] = OCCUPIED
    return OccupancyGrid(data, 0.05, (-1.25, 3.5, 0.0))


CLOSURES = [
    Closure("box", Rect(35, 5, 50, 18), windows=(AlwaysWindow(),)),
    Closure("slant", Polygon(((5.5, 25.5), (20.5, 22.5), (24.5, 36.5), (8.5, 38.5))), windows=(AlwaysWindow(),)),
]


def _as_received(grid: OccupancyGrid, tmp_path: Path, closures, grow_m: float = 0.0) -> np.ndarray:
    """The keepout mask as tvo writes it, read back by map_server's current loader (rows up)."""
    from tvo_core.maps.mapio import save_map

    meta, _ = save_map(keepout_mask(grid, closures, grow_m=grow_m), tmp_path / "keepout")
    return nav2.load_map_server(meta, "current")[::-1]


def _costmap(grid: OccupancyGrid) -> np.ndarray:
    return nav2.costmap_from_grid(grid.data[::-1])


@pytest.mark.parametrize("grow", ["0", "turtlebot"])
def test_the_keepout_mask_closes_the_closures_and_changes_nothing_else(tmp_path, grow):
    grid = _site_with_unknown()
    grow_m = PRESETS[grow].planning_radius if grow in PRESETS else 0.0
    received = _as_received(grid, tmp_path, CLOSURES, grow_m)
    mask = nav2.Mask(received, grid.origin[0], grid.origin[1], grid.resolution)
    before = _costmap(grid)
    after = nav2.keepout_process(before, grid.origin[:2], grid.resolution, mask)
    closed = closure_cells(grid, CLOSURES, grow_m)[::-1]
    assert (before == nav2.NO_INFORMATION).sum() > 300, "the site has unknown space, some under a closure"
    assert np.all(after[closed] == nav2.LETHAL_OBSTACLE)
    assert np.array_equal(after[~closed], before[~closed]), "outside the closures the costmap is as it was"


def test_a_free_background_would_have_erased_the_unknown_space(tmp_path):
    """The flaw the unknown background fixes, shown on the same emulation."""
    grid = _site_with_unknown()
    received = _as_received(grid, tmp_path, CLOSURES)
    free_background = np.where(received == nav2.OCC_GRID_OCCUPIED, received, 0).astype(np.int8)
    mask = nav2.Mask(free_background, grid.origin[0], grid.origin[1], grid.resolution)
    before = _costmap(grid)
    after = nav2.keepout_process(before, grid.origin[:2], grid.resolution, mask)
    assert (before == nav2.NO_INFORMATION).sum() > (after == nav2.NO_INFORMATION).sum() == 0


def _vo_costmap(grid: OccupancyGrid, closures, grow_m: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    params = vector_objects(grid, closures, grow_m=grow_m)["vector_object_server"]["ros__parameters"]
    yaml.safe_load(yaml.safe_dump(params))  # plain data a parameter file can hold
    mask = nav2.vector_object_map(params)
    before = _costmap(grid)
    return before, nav2.keepout_process(before, grid.origin[:2], grid.resolution, mask)


@pytest.mark.parametrize("grow", [0.0, 0.187])
def test_vector_objects_close_exactly_the_cells_tvo_closes_and_nothing_else(grow):
    grid = _site_with_unknown()
    before, after = _vo_costmap(grid, CLOSURES, grow)
    closed = closure_cells(grid, CLOSURES, grow)[::-1]
    assert np.all(after[closed] == nav2.LETHAL_OBSTACLE)
    assert np.array_equal(after[~closed], before[~closed])


def test_polygons_with_vertices_on_cell_centres_are_filled_as_tvo_covers_them():
    """The issue's case: corners at cell centres (as the console places them); filled by the
    server from their outline, column 595 included."""
    grid = OccupancyGrid(np.zeros((1300, 700), np.int8), 0.05, (0.0, 0.0, 0.0))
    polygon = Polygon(((576.5, 1161.5), (595.5, 1161.5), (595.5, 1213.5), (576.5, 1213.5)))
    closure = Closure("p", polygon, windows=(AlwaysWindow(),))
    params = vector_objects(grid, [closure])["vector_object_server"]["ros__parameters"]
    mask = nav2.vector_object_map(params)
    filled = np.zeros(grid.shape, bool)
    ys, xs = np.nonzero(mask.data == OCCUPIED)
    # the server's grid cell (mx, my) is the map's cell at the same world point (rows up)
    ox = round((mask.origin_x - grid.origin[0]) / grid.resolution)
    oy = round((mask.origin_y - grid.origin[1]) / grid.resolution)
    filled[grid.height - 1 - (ys + oy), xs + ox] = True
    want = closure_cells(grid, [closure])
    assert want[:, 595].any() and np.array_equal(filled, want)


@settings(max_examples=fuzz_examples(40), deadline=None)
@given(st.lists(st.tuples(st.floats(0.0, 30.0), st.floats(0.0, 20.0)), min_size=3, max_size=7), st.booleans())
def test_random_polygons_reach_nav2_as_tvo_covers_them(points, grow):
    from tvo_core.maps.polygon import problem

    polygon = Polygon(tuple(points))
    if problem(polygon) is not None:
        return
    grid = OccupancyGrid(np.zeros((24, 34), np.int8), 0.1, (12.3, -4.7, 0.0))
    closure = Closure("r", polygon, windows=(AlwaysWindow(),))
    grow_m = 0.15 if grow else 0.0
    before, after = _vo_costmap(grid, [closure], grow_m)
    closed = closure_cells(grid, [closure], grow_m)[::-1]
    assert np.all(after[closed] == nav2.LETHAL_OBSTACLE) and np.array_equal(after[~closed], before[~closed])


@settings(max_examples=fuzz_examples(60), deadline=None)
@given(st.integers(0, 2**32 - 1), st.floats(0.1, 0.9))
def test_any_set_of_cells_is_one_outline_the_centre_rule_fills_exactly(seed, density):
    rng = np.random.default_rng(seed)
    cells = rng.random((9, 11)) < density
    corners = outline(cells)
    xs, ys = [float(x) for x, _ in corners], [float(y) for _, y in corners]
    filled = np.zeros_like(cells)
    for y in range(cells.shape[0]):
        for x in range(cells.shape[1]):
            filled[y, x] = bool(corners) and nav2.point_in_polygon(x + 0.5, y + 0.5, xs, ys)
    assert np.array_equal(filled, cells)


def test_nothing_active_is_a_file_the_server_starts_with(tmp_path):
    out = run_tvo(
        "export", str(ROOT / "maps" / "building.yaml"), "--schedule", str(ROOT / "schedules" / "lunch.yaml"),
        "--at", "2026-12-14T10:00", "-o", str(tmp_path / "x"), "--format", "nav2-vo",
    )  # fmt: skip
    assert out.returncode == 0, out.stderr
    text = (tmp_path / "x.vo.yaml").read_text()
    params = yaml.safe_load(text)["vector_object_server"]["ros__parameters"]
    assert "shapes" not in params and params["default_value"] == -1  # no untyped empty list for rclcpp
    assert "&" not in text and "{" not in text, "block mappings, no anchors: what rcl's parser reads"
    mask = nav2.vector_object_map(params)
    assert mask.data.shape == (1, 1) and mask.data[0, 0] == nav2.OCC_GRID_UNKNOWN


def test_coordinates_float32_cannot_hold_are_refused_before_anything_is_written(tmp_path):
    from tvo_core.errors import ExportError

    grid = OccupancyGrid(np.zeros((10, 10), np.int8), 0.001, (4.0e5, 0.0, 0.0))
    with pytest.raises(ExportError, match="float32"):
        vector_objects(grid, [Closure("far", Rect(1, 1, 4, 4), windows=(AlwaysWindow(),))])


# --- --grow: the body kept out in Nav2 too ------------------------------------------------------


def test_export_grow_closes_every_cell_within_the_robots_radius(tmp_path):
    args = (
        "export", str(ROOT / "maps" / "building.yaml"), "--schedule", str(ROOT / "schedules" / "lunch.yaml"),
        "--at", "2026-12-14T12:00", "-o", str(tmp_path / "k"),
    )  # fmt: skip
    plain = run_tvo(*args, "--json")
    grown = run_tvo(*args[:-1], str(tmp_path / "g"), "--grow", "turtlebot", "--json")
    assert plain.returncode == grown.returncode == 0, grown.stderr
    assert json.loads(grown.stdout)["grow_m"] == pytest.approx(PRESETS["turtlebot"].planning_radius)
    grid = load_map(ROOT / "maps" / "building.yaml")
    from tvo_core.schedules.checking import load_schedule

    cafeteria = load_schedule(ROOT / "schedules" / "lunch.yaml", grid=grid).closure("cafeteria")
    radius = PRESETS["turtlebot"].planning_radius / grid.resolution
    want = grown_mask(grid.shape, [cafeteria.shape], radius)
    got = load_map(tmp_path / "g.yaml").data == OCCUPIED
    assert np.array_equal(got, want) and got.sum() > (load_map(tmp_path / "k.yaml").data == OCCUPIED).sum()
    # every cell whose square is within the radius of the closure's squares: the planner's rule
    ys, xs = np.nonzero(want)
    assert want.sum() == len(ys)
    bad = run_tvo(*args, "--grow", "wide")
    assert bad.returncode == 2 and "--grow 'wide'" in bad.stderr and "Traceback" not in bad.stderr
    effective = run_tvo(*args, "--grow", "0.3", "--effective")
    assert effective.returncode == 2 and "inflation layer" in effective.stderr


def test_serve_publishes_grown_masks_by_the_schedules_nav2_rules(tmp_path):
    from .console_helpers import site_copy

    schedule = site_copy(tmp_path)
    out = tmp_path / "out"
    proc = subprocess.run(
        [
            sys.executable, "-m", "tvo_tui.launcher", "serve", str(schedule), "--out", str(out),
            "--clock-start", "2026-12-14T12:00", "--until", "2026-12-14T12:00:01", "--grow", "p3dx",
        ],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    grid = load_map(tmp_path / "maps" / "building.yaml")
    from tvo_core.schedules.checking import load_schedule

    cafeteria = load_schedule(schedule, grid=grid).closure("cafeteria")
    mask = load_map(out / "keepout.yaml").data
    want = grown_mask(grid.shape, [cafeteria.shape], PRESETS["p3dx"].planning_radius / grid.resolution)
    assert np.array_equal(mask == OCCUPIED, want) and np.all(mask[~want] == UNKNOWN)


# --- Nav2 configuration, per release ----------------------------------------------------------


@pytest.mark.parametrize("distro", list(RELEASES))
def test_nav2_params_use_only_the_names_that_release_declares(tmp_path, distro):
    facts = FIXTURE[distro]
    rel = RELEASES[distro]
    assert rel.commit == facts["commit"]
    variants = [False, True] if rel.vector_objects else [False]
    assert ("vector_object_server" in facts) == rel.vector_objects
    for vo in variants:
        out = run_tvo("nav2", "params", "--distro", distro, "-o", str(tmp_path / "p.yaml"), "--mask", "/x/keepout.yaml", *(["--vector-objects"] if vo else []))  # fmt: skip
        assert out.returncode == 0, out.stderr
        doc = yaml.safe_load((tmp_path / "p.yaml").read_text())
        assert doc == keepout_params(distro, keepout_yaml="" if vo else "/x/keepout.yaml", vector_objects=vo)
        info = doc[rel.info_server]["ros__parameters"]
        assert set(info) <= set(facts["costmap_filter_info_server"]) and info["type"] == 0
        assert (info["base"], info["multiplier"]) == (0.0, 1.0)
        manager = doc[rel.lifecycle_manager]["ros__parameters"]
        assert set(manager) <= set(facts["lifecycle_manager"])
        if vo:
            assert info["mask_topic"] == "vo_map" and "vector_object_server" in manager["node_names"]
        else:
            server = doc[rel.mask_server]["ros__parameters"]
            assert set(server) <= set(facts["map_server"]) and info["mask_topic"] == server["topic_name"]
            assert manager["node_names"] == [rel.mask_server, rel.info_server]
        if "bringup_keepout_lifecycle_nodes" in facts:  # the release's own bringup names them
            assert rel.lifecycle_manager == facts["bringup_keepout_lifecycle_manager"]
            assert [rel.mask_server, rel.info_server] == facts["bringup_keepout_lifecycle_nodes"]
        for costmap in ("global_costmap", "local_costmap"):
            params = doc[costmap][costmap]["ros__parameters"]
            assert "filters" in facts["costmap_2d_ros"] and params["filters"] == ["keepout_filter"]
            assert set(params["keepout_filter"]) - {"plugin"} <= set(facts["costmap_filter"])
    if not rel.vector_objects:
        refused = run_tvo("nav2", "params", "--distro", distro, "--vector-objects", "-o", str(tmp_path / "v.yaml"))
        assert refused.returncode == 2 and "Lyrical and Rolling only" in refused.stderr


def test_vector_object_parameters_are_those_the_server_declares():
    facts = FIXTURE["rolling"]
    grid = _site_with_unknown()
    params = vector_objects(grid, CLOSURES)["vector_object_server"]["ros__parameters"]
    shapes = params.pop("shapes")
    for name in shapes:
        shape = params.pop(name)
        assert set(shape) <= set(facts["vector_object_shapes"]) | {"type", "points"}
    assert set(params) <= set(facts["vector_object_server"])


FAKE_RCLPY = """
import json, os
class _Future:
    def __init__(self, value): self._value = value
    def result(self): return self._value
class _Client:
    def wait_for_service(self, timeout_sec): return os.environ["FAKE_NAV2"] != "absent"
    def call_async(self, request):
        with open(os.environ["FAKE_CALLS"], "a") as f: f.write(json.dumps(request.map_url) + "\\n")
        result = {"ok": 0, "missing": 1, "none": None}[os.environ["FAKE_NAV2"]]
        from nav2_msgs.srv import LoadMap
        return _Future(None if result is None else LoadMap.Response(result))
class _Node:
    def create_client(self, kind, name):
        assert name == os.environ["FAKE_SERVICE"], name
        return _Client()
    def destroy_node(self): pass
def init(): pass
def shutdown(): pass
def create_node(name): return _Node()
def spin_until_future_complete(node, future, timeout_sec): pass
"""
FAKE_SRV = """
class LoadMap:
    class Request:
        map_url = ""
    class Response:
        RESULT_SUCCESS = 0
        def __init__(self, result): self.result = result
"""


@pytest.mark.parametrize(("answer", "code"), [("ok", 0), ("missing", 1), ("none", 1), ("absent", 1)])
def test_the_hook_fails_unless_nav2_says_it_loaded_the_mask(tmp_path, answer, code):
    fake = tmp_path / "fake"
    (fake / "rclpy").mkdir(parents=True)
    (fake / "rclpy" / "__init__.py").write_text(FAKE_RCLPY)
    (fake / "nav2_msgs").mkdir()
    (fake / "nav2_msgs" / "__init__.py").write_text("")
    (fake / "nav2_msgs" / "srv.py").write_text(FAKE_SRV)
    hook = tmp_path / "hook.py"
    made = run_tvo("nav2", "hook", "--distro", "kilted", "-o", str(hook))
    assert made.returncode == 0 and os.access(hook, os.X_OK)
    env = {
        **os.environ, "PYTHONPATH": str(fake), "FAKE_NAV2": answer, "FAKE_CALLS": str(tmp_path / "calls"),
        "FAKE_SERVICE": "/keepout_filter_mask_server/load_map", "TVO_KEEPOUT": "/srv/tvo/keepout.yaml",
        "TVO_HOOK_WAIT_S": "0.1",
    }  # fmt: skip
    ran = subprocess.run([sys.executable, str(hook)], env=env, capture_output=True, text=True, timeout=60)
    assert ran.returncode == code, ran.stderr
    if answer != "absent":
        assert (tmp_path / "calls").read_text().split() == ['"/srv/tvo/keepout.yaml"']
    if code:
        assert "tvo hook:" in ran.stderr


def test_vector_object_points_carry_no_floating_point_dust():
    """tum_kitchen's origin is -2.549999999999997: corners are written as the metres they are."""
    grid = OccupancyGrid(np.zeros((40, 60), np.int8), 0.05, (-2.549999999999997, -6.25, 0.0))
    closure = Closure("a", Rect(7, 5, 31, 29), "", (AlwaysWindow(),))
    for grow in (0.0, 0.187):
        params = vector_objects(grid, [closure], grow_m=grow)["vector_object_server"]["ros__parameters"]
        points = params["closure_a"]["points"]
        assert points and all(len(repr(p).split(".")[-1]) <= 6 for p in points), points


def test_the_readmes_fleet_hook_loads_every_robot_and_fails_when_one_did_not(tmp_path):
    text = (ROOT / "README.md").read_text()
    start = text.index("#!/bin/sh\n# /usr/local/bin/tvo-fleet-hook")
    script = tmp_path / "fleet-hook"
    script.write_text(text[start : text.index("```", start)])
    script.chmod(0o755)
    single = tmp_path / "one-robot"
    single.write_text(
        '#!/bin/sh\necho "$TVO_LOAD_MAP_SERVICE $TVO_KEEPOUT" >> "$LOG"\n'
        'case "$TVO_LOAD_MAP_SERVICE" in /robot2/*) [ -n "$ROBOT2_DOWN" ] && exit 1;; esac\nexit 0\n'
    )
    single.chmod(0o755)
    env = {
        **os.environ,
        "TVO_KEEPOUT_HOOK": str(single),
        "TVO_KEEPOUT": "/srv/tvo/keepout.yaml",
        "LOG": str(tmp_path / "log"),
    }
    ok = subprocess.run([str(script)], env=env, capture_output=True, text=True, timeout=60)
    assert ok.returncode == 0, ok.stderr
    assert (tmp_path / "log").read_text().split("\n")[:3] == [
        f"/robot{n}/keepout_filter_mask_server/load_map /srv/tvo/keepout.yaml" for n in (1, 2, 3)
    ]
    down = subprocess.run([str(script)], env={**env, "ROBOT2_DOWN": "1"}, capture_output=True, text=True, timeout=60)
    assert down.returncode == 1 and "robot2 did not load /srv/tvo/keepout.yaml" in down.stderr
    assert len((tmp_path / "log").read_text().split("\n")) == 7, "robot3 is still loaded when robot2 fails"


def test_published_images_stay_while_a_slow_reader_may_still_want_them(tmp_path):
    """Past the last few, an image goes only once it stopped being current over a minute ago
    (by the files' own times): at 3600x a reader waiting 2 s between the YAML and the image
    found it gone."""
    from tvo_core.nav2.publish import GRACE_S, KEEP, publish

    assert (KEEP, GRACE_S) == (3, 60.0)

    def grid(n: int) -> OccupancyGrid:
        data = np.zeros((10, 10), np.int8)
        data.flat[n] = 100
        return OccupancyGrid(data, 0.05)

    made = [publish(grid(n), tmp_path, "keepout").image for n in range(9)]
    assert all(p.exists() for p in made), "nine states in a moment: every image kept"
    base = made[-1].stat().st_mtime
    for age, path in enumerate(reversed(made)):  # each became current 25 s before the next
        os.utime(path, (base - 25 * age, base - 25 * age))
    latest = publish(grid(50), tmp_path, "keepout").image
    # made[-k] stopped being current when made[-k+1] became so: 25 (k - 2) s before made[-1].
    assert all(p.exists() for p in [latest, *made[-4:]]), "the last three, and one retired 50 s ago"
    assert not any(p.exists() for p in made[:-4]), "retired 75 s ago or more, past the last three: gone"

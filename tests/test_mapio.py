"""Loading ROS map_server maps the way Nav2 does, and refusing bad ones clearly."""

from __future__ import annotations

import re
import struct
import zlib

import numpy as np
import pytest
from PIL import Image

from tvo_core.errors import MapError
from tvo_core.maps.grid import FREE, OCCUPIED, UNKNOWN, OccupancyGrid
from tvo_core.maps.mapio import load_map, save_map

from .helpers import MAPS_REAL, needs_real_maps

YAML = "image: {image}\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\nnegate: {negate}\noccupied_thresh: 0.65\nfree_thresh: 0.196\n{extra}"


def write_map(tmp_path, pixels, *, mode_pil=None, negate=0, extra="", name="m.png"):
    image = Image.fromarray(np.asarray(pixels, dtype=np.uint8), mode=mode_pil)
    image.save(tmp_path / name)
    path = tmp_path / "m.yaml"
    path.write_text(YAML.format(image=name, negate=negate, extra=extra))
    return path


# --- the eleven real maps: counts from shared/maps-real/SOURCES.md ---------------------------

REAL_COUNTS = {
    "tum_kitchen/tum_kitchen.yaml": (148, 238, 28_610, 1_964, 4_650),
    "nav2_depot/depot.yaml": (604, 307, 179_481, 5_947, 0),
    "f1tenth_levine_lobby/levinelobby.yaml": (692, 836, 98_912, 479_583, 17),
    "racecar_stata_basement/stata_basement.yaml": (1730, 1300, 310_278, 18_384, 1_920_338),
    # RGBA: current Nav2 reads GraphicsMagick's grey of R, G, B (alpha is 255 throughout)
    "uos_cic/cic.yaml": (980, 1477, 525_910, 25_266, 896_284),
    "strands_uol_mht/uol_mht.yaml": (2014, 1042, 1_884_555 + 2_392, 66_020, 145_621),
    "strands_aaf_sim/aaf_sim.yaml": (878, 2693, 1_635_379, 63_304, 665_771),
    "nav2_random_2000/100by100_15.yaml": (2000, 2000, 3_402_083, 597_917, 0),  # negate: black is free
}


@needs_real_maps
@pytest.mark.parametrize("name", sorted(REAL_COUNTS))
def test_real_map_counts_match_sources(name):
    width, height, free, occupied, unknown = REAL_COUNTS[name]
    grid = load_map(MAPS_REAL / name)
    counts = grid.counts()
    assert (grid.width, grid.height) == (width, height)
    assert (counts["free"], counts["occupied"], counts["unknown"]) == (free, occupied, unknown)


@needs_real_maps
def test_uos_cic_by_humbles_rules_averages_alpha_in():
    counts = load_map(MAPS_REAL / "uos_cic/cic.yaml", rules="humble").counts()
    assert (counts["free"], counts["occupied"], counts["unknown"]) == (1_421_455, 24_858, 1_147)


@needs_real_maps
def test_freihaus_has_no_unknown_and_outside_is_free():
    grid = load_map(MAPS_REAL / "tuw_freihaus_eg/map.yaml")
    counts = grid.counts()
    assert (grid.width, grid.height, grid.resolution) == (1654, 1169, 0.0889)
    assert counts["unknown"] == 0
    assert counts["occupied"] >= 62_462 and counts["free"] >= 1_870_798
    assert grid.data[0, 0] == FREE


@needs_real_maps
def test_warehouse_4000_png():
    grid = load_map(MAPS_REAL / "robotnik_rbk_warehouse/rbk_warehouse.yaml")
    counts = grid.counts()
    assert (grid.width, grid.height) == (4000, 4000)
    assert counts["free"] == 125_168  # SOURCES.md: "of 125,168 free cells"
    assert counts["unknown"] >= 15_868_101
    assert sum(counts.values()) == 16_000_000


@needs_real_maps
def test_depot_speed_scale_mode_keeps_intermediate_values():
    grid = load_map(MAPS_REAL / "nav2_depot/depot_speed.yaml")
    values = set(np.unique(grid.data).tolist())
    # 254 / 205 / 191 / 127 / 0 scale to about 0 / 20 / 25 / 50 / 100
    assert {0, 20, 25, 50, 100} <= values
    assert grid.counts()["partial"] > 0


@needs_real_maps
def test_stata_origin_yaw_pi_flips_axes():
    grid = load_map(MAPS_REAL / "racecar_stata_basement/stata_basement.yaml")
    assert grid.origin == (25.9, 48.5, 3.14)
    # The lower-left corner of the image is the origin; moving right in pixels goes -x in the world.
    x0, y0 = grid.pixel_to_world(0, grid.height)
    x1, _ = grid.pixel_to_world(10, grid.height)
    assert (x0, y0) == pytest.approx((25.9, 48.5))
    assert x1 < x0


# --- Nav2's rules on tiny synthetic images ---------------------------------------------------


def test_trinary_thresholds_are_strict(tmp_path):
    # occ = 1 - v/255. 205 -> 0.19608 (not < 0.196: unknown); 206 -> 0.1922 free;
    # 89 -> 0.651 occupied; 90 -> 0.647 unknown.
    path = write_map(tmp_path, [[254, 205, 206, 89, 90, 0]])
    assert load_map(path).data.tolist() == [[FREE, UNKNOWN, FREE, OCCUPIED, UNKNOWN, OCCUPIED]]


def test_negate_swaps_black_and_white(tmp_path):
    path = write_map(tmp_path, [[0, 255]], negate=1)
    assert load_map(path).data.tolist() == [[FREE, OCCUPIED]]


def test_rgb_by_humbles_rules_is_the_mean_of_the_channels(tmp_path):
    # mean(255, 255, 0) = 170 -> occ 0.333 -> unknown; mean(255, 255, 250) free
    path = write_map(tmp_path, [[[255, 255, 0], [255, 255, 250], [0, 0, 30]]], mode_pil="RGB")
    assert load_map(path, rules="humble").data.tolist() == [[UNKNOWN, FREE, OCCUPIED]]


def test_rgb_by_the_current_rules_is_graphicsmagicks_luma(tmp_path):
    # 0.299 * 255 + 0.587 * 255 = 226.4 -> grey 226 -> occ 0.114 -> free; (0, 0, 30) -> grey 3
    path = write_map(tmp_path, [[[255, 255, 0], [255, 255, 250], [0, 0, 30]]], mode_pil="RGB")
    assert load_map(path).data.tolist() == [[FREE, FREE, OCCUPIED]]


def test_rgba_trinary_by_humbles_rules_averages_alpha_in(tmp_path):
    # (205, 205, 205, 255): mean 217.5 -> occ 0.147 -> free (the uos_cic trap)
    path = write_map(tmp_path, [[[205, 205, 205, 255], [205, 205, 205, 0]]], mode_pil="RGBA")
    assert load_map(path, rules="humble").data.tolist() == [[FREE, UNKNOWN]]


def test_rgba_by_the_current_rules_is_grey_and_unknown_where_not_opaque(tmp_path):
    # grey 205 -> occ 0.19608, not <= 0.196: unknown; alpha 254: unknown whatever the grey
    path = write_map(tmp_path, [[[205, 205, 205, 255], [254, 254, 254, 254], [254, 254, 254, 255]]], mode_pil="RGBA")
    assert load_map(path).data.tolist() == [[UNKNOWN, UNKNOWN, FREE]]


def test_scale_mode_values_and_alpha(tmp_path):
    pixels = [[[254, 254, 254, 255], [127, 127, 127, 255], [0, 0, 0, 255], [127, 127, 127, 10]]]
    path = write_map(tmp_path, pixels, mode_pil="RGBA", extra="mode: scale\n")
    # occ for 127 = 0.502; (0.502 - 0.196) / (0.65 - 0.196) * 100 = 67.4 -> 67
    assert load_map(path).data.tolist() == [[FREE, 67, OCCUPIED, UNKNOWN]]


def test_raw_mode_keeps_values_up_to_100(tmp_path):
    path = write_map(tmp_path, [[0, 37, 100, 101, 255]], extra="mode: raw\n")
    assert load_map(path).data.tolist() == [[0, 37, 100, UNKNOWN, UNKNOWN]]


def test_pgm_p2_with_comment_and_one_line_header(tmp_path):
    (tmp_path / "a.pgm").write_bytes(b"P2\n# a comment\n3 2\n255\n254 0 205\n  0 254 254\n")
    (tmp_path / "b.pgm").write_bytes(b"P5 3 2 255\n" + bytes([254, 0, 205, 0, 254, 254]))
    for name in ("a.pgm", "b.pgm"):
        (tmp_path / "m.yaml").write_text(YAML.format(image=name, negate=0, extra=""))
        assert load_map(tmp_path / "m.yaml").data.tolist() == [[FREE, OCCUPIED, UNKNOWN], [OCCUPIED, FREE, FREE]]


def test_image_path_absolute_and_relative_with_dotdot(tmp_path):
    sub = tmp_path / "maps"
    sub.mkdir()
    Image.fromarray(np.full((2, 2), 254, np.uint8)).save(tmp_path / "img.png")
    (sub / "rel.yaml").write_text(YAML.format(image="../img.png", negate=0, extra=""))
    (sub / "abs.yaml").write_text(YAML.format(image=str(tmp_path / "img.png"), negate=0, extra=""))
    assert load_map(sub / "rel.yaml").counts()["free"] == 4
    assert load_map(sub / "abs.yaml").counts()["free"] == 4


def test_save_and_load_round_trip(tmp_path):
    data = np.array([[0, 100, -1], [-1, 0, 100]], dtype=np.int8)
    from tvo_core.maps.grid import OccupancyGrid

    grid = OccupancyGrid(data, 0.05, (1.0, -2.0, 0.5))
    meta, _ = save_map(grid, tmp_path / "out" / "x")
    again = load_map(meta)
    assert np.array_equal(again.data, data)
    assert again.origin == (1.0, -2.0, 0.5) and again.resolution == 0.05


def test_pixel_world_round_trip():
    from tvo_core.maps.grid import OccupancyGrid

    grid = OccupancyGrid(np.zeros((10, 20), np.int8), 0.1, (5.0, -3.0, 0.7))
    for px, py in [(0.5, 0.5), (19.5, 9.5), (3.25, 7.75)]:
        wx, wy = grid.pixel_to_world(px, py)
        assert grid.world_to_pixel(wx, wy) == pytest.approx((px, py))
    # The origin is the lower-left corner of the lower-left pixel.
    assert grid.pixel_to_world(0, 10) == pytest.approx((5.0, -3.0))
    # The map frame (no origin applied) works on arrays, y up.
    mx, my = grid.pixel_to_map(np.array([0.0, 20.0]), np.array([10.0, 0.0]))
    assert mx.tolist() == pytest.approx([0.0, 2.0]) and my.tolist() == pytest.approx([0.0, 1.0])
    back = grid.map_to_pixel(mx, my)
    assert back[0].tolist() == pytest.approx([0.0, 20.0]) and back[1].tolist() == pytest.approx([10.0, 0.0])


# --- bad input: a MapError naming the file and the reason -----------------------------------


def _yaml(tmp_path, text):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    return path


@pytest.mark.parametrize(
    "text, reason",
    [
        ("image: x.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\n", "missing field"),
        (
            "image: x.pgm\nresolution: fast\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.2\n",
            "'resolution' must be a number",
        ),
        (
            "image: x.pgm\nresolution: 0.05\norigin: [0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.2\n",
            "3 numbers",
        ),
        (
            "image: x.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.2\nfree_thresh: 0.65\n",
            "out of order",
        ),
        (
            "image: x.pgm\nresolution: -1\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.2\n",
            "'resolution' must be between",
        ),
        (
            "image: x.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.2\nmode: fancy\n",
            "'mode'",
        ),
        ("image: [x\n", "does not parse"),
        ("- just\n- a list\n", "not a map YAML"),
    ],
)
def test_bad_yaml_fields(tmp_path, text, reason):
    with pytest.raises(MapError) as info:
        load_map(_yaml(tmp_path, text))
    assert "bad.yaml" in str(info.value) and reason in str(info.value)


def test_missing_image(tmp_path):
    path = _yaml(tmp_path, YAML.format(image="nowhere.pgm", negate=0, extra=""))
    with pytest.raises(MapError, match=r"bad\.yaml: image not found: .*nowhere\.pgm"):
        load_map(path)


def test_wrong_magic_number(tmp_path):
    (tmp_path / "x.pgm").write_bytes(b"P9\n2 2\n255\n\0\0\0\0")
    path = _yaml(tmp_path, YAML.format(image="x.pgm", negate=0, extra=""))
    with pytest.raises(MapError, match=r"x\.pgm: .*(magic|not an image)"):
        load_map(path)


def test_truncated_pixel_data(tmp_path):
    (tmp_path / "x.pgm").write_bytes(b"P5\n100 100\n255\n" + bytes(500))
    path = _yaml(tmp_path, YAML.format(image="x.pgm", negate=0, extra=""))
    with pytest.raises(MapError, match=r"x\.pgm: .*(truncated|broken)"):
        load_map(path)


def test_huge_header_refused_before_allocating(tmp_path):
    (tmp_path / "x.pgm").write_bytes(b"P5\n200000 200000\n255\n" + bytes(16))
    path = _yaml(tmp_path, YAML.format(image="x.pgm", negate=0, extra=""))
    with pytest.raises(MapError, match=r"x\.pgm: .*refused before decoding"):
        load_map(path)


def _png_chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)


def test_decompression_bomb_png_refused(tmp_path):
    # 30000 x 30000 grey PNG whose compressed data is a few kilobytes of zeros.
    width = height = 30000
    raw = zlib.compress(b"\0" * (width + 1) * 64, 9)
    png = (
        b"\x89PNG\r\n\x1a\n"
        + _png_chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0))
        + _png_chunk(b"IDAT", raw)
        + _png_chunk(b"IEND", b"")
    )
    (tmp_path / "bomb.png").write_bytes(png)
    path = _yaml(tmp_path, YAML.format(image="bomb.png", negate=0, extra=""))
    with pytest.raises(MapError) as info:
        load_map(path)
    assert "bomb.png" in str(info.value)
    assert re.search(r"refused before decoding", str(info.value))


@pytest.mark.parametrize("lethal", [1, 50, 99, 100, 127, 128, 129, 0, -5])
@pytest.mark.parametrize("allow_unknown", [False, True])
def test_blocked_is_the_two_rules_for_every_cell_value(lethal, allow_unknown):
    every = np.arange(-128, 128, dtype=np.int8).reshape(16, 16)
    expected = (every >= lethal) | (~np.bool_(allow_unknown) & (every < 0))
    got = OccupancyGrid(every, 0.05).blocked(allow_unknown=allow_unknown, lethal=lethal)
    assert got.dtype == bool and np.array_equal(got, expected)

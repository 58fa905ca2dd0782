"""The command line as a user runs it: JSON keys, exit codes, clear errors, no tracebacks."""

from __future__ import annotations

import json

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from PIL import Image

from .helpers import MAPS_REAL, ROOT, fuzz_examples, needs_real_maps, run_tvo


def small_map(tmp_path):
    pixels = np.full((20, 30), 254, np.uint8)
    pixels[0:15, 15] = 0  # a wall with a gap at the bottom
    pixels[:, 29] = 205
    Image.fromarray(pixels).save(tmp_path / "small.pgm")
    (tmp_path / "small.yaml").write_text(
        "image: small.pgm\nresolution: 0.1\norigin: [-1.0, 2.0, 0.0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n"
    )
    return tmp_path / "small.yaml"


def test_map_info_json(tmp_path):
    out = run_tvo("map", "info", str(small_map(tmp_path)), "--json")
    assert out.returncode == 0, out.stderr
    info = json.loads(out.stdout)
    assert info == {
        "width": 30,
        "height": 20,
        "resolution": 0.1,
        "origin": [-1.0, 2.0, 0.0],
        "free": 30 * 20 - 15 - 20,
        "occupied": 15,
        "unknown": 20,
        "nav2": "current",
        "cells_read_otherwise": {"humble": 0},
    }


def test_plan_json_and_exit_codes(tmp_path):
    path = small_map(tmp_path)
    out = run_tvo("plan", "--radius", "0", str(path), "--start", "2,2", "--goal", "25,2", "--json")
    assert out.returncode == 0, out.stderr
    result = json.loads(out.stdout)
    assert set(result) >= {"length", "length_m", "cells", "expanded", "elapsed_ms", "path"}
    assert result["path"][0] == [2, 2] and result["path"][-1] == [25, 2]
    assert result["cells"] == len(result["path"])
    assert abs(result["length_m"] - result["length"] * 0.1) < 1e-9
    assert result["length"] > 23  # it must go down through the gap

    # The goal on the unknown column: exit 1 with the reason.
    out = run_tvo("plan", "--radius", "0", str(path), "--start", "2,2", "--goal", "29,2")
    assert out.returncode == 1
    assert "goal (29, 2) is on an unknown cell" in out.stderr and "Traceback" not in out.stderr
    out = run_tvo("plan", "--radius", "0", str(path), "--start", "2,2", "--goal", "29,2", "--allow-unknown")
    assert out.returncode == 0, out.stderr

    # Metres: the lower-left pixel's corner is the origin (-1, 2).
    out = run_tvo("plan", "--radius", "0", str(path), "--start=-0.75m,3.75m", "--goal", "2,2", "--json")
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout)["path"][0] == [2, 2]


def test_radius_inflation_closes_the_gap(tmp_path):
    path = small_map(tmp_path)
    out = run_tvo("plan", str(path), "--start", "7,8", "--goal", "23,8", "--radius", "0.3")  # the gap is 5 rows
    assert out.returncode == 1
    assert "not connected" in out.stderr


def test_the_body_never_leaves_the_map(tmp_path):
    """Beyond the map's edge nothing is known: a robot's disc may not reach past it (Nav2's
    footprint checks count a cell off the costmap as lethal). A map one pixel high admits no
    robot with a body; the point robot still plans."""
    pixels = np.full((1, 40), 254, np.uint8)
    Image.fromarray(pixels).save(tmp_path / "strip.pgm")
    (tmp_path / "strip.yaml").write_text(
        "image: strip.pgm\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n"
    )
    plan = ("plan", str(tmp_path / "strip.yaml"), "--start", "2,0", "--goal", "37,0")
    assert run_tvo(*plan, "--radius", "0").returncode == 0
    body = run_tvo(*plan, "--robot", "turtlebot")
    assert body.returncode == 1 and "map's edge" in body.stderr
    near_edge = run_tvo("plan", str(small_map(tmp_path)), "--start", "2,2", "--goal", "7,8", "--radius", "0.3")
    assert near_edge.returncode == 1 and "start (2, 2) is too close" in near_edge.stderr


def test_bad_input_exits_2_without_traceback(tmp_path):
    for args in (
        ("map", "info", str(tmp_path / "none.yaml")),
        ("plan", str(small_map(tmp_path)), "--start", "a,b", "--goal", "1,1"),
        ("plan", str(small_map(tmp_path)), "--start", "1,1"),
    ):
        out = run_tvo(*args)
        assert out.returncode == 2, (args, out)
        assert "Traceback" not in out.stderr
        assert "error" in out.stderr


@needs_real_maps
def test_map_info_on_a_real_map():
    out = run_tvo("map", "info", str(MAPS_REAL / "tum_kitchen/tum_kitchen.yaml"))
    assert out.returncode == 0
    assert "148 x 238" in out.stdout and "28,610" in out.stdout


_plain = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(10**12), 10**12),
    st.floats(allow_nan=False, allow_infinity=False),
    st.floats(allow_nan=False, allow_infinity=False).map(np.float64),  # numpy's, a float subclass
    st.text(alphabet=st.characters(blacklist_characters="[]{}", blacklist_categories=("Cs",)), max_size=8),
)
_payloads = st.recursive(
    _plain,
    lambda inner: st.one_of(
        st.lists(inner, max_size=4),
        st.lists(inner, max_size=4).map(tuple),  # the timeline hands its ids over as tuples
        st.dictionaries(st.text(max_size=5), inner, max_size=4),
    ),
    max_leaves=30,
)


@settings(max_examples=fuzz_examples(300), deadline=None)
@given(payload=_payloads)
def test_json_is_laid_out_exactly_as_the_indent_and_fold_reference(payload):
    from tvo_core.cli.output import to_json

    from .references import folded_json

    assert to_json(payload) == folded_json(payload)


def test_a_reader_that_goes_away_ends_the_output_quietly(tmp_path):
    """``tvo timeline ... | head -1``: a broken pipe is no error (exit 0, nothing on stderr)."""
    import subprocess
    import sys

    command = (
        f"set -o pipefail; {sys.executable} -m tvo_tui.launcher timeline {ROOT / 'schedules' / 'lunch.yaml'} "
        "--from 2026-01-01T00:00 --to 2031-01-01T00:00 | head -1"
    )
    out = subprocess.run(["bash", "-c", command], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0 and out.stderr == "" and out.stdout.count("\n") == 1


def test_every_planning_command_plans_for_the_consoles_robot_unless_told():
    """One default body: the console's TurtleBot, said by tvo plan; --radius 0 is the paper's point."""
    from tvo_core.data import SCHEDULES

    lunch = str(SCHEDULES / "lunch.yaml")
    base = ("plan", lunch, "--start", "S", "--goal", "G", "--at", "2026-12-14T11:00")
    default, turtlebot, point = (run_tvo(*base, *extra) for extra in ((), ("--robot", "turtlebot"), ("--radius", "0")))
    assert "for TurtleBot 2 (Kobuki), r 0.177 m + 1 cm: 2053.9 cells" in default.stdout
    assert default.stdout.splitlines()[1] == turtlebot.stdout.splitlines()[1]
    assert "for a point: 2038.3 cells" in point.stdout
    forecast = run_tvo(
        "forecast", lunch, "--start", "S", "--goal", "G", "--from", "2026-12-14T11:00", "--to", "11:10", "--json"
    )
    stretch = json.loads(forecast.stdout)["stretches"][0]
    assert forecast.returncode == 0 and round(stretch["length"], 1) == 2053.9

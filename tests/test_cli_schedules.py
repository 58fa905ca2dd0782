"""tvo check / timeline / export / plan --schedule, as a user runs them."""

from __future__ import annotations

import json

import numpy as np
from PIL import Image

from tvo_core.maps.mapio import load_map

from .helpers import run_tvo

SCHEDULE = """\
version: 1
timezone: Europe/Berlin
map: site.yaml
closures:
  - id: left
    label: Left passage
    rect: [0, 0, 2, 10]
    windows:
      - between: "11:30-13:30"
  - id: spill
    rect: [8, 0, 10, 3]
    windows:
      - start: 2026-12-14T09:00
        duration: 20m
"""


def site(tmp_path, schedule=SCHEDULE):
    pixels = np.full((10, 10), 254, np.uint8)
    pixels[1:9, 2:8] = 0  # a block in the middle: round the left or the right
    pixels[9, 0] = 205
    Image.fromarray(pixels).save(tmp_path / "site.pgm")
    (tmp_path / "site.yaml").write_text(
        "image: site.pgm\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n"
    )
    (tmp_path / "s.yaml").write_text(schedule)
    return tmp_path / "site.yaml", tmp_path / "s.yaml"


def test_check_ok_and_with_problems(tmp_path):
    _, sched = site(tmp_path)
    out = run_tvo("check", str(sched))
    assert out.returncode == 0, out.stderr
    assert "ok, 2 closure(s), checked against 10 x 10 map" in out.stdout
    old = tmp_path / "old.yaml"
    old.write_text(SCHEDULE.replace("2026-12-14T09:00", "2020-01-06T09:00"))
    out = run_tvo("check", str(old))
    assert out.returncode == 0, out.stderr  # a one-off in the past is only a warning
    assert "old.yaml:13: warning: one-off window ended in the past (2020-01-06 09:20)" in out.stderr
    bad = tmp_path / "bad.yaml"
    bad.write_text(SCHEDULE.replace("[8, 0, 10, 3]", "[8, 0, 12, 3]").replace('"11:30-13:30"', '"11:30-"'))
    out = run_tvo("check", str(bad), "--json")
    assert out.returncode == 2
    report = json.loads(out.stdout)
    assert report["valid"] is False
    found = {(p["line"], p["severity"]) for p in report["problems"]}
    assert (9, "error") in found and (11, "error") in found
    assert "Traceback" not in out.stderr


def test_check_bad_map_and_not_a_schedule(tmp_path):
    _, sched = site(tmp_path)
    out = run_tvo("check", str(tmp_path / "site.yaml"))
    assert out.returncode == 2 and "not a tvo schedule" in out.stderr
    (tmp_path / "site.yaml").unlink()
    out = run_tvo("check", str(sched))
    assert out.returncode == 2 and "its map cannot be loaded" in out.stderr


def test_timeline_json(tmp_path):
    _, sched = site(tmp_path)
    out = run_tvo("timeline", str(sched), "--from", "2026-12-14T00:00", "--to", "2026-12-15T00:00", "--json")
    assert out.returncode == 0, out.stderr
    intervals = json.loads(out.stdout)["intervals"]
    assert intervals[0]["start"] == "2026-12-14T00:00:00+01:00"
    assert intervals[-1]["end"] == "2026-12-15T00:00:00+01:00"
    assert [i["active"] for i in intervals] == [[], ["spill"], [], ["left"], []]
    assert intervals[1] == {
        "start": "2026-12-14T09:00:00+01:00",
        "end": "2026-12-14T09:20:00+01:00",
        "active": ["spill"],
    }


def test_plan_with_schedule_adds_active_and_detours(tmp_path):
    map_path, sched = site(tmp_path)
    args = (
        "plan",
        "--radius",
        "0",
        str(map_path),
        "--start",
        "0,8",
        "--goal",
        "0,0",
        "--schedule",
        str(sched),
        "--json",
    )
    free = json.loads(run_tvo(*args, "--at", "2026-12-14T10:00").stdout)
    assert free["active"] == [] and free["length"] == 8
    lunch = run_tvo(*args, "--at", "2026-12-14T12:00")
    assert lunch.returncode == 1
    assert "start (0, 8) is inside active closure 'left' (Left passage)" in lunch.stderr
    around = json.loads(
        run_tvo(
            "plan",
            "--radius",
            "0",
            str(map_path),
            "--start",
            "3,9",
            "--goal",
            "3,0",
            "--schedule",
            str(sched),
            "--json",
            "--at",
            "2026-12-14T12:00+01:00",
        ).stdout
    )
    assert around["active"] == ["left"] and around["path"][1][0] >= 3  # goes right, not left


def test_export_keepout_and_effective_load_back(tmp_path):
    map_path, sched = site(tmp_path)
    out = run_tvo(
        "export",
        str(map_path),
        "--schedule",
        str(sched),
        "--at",
        "2026-12-14T12:00",
        "-o",
        str(tmp_path / "out" / "keepout"),
    )
    assert out.returncode == 0, out.stderr
    mask = load_map(tmp_path / "out" / "keepout.yaml")
    expected = np.full((10, 10), -1, np.int8)  # unknown: the keepout filter leaves the costmap alone there
    expected[0:10, 0:2] = 100
    assert np.array_equal(mask.data, expected)
    out = run_tvo(
        "export",
        str(map_path),
        "--schedule",
        str(sched),
        "--at",
        "2026-12-14T12:00",
        "-o",
        str(tmp_path / "eff"),
        "--effective",
    )
    assert out.returncode == 0, out.stderr
    merged = load_map(tmp_path / "eff.yaml")
    base = load_map(map_path)
    want = base.data.copy()
    want[0:10, 0:2] = 100
    assert np.array_equal(merged.data, want)
    assert merged.resolution == base.resolution and merged.origin == base.origin


def test_a_place_named_like_a_point_or_with_spaces_is_warned_of_and_the_point_wins(tmp_path):
    map_path, sched = site(tmp_path)
    text = sched.read_text()
    sched.write_text(text.replace("closures:", 'places:\n  "8,6": [8, 8]\n  " sp ": [9, 9]\nclosures:', 1))
    checked = run_tvo("check", str(sched))
    said = checked.stdout + checked.stderr
    assert checked.returncode == 0, said
    assert "has a comma" in said and "spaces at its ends" in said
    plan = ("plan", "--radius", "0", str(map_path), "--schedule", str(sched), "--at", "2026-12-14T10:00")
    out = run_tvo(*plan, "--start", "8,6", "--goal", "sp", "--json")
    assert out.returncode == 0, out.stderr
    result = json.loads(out.stdout)
    path = result["path"]
    assert path[0] == [8, 6] and path[-1] == [9, 9], "the point, and the place without its spaces"


def test_a_schedule_where_the_map_goes_brings_its_map(tmp_path):
    schedule = str(site(tmp_path)[1])
    planned = run_tvo(
        "plan", "--radius", "0", schedule, "--start", "3,9", "--goal", "9,5", "--at", "2026-12-14T12:00", "--json"
    )
    assert planned.returncode == 0, planned.stderr
    assert json.loads(planned.stdout)["active"] == ["left"]
    same = run_tvo(
        "plan",
        "--radius",
        "0",
        str(tmp_path / "site.yaml"),
        "--schedule",
        schedule,
        "--start",
        "3,9",
        "--goal",
        "9,5",
        "--at",
        "2026-12-14T12:00",
        "--json",
    )
    assert json.loads(same.stdout)["length"] == json.loads(planned.stdout)["length"]
    exported = run_tvo("export", schedule, "--at", "2026-12-14T12:00", "-o", str(tmp_path / "ko"))
    assert exported.returncode == 0 and (tmp_path / "ko.pgm").exists(), exported.stderr
    simulated = run_tvo("simulate", schedule, "--at", "2026-12-14T12:00", "--start", "3,9", "--goal", "9,5")
    assert simulated.returncode in (0, 1) and "Traceback" not in simulated.stderr, simulated.stderr
    needs = run_tvo("export", str(tmp_path / "site.yaml"), "-o", str(tmp_path / "ko2"))
    assert needs.returncode == 2 and "a schedule is needed: give SCHEDULE.yaml" in needs.stderr
    now = run_tvo("plan", "--radius", "0", schedule, "--start", "3,9", "--goal", "9,5", "--json")
    assert (
        now.returncode == 0
        and "." not in json.loads(now.stdout)["at"]
        and json.loads(now.stdout)["at"].endswith(("+01:00", "+02:00"))
    )

"""Site impact: hand-drawn sites where the answer is obvious, the paper's building against
scipy's Dijkstra, the skips against searching every pair, and the command line."""

from __future__ import annotations

import json
import math
from itertools import combinations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from tvo_core.data import MAPS, SCHEDULES
from tvo_core.maps.geometry import Rect
from tvo_core.maps.mapio import load_map
from tvo_core.planning._field import distance_field
from tvo_core.planning.impact import SiteImpact
from tvo_core.schedules.checking import load_schedule
from tvo_core.schedules.closure import Closure
from tvo_core.schedules.windows import AlwaysWindow

from .helpers import blocked_from, brute_dijkstra, find, fuzz_examples, run_tvo
from .references import csr_graph, shut_in_brute

NONE = np.zeros((0, 2), np.int64)

WING = """
##################
#S......#........#
#.......#........#
#.......a...W....#
#.......#........#
#.......b...R....#
#.......##########
#.......#..E.....#
#.......c........#
#.......#........#
##################
"""


def closure(ident: str, x: int, y: int, w: int = 1, h: int = 1) -> Closure:
    return Closure(ident, Rect(x, y, x + w, y + h), windows=(AlwaysWindow(),))


def wing_site() -> tuple[np.ndarray, dict[str, tuple[int, int]]]:
    blocked = blocked_from(WING.replace("a", ".").replace("b", ".").replace("c", "."))
    return blocked, {m: find(WING, m) for m in "SWRE"}


LADDER = """
###################
#S.......a.......G#
#.###############.#
#.###############.#
#........b........#
#.###############.#
#.###############.#
#.................#
###################
"""


def test_a_detour_that_meets_a_second_closure_is_searched_again_with_both():
    """Only a touches S to G's route; alone it sends the robot down the middle corridor, which b
    closes: with both closed the route is the bottom one, not the middle one."""
    blocked = blocked_from(LADDER.replace("a", ".").replace("b", "."))
    places = {"S": find(LADDER, "S"), "G": find(LADDER, "G")}
    a, b = closure("a", *find(LADDER, "a")), closure("b", *find(LADDER, "b"))
    impact = SiteImpact(blocked, places, [a, b])
    middle = impact.findings(["a"]).longer[0].length
    (both,) = impact.findings(["a", "b"]).longer
    assert both.length == brute_dijkstra(_closed(blocked, [a, b]), places["S"], places["G"]) > middle
    assert middle == brute_dijkstra(_closed(blocked, [a]), places["S"], places["G"])
    assert SiteImpact(blocked, places, [a, b]).findings(["a", "b"]).longer[0].length == both.length  # asked first


def test_one_door_closed_cuts_off_the_room_and_names_the_door():
    blocked, places = wing_site()
    door = closure("door-c", *find(WING, "c"))
    findings = SiteImpact(blocked, places, [door]).findings(["door-c"])
    assert [(p.a, p.b) for p in findings.unreachable] == [("S", "E"), ("W", "E"), ("R", "E")]
    assert all(p.blocking == ("door-c",) for p in findings.unreachable)
    assert [(c.places, c.blocking) for c in findings.cut_off] == [(("E",), ("door-c",))]
    assert not findings.inside and not findings.longer


def test_what_one_closure_adds_comes_as_kinds_and_numbers_and_the_console_says_it():
    from datetime import datetime, timedelta, timezone

    from tvo_core.planning.impact import effects_of
    from tvo_tui.presenting import effect_words, impact_summary

    blocked, places = wing_site()
    a, b = closure("door-a", *find(WING, "a")), closure("door-b", *find(WING, "b"))
    t0 = datetime(2026, 12, 14, tzinfo=timezone.utc)
    impact = SiteImpact(blocked, places, [a, b])
    effects = effects_of(impact, "door-b", t0, t0 + timedelta(hours=1), timezone.utc)
    kinds = {(e.kind, e.places) for e in effects}
    assert ("cut_off", ("W", "R")) in kinds and ("unreachable", ("S", "W")) in kinds
    assert all(e.percent is None for e in effects if e.kind != "longer")
    assert "cuts off W, R" in [effect_words(e) for e in effects]
    alone = effects_of(SiteImpact(blocked, places, [a]), "door-a", t0, t0 + timedelta(hours=1), timezone.utc)
    [longer, *_] = [e for e in alone if e.kind == "longer"]
    assert longer.percent is not None and longer.percent > 0
    assert effect_words(longer) == f"{longer.places[0]} to {longer.places[1]} {longer.percent:+.1f} %"
    style, line = impact_summary(effects, timezone.utc)[0]
    assert style == "bold red" and line == "cuts off W, R 00:00-01:00"  # the worst first, with when


def test_two_doors_that_only_together_seal_a_wing():
    blocked, places = wing_site()
    a, b = closure("door-a", *find(WING, "a")), closure("door-b", *find(WING, "b"))
    impact = SiteImpact(blocked, places, [a, b])
    alone = impact.findings(["door-a"])
    assert not alone.unreachable and not alone.cut_off
    assert {(p.a, p.b) for p in alone.longer} <= {("S", "W"), ("S", "R")}  # the other door is a detour
    both = impact.findings(["door-a", "door-b"])
    assert {(p.a, p.b) for p in both.unreachable} == {("S", "W"), ("S", "R"), ("W", "E"), ("R", "E")}
    # Together they seal it, and lifting either one alone opens it again: both are to blame.
    assert all(p.blocking == ("door-a", "door-b") for p in both.unreachable)
    [cut] = both.cut_off
    assert cut.places == ("W", "R") and cut.blocking == ("door-a", "door-b")


def test_closures_that_must_all_be_lifted_are_blamed_only_together():
    blocked, places = wing_site()
    x, y = find(WING, "c")
    spill, works = closure("spill", x, y), closure("works", x - 1, y - 1, 2, 3)  # both over door c
    findings = SiteImpact(blocked, places, [spill, works]).findings(["spill", "works"])
    assert findings.unreachable and all(p.blocking == () for p in findings.unreachable)
    assert [c.blocking for c in findings.cut_off] == [()]


def test_a_place_inside_a_closure_is_said_and_its_routes_are_gone():
    blocked, places = wing_site()
    x, y = places["W"]
    spill = closure("spill", x - 1, y - 1, 3, 3)
    findings = SiteImpact(blocked, places, [spill]).findings(["spill"])
    assert findings.inside == (("W", "spill"),)
    assert {(p.a, p.b) for p in findings.unreachable} == {("S", "W"), ("W", "R"), ("W", "E")}
    assert all(p.blocking == ("spill",) for p in findings.unreachable)


@st.composite
def little_sites(draw):
    h, w = draw(st.integers(6, 14)), draw(st.integers(6, 14))
    cells = draw(st.lists(st.booleans(), min_size=h * w, max_size=h * w))
    blocked = np.array(cells, bool).reshape(h, w) & (
        np.random.default_rng(draw(st.integers(0, 99))).random((h, w)) < 0.5
    )
    free = [(int(x), int(y)) for y, x in np.argwhere(~blocked)]
    if len(free) < 4:
        free = [(0, 0), (w - 1, h - 1), (0, h - 1), (w - 1, 0)]
        for x, y in free:
            blocked[y, x] = False
    names = draw(st.lists(st.sampled_from(free), min_size=3, max_size=5, unique=True))
    rects = draw(
        st.lists(
            st.tuples(st.integers(0, w - 1), st.integers(0, h - 1), st.integers(1, 3), st.integers(1, 3)),
            min_size=1,
            max_size=3,
        )
    )
    return blocked, {f"p{i}": p for i, p in enumerate(names)}, [closure(f"c{i}", *r) for i, r in enumerate(rects)]


@settings(max_examples=fuzz_examples(40), deadline=None)
@given(little_sites())
def test_every_answer_matches_searching_every_pair_from_scratch(site):
    """The skips are exact: each pair's length with the closures equals a plain Dijkstra's."""
    blocked, places, closures = site
    impact = SiteImpact(blocked, places, closures)
    quick = SiteImpact(blocked, places, closures)  # asked only what a timeline asks
    for n in range(1, len(closures) + 1):  # growing sets: the larger ones reuse the smaller's routes
        check_against_dijkstra(impact, blocked, places, closures[:n])
        ids = [c.id for c in closures[:n]]
        found = impact.findings(ids)
        named = {p for c in found.cut_off for p in c.places} | {p for p, _ in found.inside}
        assert set(quick.shut_in(ids)) == named == shut_in_brute(blocked, places, [c.shape for c in closures[:n]])
    for n in range(1, len(closures)):  # then smaller ones: what the larger left alone stays alone
        check_against_dijkstra(impact, blocked, places, closures[n:])


@settings(max_examples=fuzz_examples(40), deadline=None)
@given(little_sites(), st.randoms(use_true_random=False))
def test_sets_asked_in_any_order_give_the_answers_of_a_fresh_search(site, rng):
    """A pair's answer is kept for the closures that touch it, and reused by any later set with
    the same ones: whatever order the sets come in (larger first, disjoint, overlapping)."""
    blocked, places, closures = site
    subsets = [[c for i, c in enumerate(closures) if mask >> i & 1] for mask in range(1, 1 << len(closures))]
    rng.shuffle(subsets)
    impact = SiteImpact(blocked, places, closures)
    for chosen in subsets:
        check_against_dijkstra(impact, blocked, places, chosen)


@settings(max_examples=fuzz_examples(40), deadline=None)
@given(little_sites())
def test_a_site_shared_by_other_closures_answers_as_a_fresh_one(site):
    """with_closures shares only what holds with nothing closed: the same site with other
    closures, or one closure moved under the same id (a box being drawn), answers as a fresh
    SiteImpact would, and the bare site's own answers stay as they were."""
    blocked, places, closures = site
    bare = SiteImpact(blocked, places, ())
    moved = [
        closure(c.id, c.shape.x1 + 1, c.shape.y1, c.shape.x2 - c.shape.x1, c.shape.y2 - c.shape.y1) for c in closures
    ]
    for chosen in (closures, moved, closures[:1]):
        shared = bare.with_closures(chosen)
        check_against_dijkstra(shared, blocked, places, chosen)
        ids = [c.id for c in chosen]
        fresh = SiteImpact(blocked, places, chosen)
        assert shared.findings(ids) == fresh.findings(ids)
    assert bare.findings([]) == SiteImpact(blocked, places, ()).findings([])


def _closed(blocked, closures):
    closed = blocked.copy()
    for c in closures:
        closed[c.shape.slices()] = True
    return closed


def check_against_dijkstra(impact, blocked, places, closures):
    findings = impact.findings([c.id for c in closures])
    closed = _closed(blocked, closures)
    changed = {(p.a, p.b): p.length for p in findings.longer + findings.unreachable}
    for a, b in combinations(places, 2):
        before = brute_dijkstra(blocked, places[a], places[b])
        ends_free = not closed[places[a][1], places[a][0]] and not closed[places[b][1], places[b][0]]
        after = brute_dijkstra(closed, places[a], places[b]) if ends_free else math.inf
        if not math.isfinite(before):
            assert (a, b) not in changed
            continue
        got = changed.get((a, b), before)
        if math.isfinite(after):
            assert got is not None and math.isclose(got, after, abs_tol=1e-9), (a, b)
        else:
            assert got is None, (a, b)
            # To blame: each closure whose lifting alone (the others staying) lets a route through.
            blame = next(p.blocking for p in findings.unreachable if (p.a, p.b) == (a, b))
            assert blame == tuple(c.id for c in closures if _route_without(blocked, closures, c, places[a], places[b]))


def _route_without(blocked, closures, lifted, start, goal) -> bool:
    closed = _closed(blocked, [c for c in closures if c is not lifted])
    return (
        not closed[start[1], start[0]]
        and not closed[goal[1], goal[0]]
        and math.isfinite(brute_dijkstra(closed, start, goal))
    )


@settings(max_examples=fuzz_examples(30), deadline=None)
@given(st.integers(0, 10_000), st.integers(5, 20), st.integers(5, 20))
def test_a_distance_field_matches_dijkstra_cell_by_cell(seed, h, w):
    rng = np.random.default_rng(seed)
    blocked = rng.random((h, w)) < 0.3
    blocked[0, 0] = False
    field = distance_field(blocked.astype(np.uint8), 0, 0, NONE)
    for y, x in [(int(y), int(x)) for y, x in np.argwhere(~blocked)][:25]:
        assert math.isclose(field[y, x], brute_dijkstra(blocked, (0, 0), (x, y)), abs_tol=1e-9) or (
            math.isinf(field[y, x]) and math.isinf(brute_dijkstra(blocked, (0, 0), (x, y)))
        )
    # Stopping early at a target gives that target's distance exactly.
    y, x = [int(v) for v in np.argwhere(~blocked)[-1]]
    early = distance_field(blocked.astype(np.uint8), 0, 0, np.array([[x, y]], np.int64))
    assert early[y, x] == field[y, x]


def test_the_lunch_closure_on_the_paper_building_against_scipy():
    from scipy.sparse.csgraph import dijkstra

    schedule = load_schedule(SCHEDULES / "lunch.yaml")
    base = load_map(MAPS / "building.yaml").blocked()
    impact = SiteImpact(base, schedule.places, schedule.closures)
    findings = impact.findings(["cafeteria"])
    assert not findings.unreachable and not findings.cut_off and not findings.inside
    by_pair = {(p.a, p.b): p for p in findings.longer}
    sg = by_pair[("S", "G")]
    assert 19 < (sg.length / sg.base - 1) * 100 < 21  # the paper: 2038 -> 2450, about +20 %
    closed = base.copy()
    closed[schedule.closure("cafeteria").shape.slices()] = True
    w = base.shape[1]
    for grid, pick in ((base, lambda p: p.base), (closed, lambda p: p.length)):
        dist = dijkstra(csr_graph(grid), indices=[schedule.places[n][1] * w + schedule.places[n][0] for n in "SG"])
        for row, name in enumerate("SG"):
            for other, (x, y) in schedule.places.items():
                pair = (name, other) if (name, other) in by_pair else (other, name)
                if pair in by_pair:
                    assert math.isclose(pick(by_pair[pair]), dist[row, y * w + x], abs_tol=1e-6)


def test_tvo_impact_json_on_the_shipped_lunch_schedule():
    out = run_tvo(
        "impact", str(SCHEDULES / "lunch.yaml"), "--from", "2026-12-14T11:00", "--to", "14:00",
        "--robot", "turtlebot", "--pairs", "S-G,n1-n2", "--json",
    )  # fmt: skip
    assert out.returncode == 0, out.stderr
    segments = json.loads(out.stdout)["segments"]
    assert [s["active"] for s in segments] == [[], ["cafeteria"], []]
    lunch = segments[1]
    assert lunch["start"] == "2026-12-14T11:30:00+09:00" and lunch["end"] == "2026-12-14T13:30:00+09:00"
    sg = next(p for p in lunch["longer"] if (p["from"], p["to"]) == ("S", "G"))
    assert sg["increase_pct"] == 20.7 and math.isclose(sg["length_m"], sg["length"] * 0.05, abs_tol=1e-3)
    assert lunch["unreachable"] == [] and lunch["cut_off"] == [] and lunch["inside"] == []
    bad = run_tvo("impact", str(SCHEDULES / "lunch.yaml"), "--pairs", "S-Nowhere")
    assert bad.returncode == 2 and "--pairs 'S-Nowhere'" in bad.stderr and "Traceback" not in bad.stderr


def test_tvo_check_impact_warns_at_the_closures_line(tmp_path):
    from PIL import Image

    blocked, places = wing_site()
    Image.fromarray(np.where(blocked, 0, 254).astype(np.uint8)).save(tmp_path / "wing.pgm")
    (tmp_path / "wing.yaml").write_text(
        "image: wing.pgm\nresolution: 0.5\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n"
    )
    cx, cy = find(WING, "c")
    places_yaml = "".join(f"  {n}: [{x}, {y}]\n" for n, (x, y) in places.items())
    (tmp_path / "site.yaml").write_text(
        f"version: 1\ntimezone: UTC\nmap: wing.yaml\nplaces:\n{places_yaml}closures:\n"
        f"  - id: door\n    rect: [{cx}, {cy}, {cx + 1}, {cy + 1}]\n    windows:\n      - always: true\n"
    )
    out = run_tvo("check", str(tmp_path / "site.yaml"), "--impact", "--radius", "0", "--json")
    assert out.returncode == 0, out.stderr
    warnings = [p for p in json.loads(out.stdout)["problems"] if p["severity"] == "warning"]
    assert any(p["line"] == 10 and "cuts off E" in p["message"] and "by door" in p["message"] for p in warnings)
    assert any(p["line"] == 10 and "S to E: no route" in p["message"] for p in warnings)


async def test_the_console_says_a_box_cuts_off_a_room_and_asks_before_saving_it(tmp_path):
    from PIL import Image

    from tvo_tui.app import make_app
    from tvo_tui.screens.closure_dialog import ClosureDialog
    from tvo_tui.screens.prompts import Choose

    from .console_helpers import at, click, settle, until

    small, little_places = wing_site()
    k = 30  # the wing drawn 30 times larger, so a TurtleBot fits through its doors
    blocked = np.kron(small, np.ones((k, k), bool))
    places = {n: (x * k + k // 2, y * k + k // 2) for n, (x, y) in little_places.items()}
    Image.fromarray(np.where(blocked, 0, 254).astype(np.uint8)).save(tmp_path / "wing.pgm")
    (tmp_path / "wing.yaml").write_text(
        "image: wing.pgm\nresolution: 0.02\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n"
    )
    places_yaml = "".join(f"  {n}: [{x}, {y}]\n" for n, (x, y) in places.items())
    schedule = tmp_path / "site.yaml"
    schedule.write_text(f"version: 1\ntimezone: UTC\nmap: wing.yaml\nplaces:\n{places_yaml}closures: []\n")
    app = make_app(schedule=schedule, now=at(9), running=False, robot="turtlebot")
    app.animation_level = "none"
    async with app.run_test(size=(120, 40)) as pilot:
        await settle(pilot)
        screen = app.main_screen
        view = screen.map_view
        cx, cy = find(WING, "c")
        view.move_to((cx * k, cy * k))
        await pilot.press("n")
        view.move_to((cx * k + k - 1, cy * k + k - 1))  # the door, wall to wall
        panel = screen.query_one("#drawing-impact")
        # The panel asks once the cursor has rested (a timer), then a worker answers: wait for it.
        await until(pilot, lambda: panel.cut_off_places() != ())
        await settle(pilot)
        shown = str(panel.render())
        assert panel.cut_off_places() == ("E",) and "If closed now:" in shown and "cuts off E" in shown
        assert "09:00" not in shown, "a box being drawn has no windows yet: no times"
        await pilot.press("enter")
        await settle(pilot)
        dialog = app.screen
        assert isinstance(dialog, ClosureDialog)
        dialog.query_one("#kind").value = "always"
        dialog.query_one("#label").value = "Door works"
        await settle(pilot)
        assert "cuts off E" in str(dialog.query_one("#dialog-impact").render())
        await pilot.press("ctrl+s")
        await settle(pilot)
        assert isinstance(app.screen, Choose) and "cuts off E" in app.screen.question
        await click(pilot, "#back")
        await settle(pilot)
        assert isinstance(app.screen, ClosureDialog) and not screen.session.closures
        await pilot.press("ctrl+s")
        await settle(pilot)
        await click(pilot, "#save")
        await settle(pilot)
        assert [c.id for c in screen.session.closures] == ["door-works"]
        # The timeline marks the whole day: E is cut off while the door works last.
        from tvo_tui.widgets.timeline import Timeline

        await settle(pilot)
        timeline = screen.query_one(Timeline)
        assert timeline.cut_off and timeline.cut_off[0][2] == "E" and "cut off" in str(timeline.render())


def test_the_bare_site_is_made_once_per_body_and_places_and_shared():
    from tvo_core.planning.footprint import BodyGrid

    grid = load_map(MAPS / "building.yaml")
    body, other = BodyGrid(grid, 0.177), BodyGrid(grid, 0.177)
    places = {"S": (499, 82), "G": (760, 1255)}
    shared = SiteImpact.bare(body, places)
    assert SiteImpact.bare(body, dict(places)) is shared, "equal places, the same body: the same site"
    assert SiteImpact.bare(other, places) is not shared, "another body (another radius, or map) its own"
    assert SiteImpact.bare(body, {"S": (499, 82)}) is not shared


async def test_the_consoles_panels_and_lanes_work_the_bare_site_out_once(monkeypatch):
    """The day's lanes, the drawing panel and each closure dialog's panel share one base (a field
    per place): opening the dialog does not search the whole site again."""
    from .console_helpers import demo_app, settle

    made = []
    for_body = SiteImpact.for_body.__func__

    def counted(cls, body, places, closures, **kw):
        made.append(tuple(closures))
        return for_body(cls, body, places, closures, **kw)

    monkeypatch.setattr(SiteImpact, "for_body", classmethod(counted))
    from tvo_core.kept import Kept
    from tvo_core.planning import footprint

    monkeypatch.setattr(footprint, "_SHARED", Kept(footprint._SHARED.size))  # the first console in the process
    app = demo_app(12)
    async with app.run_test(size=(120, 40)) as pilot:
        await settle(pilot)
        for _ in range(2):
            await pilot.press("c", "e")  # the closure's dialog, with its impact panel
            await settle(pilot)
            assert app.screen.query_one("#dialog-impact").effects is not None
            await pilot.press("escape")
            await settle(pilot)
    assert made == [()], "the site with nothing closed, once"

"""libyaml's tree (tvo_core.schedules.quick_yaml) is ruamel's round-trip tree without the comments:
the same types, values and lines, or it declines and ruamel reads the text; and it stops at the
caps of tvo_core.schedules.limits as soon as they are passed."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from ruamel.yaml.comments import CommentedMap, CommentedSeq

from tvo_core.data import SCHEDULES
from tvo_core.schedules.checking import check_text
from tvo_core.schedules.limits import MAX_DEPTH, MAX_TOTAL_VERTICES, MAX_VALUES
from tvo_core.schedules.parsing import parse_text, round_trip_yaml
from tvo_core.schedules.quick_yaml import Declined, TooLarge, quick_load

from .helpers import ROOT


def difference(a: object, b: object, path: str = "$") -> str | None:
    """Where two trees differ in type, value or recorded line and column (of each list and
    mapping, each key and each item: all that ``parsing.line_of`` reads), or None."""
    if type(a) is not type(b):
        return f"{path}: {type(a).__name__} vs {type(b).__name__}"
    if isinstance(a, CommentedMap):
        assert isinstance(b, CommentedMap)
        if list(a) != list(b) or (a.lc.line, a.lc.col) != (b.lc.line, b.lc.col):
            return f"{path}: keys or position"
        for key in a:
            if a.lc.key(key) != b.lc.key(key):
                return f"{path}.{key}: line and column"
            found = difference(a[key], b[key], f"{path}.{key}")
            if found:
                return found
        return None
    if isinstance(a, CommentedSeq):
        assert isinstance(b, CommentedSeq)
        if len(a) != len(b) or (a.lc.line, a.lc.col) != (b.lc.line, b.lc.col):
            return f"{path}: length or position"
        for index, (x, y) in enumerate(zip(a, b)):
            if a.lc.item(index) != b.lc.item(index):
                return f"{path}[{index}]: line and column"
            found = difference(x, y, f"{path}[{index}]")
            if found:
                return found
        return None
    same = a == b or (isinstance(a, float) and math.isnan(a) and isinstance(b, float) and math.isnan(b))
    return None if same else f"{path}: {a!r} vs {b!r}"


def agrees_with_ruamel(text: str) -> None:
    try:
        quick = quick_load("f.yaml", text)
    except Declined:
        return  # ruamel reads it (the callers' fallback, tested below)
    tree = round_trip_yaml().load(text)
    assert difference(quick, tree) is None, text


SNIPPETS = [
    "",
    "a: 1\n",
    "version: 1\ntimezone: Asia/Tokyo\nclosures: []\n",
    "a: yes\nb: no\nc: on\nd: off\ne: y\nf: True\ng: FALSE\nh: ~\ni: null\nj: Null\nk:\n",
    "a: 010\nb: 0o17\nc: 0x1F\nd: 1_000\ne: +12\nf: -0\ng: 1e3\nh: .5\ni: -.inf\nj: .NaN\nk: 1.0\nl: 6.02e+23\n",
    "a: 1:30\nb: 11:30-13:30\nc: 2026-12-14\nd: 2026-12-14T11:30:00\ne: 2026-12-14 11:30:00+09:00\n",
    "a: '12'\nb: \"yes\"\nc: 'it''s'\nd: \"tab\\there\"\ne: |\n  two\n  lines\nf: >\n  folded\n  text\n",
    "a: &x [1, 2, 3]\nb: *x\nc: &y {k: v}\nd: *y\ne: &z 5\nf: *z\n",
    'closures:\n  - id: a\n    rect: [1, 2, 3, 4]   # a comment\n    windows:\n      - {between: "11:30-13:30"}\n',
    "places:\n  S: [499, 82]\n  'Mail room': [1, 2]\n  \"3,4\": [5, 6]\n",
    "? complex\n: value\n",
    "a:\n- 1\n- - 2\n  - 3\n- {b: [4, {c: 5}]}\n",
    "- a\n- b\n",
    "plain string at the top\n",
    "a: 'multi\n  line'\nb: \"über ✓\"\nc: 日本\n",
    "a: !!str 12\n",  # explicit tags: declined
    "a: !custom x\n",
    "base: &b {x: 1}\nderived:\n  <<: *b\n  y: 2\n",  # a merge key: declined
    "a: 1\na: 2\n",  # a duplicate key: declined
    "[a, b]: 1\n",  # a list as a key: declined
    "%YAML 1.1\n---\na: yes\n",  # a directive: declined
    "a: 1\n---\nb: 2\n",  # two documents: declined
    "a: *nowhere\n",  # an undefined alias: declined
    "a: [1, 2\n",  # broken: declined
    "a: 2026-13-45\n",
    "1: one\n2.5: two\ntrue: three\n~: four\n",
]


@pytest.mark.parametrize("text", SNIPPETS)
def test_a_snippet_reads_as_ruamel_reads_it_or_is_declined(text):
    agrees_with_ruamel(text)


@pytest.mark.parametrize(
    "text",
    ["a: !!str 12\n", "base: &b {x: 1}\nd:\n  <<: *b\n", "a: 1\na: 2\n", "%YAML 1.1\n---\na: yes\n", "a: [1, 2\n"],
)
def test_what_libyaml_declines_ruamel_reads_with_its_own_answer(text):
    with pytest.raises(Declined):
        quick_load("f.yaml", text)
    data = text.encode()
    quick_tree, quick_problems = parse_text(Path("f.yaml"), data)
    full_tree, full_problems = parse_text(Path("f.yaml"), data, comments=True)
    assert [p.message for p in quick_problems] == [p.message for p in full_problems]
    assert (quick_tree is None) == (full_tree is None)


SCALARS = st.one_of(
    st.sampled_from(
        [
            "yes",
            "No",
            "on",
            "~",
            "null",
            "0o7",
            "07",
            "0x1f",
            "1_0",
            "+1",
            "-2",
            "1e3",
            "1E-3",
            ".5",
            ".inf",
            "-.Inf",
            ".nan",
            "True",
            "FALSE",
            "2026-12-14",
            "2026-12-14T11:30:00Z",
            "1:30",
            "11:30-13:30",
            "12.5m",
            "a b",
            "é",
        ]
    ),
    st.integers(-(10**12), 10**12),
    st.floats(allow_nan=False, allow_infinity=False, width=32),
    st.booleans(),
    st.none(),
    st.text(st.characters(codec="utf-8", exclude_categories=("Cs", "Cc")), max_size=8),
)
TREES = st.recursive(
    SCALARS,
    lambda inner: st.one_of(
        st.lists(inner, max_size=4),
        st.dictionaries(
            st.one_of(st.text(alphabet="abcxyz_", min_size=1, max_size=5), st.integers(0, 9)), inner, max_size=4
        ),
    ),
    max_leaves=20,
)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(tree=TREES, flow=st.booleans())
def test_any_tree_ruamel_writes_reads_back_as_ruamel_reads_it(tree, flow):
    import io

    yaml = round_trip_yaml()
    yaml.default_flow_style = flow
    buffer = io.StringIO()
    yaml.dump({"root": tree}, buffer)
    agrees_with_ruamel(buffer.getvalue())


def test_every_bundled_and_shipped_schedule_reads_alike_and_checks_alike():
    files = sorted((ROOT / "schedules").glob("*.yaml")) + sorted(
        (ROOT / "tvo_core" / "data" / "schedules").glob("*.yaml")
    )
    assert files
    for path in files:
        data = path.read_bytes()
        agrees_with_ruamel(data.decode("utf-8-sig"))
        quick = check_text(path, data)
        full = check_text(path, data, comments=True)
        assert quick[0] == full[0] and [str(p) for p in quick[2]] == [str(p) for p in full[2]], path


def test_an_alias_bomb_is_refused_by_count_not_built():
    bomb = "a: &a [x, x, x, x, x, x, x, x, x, x]\n" + "".join(
        f"{chr(98 + i)}: &{chr(98 + i)} [{', '.join([f'*{chr(97 + i)}'] * 10)}]\n" for i in range(6)
    )  # 10**7 values once expanded
    with pytest.raises(TooLarge) as refused:
        quick_load("f.yaml", bomb)
    assert f"{MAX_VALUES:,} values" in refused.value.reason and refused.value.line == 6  # f: a million


@pytest.mark.parametrize("depth", [MAX_DEPTH + 1, 5000])
def test_a_file_nested_deeper_than_a_schedule_is_refused_before_ruamel_reads_it(depth):
    """ruamel's scanner takes seconds on thousands of levels (libyaml refuses past its own cap and
    would hand the file to ruamel): both are refused here, with the line, in no time."""
    text = "version: 1\ntimezone: UTC\nclosures: " + "[" * depth + "]" * depth + "\n"
    doc, problems = parse_text(Path("deep.yaml"), text.encode())
    assert doc is None and len(problems) == 1
    assert problems[0].line == 3 and "nests lists and mappings more than" in problems[0].message
    assert quick_load("ok", "version: 1\nclosures: " + "[" * (MAX_DEPTH - 1) + "]" * (MAX_DEPTH - 1)) is not None


def test_a_polygon_of_the_cap_is_read_and_one_vertex_more_is_refused_at_that_vertex():
    def text(count: int) -> str:
        vertices = "\n".join(f"    - [{i % 50}, {i // 50}]" for i in range(count))
        return f"closures:\n- id: p\n  polygon:\n{vertices}\n"

    assert len(quick_load("f.yaml", text(10_000))["closures"][0]["polygon"]) == 10_000
    with pytest.raises(TooLarge) as refused:
        quick_load("f.yaml", text(10_001))
    assert "at most 10,000 vertices: this is vertex 10,001" in refused.value.reason
    assert refused.value.line == 3 + 10_001


def test_polygons_together_are_capped_where_the_total_passes():
    each = 9_000
    count = MAX_TOTAL_VERTICES // each + 1
    polygon = "[" + ", ".join(f"[{i % 90}, {i // 90}]" for i in range(each)) + "]"
    text = "closures:\n" + "".join(f"- id: p{k}\n  polygon: {polygon}\n" for k in range(count))
    with pytest.raises(TooLarge) as refused:
        quick_load("f.yaml", text)
    assert f"{MAX_TOTAL_VERTICES:,} vertices in all: this is vertex {MAX_TOTAL_VERTICES + 1:,}" in refused.value.reason
    assert refused.value.line == 2 * count + 1  # the last polygon's line


def test_a_file_too_large_for_ruamel_says_what_libyaml_found_with_its_line(tmp_path):
    closure = '- id: c{k}\n  rect: [0, 0, 4, 4]\n  windows: [{{between: "11:30-13:30"}}]\n'
    text = "version: 1\ntimezone: UTC\nclosures:\n" + "".join(closure.format(k=k) for k in range(20_000))
    data = (text + "- id: c1\n  rect: [0, 0, 4, 4]\n  rect: [1, 1, 4, 4]\n").encode()
    assert len(data) > 1 << 20
    _, problems = parse_text(tmp_path / "big.yaml", data)
    assert [(p.line, p.message) for p in problems] == [
        (3 + 3 * 20_000 + 3, "a duplicate key ('rect'), in a file too large to read otherwise")
    ]


def test_a_schedule_is_parsed_once_from_its_map_to_its_check_and_again_if_it_changed(tmp_path, monkeypatch):
    """The map is read before the closures are checked; the check takes the tree the map was read
    from (handed over explicitly, as ``Declared.parsed``), unless the bytes changed meanwhile."""
    from tvo_core.cli.main import main
    from tvo_core.schedules import checking, parsing

    calls: list[bytes] = []
    real = parsing._parse_uncached

    def counted(path, data, comments):
        calls.append(data)
        return real(path, data, comments)

    monkeypatch.setattr(parsing, "_parse_uncached", counted)
    assert main(["check", str(SCHEDULES / "lunch.yaml")]) == 0
    assert len(calls) == 1
    said = checking.declared(SCHEDULES / "lunch.yaml")
    edited = said.parsed.data.replace(b"11:30-13:30", b"11:30-14:00")
    copy = tmp_path / "lunch.yaml"
    copy.write_bytes(edited)
    calls.clear()
    schedule = checking.load_schedule(copy, parsed=said.parsed)  # another file's tree: not taken
    assert len(calls) == 1 and schedule.closures[0].windows[0].end.hour == 14

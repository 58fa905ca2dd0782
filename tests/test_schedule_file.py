"""Schedule files: every problem with its line, safe saves, comments kept, fuzzed loader."""

from __future__ import annotations

import dataclasses
import os
import signal
import subprocess
import sys
import textwrap
import time
from datetime import datetime

import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from tvo_core.errors import ConflictError, ScheduleError
from tvo_core.maps.geometry import Rect
from tvo_core.schedules.checking import check_schedule, check_text, load_schedule
from tvo_core.schedules.closure import Closure
from tvo_core.schedules.document import ScheduleDocument
from tvo_core.schedules.timeparse import UTC, parse_clock
from tvo_core.schedules.windows import BetweenWindow

from .helpers import fuzz_examples

GOOD = """\
version: 1
timezone: Asia/Tokyo          # times in this file are wall-clock times there
closures:
  # the lunch crowd
  - id: cafeteria
    label: Cafeteria passage, lunch crowd
    rect: [576, 1161, 596, 1214]
    windows:
      - between: "11:30-13:30"
  - id: wet-floor
    rect: [15, 328, 75, 345]
    windows:
      - start: 2026-12-14T09:00
        duration: 20m
"""


def write(tmp_path, text, name="s.yaml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


def problems_of(tmp_path, text, **kw):
    _, problems = check_schedule(write(tmp_path, text), **kw)
    return [(p.line, p.severity, p.message) for p in problems]


def test_good_file_loads(tmp_path):
    schedule = load_schedule(write(tmp_path, GOOD))
    assert [c.id for c in schedule.closures] == ["cafeteria", "wet-floor"]
    assert schedule.closure("cafeteria").shape == Rect(576, 1161, 596, 1214)
    assert schedule.timezone == "Asia/Tokyo"


@pytest.mark.parametrize(
    "snippet, line, words",
    [
        ('      - cron: "61 * * * *"\n        duration: 2h\n', 7, "cron '61 * * * *' is not valid"),
        ('      - cron: "0 9 * * *"\n        duration: 2 hours\n', 8, "duration '2 hours'"),
        ('      - between: "25:00-26:00"\n', 7, "not a time of day"),
        ("      - start: 2026-13-45T09:00\n        duration: 1h\n", 7, "not ISO 8601"),
        ("      - start: 2026-12-14T09:00\n        end: 2026-12-14T08:00\n", 8, "not after start"),
        ('      - between: "09:00-10:00"\n        colour: red\n', 8, "unknown key 'colour'"),
        ("      - always: false\n", 7, "always must be true"),
        ('      - between: "09:00-10:00"\n        days: someday\n', 8, "days 'someday'"),
    ],
)
def test_window_problems_name_the_line(tmp_path, snippet, line, words):
    text = "version: 1\ntimezone: UTC\nclosures:\n  - id: a\n    rect: [0, 0, 4, 4]\n    windows:\n" + snippet
    found = problems_of(tmp_path, text)
    assert any(l == line and s == "error" and words in m for l, s, m in found), found


def test_closure_problems(tmp_path):
    text = """\
    version: 1
    timezone: Mars/Olympus
    closures:
      - id: a
        rect: [10, 10, 5, 20]
      - id: a
        rect: [0, 0, 0, 5]
      - id: b
        rect: [0, 0, 900, 5]
        shape: round
    """
    found = problems_of(tmp_path, text, map_size=(100, 100))
    text_all = "\n".join(f"{l}: {m}" for l, _, m in found)
    assert "2: unknown timezone 'Mars/Olympus'" in text_all
    assert "5: rect [10, 10, 5, 20] is inverted" in text_all
    assert "6: duplicate id 'a' (first used on line 4)" in text_all
    assert "7: rect [0, 0, 0, 5] is empty" in text_all
    assert "9: rect [0, 0, 900, 5] is outside the map (100 x 100 pixels)" in text_all
    assert "10: unknown key 'shape'" in text_all
    assert {severity for line, severity, _ in found if line in (2, 5, 6, 7, 9, 10)} == {"error"}


def test_not_a_schedule_and_bad_yaml(tmp_path):
    assert problems_of(tmp_path, "- a\n- b\n")[0][2].startswith("not a tvo schedule")
    assert problems_of(tmp_path, "image: map.pgm\nresolution: 0.05\n")[0][2].startswith("not a tvo schedule")
    ((line, _, message),) = problems_of(tmp_path, "version: 1\nclosures: [\n")
    assert "YAML does not parse" in message and line == 3
    (tmp_path / "bin.yaml").write_bytes(b"\xff\xfe\x00garbage")
    _, problems = check_schedule(tmp_path / "bin.yaml")
    assert "not UTF-8" in problems[0].message
    _, problems = check_schedule(tmp_path / "missing.yaml")
    assert problems[0].message == "file not found"


def test_absurd_durations_and_dates_are_problems(tmp_path):
    base = "version: 1\ntimezone: UTC\nclosures:\n  - id: a\n    rect: [0, 0, 4, 4]\n    windows:\n"
    found = problems_of(tmp_path, base + '      - cron: "0 9 * * *"\n        duration: 999999999d\n')
    assert any("longer than a year" in m for _, _, m in found)
    found = problems_of(tmp_path, base + "      - start: 9999-12-31T00:00\n        duration: 300d\n")
    assert any("outside the years tvo handles (1970 to 9000)" in m for _, _, m in found)


def test_past_one_off_is_a_warning_not_an_error(tmp_path):
    now = datetime(2027, 1, 1, tzinfo=UTC)
    schedule, problems = check_schedule(write(tmp_path, GOOD), now=now)
    assert schedule is not None
    assert [(p.line, p.severity) for p in problems] == [(13, "warning")]
    assert "ended in the past" in problems[0].message


def test_load_raises_with_every_error(tmp_path):
    path = write(tmp_path, "version: 2\nclosures:\n  - id: x\n")
    with pytest.raises(ScheduleError) as info:
        load_schedule(path)
    lines = [p.line for p in info.value.problems]
    assert 1 in lines and 3 in lines


# --- editing and saving ------------------------------------------------------------------


def test_edit_keeps_comments_order_and_quotes(tmp_path):
    path = write(tmp_path, GOOD)
    doc = ScheduleDocument.open(path)
    caf = doc.schedule.closure("cafeteria")
    doc.put(dataclasses.replace(caf, enabled=False))
    doc.put(
        Closure(
            "new",
            Rect(1, 2, 3, 4),
            "A new one",
            (BetweenWindow(parse_clock("08:00"), parse_clock("09:00"), "mon-fri"),),
        )
    )
    doc.save()
    text = path.read_text()
    assert "# times in this file are wall-clock times there" in text
    assert "  # the lunch crowd\n" in text
    assert 'between: "11:30-13:30"' in text  # untouched value keeps its quotes
    assert text.index("cafeteria") < text.index("wet-floor") < text.index("id: new")
    again = load_schedule(path)
    assert again.closure("cafeteria").enabled is False
    assert again.closure("new").windows[0].days == "mon-fri"
    assert (tmp_path / "s.yaml.bak").read_text() == GOOD


def test_remove_and_round_trip_all_window_kinds(tmp_path):
    text = """\
    version: 1
    timezone: Europe/Berlin
    closures:
      - id: a
        rect: [0, 0, 4, 4]
        windows:
          - cron: "30 11 * * 1-5"
            duration: 1h30m
          - between: "22:00-02:00"
            days: weekends
          - start: 2026-12-14T09:00
            duration: 20m
          - always: true
        note: ask facilities first
      - id: b
        rect: [5, 5, 6, 6]
    """
    path = write(tmp_path, text)
    doc = ScheduleDocument.open(path)
    original = doc.schedule.closure("a")
    doc.remove("b")
    doc.put(dataclasses.replace(original, label="Relabelled"))
    doc.save()
    again = load_schedule(path)
    assert [c.id for c in again.closures] == ["a"]
    assert again.closure("a").windows == original.windows
    assert again.closure("a").note == "ask facilities first"


def test_refuses_to_overwrite_a_file_changed_on_disk(tmp_path):
    path = write(tmp_path, GOOD)
    doc = ScheduleDocument.open(path)
    path.write_text(GOOD.replace("20m", "30m"))  # someone else edits it (same size: told by content)
    doc.remove("wet-floor")
    with pytest.raises(ConflictError, match="changed on disk"):
        doc.save()
    assert "30m" in path.read_text(), "their edit survives"
    doc.save(overwrite=True)
    assert "wet-floor" not in path.read_text()


def test_save_as_refuses_existing_file_and_fixes_map_path(tmp_path):
    (tmp_path / "site").mkdir()
    path = write(tmp_path, GOOD.replace("closures:", "map: building.yaml\nclosures:"), name="site/s.yaml")
    doc = ScheduleDocument.open(path)
    other = tmp_path / "other.yaml"
    other.write_text("x")
    with pytest.raises(ConflictError, match="already exists"):
        doc.save(other)
    target = tmp_path / "copy" / "s.yaml"
    doc.save(target)
    assert load_schedule(target).map_path.resolve() == (tmp_path / "site" / "building.yaml").resolve()


WRITER = """
import sys, itertools
from pathlib import Path
from tvo_core.safe_write import atomic_write
path = Path(sys.argv[1])
a, b = Path(sys.argv[2]).read_bytes(), Path(sys.argv[3]).read_bytes()
print("ready", flush=True)
for i in itertools.count():
    atomic_write(path, a if i % 2 else b, check=False)
"""


def test_a_writer_killed_mid_save_leaves_old_or_new(tmp_path):
    big_a = ("# version A\n" + GOOD + "# " + "a" * 2_000_000 + "\n").encode()
    big_b = ("# version B\n" + GOOD + "# " + "b" * 3_000_000 + "\n").encode()
    (tmp_path / "a.bin").write_bytes(big_a)
    (tmp_path / "b.bin").write_bytes(big_b)
    target = tmp_path / "s.yaml"
    target.write_bytes(big_a)
    env = dict(os.environ, PYTHONPATH=str(__import__("pathlib").Path(__file__).resolve().parents[1]))
    for delay in (0.05, 0.11, 0.17, 0.23, 0.31):
        proc = subprocess.Popen(
            [sys.executable, "-c", WRITER, str(target), str(tmp_path / "a.bin"), str(tmp_path / "b.bin")],
            stdout=subprocess.PIPE,
            env=env,
        )
        try:
            assert proc.stdout.readline().strip() == b"ready"
            time.sleep(delay)
        finally:  # never left writing forever, whatever failed
            proc.send_signal(signal.SIGKILL)
            proc.wait()
            proc.stdout.close()
        data = target.read_bytes()
        assert data in (big_a, big_b)
        assert load_schedule(target).closure("cafeteria")


# --- fuzzing ------------------------------------------------------------------------------


@settings(max_examples=fuzz_examples(200), deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.binary(max_size=400))
def test_random_bytes_never_crash(tmp_path, data):
    schedule, _, problems = check_text(tmp_path / "f.yaml", data)
    assert schedule is not None or problems


def _garble(text: str, cuts: list[tuple[int, str]]) -> str:
    for pos, insert in cuts:
        pos = pos % (len(text) + 1)
        text = text[:pos] + insert + text[pos + 1 :]
    return text


@settings(max_examples=fuzz_examples(300), deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@example(cuts=[(366, "99999"), (366, "99999"), (366, "99999")])  # a duration too large for timedelta
@example(cuts=[(366, "99999"), (366, "99999")])  # a one-off ending after the year 9999
@given(
    st.lists(
        st.tuples(
            st.integers(0, 10_000),
            st.sampled_from(
                [
                    "",
                    ":",
                    "-",
                    "[",
                    "]",
                    "{",
                    "}",
                    "'",
                    '"',
                    "*",
                    "&a",
                    "!!int",
                    "\t",
                    "\n",
                    " ",
                    "x",
                    "0",
                    "99999",
                    "~",
                    "true",
                    "- ",
                    "#",
                ]
            ),
        ),
        max_size=6,
    )
)
def test_garbled_schedules_give_problems_not_crashes(tmp_path, cuts):
    text = _garble(GOOD, cuts)
    schedule, _, problems = check_text(tmp_path / "f.yaml", text.encode())
    assert schedule is not None or any(p.severity == "error" for p in problems)
    for p in problems:
        assert p.path.endswith("f.yaml") and p.message


EVERY_SPELLING = """\
version: 1
timezone: America/New_York
closures:
  - id: a
    label: First
    rect: [0, 0, 4, 4]
    windows:
      # the second 01:30 of the fall-back night, written with its offset
      - start: "2026-11-01T01:30:00-05:00"
        end: "2026-11-01T02:15:00-05:00"
      - start: 2026-12-14T09:00:30   # to the second
        duration: 20m
      - start: 2026-12-14T14:00:00Z
        duration: 1h
      - between: "22:00-02:00"
        days: sat,sun
      - cron: "*/15 9-17 * * mon-fri"   # every quarter hour in office hours
        duration: 5m
  - id: b
    rect: [10, 10, 12, 12]
    windows:
      - always: true
"""


def test_editing_a_label_leaves_every_window_byte_for_byte(tmp_path):
    import dataclasses

    path = tmp_path / "s.yaml"
    path.write_text(EVERY_SPELLING)
    doc = ScheduleDocument.open(path)
    doc.put(dataclasses.replace(doc.schedule.closure("a"), label="Renamed"))
    doc.save()
    before, after = EVERY_SPELLING.splitlines(), path.read_text().splitlines()
    changed = [(x, y) for x, y in zip(before, after) if x != y]
    assert changed == [("    label: First", "    label: Renamed")] and len(before) == len(after)


def test_an_edited_window_means_exactly_what_was_set(tmp_path):
    import dataclasses
    from datetime import datetime, timedelta

    from tvo_core.schedules.windows import OneOffWindow

    path = tmp_path / "s.yaml"
    path.write_text(EVERY_SPELLING)
    doc = ScheduleDocument.open(path)
    closure = doc.schedule.closure("a")
    second_0130 = datetime(2026, 11, 1, 6, 30, tzinfo=UTC)  # 01:30 EST, the repeated hour's second pass
    edited = OneOffWindow(second_0130, second_0130 + timedelta(minutes=30, seconds=15))
    doc.put(dataclasses.replace(closure, windows=(edited, *closure.windows[1:])))
    doc.save()
    again = load_schedule(path).closure("a")
    assert again.windows[0] == edited
    assert again.windows[1:] == closure.windows[1:]
    text = path.read_text()
    assert "start: 2026-11-01T01:30-05:00" in text and "duration: 30m15s" in text
    assert "# to the second" in text and "2026-12-14T14:00:00Z" in text


@settings(max_examples=fuzz_examples(25), deadline=None)
@given(st.sampled_from(["a", "b"]), st.text(alphabet="abcdefghij XYZ-", min_size=1, max_size=20).filter(str.strip))
def test_any_label_edit_changes_only_its_own_line(tmp_path_factory, closure_id, label):
    import dataclasses

    path = tmp_path_factory.mktemp("edit") / "s.yaml"
    path.write_text(EVERY_SPELLING)
    doc = ScheduleDocument.open(path)
    doc.put(dataclasses.replace(doc.schedule.closure(closure_id), label=label.strip()))
    doc.save()
    before, after = EVERY_SPELLING.splitlines(), path.read_text().splitlines()
    removed = [line for line in before if line not in after]
    added = [line for line in after if line not in before]
    assert removed in ([], ["    label: First"]) and len(added) <= 1
    assert load_schedule(path).closure(closure_id).label == label.strip()
    assert load_schedule(path).closure(closure_id).windows == doc.schedule.closure(closure_id).windows

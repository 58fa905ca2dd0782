"""Saving respects the file: its link, its mode and owner, its line ends and BOM, its backup;
never a temp file left behind; exports never write through a link or beside a folder."""

from __future__ import annotations

import codecs
import dataclasses
import os
import stat

import pytest

from tvo_core.errors import ReadOnlyError
from tvo_core.schedules.checking import load_schedule
from tvo_core.schedules.document import ScheduleDocument

from .console_helpers import site_copy
from .helpers import ROOT, run_tvo


def export_lunch(prefix: str):
    """``tvo export`` of the lunch schedule at noon to ``prefix``, as a user runs it."""
    return run_tvo(
        "export",
        str(ROOT / "maps" / "building.yaml"),
        "--schedule",
        str(ROOT / "schedules" / "lunch.yaml"),
        "--at",
        "2026-12-14T12:00",
        "-o",
        prefix,
    )


def relabel(path, label="Edited"):
    doc = ScheduleDocument.open(path)
    doc.put(dataclasses.replace(doc.schedule.closure("cafeteria"), label=label))
    return doc


def test_saving_through_a_symlink_replaces_the_target_and_keeps_the_link(tmp_path):
    real = site_copy(tmp_path)
    link = tmp_path / "site.yaml"
    link.symlink_to(real)
    relabel(link).save()
    assert link.is_symlink() and os.readlink(link) == str(real)
    assert load_schedule(real).closure("cafeteria").label == "Edited"


def test_a_read_only_file_is_refused_even_for_root(tmp_path):
    path = site_copy(tmp_path)
    before = path.read_bytes()
    path.chmod(0o444)
    with pytest.raises(ReadOnlyError, match="read-only"):
        relabel(path).save()
    assert path.read_bytes() == before


def test_mode_and_owner_are_kept_and_new_files_follow_the_umask(tmp_path):
    path = site_copy(tmp_path)
    path.chmod(0o640)
    if os.getuid() == 0:
        os.chown(path, 1234, 1234)
    relabel(path).save()
    info = path.stat()
    assert stat.S_IMODE(info.st_mode) == 0o640
    assert stat.S_IMODE((path.with_name(path.name + ".bak")).stat().st_mode) == 0o640
    if os.getuid() == 0:
        assert (info.st_uid, info.st_gid) == (1234, 1234), "root saving a user's file leaves it theirs"
    fresh = tmp_path / "new.yaml"
    old = os.umask(0o022)
    try:
        ScheduleDocument.new("UTC").save(fresh)
    finally:
        os.umask(old)
    assert stat.S_IMODE(fresh.stat().st_mode) == 0o644, "like an editor: readable by the robot's user"


def test_crlf_and_bom_survive_a_save(tmp_path):
    path = site_copy(tmp_path)
    text = path.read_text()
    path.write_bytes(codecs.BOM_UTF8 + text.replace("\n", "\r\n").encode())
    relabel(path).save()
    data = path.read_bytes()
    assert data.startswith(codecs.BOM_UTF8)
    body = data[len(codecs.BOM_UTF8) :]
    assert body.count(b"\r\n") == body.count(b"\n"), "every line ends CR LF, none mixed"
    assert load_schedule(path).closure("cafeteria").label == "Edited"


def test_a_folder_where_the_backup_goes_is_refused_before_anything_is_written(tmp_path):
    path = site_copy(tmp_path)
    before = path.read_bytes()
    path.with_name(path.name + ".bak").mkdir()
    with pytest.raises(ReadOnlyError, match="backup"):
        relabel(path).save()
    assert path.read_bytes() == before
    assert [p.name for p in tmp_path.rglob("*.tmp")] == []


def test_temp_files_of_killed_writers_are_swept_at_the_next_save(tmp_path):
    path = site_copy(tmp_path)
    dead = path.with_name(f".{path.name}.999999999.abcd.tmp")  # no such pid: a writer that was killed
    dead.write_text("half a file")
    relabel(path).save()
    assert not dead.exists()
    assert [p.name for p in path.parent.glob("*.tmp")] == []


def test_export_replaces_a_link_at_its_prefix_and_never_writes_through_it(tmp_path):
    victim = tmp_path / "unrelated.txt"
    victim.write_text("keep me")
    (tmp_path / "mask.yaml").symlink_to(victim)
    out = export_lunch(str(tmp_path / "mask"))
    assert out.returncode == 0, out.stderr
    assert victim.read_text() == "keep me"
    assert not (tmp_path / "mask.yaml").is_symlink() and "image: mask.pgm" in (tmp_path / "mask.yaml").read_text()


@pytest.mark.parametrize(
    "prefix, words",
    [("{tmp}/", "that is a folder"), ("/dev/null/x", "cannot write it there"), ("/proc/x", "cannot write it there")],
)
def test_unwritable_outputs_are_one_clean_line(tmp_path, prefix, words):
    out = export_lunch(prefix.format(tmp=tmp_path))
    assert out.returncode == 2 and words in out.stderr and "Traceback" not in out.stderr
    assert not list(tmp_path.parent.glob(f"{tmp_path.name}.yaml"))


def test_map_build_refuses_a_negative_seed_and_an_unwritable_output(tmp_path):
    for extra, words in (
        (["--seed", "-1", "-o", str(tmp_path / "b")], "--seed"),
        (["-o", "/dev/null/b"], "cannot write"),
    ):
        out = run_tvo("map", "build", str(ROOT / "maps" / "lab.yaml"), "--waypoints", "64,435", "66,240", *extra)
        assert out.returncode == 2 and words in out.stderr and "Traceback" not in out.stderr


def _within(seconds: float, work):
    """Run ``work`` in a thread; its result, or a failure if it is still running after ``seconds``
    (a limit for a hang, far above the milliseconds it takes)."""
    import threading

    box: dict = {}

    def run() -> None:
        try:
            box["value"] = work()
        except BaseException as exc:  # noqa: BLE001 - handed back to the test
            box["error"] = exc

    thread = threading.Thread(target=run, daemon=True)
    thread.start()
    thread.join(seconds)
    assert not thread.is_alive(), "it hangs"
    if "error" in box:
        raise box["error"]
    return box.get("value")


def test_save_as_onto_a_fifo_is_refused_not_waited_on(tmp_path):
    doc = ScheduleDocument.open(site_copy(tmp_path))
    fifo = tmp_path / "pipe.yaml"
    os.mkfifo(fifo)
    with pytest.raises(ReadOnlyError, match="not a regular file"):
        _within(60, lambda: doc.save(fifo, overwrite=True))
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode), "left as it was"


def test_a_planted_lock_symlink_is_refused_and_its_target_never_made(tmp_path):
    schedule = site_copy(tmp_path)
    doc = ScheduleDocument.open(schedule)
    target = tmp_path / "elsewhere" / "made-by-tvo"
    (tmp_path / "elsewhere").mkdir()
    (schedule.parent / f".{schedule.name}.lock").symlink_to(target)
    with pytest.raises(ReadOnlyError, match="symbolic link"):
        doc.save(overwrite=True)
    assert not target.exists() and not os.path.lexists(target)


def test_a_new_schedule_on_a_map_reached_through_a_symlink_names_it_by_the_link(tmp_path):
    """The site folder is a link into a deep store: the saved ``map:`` is the short path the
    operator sees, not one climbing out through the link's target."""
    import shutil
    from datetime import UTC, datetime

    from tvo_core.data import MAPS
    from tvo_core.maps.geometry import Rect
    from tvo_core.schedules.checking import load_schedule
    from tvo_core.schedules.closure import Closure
    from tvo_core.schedules.windows import AlwaysWindow
    from tvo_tui.app import make_app

    store = tmp_path / "store" / "a" / "b" / "site"
    (store / "maps").mkdir(parents=True)
    (store / "schedules").mkdir()
    for name in ("building.yaml", "building.pgm"):
        shutil.copy(MAPS / name, store / "maps" / name)
    (tmp_path / "site").symlink_to(store)
    link = tmp_path / "site"
    (tmp_path / "work").mkdir()
    app = make_app(
        map_path=link / "maps" / "building.yaml",
        new_schedule=tmp_path / "work" / "new.yaml",
        now=datetime(2026, 12, 14, 3, tzinfo=UTC),
    )
    app.doc.put(Closure("a", Rect(576, 1161, 596, 1214), "", (AlwaysWindow(),)))
    saved = app.doc.save()
    assert "map: ../site/maps/building.yaml" in saved.read_text()
    assert load_schedule(saved).map_path is not None
    elsewhere = app.doc.save(link / "copy.yaml")
    assert "map: maps/building.yaml" in elsewhere.read_text()

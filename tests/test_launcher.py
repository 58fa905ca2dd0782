"""The ``tvo`` command tree: the console is the default command, and every command is listed."""

from __future__ import annotations

from .helpers import ROOT, run_tvo, run_tvo_process

COMMANDS = ("console", "map", "plan", "check", "timeline", "export", "simulate", "reproduce")


def test_help_lists_every_command_and_the_consoles_options():
    out = run_tvo_process("--help")  # the installed entry point, as a process
    assert out.returncode == 0
    for name in COMMANDS:
        assert f"    {name}" in out.stdout
    for option in ("--schedule FILE", "--at", "--robot {p3dx,turtlebot}"):
        assert option in out.stdout, option


def test_version():
    from tvo_core import __version__

    out = run_tvo_process("--version")
    assert out.returncode == 0 and out.stdout.strip() == f"tvo {__version__}"


def test_an_unknown_word_is_an_unknown_command_with_the_list():
    out = run_tvo("frob")
    assert out.returncode == 2 and "Traceback" not in out.stderr
    assert "unknown command 'frob'" in out.stderr and "plan" in out.stderr and "console" in out.stderr


def test_a_missing_file_is_still_a_file():
    out = run_tvo("no/such/site.yaml")
    assert out.returncode == 2 and "no/such/site.yaml: file not found" in out.stderr


def test_console_options_without_a_file_go_to_the_console():
    out = run_tvo("--robot", "roomba")  # the console's own option, checked by the console's parser
    assert out.returncode == 2 and "invalid choice: 'roomba'" in out.stderr and "'p3dx', 'turtlebot'" in out.stderr


def test_console_options_after_the_map_argument_are_parsed_by_the_console():
    out = run_tvo(str(ROOT / "maps" / "building.yaml"), "--at", "not-a-time")
    assert out.returncode == 2 and "not-a-time" in out.stderr and "Traceback" not in out.stderr


def test_subcommand_help_and_the_robot_choices_are_shared():
    for command in ("simulate", "map build"):
        out = run_tvo(*command.split(), "--help")
        assert out.returncode == 0 and "{p3dx,turtlebot}" in out.stdout


def test_map_needs_an_action():
    out = run_tvo("map")
    assert out.returncode == 2 and "ACTION" in out.stderr


def test_times_as_operators_write_them_and_sensible_defaults():
    """HH:MM (today, in the schedule's zone) wherever a time is asked; --schedule without --at
    means now; a timeline without a span is the next 24 hours; a negative metre point after
    --start needs no '='."""
    import json

    maps, schedules = ROOT / "maps", ROOT / "schedules"
    plan = [
        "plan",
        str(maps / "building.yaml"),
        "--schedule",
        str(schedules / "lunch.yaml"),
        "--start",
        "S",
        "--goal",
        "G",
        "--json",
    ]
    at_noon = json.loads(run_tvo(*plan, "--at", "12:00").stdout)
    assert at_noon["at"].endswith("T12:00:00+09:00") and at_noon["active"] == ["cafeteria"]
    assert run_tvo(*plan).returncode == 0, "--schedule without --at plans for now"
    wrong = run_tvo(*plan, "--at", "lunch")
    assert wrong.returncode == 2 and "neither HH:MM nor ISO 8601" in wrong.stderr and "Traceback" not in wrong.stderr
    span = json.loads(run_tvo("timeline", str(schedules / "lunch.yaml"), "--json").stdout)["intervals"]
    from datetime import datetime

    first, last = datetime.fromisoformat(span[0]["start"]), datetime.fromisoformat(span[-1]["end"])
    assert (last - first).total_seconds() == 24 * 3600
    negative = run_tvo("plan", str(maps / "building.yaml"), "--start", "-1m,2m", "--goal", "760,1255")
    assert "expected one argument" not in negative.stderr and "(80, 1207)" in negative.stderr


def test_a_new_schedule_is_in_the_operators_zone(monkeypatch):
    from datetime import datetime, timezone

    from tvo_core.data import MAPS, SCHEDULES
    from tvo_tui.app import make_app
    from tvo_tui.console_cli import local_zone

    monkeypatch.setenv("TZ", "Asia/Tokyo")
    assert local_zone() == "Asia/Tokyo"
    monkeypatch.setenv("TZ", "Not/AZone")
    assert local_zone() != "Not/AZone"  # falls back to /etc/localtime, else UTC
    app = make_app(
        map_path=MAPS / "lab.yaml", now=datetime(2026, 12, 14, 9, tzinfo=timezone.utc), timezone_name="Europe/Paris"
    )
    assert app.doc.schedule.timezone == "Europe/Paris" and app.doc.tree["timezone"] == "Europe/Paris"
    out = run_tvo(str(SCHEDULES / "lunch.yaml"), "--timezone", "UTC")
    assert out.returncode == 2 and "--timezone is for a new schedule" in out.stderr

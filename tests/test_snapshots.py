"""SVG snapshots of the console (pytest-textual-snapshot). Review before --snapshot-update.

Deterministic: a fixed terminal size, a clock that starts at a fixed instant and stands still,
no animation, no cursor blink, and no toasts in these scenarios.
"""

from __future__ import annotations

import pytest
from textual.widgets import Input
from textual.widgets.input import Selection

from .console_helpers import click, demo_app, settle


def _no_blink(app) -> None:
    for widget in app.screen.query(Input):
        widget.cursor_blink = False


async def _ready(pilot) -> None:
    await settle(pilot)


def test_demo_at_1100_nothing_active(snap_compare):
    assert snap_compare(demo_app(11), terminal_size=(120, 40), run_before=_ready)


def test_demo_at_1200_lunch_closure_and_detour(snap_compare):
    assert snap_compare(demo_app(12), terminal_size=(120, 40), run_before=_ready)


def test_closure_dialog_with_an_invalid_cron(snap_compare):
    async def run_before(pilot) -> None:
        await settle(pilot)
        await pilot.press("n", "right", "right", "right", "down", "enter")
        await pilot.pause()
        dialog = pilot.app.screen
        dialog.query_one("#kind").value = "cron"
        await pilot.pause()
        dialog.query_one("#cron").value = "61 * * * *"
        dialog.query_one("#label").value = "Broken lift"
        _no_blink(pilot.app)
        await pilot.pause()

    assert snap_compare(demo_app(12), terminal_size=(120, 40), run_before=run_before)


def test_help_screen(snap_compare):
    async def run_before(pilot) -> None:
        await settle(pilot)
        await pilot.press("question_mark")
        await pilot.pause()

    assert snap_compare(demo_app(12), terminal_size=(120, 40), run_before=run_before)


def test_small_terminal_80x24(snap_compare):
    assert snap_compare(demo_app(12), terminal_size=(80, 24), run_before=_ready)


def test_zoomed_in_route_shows_the_ground_the_robots_body_sweeps(snap_compare):
    async def run_before(pilot) -> None:
        await settle(pilot)
        await pilot.press("z", "z", "z", "z")  # 20 -> 16 -> 8 -> 4 -> 2 pixels a square: the body shows
        await settle(pilot)

    assert snap_compare(demo_app(12), terminal_size=(120, 40), run_before=run_before)


def test_a_polygon_closure_at_lunch_and_the_route_around_it(snap_compare):
    from tvo_core.data import SCHEDULES

    app = demo_app(12, schedule=SCHEDULES / "lunch-polygon.yaml")
    assert snap_compare(app, terminal_size=(120, 40), run_before=_ready)


def dialog_with(open_it, **fields: str):
    """A ``run_before`` that opens the closure dialog (``open_it(pilot)``) and fills ``fields``
    (by widget id), then lets the workers answer."""

    async def run_before(pilot) -> None:
        await settle(pilot)
        await open_it(pilot)
        await pilot.pause()
        for ident, value in fields.items():
            pilot.app.screen.query_one(f"#{ident}").value = value
        await settle(pilot)
        _no_blink(pilot.app)

    return run_before


async def _new_box(pilot) -> None:
    await pilot.press("n", "right", "enter")


async def _second_window(pilot) -> None:
    pilot.app.main_screen.go_to_closure("cafeteria")
    await pilot.press("e")
    await settle(pilot)
    await click(pilot, "#add-window")


def test_closure_dialog_in_cron_mode_at_80x24_keeps_save_and_cancel_on_screen(snap_compare):
    run_before = dialog_with(_new_box, kind="cron", label="Night cleaning")
    assert snap_compare(demo_app(9), terminal_size=(80, 24), run_before=run_before)


def test_closure_dialog_with_two_windows(snap_compare):
    run_before = dialog_with(_second_window, kind="weekdays", between="07:00-08:00")
    assert snap_compare(demo_app(9), terminal_size=(120, 40), run_before=run_before)


def test_help_screen_legend(snap_compare):
    async def run_before(pilot) -> None:
        await settle(pilot)
        await pilot.press("question_mark")
        await pilot.pause()
        pilot.app.screen.query_one("#help").scroll_end(animate=False)
        await pilot.pause()

    assert snap_compare(demo_app(12), terminal_size=(120, 40), run_before=run_before)


SIZES = [(80, 24), (120, 40), (200, 60)]


async def _selected(pilot) -> None:
    await settle(pilot)
    await pilot.press("c")  # a closure selected: the status bar's longest line
    await settle(pilot)


async def _dialog(pilot) -> None:
    await settle(pilot)
    await pilot.press("c", "e")
    await settle(pilot)
    _no_blink(pilot.app)


async def _quit_prompt(pilot) -> None:
    await settle(pilot)
    await pilot.press("c", "x", "q")
    await settle(pilot)


async def _save_prompt(pilot) -> None:
    await settle(pilot)
    await pilot.press("c", "x", "ctrl+s")
    await settle(pilot)
    path = pilot.app.screen.query_one("#ask-input", Input)
    path.value = "/srv/tvo/lunch.yaml"  # not this checkout's path (the default is the working folder's)
    path.selection = Selection(0, len(path.value))  # as the default was: all of it, wherever the checkout is
    _no_blink(pilot.app)
    await pilot.pause()


async def _help(pilot) -> None:
    await settle(pilot)
    await pilot.press("question_mark")
    await settle(pilot)


SCREENS = {"console": _selected, "dialog": _dialog, "quit": _quit_prompt, "save_as": _save_prompt, "help": _help}


@pytest.mark.parametrize("size", SIZES, ids=lambda s: f"{s[0]}x{s[1]}")
@pytest.mark.parametrize("screen", list(SCREENS))
def test_every_screen_at_every_size(snap_compare, screen, size):
    assert snap_compare(demo_app(12), terminal_size=size, run_before=SCREENS[screen])


def test_the_crowd_test_chart_for_the_lunch_closure(snap_compare, monkeypatch):
    """C on the cafeteria closure: the chart, closed against open (the numbers given, not run)."""
    import tvo_core.crowds.experiment as experiment

    from .console_helpers import until
    from .test_console_crowds import CLOSED, OPEN, _result

    monkeypatch.setattr(experiment, "run_pairs", lambda *a, progress, **k: [progress(6, 6)] * 6)
    monkeypatch.setattr(experiment, "summary", lambda pairs: _result(CLOSED, OPEN))

    async def run_before(pilot) -> None:
        await settle(pilot)
        pilot.app.main_screen.go_to_closure("cafeteria")
        await pilot.press("C")
        await until(pilot, lambda: getattr(pilot.app.screen, "result", None) is not None)
        await settle(pilot)

    assert snap_compare(demo_app(11), terminal_size=(120, 40), run_before=run_before)

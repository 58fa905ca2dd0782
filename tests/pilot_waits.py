"""Textual's pilot waits, after each key and pause, until the process's CPU clock stands still
for a 20 ms slice (``textual._wait.wait_for_idle``). That is a guess about wall time: on a busy
machine the process is starved, its CPU clock stands still while work is pending, and the guess
says "idle" too early; on a quiet one it costs at least 40 ms a key, most of the console tests'
time. Here the pilot waits instead until every widget on the screen has handled what was queued
for it: a condition, not a clock. Textual waits so at least twice in a row (a key: three times;
a pause: twice), so what a handler posts is handled too. One round here, not two: each round
posts a callback to every widget (a hundred on the console); the second was a tenth of the
messages the console tests dispatch. Work in worker threads is waited for by the tests
themselves (``settle``, ``until``)."""

from __future__ import annotations

import asyncio


async def _queues_emptied(min_sleep: float = 0.0, max_sleep: float = 1.0) -> None:
    from textual._context import active_app
    from textual.pilot import Pilot

    try:
        app = active_app.get()
    except LookupError:  # no app running: nothing to wait for
        await asyncio.sleep(0)
        return
    await Pilot(app)._wait_for_screen()


def wait_on_queues_not_cpu() -> None:
    """Put :func:`_queues_emptied` where Textual's app and pilot call ``wait_for_idle``."""
    import textual.app
    import textual.pilot

    textual.app.wait_for_idle = _queues_emptied  # type: ignore[attr-defined]
    textual.pilot.wait_for_idle = _queues_emptied  # type: ignore[attr-defined]

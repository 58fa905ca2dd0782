"""The tests' own waits: ``settle`` waits for work queued for after the first frame and for workers
that the answers of other workers start, as the console's are (it plans after its first frame,
and its first route starts the day's forecast), however slow each one is."""

from __future__ import annotations

import time

from textual.app import App, ComposeResult
from textual.message import Message
from textual.widgets import Static

from .console_helpers import settle

LEVELS = 6


class Chain(App[None]):
    """Each worker's answer starts the next worker, ``LEVELS`` deep."""

    class Done(Message):
        def __init__(self, level: int) -> None:
            super().__init__()
            self.level = level

    def __init__(self) -> None:
        super().__init__()
        self.answered: list[int] = []

    def compose(self) -> ComposeResult:
        yield Static("chain")

    def on_mount(self) -> None:
        self.call_after_refresh(self.start, 0)  # as the console starts planning: after its first frame

    def start(self, level: int) -> None:
        def work() -> None:
            time.sleep(0.02)  # slow enough that a fixed number of waits misses the last ones
            self.post_message(self.Done(level))

        self.run_worker(work, thread=True)

    def on_chain_done(self, message: Done) -> None:
        self.answered.append(message.level)
        if message.level + 1 < LEVELS:
            self.start(message.level + 1)


async def test_settle_waits_for_the_workers_that_answers_start():
    app = Chain()
    async with app.run_test() as pilot:
        await settle(pilot)
        assert app.answered == list(range(LEVELS))

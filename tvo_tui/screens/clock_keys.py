"""The console's clock and robot keys: step, jump, speed, run or pause, drive again; and the
clock's tick and the robot's news, which end in the same redraws.

One half of the console screen (named handlers, so Textual finds them here), as
:mod:`.closure_keys` is for closures; both are :class:`.console_view.ConsoleView`, whose
``update_*`` push the session down to the widgets.
"""

from __future__ import annotations

import time

from tvo_core.schedules.timeparse import parse_when

from ..editing import Change
from ..presenting import change_news, robot_news
from ..widgets.robot_driver import RobotDriver
from .console_view import ConsoleView
from .prompts import AskTime

NEWS_S = 3.0  # seconds a replan or window toast stays: long enough to read, not to hide the map


class ClockKeys(ConsoleView):
    """The clock half of the console's routing."""

    _last_tick: float

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        if action in ("run_pause", "pause"):  # space: the word says what it will do
            return self.space_pauses() == (action == "pause")
        if action == "again":  # shown once the robot has arrived
            frame = self.driver.frame
            return frame is not None and frame.status == "arrived"
        return super().check_action(action, parameters)

    def _tick(self) -> None:
        now = time.monotonic()
        elapsed, self._last_tick = now - self._last_tick, now
        if not self.clock.running:
            return
        self.clock.advance(min(elapsed, 0.5))
        self._time_moved(notify=True)
        self.driver.drive_to(self.clock.now)
        self.update_status()

    def on_robot_driver_moved(self, message: RobotDriver.Moved) -> None:
        self.refresh_bindings()  # 'a' (again) shows once the robot has arrived; space's word
        for text, title, severity in robot_news(message.frames):
            self.notify(text, title=title, severity=severity, markup=False, timeout=NEWS_S)  # type: ignore[arg-type]
        self.update_map()
        self.update_status()

    def on_robot_driver_failed(self, message: RobotDriver.Failed) -> None:
        self.notify(message.reason, title="Robot cannot start", severity="warning", markup=False)

    def _time_moved(self, *, notify: bool) -> None:
        self.follow_crowds()
        change = self.session.time_moved()
        if change:
            if notify:
                self._announce(change)
            self.update_map()
            self.update_list()
            self.request_plan()
        self.update_timeline()

    def _announce(self, change: Change) -> None:
        for text, title, _ in change_news(change, self.session.tz):
            self.notify(text, title=title, markup=False, timeout=NEWS_S)

    def action_clock_step(self, minutes: int) -> None:
        self.clock.step(minutes)
        self._time_moved(notify=False)
        self.update_status()

    def action_faster(self) -> None:
        self.clock.faster()
        self.update_status()

    def action_slower(self) -> None:
        self.clock.slower()
        self.update_status()

    def action_again(self) -> None:
        """Drive the same trip again, from the start, at the clock's time (shown once it arrived)."""
        s = self.session
        if s.start and s.goal and not self.driver.driving:
            self.clock.running = True
            self._last_tick = time.monotonic()
            self.driver.depart(s.closures, s.tz, self.clock.now, s.start, s.goal, s.crowds)
            self.refresh_bindings()
            self.update_status()

    def action_pause(self) -> None:
        self.action_run_pause()

    def action_run_pause(self) -> None:
        s = self.session
        self.clock.running = not self.space_pauses()
        self._last_tick = time.monotonic()
        if self.clock.running and s.start and s.goal:
            self.driver.depart(s.closures, s.tz, self.clock.now, s.start, s.goal, s.crowds)
        self.refresh_bindings()
        self.update_status()

    def action_jump_time(self) -> None:
        self.app.push_screen(AskTime(self.session.tz, self.clock.now), self._jumped)

    def _jumped(self, text: str | None) -> None:
        if text is not None:
            self.clock.now = parse_when(text, self.session.tz, self.clock.now)
            self._time_moved(notify=False)
            self.update_status()

"""A slow zone's speed limit (``limit:`` on a closure): metres per second, or a percentage of the
robot's top speed, as Nav2's speed filter takes either (``SPEED_FILTER_ABSOLUTE``, ``_PERCENT``)."""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Literal

Unit = Literal["m/s", "%"]
#: The fastest limit a zone may set: Nav2's speed mask holds 0.01 to 1.00 m/s (values 1-100 at
#: 0.01 m/s each, see :mod:`tvo_core.nav2.speed_mask`); a slow zone is slower than that.
MAX_LIMIT_MPS = 1.0
_TEXT = re.compile(r"^\s*(?P<value>[0-9]+(?:\.[0-9]*)?|\.[0-9]+)\s*(?P<unit>%|m/s)?\s*$")


class LimitError(ValueError):
    """A ``limit:`` that is not a speed limit; the message says why."""


@dataclass(frozen=True)
class SpeedLimit:
    """How fast the robot may go in a zone: ``value`` m/s, or ``value`` percent of its top speed."""

    value: float
    unit: Unit = "m/s"

    def mps(self, top_speed: float) -> float:
        """The limit in m/s for a robot whose top speed is ``top_speed``: never above it."""
        limit = self.value if self.unit == "m/s" else top_speed * self.value / 100.0
        return min(limit, top_speed)

    def text(self) -> str:
        """As the schedule file writes it (``0.3`` or ``50%``) and reads it back."""
        return f"{self.value:g}%" if self.unit == "%" else f"{self.value:g} m/s"

    def yaml_value(self) -> float | str:
        return f"{self.value:g}%" if self.unit == "%" else self.value


def parse_limit(raw: object) -> SpeedLimit:
    """``0.3``, ``"0.3 m/s"`` or ``"50%"`` as a limit; :class:`LimitError` says what is wrong."""
    if isinstance(raw, bool) or raw is None:
        raise LimitError(f"limit must be a speed in m/s (0.3) or a percentage of the top speed (50%), got {raw!r}")
    if isinstance(raw, (int, float)):
        value, unit = float(raw), "m/s"
    elif isinstance(raw, str):
        found = _TEXT.match(raw)
        if found is None:
            raise LimitError(f"limit must be a speed in m/s (0.3) or a percentage of the top speed (50%), got {raw!r}")
        value, unit = float(found["value"]), found["unit"] or "m/s"
    else:
        raise LimitError(f"limit must be a speed in m/s (0.3) or a percentage of the top speed (50%), got {raw!r}")
    if not math.isfinite(value) or value <= 0:
        raise LimitError(f"limit must be above 0 (a zone the robot may not enter is a closure: no limit), got {raw!r}")
    if unit == "%":
        if value >= 100 or value < 1:
            raise LimitError(f"a limit in percent must be from 1% to below 100% of the top speed, got {raw!r}")
        if value != round(value):
            raise LimitError(f"a limit in percent must be a whole number (Nav2's speed mask holds 1-99), got {raw!r}")
        return SpeedLimit(value, "%")
    if value > MAX_LIMIT_MPS:
        raise LimitError(
            f"limit {value:g} m/s is above {MAX_LIMIT_MPS:g} m/s, the fastest Nav2's speed mask holds in m/s "
            "(a percentage of the top speed has no such bound)"
        )
    hundredths = round(value * 100)
    if abs(value * 100 - hundredths) > 1e-6 or hundredths < 1:
        raise LimitError(
            f"a limit in m/s is 0.01 or more, with at most two decimals (Nav2's speed mask steps by 0.01), got {raw!r}"
        )
    return SpeedLimit(hundredths / 100, "m/s")

"""The distance fields' cell state, apart from the kernels so that callers need no numba to set
it up: one byte a cell, on a grid padded with a wall one cell wide (see :mod:`._field`)."""

from __future__ import annotations

import numpy as np

WALL, DONE, WANT = (
    1,
    2,
    4,
)  # WALL must stay 1 (see padded_state); bits of a cell's state: one byte, one cache line fewer per step


def padded_state(blocked: np.ndarray) -> np.ndarray:
    """The state a search starts from: ``blocked`` (H x W) as WALL bits, padded with a wall one
    cell wide, flat. Searches on one grid share it, each on a copy (see ``_field.settle``)."""
    h, w = blocked.shape
    state = np.full((h + 2) * (w + 2), WALL, np.uint8)
    inner = state.reshape(h + 2, w + 2)[1 : h + 1, 1 : w + 1]
    np.not_equal(blocked, 0, out=inner.view(bool))  # WALL is 1: a blocked cell is True, as a byte
    return state

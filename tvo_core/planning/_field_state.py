"""The distance fields' cell state, apart from the kernels so that callers need no numba to set
it up: one byte a cell, on a grid padded with a wall one cell wide (see :mod:`._field`).

WALL is 1 on purpose: the planner's :func:`~.planner.pad` (1 outside, the blocked cells as 1
inside) is then exactly the state a field starts from."""

from __future__ import annotations

# Bits of a cell's state, one byte a cell: one cache line fewer per step.
WALL, DONE, WANT = 1, 2, 4
#: A cell the search reaches and settles but never steps on from: the exits of an escape.
STOP = 8

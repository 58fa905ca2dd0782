"""Rectangles in map pixels: top-left inclusive, bottom-right exclusive (the paper's Algorithm 2)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Rect:
    """``[x1, y1, x2, y2)``: columns x1..x2-1 and rows y1..y2-1."""

    x1: int
    y1: int
    x2: int
    y2: int

    @classmethod
    def from_corners(cls, ax: int, ay: int, bx: int, by: int) -> "Rect":
        """The rect spanning two corner cells, both included (what a box drawn by hand means)."""
        return cls(min(ax, bx), min(ay, by), max(ax, bx) + 1, max(ay, by) + 1)

    @property
    def width(self) -> int:
        return self.x2 - self.x1

    @property
    def height(self) -> int:
        return self.y2 - self.y1

    @property
    def area(self) -> int:
        return max(0, self.width) * max(0, self.height)

    def is_empty(self) -> bool:
        return self.width <= 0 or self.height <= 0

    def contains(self, x: int, y: int) -> bool:
        return self.x1 <= x < self.x2 and self.y1 <= y < self.y2

    def inside(self, width: int, height: int) -> bool:
        return 0 <= self.x1 and 0 <= self.y1 and self.x2 <= width and self.y2 <= height

    def clipped(self, width: int, height: int) -> "Rect":
        return Rect(max(0, self.x1), max(0, self.y1), min(width, self.x2), min(height, self.y2))

    def slices(self) -> tuple[slice, slice]:
        """``grid[rect.slices()]`` is the block of cells the rect covers."""
        return slice(self.y1, self.y2), slice(self.x1, self.x2)

    @property
    def bounds(self) -> "Rect":
        return self

    def cells(self, width: int, height: int) -> tuple["Rect", np.ndarray]:
        """The covered cells inside a ``width`` x ``height`` map: the clipped block, all of it."""
        block = self.clipped(width, height)
        return block, np.ones((max(0, block.height), max(0, block.width)), bool)

    def translated(self, dx: int, dy: int) -> "Rect":
        return Rect(self.x1 + dx, self.y1 + dy, self.x2 + dx, self.y2 + dy)

    def as_list(self) -> list[int]:
        return [self.x1, self.y1, self.x2, self.y2]

    def __str__(self) -> str:
        return f"[{self.x1}, {self.y1}, {self.x2}, {self.y2}]"

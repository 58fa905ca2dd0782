"""Draw the paper's two maps as ROS map_server maps (PGM + YAML) in maps/.

Run: python tools/make_paper_maps.py  (deterministic; the shipped files are its output).

* lab.pgm, 444 x 490: Experiment 1's lab. Start (64, 435), goal (66, 240); a short way up the
  left corridor, which the virtual obstacle [15, 328, 75, 345] closes, and a long way round.
* building.pgm, 1279 x 1327: Experiment 2's engineering building. A loop of corridors with the
  cafeteria passage n1-n2 along the bottom; the lunch closure [576, 1161, 596, 1214] spans it.

Both are drawn like SLAM maps: thin dark walls, rooms with doors, furniture, grey unknown space
outside the walls and a little sensor speckle, at 0.05 m per pixel.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from PIL import Image

FREE, WALL, UNKNOWN = 254, 0, 205
RES = 0.05
OUT = Path(__file__).resolve().parent.parent / "maps"


class Canvas:
    """Unknown space to start with; walls, corridors, rooms and doors are drawn onto it."""

    def __init__(self, width: int, height: int, seed: int) -> None:
        self.px = np.full((height, width), UNKNOWN, np.uint8)
        self.rng = np.random.default_rng(seed)
        self.keep_clear: list[tuple[int, int, int, int]] = []

    def fill(self, x1, y1, x2, y2, value):
        self.px[y1:y2, x1:x2] = value

    def room(self, x1, y1, x2, y2, wall=3):
        """A room whose free inside is [x1, x2) x [y1, y2), with walls just outside it."""
        self.px[y1 - wall : y2 + wall, x1 - wall : x2 + wall][
            self.px[y1 - wall : y2 + wall, x1 - wall : x2 + wall] != FREE
        ] = WALL
        self.fill(x1, y1, x2, y2, FREE)

    def corridors(self, boxes, wall=3):
        """Corridors: walls around each, then all of them carved, so junctions open up."""
        for x1, y1, x2, y2 in boxes:
            self.fill(x1 - wall, y1 - wall, x2 + wall, y2 + wall, WALL)
        for x1, y1, x2, y2 in boxes:
            self.fill(x1, y1, x2, y2, FREE)
            self.keep_clear.append((x1, y1, x2, y2))

    def door(self, x1, y1, x2, y2):
        """An opening through a wall (give the box across the wall's whole thickness)."""
        self.fill(x1, y1, x2, y2, FREE)
        self.keep_clear.append((x1 - 10, y1 - 10, x2 + 10, y2 + 10))

    def clear(self, x, y, r=12):
        """Keep furniture and speckle away from a named place."""
        self.keep_clear.append((x - r, y - r, x + r, y + r))

    def furniture(self, x1, y1, x2, y2, count, size=(8, 22)):
        """Desks and cabinets: small dark blocks inside a room, off doors and named places."""
        for _ in range(count):
            w, h = (int(v) for v in self.rng.integers(size[0], size[1], 2))
            x = int(self.rng.integers(x1 + 10, max(x1 + 11, x2 - 10 - w)))
            y = int(self.rng.integers(y1 + 10, max(y1 + 11, y2 - 10 - h)))
            if any(x < cx2 and x + w > cx1 and y < cy2 and y + h > cy1 for cx1, cy1, cx2, cy2 in self.keep_clear):
                continue
            self.fill(x, y, x + w, y + h, WALL)

    def speckle(self, amount: float):
        """Unknown pixels sprinkled in rooms, as a real scan leaves where it saw little;
        never in corridors or doorways, so the maps' connectivity is what was drawn."""
        noise = self.rng.random(self.px.shape)
        clear = np.zeros(self.px.shape, bool)
        for x1, y1, x2, y2 in self.keep_clear:
            clear[max(0, y1) : y2, max(0, x1) : x2] = True
        self.px[(self.px == FREE) & ~clear & (noise < amount)] = UNKNOWN

    def save(self, name: str, origin=(0.0, 0.0, 0.0)) -> None:
        OUT.mkdir(exist_ok=True)
        Image.fromarray(self.px, mode="L").save(OUT / f"{name}.pgm", format="PPM")
        (OUT / f"{name}.yaml").write_text(
            f"image: {name}.pgm\nmode: trinary\nresolution: {RES}\n"
            f"origin: [{origin[0]}, {origin[1]}, {origin[2]}]\nnegate: 0\n"
            "occupied_thresh: 0.65\nfree_thresh: 0.196\n"
        )


def lab() -> None:
    c = Canvas(444, 490, seed=1)
    # Left corridor x 15..75 (60 px, 3 m) between the top and bottom passages; the right
    # corridor is the long way round.
    c.corridors([(15, 200, 75, 472), (15, 200, 428, 262), (15, 412, 428, 472), (366, 200, 428, 472)])
    c.clear(64, 435)
    c.clear(66, 240)
    # The island between the corridors: a workshop with one door onto the bottom passage.
    c.room(81, 268, 360, 406)
    c.door(300, 405, 330, 412)
    c.furniture(81, 268, 360, 406, 22)
    # Offices above the top passage, doors onto it.
    for x in (18, 122, 226, 330):
        c.room(x, 110, x + 98, 194)
        c.door(x + 38, 193, x + 62, 200)
        c.furniture(x, 110, x + 98, 194, 4)
    c.speckle(0.004)
    c.save("lab", origin=(-3.2, -2.0, 0.0))


# Experiment 2: a loop of corridors, 45 px (2.25 m) wide. Node coordinates are centre lines.
W = 45
WEST_X = 130  # west corridor x 130..175: n5 and n1 on x = 152
SERVICE_Y = 60  # service corridor y 60..105, from S west to the west corridor
TOP_Y = 380  # main corridor y 380..425: n5 .. n4
BOTTOM_Y = 1165  # cafeteria passage y 1165..1210: n1 .. n2 .. n3
EAST_X = 979  # east corridor x 979..1024: n4 and n3 on x = 1001
N2_X = 760  # n2: where the door down to the goal's room opens
S_X = 499  # S: the east end of the service corridor
G_Y = 1255


def building() -> None:
    c = Canvas(1279, 1327, seed=2)
    c.corridors(
        [
            (WEST_X, SERVICE_Y, WEST_X + W, BOTTOM_Y + W),
            (WEST_X, SERVICE_Y, S_X + 30, SERVICE_Y + W),
            (WEST_X, TOP_Y, EAST_X + W, TOP_Y + W),
            (EAST_X, TOP_Y, EAST_X + W, BOTTOM_Y + W),
            (WEST_X, BOTTOM_Y, EAST_X + W, BOTTOM_Y + W),
        ]
    )
    for x, y in ((S_X, 82), (N2_X, G_Y)):
        c.clear(x, y)

    def offices(xs, y1, y2, width, door_top):
        """A row of offices [y1, y2), each with a door in its top (or bottom) wall."""
        for x in xs:
            c.room(x, y1, x + width, y2)
            dy = (y1 - 4, y1) if door_top else (y2, y2 + 4)
            c.door(x + width // 2 - 10, dy[0], x + width // 2 + 10, dy[1])
            c.furniture(x, y1, x + width, y2, 4)

    # Between the service corridor and the main corridor: offices opening onto the main one.
    offices(range(181, 900, 126), 140, TOP_Y - 3, 120, door_top=False)
    # Inside the loop: offices along the main corridor and the passage, a laboratory between.
    offices(range(181, 900, 126), TOP_Y + W + 3, TOP_Y + W + 150, 120, door_top=True)
    offices(range(181, 800, 126), BOTTOM_Y - 150, BOTTOM_Y - 3, 120, door_top=False)
    c.room(181, TOP_Y + W + 156, 938, BOTTOM_Y - 156)
    c.door(WEST_X + W, 760, 181, 800)  # the laboratory opens onto the west corridor only
    c.furniture(181, TOP_Y + W + 156, 938, BOTTOM_Y - 156, 70, size=(10, 40))
    # East of the east corridor: seminar rooms, doors onto the east corridor.
    for y in range(TOP_Y, BOTTOM_Y + W - 150, 160):
        c.room(EAST_X + W + 3, y, 1236, y + 154)
        c.door(EAST_X + W, y + 60, EAST_X + W + 3, y + 90)
        c.furniture(EAST_X + W + 3, y, 1236, y + 154, 6)
    # West of the west corridor: storage rooms, doors onto the west corridor.
    for y in range(SERVICE_Y, BOTTOM_Y, 185):
        c.room(44, y, WEST_X - 3, y + 179)
        c.door(WEST_X - 3, y + 70, WEST_X, y + 100)
        c.furniture(44, y, WEST_X - 3, y + 179, 3)
    # South of the passage: the cafeteria (its one door east of the lunch closure), the goal's
    # room below n2, and a lecture hall.
    south = BOTTOM_Y + W + 3
    c.room(300, south, 700, 1288)
    c.door(620, south - 3, 660, south)
    c.furniture(300, south, 700, 1288, 16, size=(10, 16))
    c.room(706, south, 820, 1288)
    c.door(N2_X - 12, south - 3, N2_X + 12, south)
    c.room(826, south, 1236, 1288)
    c.door(900, south - 3, 930, south)
    c.furniture(826, south, 1236, 1288, 10)
    c.speckle(0.003)
    c.save("building", origin=(-5.0, -4.0, 0.0))


if __name__ == "__main__":
    lab()
    building()
    print(f"wrote lab and building to {OUT}", file=sys.stderr)

"""The map as the console draws it, without a terminal: squares of colour codes with the
closures, the route, the ends, the robot, what is drawn and the cursor composited over them."""

from __future__ import annotations

import numpy as np

from tvo_core.maps.geometry import Rect
from tvo_core.maps.grid import OccupancyGrid
from tvo_core.maps.polygon import Polygon
from tvo_tui import palette as P
from tvo_tui.raster import Raster
from tvo_tui.views import Overlay


def room() -> OccupancyGrid:
    data = np.zeros((8, 12), np.int8)
    data[0, :] = data[-1, :] = data[:, 0] = data[:, -1] = 100
    return OccupancyGrid(data, 0.05)


def test_each_layer_lands_on_its_squares_and_the_map_shows_through():
    overlay = Overlay(
        closures=((Rect(4, 2, 6, 4), "active"), (Rect(8, 5, 10, 7), "off")),
        path=np.array([[2, 6], [3, 6], [4, 6]]),
        start=(2, 6),
        goal=(9, 1),
        robot=(3.0, 6.0, 0.0),
    )
    codes, glyphs = Raster(room()).compose(1, overlay, cursor=(10, 3))
    assert codes.shape == (8, 12)  # an even number of rows: two a terminal cell
    assert (codes[0, :] == P.WALL).all() and codes[1, 1] == P.FREE
    assert (codes[2:4, 4:6] == P.STATE_CODES["active"][0]).all()
    assert (codes[5:7, 8:10] == P.STATE_CODES["off"][0]).all()
    assert codes[6, 2] == P.START and codes[6, 4] == P.PATH and codes[6, 3] == P.ROBOT
    assert codes[1, 9] == P.GOAL and codes[3, 10] == P.CURSOR
    assert glyphs[(3, 3)][0] == "→"  # the robot's heading, on its terminal cell


def test_what_is_being_drawn_is_outlined_and_a_closure_over_a_wall_keeps_the_wall():
    raster = Raster(room())
    box = Rect(2, 2, 5, 5)
    sketch = Polygon(((6.0, 2.0), (9.0, 2.0), (9.0, 5.0)))
    overlay = Overlay(closures=((Rect(0, 3, 3, 4), "later"),))
    codes, _ = raster.compose(1, overlay, cursor=(0, 0), drawn=(box, sketch, None))
    assert codes[2, 2] == P.BOX and codes[4, 4] == P.BOX and codes[3, 3] == P.FREE  # an outline
    assert codes[2, 6] == P.BOX and codes[2, 9] == P.BOX  # the sketch's first edge
    assert codes[3, 0] == P.STATE_CODES["later"][1] and codes[3, 1] == P.STATE_CODES["later"][0]


def test_the_closures_layer_is_kept_between_frames_and_redone_when_they_change():
    raster = Raster(room())
    shut = Overlay(closures=((Rect(4, 2, 6, 4), "active"),))
    first, _ = raster.compose(1, shut, cursor=(1, 1))
    layer = raster._closed_for
    again, _ = raster.compose(1, Overlay(closures=shut.closures, robot=(2.0, 2.0, 1.0)), cursor=(1, 1))
    assert raster._closed_for is layer  # the robot moved, the closures stayed
    assert (again[2:4, 4:6] == first[2:4, 4:6]).all()
    lifted, _ = raster.compose(1, Overlay(), cursor=(1, 1))
    assert raster._closed_for is not layer and (lifted[2:4, 4:6] == P.FREE).all()

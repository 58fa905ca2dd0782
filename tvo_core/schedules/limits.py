"""The work one schedule file may ask for. Bytes are capped where the file is read
(``reading.MAX_SCHEDULE_BYTES``); these cap what the bytes can make tvo do, each refused as soon
as it is passed (while the YAML is read, before anything is built from it), with the cap named.

Each is far above what a site needs: the largest schedule in use has a few hundred closures, and
a polygon exported from a plan has a few hundred vertices."""

from __future__ import annotations

from ..maps.polygon import MAX_VERTICES

#: Values in the YAML (scalars, lists and mappings, an alias counted at its full size each time).
MAX_VALUES = 1_000_000
#: Lists and mappings inside one another: a schedule nests six deep (closures, a closure, its
#: windows, a window, a polygon, a vertex). ruamel's scanner takes time growing with the square
#: of the depth (8 s for 5,000 levels), so a deeper file is refused before ruamel sees it.
MAX_DEPTH = 64
#: Closures in one schedule: ``tvo check`` and ``tvo timeline`` answer on this many in seconds.
MAX_CLOSURES = 20_000
#: Vertices of all its polygons together (each polygon has at most ``MAX_VERTICES``).
MAX_TOTAL_VERTICES = 100_000
#: Cells inside the bounding boxes of all its polygons together: what rasterising them costs
#: (one polygon may span ``polygon.MAX_SPAN_CELLS``, 8192 x 8192; this is two of those).
MAX_TOTAL_SPAN_CELLS = 1 << 27

#: Lists capped by the key they are under: the cap, and the refusal of the item past it.
LIST_CAPS: dict[str, tuple[int, str]] = {
    "polygon": (MAX_VERTICES, f"a polygon may have at most {MAX_VERTICES:,} vertices: this is vertex {{n:,}}"),
    "closures": (MAX_CLOSURES, f"a schedule may have at most {MAX_CLOSURES:,} closures: this is closure {{n:,}}"),
}
TOTAL_VERTICES = f"a schedule's polygons may have at most {MAX_TOTAL_VERTICES:,} vertices in all"
TOO_DEEP = f"the YAML nests lists and mappings more than {MAX_DEPTH} deep: not a schedule"
TOTAL_VALUES = f"the YAML holds more than {MAX_VALUES:,} values (an alias counts all it repeats): not a schedule"

"""The status bar's words fitted to its width: every field is said in its longest form that fits,
and when the line is too long the least important field gives way first (the cursor's metres,
then the mode's detail, the clock's date, the robot planned for, ...), so what matters (what is drawn or
selected, the time, what is closed, the route and its reason, the cursor) stays on the line.

No Textual here: the fitting is unit-tested at any width.
"""

from __future__ import annotations

from .views import Status

Piece = tuple[str, str]  # text, style


def _mode_forms(mode: str) -> list[str]:
    """``SELECTED a: rect [..] (20 x 53 px, ...)`` -> the same without the size, then the name."""
    if not mode:
        return [""]
    forms = [mode]
    if " (" in mode:
        forms.append(mode.split(" (", 1)[0])
    if ": " in mode:
        forms.append(mode.split(": ", 1)[0])
    return list(dict.fromkeys(forms))  # each form once, longest first


def _route_forms(route: str) -> list[str]:
    """``2054 px (102.7 m), +0.8 %`` -> ``2054 px, +0.8 %`` -> ``2054 px``; a reason keeps its words."""
    forms = [route]
    if " (" in route and ")" in route and not route.startswith("no route"):
        head, rest = route.split(" (", 1)
        short = head + rest.split(")", 1)[1]
        forms += [short, head]
    return list(dict.fromkeys(forms))


def status_pieces(s: Status, width: int) -> list[Piece]:
    """The bar's text, as (text, style) pieces, at most ``width`` cells where it can be."""
    local = s.local
    slowed: list[list[Piece]] = (  # slow zones, beside the closures, in as many words as those
        [
            [(" · slowed: ", "dim"), (", ".join(s.slowed), "bold")],
            [(" · slow: ", "dim"), (", ".join(s.slowed), "bold")],
            [(f" {len(s.slowed)} slow", "bold")],
        ]
        if s.slowed
        else [[], [], []]
    )
    fields: dict[str, list[list[Piece]]] = {
        "mode": [[(f" {m} ", "bold reverse"), (" ", "")] if m else [] for m in _mode_forms(s.mode)],
        "clock": (
            [
                [(f"{local:%a %d %b %H:%M:%S} {s.clock_label}", "bold")],
                [(f"{local:%a %H:%M} {s.clock_label}", "bold")],
                [(f"{local:%H:%M}", "bold")],
            ]
            if local is not None
            else [[]]
        ),
        "closed": [
            [("closed: ", "dim"), (", ".join(s.active) or "none", "bold"), *slowed[0]],
            [(", ".join(s.active) or "open", "bold"), *slowed[1]],
            [(f"{len(s.active)} closed" if s.active else "open", "bold"), *slowed[2]],
        ],
        "route": [[(r, "")] for r in _route_forms(s.route)],
        "robot": [[(s.robot, "dim")], []] if s.robot else [[]],
        "cursor": [
            [(f"x {s.cell[0]} y {s.cell[1]} px · {s.world[0]:.2f} m, {s.world[1]:.2f} m", "")],
            [(f"{s.cell[0]},{s.cell[1]}", "")],
        ],
    }
    order = ["mode", "clock", "closed", "route", "robot", "cursor"]  # left to right on the line
    chosen = dict.fromkeys(order, 0)

    def line(bar: str) -> list[Piece]:
        out: list[Piece] = []
        after_mode = False
        for name in order:
            pieces = fields[name][chosen[name]]
            if not pieces:
                continue
            if out and not after_mode:
                out.append((bar, "dim"))
            out.extend(pieces)
            after_mode = name == "mode"  # the mode's own trailing space parts it from the clock
        return out

    def fits(bar: str) -> bool:
        return sum(len(text) for text, _ in line(bar)) <= width

    if fits("  │  "):
        return line("  │  ")
    for name, form in GIVES_WAY:
        if fits(" │ "):
            break
        chosen[name] = min(form, len(fields[name]) - 1)
    return line(" │ ")


#: What gives way, in turn, when the line is too long: (field, its next shorter form).
GIVES_WAY = (
    ("cursor", 1),
    ("mode", 1),
    ("clock", 1),
    ("robot", 1),
    ("mode", 2),
    ("closed", 1),
    ("route", 1),
    ("clock", 2),
    ("route", 2),
    ("closed", 2),
)

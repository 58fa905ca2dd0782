"""``tvo impact``: what a schedule's closures do to every route between the site's places."""

from __future__ import annotations

import argparse
import math
from typing import Any

from ...errors import UsageError
from ...maps.grid import OccupancyGrid
from ...maps.mapio import load_map
from ...maps.nav2_rules import in_force
from ...schedules.checking import declared, load_schedule
from ...schedules.schedule import Schedule
from ...schedules.timeparse import iso
from ..options import TIME_HELP, add_body, add_json, add_nav2, planning_radius, span
from ..output import Outcome


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:

    impact = sub.add_parser("impact", help="what the closures do to every route between the site's places")
    impact.add_argument("schedule", metavar="FILE")
    impact.add_argument("--map", metavar="MAP.yaml", help="the map (default: the one the schedule names)")
    impact.add_argument("--from", dest="t_from", metavar="TIME", help=f"{TIME_HELP} (default: now)")
    impact.add_argument("--to", dest="t_to", metavar="TIME", help="as --from (default: 24 hours after --from)")
    add_body(impact)
    impact.add_argument(
        "--pairs", default="all", metavar="all|A-B,C-D", help="which pairs of places (default: every pair)"
    )
    impact.add_argument(
        "--min-area",
        type=float,
        default=1.0,
        metavar="M2",
        help="report cut-off space without a place from this area (default 1 m²)",
    )
    add_nav2(impact)
    add_json(impact)
    impact.set_defaults(run=run)


def parse_pairs(text: str, names: set[str]) -> list[tuple[str, str]] | None:
    """``all`` (None) or ``A-B,C-D`` over known place names (which may hold '-' themselves)."""
    if text.strip() == "all":
        return None
    out = []
    for item in (t.strip() for t in text.split(",") if t.strip()):
        splits = [(item[:i], item[i + 1 :]) for i, ch in enumerate(item) if ch == "-"]
        found = [(a, b) for a, b in splits if a in names and b in names]
        if len(found) != 1:
            known = ", ".join(sorted(names)) or "none"
            raise UsageError(f"--pairs {item!r}: expected A-B with two place names (places: {known})")
        out.append(found[0])
    return out


def site(args: argparse.Namespace) -> tuple[Schedule, OccupancyGrid, float]:
    """The schedule, its map and the robot's radius in metres, as the options say."""
    radius_m, _ = planning_radius(args)
    said = declared(args.schedule)
    map_path = args.map or said.map_path
    if map_path is None:
        load_schedule(args.schedule, now=args.now)  # a file that does not parse names no map either: say why
        raise UsageError(f"{args.schedule} names no map: give --map MAP.yaml")
    grid = load_map(str(map_path), rules=in_force(args.nav2, said.nav2))
    return load_schedule(args.schedule, grid=grid, now=args.now, parsed=said.parsed), grid, radius_m


def run(args: argparse.Namespace) -> Outcome:
    from ...planning.footprint import BodyGrid
    from ...planning.impact import SiteImpact

    schedule, grid, radius_m = site(args)
    if not schedule.places:
        raise UsageError(f"{args.schedule} has no places: add 'places:' with the site's stations")
    if not (math.isfinite(args.min_area) and args.min_area >= 0):
        raise UsageError(f"--min-area must be square metres, zero or more, got {args.min_area}")
    t0, t1 = span(args.t_from, args.t_to, schedule.tz, args.now)
    pairs = parse_pairs(args.pairs, set(schedule.places))
    body = BodyGrid(grid, radius_m)
    res = grid.resolution
    impact = SiteImpact.for_body(
        body, schedule.places, schedule.closures, pairs=pairs, min_area_cells=math.ceil(args.min_area / (res * res))
    )
    stretches = impact.over(t0, t1, schedule.tz)
    segments = [stretch_json(s, res, schedule.tz) for s in stretches]
    payload: dict[str, Any] = {"timezone": schedule.timezone, "segments": segments}
    unusable = sorted(set(schedule.places) - set(impact.usable))
    if unusable:
        payload["unusable_places"] = unusable
    slow = _slow_segments(schedule, body, impact, t0, t1, args)
    if slow is not None:
        payload["slow_segments"] = slow

    def text() -> str:
        lines = [
            f"{args.schedule}: {len(impact.usable)} places, {len(impact.pairs)} pair{'s' if len(impact.pairs) != 1 else ''}, radius {radius_m:.3f} m"
        ]
        for name in unusable:
            lines.append(f"  place {name} is on a wall or off the map for this body: left out")
        for s, out in zip(stretches, segments):
            span = f"{iso(s.start, schedule.tz)} to {iso(s.end, schedule.tz)}"
            lines.append(f"{span}  closed: {', '.join(s.active) or 'nothing'}")
            lines.extend(f"  {line}" for line in finding_lines(out))
            if s.active and not s.findings:
                lines.append("  no route is longer, nothing is cut off")
        for seg in payload.get("slow_segments", []):
            lines.append(f"{seg['start']} to {seg['end']}  slowed: {', '.join(seg['slowing'])}")
            for p in seg["slower"]:
                lines.append(f"  {p['from']} to {p['to']} {p['time_s']:.1f} s, +{p['extra_s']:.1f} s")
            if not seg["slower"]:
                lines.append("  no route is slower")
        return "\n".join(lines)

    return Outcome(payload, text)


def _slow_segments(
    schedule: Schedule, body: Any, impact: Any, t0: Any, t1: Any, args: argparse.Namespace
) -> list[dict[str, Any]] | None:
    """Each stretch with slow zones active, and the pairs they make slower (None: the schedule has none)."""
    if not any(c.limit is not None for c in schedule.closures):
        return None
    from ...planning.impact.slower import slower_pairs
    from ...planning.slow_zones import Pace
    from ...schedules.timeline import timeline
    from ..options import top_speed

    pace = Pace(top_speed(args), body.grid.resolution)
    known: dict[tuple[str, ...], list[Any]] = {}
    out = []
    for seg in timeline(schedule.closures, t0, t1, schedule.tz):
        on = [schedule.closure(cid) for cid in seg.active]
        if not any(c.limit is not None for c in on):
            continue
        if seg.active not in known:
            known[seg.active] = slower_pairs(
                body.base(), impact.usable, impact.pairs, on, grow=body.radius_cells, pace=pace
            )
        out.append(
            {
                "start": iso(seg.start, schedule.tz),
                "end": iso(seg.end, schedule.tz),
                "slowing": [c.id for c in on if c.limit is not None],
                "closed": [c.id for c in on if c.limit is None],
                "slower": [
                    {
                        "from": p.a,
                        "to": p.b,
                        "time_s": round(p.time_s, 3),
                        "base_time_s": round(p.base_s, 3),
                        "extra_s": round(p.time_s - p.base_s, 3),
                    }
                    for p in known[seg.active]
                ],
            }
        )
    return out


def _blame(blocking: tuple[str, ...], active: tuple[str, ...]) -> dict[str, Any]:
    return {"blocking": list(blocking or active), "together": not blocking}


def stretch_json(stretch: Any, resolution: float, tz: Any) -> dict[str, Any]:
    f = stretch.findings
    return {
        "start": iso(stretch.start, tz),
        "end": iso(stretch.end, tz),
        "active": list(stretch.active),
        "longer": [
            {
                "from": p.a,
                "to": p.b,
                "length": round(p.length, 3),
                "length_m": round(p.length * resolution, 3),
                "base_length": round(p.base, 3),
                "increase_pct": round((p.length / p.base - 1) * 100, 1) if p.base else None,
            }
            for p in f.longer
        ],
        "unreachable": [{"from": p.a, "to": p.b, **_blame(p.blocking, stretch.active)} for p in f.unreachable],
        "cut_off": [
            {
                "places": list(c.places),
                "area_m2": round(c.cells * resolution**2, 2),
                **_blame(c.blocking, stretch.active),
            }
            for c in f.cut_off
        ],
        "inside": [{"place": place, "closure": closure} for place, closure in f.inside],
    }


def findings_by_closure(segment: dict[str, Any]) -> list[tuple[str, tuple[str, ...]]]:
    """A stretch's findings in words, each with the closures it is about: those to blame for a
    cut or a lost route, the one a place is inside, every active one for a longer route."""

    def by(item: dict[str, Any]) -> str:
        names = ", ".join(item["blocking"])
        return f"{names} together" if item["together"] and len(item["blocking"]) > 1 else names

    active = tuple(segment["active"])
    out: list[tuple[str, tuple[str, ...]]] = [
        (f"place {i['place']} is inside {i['closure']}", (i["closure"],)) for i in segment["inside"]
    ]
    out += [
        (
            f"cuts off {', '.join(c['places']) or 'a region without places'} ({c['area_m2']:.1f} m²), by {by(c)}",
            tuple(c["blocking"]),
        )
        for c in segment["cut_off"]
    ]
    out += [(f"{u['from']} to {u['to']}: no route, by {by(u)}", tuple(u["blocking"])) for u in segment["unreachable"]]
    out += [
        (
            f"{p['from']} to {p['to']} {p['increase_pct']:+.1f} % "
            f"({p['base_length']:.0f} -> {p['length']:.0f} px, {p['length_m']:.1f} m)",
            active,
        )
        for p in segment["longer"]
    ]
    return out


def finding_lines(segment: dict[str, Any]) -> list[str]:
    """A stretch's findings in words: 'S to G +20.7 %', 'cuts off G', 'G inside cafeteria'."""
    return [text for text, _ in findings_by_closure(segment)]

"""``tvo export``: the Nav2 keepout mask (or the merged map, or Vector Object parameters) for one instant."""

from __future__ import annotations

import argparse

from ...errors import UsageError
from ...nav2.masks import export_at
from ...nav2.speed_mask import export_speed_at
from ...nav2.vector_objects import vector_objects_text, write_text
from ...schedules.checking import load_schedule
from ...schedules.timeline import active
from ..options import (
    TIME_HELP,
    add_grow,
    add_json,
    add_nav2,
    add_site,
    grow_metres,
    output_prefix,
    site_files,
    site_map,
    when,
)
from ..output import Outcome


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    export = sub.add_parser("export", help="write a Nav2 keepout mask (or the merged map) for an instant")
    add_site(export)
    export.add_argument("--at", metavar="TIME", help=f"{TIME_HELP} (default: now)")
    export.add_argument("-o", "--output", required=True, metavar="PREFIX", help="writes PREFIX.yaml and PREFIX.pgm")
    export.add_argument(
        "--effective", action="store_true", help="write the merged map (map_server) instead of a keepout mask"
    )
    export.add_argument(
        "--format",
        choices=["keepout", "nav2-vo", "nav2-speed"],
        default="keepout",
        help="nav2-vo: also write PREFIX.vo.yaml, the active closures as polygons in metres for Nav2's "
        "vector_object_server (beside the keepout mask); nav2-speed: also write PREFIX.speed.yaml and "
        "PREFIX.speed.pgm, the active slow zones as a mask for Nav2's speed filter",
    )
    add_grow(export)
    add_nav2(export)
    add_json(export)
    export.set_defaults(run=run)


def run(args: argparse.Namespace) -> Outcome:
    site_files(args, need_schedule=True)
    prefix = output_prefix(args.output)
    grow_m = grow_metres(args.grow)
    if grow_m and args.effective:
        raise UsageError(
            "--grow is for the keepout mask and vector objects; in the merged map (--effective) Nav2's inflation "
            "layer inflates the closures as it inflates walls"
        )
    grid = site_map(args.map, args, args.schedule)
    schedule = load_schedule(args.schedule, grid=grid, now=args.now)
    at = when(args.at, schedule.tz, args.now)
    vo_text = None
    if args.format == "nav2-vo":  # made first: if Nav2 cannot be told exactly, nothing is written
        keepouts = [c for c in active(schedule.closures, at, schedule.tz) if c.is_keepout]
        vo_text = vector_objects_text(grid, keepouts, grow_m=grow_m)
    meta, image, ids = export_at(
        grid, schedule.closures, at, schedule.tz, prefix, effective=args.effective, grow_m=grow_m
    )
    payload = {
        "yaml": str(meta),
        "image": str(image),
        "at": at.isoformat(),
        "active": list(ids),
        "kind": "effective" if args.effective else "keepout",
        "grow_m": grow_m,
    }
    vo = write_text(vo_text, f"{prefix}.vo.yaml") if vo_text is not None else None
    if vo is not None:
        payload["vector_objects"] = str(vo)
    speed = None
    if args.format == "nav2-speed":
        speed_yaml, speed_image, slowed, encoding = export_speed_at(
            grid, schedule.closures, at, schedule.tz, f"{prefix}.speed", grow_m=grow_m
        )
        speed = (speed_yaml, slowed, encoding)
        payload["speed"] = {
            "yaml": str(speed_yaml),
            "image": str(speed_image),
            "active": list(slowed),
            "filter_info": encoding.as_params(),
        }

    def text() -> str:
        kind = "merged map" if args.effective else "keepout mask"
        also = f" and Vector Object parameters {vo}" if vo is not None else ""
        if speed is not None:
            unit = "percent" if speed[2].percent else "m/s"
            also = f" and speed mask {speed[0]} ({unit}; slowing: {', '.join(speed[1]) or 'none'})"
        grown = f", closures grown by {grow_m:g} m" if grow_m else ""
        return f"wrote {kind} {meta} and {image}{also} (active at {at.isoformat()}: {', '.join(ids) or 'none'}{grown})"

    return Outcome(payload, text)

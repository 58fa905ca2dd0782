"""``tvo export``: the Nav2 keepout mask (or the merged map, or Vector Object parameters) for one instant."""

from __future__ import annotations

import argparse

from ...errors import UsageError
from ...nav2.masks import export_at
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
        choices=["keepout", "nav2-vo"],
        default="keepout",
        help="nav2-vo: also write PREFIX.vo.yaml, the active closures as polygons in metres for Nav2's "
        "vector_object_server (beside the keepout mask)",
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
        vo_text = vector_objects_text(grid, active(schedule.closures, at, schedule.tz), grow_m=grow_m)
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

    def text() -> str:
        kind = "merged map" if args.effective else "keepout mask"
        also = f" and Vector Object parameters {vo}" if vo is not None else ""
        grown = f", closures grown by {grow_m:g} m" if grow_m else ""
        return f"wrote {kind} {meta} and {image}{also} (active at {at.isoformat()}: {', '.join(ids) or 'none'}{grown})"

    return Outcome(payload, text)

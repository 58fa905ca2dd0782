"""``tvo export``: the Nav2 keepout mask (or the merged map, or Vector Object parameters) for one instant."""

from __future__ import annotations

import argparse

from ...maps.mapio import load_map
from ...ros.export import export_at
from ...ros.vector_objects import write_vector_objects
from ...schedules.schedule_file import load_schedule
from ..options import TIME_HELP, add_json, output_prefix, when
from ..output import Outcome


def register(sub: argparse._SubParsersAction) -> None:
    export = sub.add_parser("export", help="write a Nav2 keepout mask (or the merged map) for an instant")
    export.add_argument("map", metavar="MAP.yaml")
    export.add_argument("--schedule", required=True, metavar="FILE")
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
    add_json(export)
    export.set_defaults(run=run)


def run(args: argparse.Namespace) -> Outcome:
    prefix = output_prefix(args.output)
    grid = load_map(args.map)
    schedule = load_schedule(args.schedule, grid=grid, now=args.now)
    at = when(args.at, schedule.tz, args.now)
    meta, image, ids = export_at(grid, schedule.closures, at, schedule.tz, prefix, effective=args.effective)
    payload = {
        "yaml": str(meta),
        "image": str(image),
        "at": at.isoformat(),
        "active": list(ids),
        "kind": "effective" if args.effective else "keepout",
    }
    vo = None
    if args.format == "nav2-vo":
        now_active = [c for c in schedule.closures if c.id in ids]
        vo = write_vector_objects(grid, now_active, f"{prefix}.vo.yaml")
        payload["vector_objects"] = str(vo)

    def text() -> str:
        kind = "merged map" if args.effective else "keepout mask"
        also = f" and Vector Object parameters {vo}" if vo is not None else ""
        return f"wrote {kind} {meta} and {image}{also} (active at {at.isoformat()}: {', '.join(ids) or 'none'})"

    return Outcome(payload, text)

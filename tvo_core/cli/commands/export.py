"""``tvo export``: the Nav2 keepout mask (or the merged map) for one instant."""

from __future__ import annotations

import argparse

from ...maps.mapio import load_map
from ...ros.export import export_at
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
    add_json(export)
    export.set_defaults(run=run)


def run(args: argparse.Namespace) -> Outcome:
    prefix = output_prefix(args.output)
    grid = load_map(args.map)
    schedule = load_schedule(args.schedule, map_size=(grid.width, grid.height), now=args.now)
    at = when(args.at, schedule.tz, args.now)
    meta, image, ids = export_at(grid, schedule.closures, at, schedule.tz, prefix, effective=args.effective)
    payload = {
        "yaml": str(meta),
        "image": str(image),
        "at": at.isoformat(),
        "active": list(ids),
        "kind": "effective" if args.effective else "keepout",
    }

    def text() -> str:
        kind = "merged map" if args.effective else "keepout mask"
        return f"wrote {kind} {meta} and {image} (active at {at.isoformat()}: {', '.join(ids) or 'none'})"

    return Outcome(payload, text)

"""``tvo map info`` and ``tvo map build``: inspect a map, or map a site in simulation."""

from __future__ import annotations

import argparse
from typing import Any

import numpy as np

from ...errors import UsageError
from ...maps.mapio import load_map
from ...maps.nav2_rules import RELEASES, RULES
from ...planning.points import parse_point
from ..options import Parser, add_json, add_nav2, add_robot, map_rules, output_prefix, site_map
from ..output import Outcome


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    map_cmd = sub.add_parser("map", help="inspect a map, or build one in simulation")
    actions = map_cmd.add_subparsers(dest="map_command", metavar="ACTION", parser_class=Parser, required=True)
    info = actions.add_parser("info", help="size, resolution, origin and cell counts of a map")
    info.add_argument("map", metavar="MAP.yaml")
    add_nav2(info)
    add_json(info)
    info.set_defaults(run=run_info)

    build = actions.add_parser("build", help="map a site in simulation: drive the waypoints, scan, write a map")
    build.add_argument("map", metavar="MAP.yaml", help="the ground truth the simulated laser sees")
    build.add_argument(
        "--waypoints", nargs="+", required=True, metavar="X,Y", help="two or more points to drive through"
    )
    build.add_argument("-o", "--output", required=True, metavar="PREFIX", help="writes PREFIX.yaml and PREFIX.pgm")
    add_robot(build)
    build.add_argument("--seed", type=int, default=0, help="sensor noise seed (default 0)")
    build.add_argument(
        "--truth",
        metavar="MAP.yaml",
        help="score the built map against this map (default: the ground truth MAP itself)",
    )
    add_nav2(build)
    add_json(build)
    build.set_defaults(run=run_build)


def run_info(args: argparse.Namespace) -> Outcome:
    rules = map_rules(args)
    grid = load_map(args.map, rules=rules)
    counts = grid.counts()
    other = next(r for r in RULES if r != rules)
    differ = int(np.count_nonzero(load_map(args.map, rules=other).data != grid.data))
    payload: dict[str, Any] = {
        "width": grid.width,
        "height": grid.height,
        "resolution": grid.resolution,
        "origin": list(grid.origin),
        "free": counts["free"],
        "occupied": counts["occupied"],
        "unknown": counts["unknown"],
        "nav2": rules,
        "cells_read_otherwise": {other: differ},
    }
    if counts["partial"]:
        payload["partial"] = counts["partial"]

    def text() -> str:
        w_m, h_m = grid.width * grid.resolution, grid.height * grid.resolution
        lines = [
            f"{args.map}",
            f"  size        {grid.width} x {grid.height} pixels ({w_m:.2f} x {h_m:.2f} m)",
            f"  resolution  {grid.resolution} m/pixel",
            f"  origin      x {grid.origin[0]}, y {grid.origin[1]}, yaw {grid.origin[2]}",
            f"  free        {counts['free']:,}",
            f"  occupied    {counts['occupied']:,}",
            f"  unknown     {counts['unknown']:,}",
        ]
        if counts["partial"]:
            lines.append(f"  1..99       {counts['partial']:,} (traversable)")
        lines.append(f"  read as     Nav2 {rules} ({RELEASES[rules]})")
        if differ:
            lines.append(
                f"  warning: Nav2 {other} ({RELEASES[other]}) reads {differ:,} of these cells otherwise; "
                f"pass --nav2 {other} (or nav2: {other} in the schedule) if the robots run it"
            )
        if grid.origin[2]:
            lines.append("  note: Nav2's costmaps ignore the origin's yaw; masks and vector objects follow them")
        return "\n".join(lines)

    return Outcome(payload, text)


def run_build(args: argparse.Namespace) -> Outcome:
    from ...maps.mapio import save_map
    from ...robot.model import PRESETS
    from ...sensing.survey import fidelity, survey

    prefix = output_prefix(args.output)
    if args.seed < 0:
        raise UsageError(f"--seed must be zero or more, got {args.seed}")
    truth = site_map(args.map, args)
    reference = site_map(args.truth, args) if args.truth else truth
    waypoints = [parse_point(w, truth, {}, "--waypoints") for w in args.waypoints]
    if len(waypoints) < 2:
        raise UsageError("--waypoints needs at least two points")
    result = survey(truth, waypoints, PRESETS[args.robot], seed=args.seed)
    meta, image = save_map(result.built, prefix)
    counts = result.built.counts()
    payload: dict[str, Any] = {
        "yaml": str(meta),
        "image": str(image),
        "scans": result.scans,
        "distance_m": round(result.distance_m, 3),
        "free": counts["free"],
        "occupied": counts["occupied"],
        "unknown": counts["unknown"],
    }
    quality = fidelity(result.built, reference)
    payload.update(quality.as_json())

    def text() -> str:
        return (
            f"wrote {meta} and {image}: {result.scans} scans over {result.distance_m:.1f} m; "
            f"{counts['free']:,} free, {counts['occupied']:,} occupied, {counts['unknown']:,} unknown; "
            f"agrees with the truth on {quality.agreement * 100:.1f} % of the cells it knows; of the cells it marks "
            f"occupied {quality.precision * 100:.1f} % are (and {quality.precision_within_1 * 100:.1f} % within a cell); "
            f"it finds {quality.recall_within_1 * 100:.1f} % of the walls it could see, within a cell"
        )

    return Outcome(payload, text)

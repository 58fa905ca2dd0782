"""``tvo nav2 params`` and ``tvo nav2 hook``: what a Nav2 release needs to obey tvo's masks."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..options import Parser, add_json
from ..output import Outcome


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    from ...nav2.params import DISTROS

    nav2 = sub.add_parser("nav2", help="Nav2 parameters and a hook that make the robots obey tvo's masks")
    actions = nav2.add_subparsers(dest="nav2_command", metavar="ACTION", parser_class=Parser, required=True)
    params = actions.add_parser(
        "params",
        help="the mask server, filter info server, lifecycle manager and costmap filter parameters for a release",
    )
    params.add_argument("--distro", required=True, choices=DISTROS, help="the Nav2 release the robots run")
    params.add_argument(
        "--mask",
        default="keepout.yaml",
        metavar="YAML",
        help="the keepout mask the mask server loads at start (tvo serve's OUT/keepout.yaml; default keepout.yaml)",
    )
    params.add_argument(
        "--vector-objects",
        action="store_true",
        help="feed the keepout filter from the Vector Object server (Lyrical, Rolling) instead of a mask",
    )
    params.add_argument(
        "--speed",
        action="store_true",
        help="also the speed filter, fed by tvo's speed mask of the slow zones (tvo serve's OUT/speed.yaml)",
    )
    params.add_argument(
        "--speed-mask", default="speed.yaml", metavar="YAML", help="with --speed: the speed mask (default speed.yaml)"
    )
    params.add_argument(
        "--speed-unit",
        choices=["m/s", "percent"],
        default="m/s",
        help="with --speed: the unit of the schedule's limits (default m/s), which sets the filter info's type",
    )
    params.add_argument("-o", "--output", required=True, metavar="FILE", help="the parameter YAML to write")
    add_json(params)
    params.set_defaults(run=run_params)

    hook = actions.add_parser("hook", help="a tvo serve hook that loads each new mask and fails when Nav2 did not")
    hook.add_argument("--distro", required=True, choices=DISTROS, help="the Nav2 release the robots run")
    hook.add_argument("-o", "--output", required=True, metavar="FILE", help="the script to write (made executable)")
    add_json(hook)
    hook.set_defaults(run=run_hook)


def _write(path: Path, text: str, mode: int) -> None:
    from ...safe_write import atomic_write

    atomic_write(path, text.encode("utf-8"), check=False, backup=False)
    path.chmod(mode)


def run_params(args: argparse.Namespace) -> Outcome:
    from ...nav2.params import keepout_params, release
    from ...nav2.params_yaml import ros_yaml
    from ...nav2.speed_mask import encoding_for

    rel = release(args.distro)
    mask = str(Path(args.mask).resolve()) if not args.vector_objects else ""
    speed = str(Path(args.speed_mask).resolve()) if args.speed else None
    encoding = encoding_for("%" if args.speed_unit == "percent" else "m/s")
    params = keepout_params(
        args.distro,
        keepout_yaml=mask,
        vector_objects=args.vector_objects,
        speed_yaml=speed,
        speed_info=encoding.as_params(),
    )
    head = (
        f"# Nav2 {rel.name}: the keepout filter fed by tvo's "
        + ("Vector Object parameters (tvo export --format nav2-vo)" if args.vector_objects else "keepout mask")
        + (f", and the speed filter fed by tvo's speed mask ({args.speed_unit})" if speed else "")
        + f".\n# Node and parameter names read from ros-navigation/navigation2 {rel.branch} at {rel.commit}.\n"
        "# Merge the costmap parts into your nav2_params.yaml (they replace its 'filters' lists).\n"
    )
    path = Path(args.output)
    _write(path, head + ros_yaml(params), 0o644)
    nodes = params[rel.lifecycle_manager]["ros__parameters"]["node_names"]
    payload = {"path": str(path), "distro": rel.name, "lifecycle_manager": rel.lifecycle_manager, "nodes": nodes}
    if speed:
        payload["speed_filter"] = {"mask": speed, **encoding.as_params()}

    def text() -> str:
        feed = "Vector Object server" if args.vector_objects else f"mask server {rel.mask_server} ({mask})"
        also = f"; speed filter fed by {speed} ({args.speed_unit})" if speed else ""
        return (
            f"wrote {path}: Nav2 {rel.name}, keepout filter fed by the {feed}; "
            f"{rel.lifecycle_manager} manages {', '.join(nodes)}{also}"
        )

    return Outcome(payload, text)


def run_hook(args: argparse.Namespace) -> Outcome:
    from ...nav2.hook_script import hook_script
    from ...nav2.params import load_service

    path = Path(args.output)
    _write(path, hook_script(args.distro), 0o755)
    service = load_service(args.distro)
    payload = {"path": str(path), "distro": args.distro, "service": service}
    return Outcome(
        payload, lambda: f"wrote {path}: loads $TVO_KEEPOUT through {service}; use it as tvo serve --hook {path}"
    )

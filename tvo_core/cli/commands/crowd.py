"""``tvo crowd``: does closing a passage while people crowd it make the trips safer, and what
does it cost? Trips with and without the closures, among the schedule's crowds, paired by seed."""

from __future__ import annotations

import argparse
import os
import sys
from datetime import datetime, timedelta
from typing import Any

from ...errors import UsageError
from ...planning.points import parse_point
from ...robot.model import PRESETS
from ...schedules.checking import load_schedule
from ...schedules.crowd import next_walking
from ...schedules.timeparse import iso, parse_duration
from ..options import TIME_HELP, add_json, add_robot, add_site, site_files, site_map, when
from ..output import EXIT_OK, Outcome

MAX_PAIRS = 2000


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    crowd = sub.add_parser(
        "crowd",
        help="trips among the schedule's crowds with and without the closures, paired by seed",
    )
    add_site(crowd)
    crowd.add_argument("--start", required=True, help="X,Y pixels, Xm,Ym metres, or a place name")
    crowd.add_argument("--goal", required=True, help="as --start")
    crowd.add_argument(
        "--from",
        dest="start_at",
        metavar="TIME",
        help=f"first departure: {TIME_HELP} (default: when the first crowd's window opens next)",
    )
    crowd.add_argument(
        "--to", dest="end_at", metavar="TIME", help="last departure before this (default: 2 h after --from)"
    )
    crowd.add_argument("--every", default="10m", help="time between departures (default 10m)")
    crowd.add_argument("--seeds", type=int, default=3, help="crowds drawn per departure (default 3)")
    crowd.add_argument(
        "--slow",
        metavar="LIMIT",
        help="also trips with the closures made slow zones at LIMIT (0.3 for m/s, or 50%%): closed, slowed or open?",
    )
    add_robot(crowd)
    crowd.add_argument("--workers", type=int, default=min(2, os.cpu_count() or 1), help="processes (default 2)")
    add_json(crowd)
    crowd.add_argument("--trace", action="store_true", help="with --json: every frame's robot pose and people")
    crowd.add_argument(
        "--sweep",
        metavar="F,F,...",
        help="also run with every crowd's rate times each factor (e.g. 0.25,0.5,1,2): where the detour becomes quicker",
    )
    crowd.set_defaults(run=run)


def run(args: argparse.Namespace) -> Outcome:
    from ...crowds.experiment import Setup, run_pairs, summary

    site_files(args, need_schedule=True)
    grid = site_map(args.map, args, args.schedule)
    schedule = load_schedule(args.schedule, grid=grid, now=args.now)
    if not schedule.crowds:
        raise UsageError(
            f"{args.schedule}: no crowds: add 'crowds:' (people walking between two places) to compare trips among them"
        )
    places = schedule.place_cells()
    start = parse_point(args.start, grid, places, "--start")
    goal = parse_point(args.goal, grid, places, "--goal")
    if not 1 <= args.seeds <= 100:
        raise UsageError(f"--seeds must be 1 to 100, got {args.seeds}")
    if not 1 <= args.workers <= 64:
        raise UsageError(f"--workers must be 1 to 64, got {args.workers}")
    try:
        every = parse_duration(args.every)
    except Exception as exc:  # noqa: BLE001 - TimeFormatError says what is wrong
        raise UsageError(f"--every: {exc}") from None
    first = when(args.start_at, schedule.tz, args.now) if args.start_at else _first_window(schedule, args.now)
    last = when(args.end_at, schedule.tz, args.now) if args.end_at else first + timedelta(hours=2)
    if last <= first:
        raise UsageError("--to must be after --from")
    departures = []
    t = first
    while t < last:
        departures.append(t)
        t += every
    if len(departures) * args.seeds > MAX_PAIRS:
        raise UsageError(
            f"{len(departures)} departures x {args.seeds} seeds is more than {MAX_PAIRS} pairs: ask for fewer"
        )
    factors = _factors(args.sweep) if args.sweep else []
    if len(departures) * args.seeds * (1 + len(factors)) > MAX_PAIRS:
        raise UsageError(f"the sweep asks for more than {MAX_PAIRS} pairs of trips: ask for fewer")
    robot = PRESETS[args.robot]
    slow = None
    if args.slow is not None:
        from ...crowds.experiment import slowed
        from ...schedules.speed_limit import LimitError, parse_limit

        try:
            limit = parse_limit(args.slow)
        except LimitError as exc:
            raise UsageError(f"--slow: {exc}") from None
        slow = slowed(schedule.closures, limit)
    setup = Setup(grid, schedule.crowds, schedule.closures, schedule.tz, start, goal, robot, slow)
    seeds = list(range(1, args.seeds + 1))
    show = sys.stderr.isatty() and not args.json

    def progress(done: int, total: int) -> None:
        if show:
            filled = round(30 * done / total)
            sys.stderr.write(f"\r  [{'#' * filled}{'.' * (30 - filled)}] {done}/{total} pairs of trips")
            sys.stderr.flush()
            if done == total:
                sys.stderr.write("\n")

    pairs = run_pairs(setup, departures, seeds, trace=args.trace and args.json, workers=args.workers, progress=progress)
    payload: dict[str, Any] = summary(pairs)
    if slow is not None:
        payload["slowed_limit"] = limit.text()
    payload.update(
        {
            "runs": len(pairs),
            "seeds": seeds,
            "departures": [iso(d, schedule.tz) for d in departures],
            "robot": robot.as_json(),
            "crowds": [
                {"id": c.id, "rate_per_min": c.rate_per_min, "one_way": c.one_way, "speed_mps": list(c.speed_mps)}
                for c in schedule.crowds
            ],
        }
    )
    payload["pairs"] = [
        {"depart": iso(p.depart, schedule.tz), "seed": p.seed, **{v: _row(p.runs[v]) for v in p.runs}} for p in pairs
    ]
    if factors:
        payload["sweep"] = _sweep(setup, departures, seeds, factors, args.workers, progress)
        quicker = [r["factor"] for r in payload["sweep"] if r["difference_s"] is not None and r["difference_s"] < 0]
        payload["detour_quicker_from_factor"] = min(quicker) if quicker else None
    if args.trace and args.json:
        payload["trace"] = [{"seed": p.seed, "depart": iso(p.depart, schedule.tz), **(p.traces or {})} for p in pairs]

    def text() -> str:
        v, d = payload["variants"], payload["differences"]
        rows = [
            ("trips that arrived (all trips)", "arrived"),
            ("trip time, mean (s)", "trip_s_mean"),
            ("trip time, 95th percentile (s)", "trip_s_p95"),
            ("stops for people", "stops"),
            ("brakes harder than normal", "hard_brakes"),
            ("smallest gap to a person (m)", "min_gap_m"),
            ("people within 0.5 m", "people_within_0_5m"),
            ("people within 1.2 m", "people_within_1_2m"),
            ("person-seconds within 1.2 m", "person_seconds_within_1_2m"),
            ("contacts (all trips)", "contacts"),
            ("delay caused to people (s)", "pedestrian_delay_s"),
        ]
        slowing = "slowed" in v
        lines = [
            f"{robot.name}, {len(departures)} departure(s) x {len(seeds)} seed(s) = {len(pairs)} pairs of trips "
            f"({iso(departures[0], schedule.tz)} on, every {args.every}); per trip unless said",
            f"  {'':32} {'closed':>9} {'open':>9}"
            + (f" {'slowed':>9}" if slowing else "")
            + f"   {'closed - open (95% CI)':>28}"
            + (f"   {'slowed - closed (95% CI)':>28}" if slowing else ""),
        ]
        none: dict[str, Any] = {"mean": None, "ci95": [None, None]}

        def diff_text(which: dict[str, Any], key: str) -> str:
            diff = which.get(key) or which.get(key.replace("_mean", "")) or none
            lo, hi = diff["ci95"]
            return f"{_n(diff['mean']):>9} [{_n(lo)}, {_n(hi)}]"

        for label, key in rows:
            line = f"  {label:32} {_n(v['with'].get(key)):>9} {_n(v['without'].get(key)):>9}"
            if slowing:
                line += f" {_n(v['slowed'].get(key)):>9}"
            line += f"   {diff_text(d, key):>28}"
            if slowing:
                line += f"   {diff_text(payload['slowed_vs_closed'], key):>28}"
            lines.append(line)
        if slowing:
            lines.insert(
                1, f"  slowed: the closures as slow zones at {payload['slowed_limit']} (same regions, same windows)"
            )
        for row in payload.get("sweep", []):
            lines.append(
                f"  rates x{row['factor']:g}: trip closed {_n(row['with_trip_s_mean'])} s, open {_n(row['without_trip_s_mean'])} s, "
                f"closed - open {_n(row['difference_s'])} [{_n(row['ci95'][0])}, {_n(row['ci95'][1])}]"
            )
        if "sweep" in payload:
            factor = payload["detour_quicker_from_factor"]
            lines.append(
                f"  the detour is quicker from rates x{factor:g} on"
                if factor is not None
                else "  the detour is never quicker in this sweep"
            )
        lines.append(
            "A simulation's result: social force pedestrians, the robot's zones as Nav2's collision monitor's."
        )
        return "\n".join(lines)

    return Outcome(payload, text, EXIT_OK)


def _factors(text: str) -> list[float]:
    try:
        factors = sorted({float(part) for part in text.split(",") if part.strip()})
    except ValueError:
        raise UsageError(f"--sweep {text!r} must be factors like 0.25,0.5,1,2") from None
    if not factors or not all(0 < f <= 20 for f in factors):
        raise UsageError(f"--sweep {text!r}: each factor must be more than 0 and at most 20")
    return factors


def _sweep(
    setup: Any, departures: list[datetime], seeds: list[int], factors: list[float], workers: int, progress: Any
) -> list[dict[str, Any]]:
    """The trip times, closed and open, with every crowd's rate times each factor."""
    from dataclasses import replace

    from ...crowds.experiment import run_pairs, summary

    rows = []
    for factor in factors:
        scaled = replace(setup, crowds=tuple(c.scaled(factor) for c in setup.crowds))
        report = summary(run_pairs(scaled, departures, seeds, workers=workers, progress=progress))
        diff = report["differences"]["trip_s_mean"]
        rows.append(
            {
                "factor": factor,
                "rates_per_min": [c.rate_per_min * factor for c in setup.crowds],
                "with_trip_s_mean": report["variants"]["with"]["trip_s_mean"],
                "without_trip_s_mean": report["variants"]["without"]["trip_s_mean"],
                "difference_s": diff["mean"],
                "ci95": diff["ci95"],
            }
        )
    return rows


def _row(run: dict[str, float]) -> dict[str, float | bool | None]:
    """One trip's figures for the JSON: rounded, the smallest gap None when it met nobody."""
    from ...crowds.experiment import rounded

    out: dict[str, float | bool | None] = {k: rounded(v) for k, v in run.items()}
    out["arrived"] = bool(run["arrived"])
    return out


def _n(value: float | None) -> str:
    return "-" if value is None else f"{value:,.2f}"


def _first_window(schedule: Any, now: datetime | None) -> datetime:
    """When the first crowd next walks (or now, if one is walking)."""
    from ..clocks import WallClock

    reference = (now or WallClock().now()).astimezone(schedule.tz).replace(microsecond=0)
    found = next_walking(schedule.crowds, reference, schedule.tz)
    if found is None:
        raise UsageError("no crowd's window ever opens: give --from")
    return found.astimezone(schedule.tz)

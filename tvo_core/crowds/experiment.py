"""The crowd experiment: trips with the closures and without, paired by seed and departure.

For each departure and seed the same people set off at the same instants from the same spots
(:func:`.walkers.arrivals` draws them from the seed alone) and the robot makes the trip twice:
once on the schedule's closures ("with") and once with none ("without"), and, asked with a
speed limit, once more with the closures made slow zones at that limit ("slowed": the same
regions and windows, driven through no faster than the limit). A run of the same people with no
robot is what their delay is measured against. The paired differences (with minus without,
slowed minus without, slowed minus with) get bootstrap 95 % confidence intervals
(``scipy.stats.bootstrap``, percentile method, a fixed seed so a report can be reproduced).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, replace
from datetime import datetime, tzinfo
from multiprocessing import get_context
from typing import Any

import numpy as np

from ..maps.grid import OccupancyGrid
from ..planning.planner import Point
from ..robot.model import RobotModel
from ..robot.simulate import Mission
from ..schedules.closure import Closure
from ..schedules.crowd import Crowd
from ..schedules.speed_limit import SpeedLimit
from .trip import RATE_HZ, TripRecord, drive_among, trip_limit_s
from .walkers import Walkers, WalkingSite, arrivals, walking_site, warmup_for

METRICS = (
    "trip_s",
    "stops",
    "hard_brakes",
    "min_gap_m",
    "people_within_0_5m",
    "people_within_1_2m",
    "person_seconds_within_1_2m",
    "contacts",
    "pedestrian_delay_s",
)
VARIANTS = ("with", "without")
SLOWED = "slowed"
#: The paired differences reported: their name in the summary, the variant and what it is less.
COMPARISONS = (
    ("differences", "with", "without"),
    ("slowed_differences", SLOWED, "without"),
    ("slowed_vs_closed", SLOWED, "with"),
)
#: People walk this long after the robot arrives, so those it held up finish in both runs.
TAIL_S = 20.0
BOOTSTRAP_RESAMPLES = 4999


@dataclass(frozen=True)
class Setup:
    """What every pair of trips shares (sent once to each worker process)."""

    grid: OccupancyGrid
    crowds: tuple[Crowd, ...]
    closures: tuple[Closure, ...]
    tz: tzinfo
    start: Point
    goal: Point
    robot: RobotModel
    #: The closures as slow zones (the "slowed" variant), or None: closed and open only.
    slowed: tuple[Closure, ...] | None = None

    @property
    def variants(self) -> tuple[str, ...]:
        return VARIANTS if self.slowed is None else (*VARIANTS, SLOWED)

    def closures_of(self, variant: str) -> tuple[Closure, ...]:
        if variant == SLOWED:
            return self.slowed or ()
        return self.closures if variant == "with" else ()


def slowed(closures: Sequence[Closure], limit: SpeedLimit) -> tuple[Closure, ...]:
    """``closures`` with every keepout made a slow zone at ``limit`` (same region, same windows)."""
    return tuple(replace(c, limit=limit) if c.is_keepout else c for c in closures)


@dataclass(frozen=True)
class Pair:
    seed: int
    depart: datetime
    runs: dict[str, dict[str, float]]
    traces: dict[str, dict[str, Any]] | None = None


_shared: dict[str, Any] = {}


def _prepare(setup: Setup) -> dict[str, Any]:
    site = walking_site(setup.grid, setup.crowds)
    missions = {v: Mission(setup.grid, setup.closures_of(v), setup.goal, setup.robot) for v in setup.variants}
    return {
        "setup": setup,
        "site": site,
        "missions": missions,
        "warmup_s": warmup_for(site, setup.crowds),
        "limit_s": trip_limit_s(setup.grid, setup.start, setup.goal, setup.robot),
    }


def _one_pair(seed: int, depart: datetime, trace: bool) -> Pair:
    state = _shared
    setup: Setup = state["setup"]
    site: WalkingSite = state["site"]
    warmup, limit = state["warmup_s"], state["limit_s"]
    start = depart.timestamp() - warmup
    plan = arrivals(
        site, setup.crowds, seed, datetime.fromtimestamp(start, depart.tzinfo), warmup + limit + TAIL_S, setup.tz
    )
    records: dict[str, TripRecord] = {}
    walkers: dict[str, Walkers] = {}
    variants = setup.variants
    for variant in variants:
        people = Walkers(site, plan)
        closures = setup.closures_of(variant)
        records[variant] = drive_among(
            setup.grid,
            state["missions"][variant],
            closures,
            setup.tz,
            depart,
            setup.start,
            people,
            warmup,
            limit_s=limit,
            trace=trace,
        )
        walkers[variant] = people
    # The same people with no robot, looked at when each variant's trip ended (plus the tail).
    alone = Walkers(site, plan)
    ends = {v: warmup + records[v].trip_s for v in variants}
    dt = 1.0 / RATE_HZ
    t = 0.0
    reference: dict[str, dict[int, float]] = {}
    for variant in sorted(variants, key=lambda v: ends[v]):
        while t + dt <= ends[variant] + TAIL_S + 1e-9:
            alone.step(t, dt)
            t += dt
        reference[variant] = alone.finish_estimates(t)
    runs: dict[str, dict[str, float]] = {}
    for variant in variants:
        people, record = walkers[variant], records[variant]
        t_end = ends[variant]
        while t_end + dt <= ends[variant] + TAIL_S + 1e-9:  # the tail: those held up walk on
            people.step(t_end, dt)
            t_end += dt
        mine, free = people.finish_estimates(t_end), reference[variant]
        delay = sum(mine[p] - free[p] for p in mine.keys() & free.keys())
        runs[variant] = {
            "trip_s": record.trip_s,
            "arrived": float(record.arrived),
            "stops": float(record.stops),
            "hard_brakes": float(record.hard_brakes),
            "min_gap_m": record.min_gap_m,
            "people_within_0_5m": float(record.people_within_0_5m),
            "people_within_1_2m": float(record.people_within_1_2m),
            "person_seconds_within_1_2m": record.person_seconds_within_1_2m,
            "contacts": float(record.contacts),
            "pedestrian_delay_s": float(delay),
            "distance_m": record.distance_m,
        }
    traces = None
    if trace:
        traces = {
            v: {
                "robot": [[t, round(x, 3), round(y, 3), round(th, 4)] for t, x, y, th in records[v].frames],
                "people": [[[i, round(x, 3), round(y, 3)] for i, x, y in frame] for frame in records[v].people],
            }
            for v in variants
        }
    return Pair(seed, depart, runs, traces)


def _init(setup: Setup) -> None:
    _shared.clear()
    _shared.update(_prepare(setup))


def _work(job: tuple[int, datetime, bool]) -> Pair:
    return _one_pair(*job)


def run_pairs(
    setup: Setup,
    departures: Sequence[datetime],
    seeds: Sequence[int],
    *,
    trace: bool = False,
    workers: int = 1,
    progress: Callable[[int, int], None] | None = None,
) -> list[Pair]:
    """Every (departure, seed) pair, in that order; ``workers`` processes share the work."""
    jobs = [(seed, depart, trace) for depart in departures for seed in seeds]
    out: list[Pair] = []
    if workers <= 1 or len(jobs) <= 1:
        _init(setup)
        for job in jobs:
            out.append(_work(job))
            if progress:
                progress(len(out), len(jobs))
        return out
    with ProcessPoolExecutor(workers, mp_context=get_context("fork"), initializer=_init, initargs=(setup,)) as pool:
        for pair in pool.map(_work, jobs):
            out.append(pair)
            if progress:
                progress(len(out), len(jobs))
    return out


def summary(pairs: Sequence[Pair], seed: int = 0) -> dict[str, Any]:
    """Per variant: means over trips (the 95th percentile of trip time; the smallest gap of all
    trips; contacts in total, every one counted), and the paired differences with their CIs."""
    variants: dict[str, dict[str, float | None]] = {}
    names = [v for v in (*VARIANTS, SLOWED) if pairs and v in pairs[0].runs]
    for variant in names:
        rows = [p.runs[variant] for p in pairs]
        column = {m: np.array([r[m] for r in rows]) for m in METRICS}
        means = {m: float(np.mean(column[m])) for m in METRICS if m not in ("trip_s", "min_gap_m", "contacts")}
        means["trip_s_mean"] = float(np.mean(column["trip_s"]))
        means["trip_s_p95"] = float(np.percentile(column["trip_s"], 95))
        means["min_gap_m"] = float(np.min(column["min_gap_m"]))
        means["contacts"] = float(np.sum(column["contacts"]))
        means["arrived"] = float(sum(r["arrived"] for r in rows))
        variants[variant] = {k: rounded(v) for k, v in sorted(means.items())}
    out: dict[str, Any] = {"variants": variants}
    for key, first, second in COMPARISONS:
        if first not in names or second not in names:
            continue
        differences = {}
        for metric in METRICS:
            d = np.array([p.runs[first][metric] - p.runs[second][metric] for p in pairs])
            d = d[np.isfinite(d)]
            name = "trip_s_mean" if metric == "trip_s" else metric
            mean = float(np.mean(d)) if len(d) else math.nan
            lo, hi = confidence_interval(d, seed)
            differences[name] = {"mean": rounded(mean), "ci95": [rounded(lo), rounded(hi)]}
        out[key] = differences
    return out


def confidence_interval(values: np.ndarray, seed: int = 0) -> tuple[float, float]:
    """A bootstrap 95 % interval of the mean of ``values`` (paired differences)."""
    from scipy.stats import bootstrap

    if len(values) == 0:
        return math.nan, math.nan
    if len(values) == 1 or float(np.ptp(values)) == 0.0:
        return float(values[0]), float(values[0])
    result = bootstrap(
        (values,),
        np.mean,
        n_resamples=BOOTSTRAP_RESAMPLES,
        confidence_level=0.95,
        method="percentile",
        rng=np.random.default_rng(seed),
    )
    return float(result.confidence_interval.low), float(result.confidence_interval.high)


def rounded(value: float) -> float | None:
    """Three decimals; None for what is not a finite number (a gap to nobody)."""
    """Three decimals; None for what is not a finite number (a gap to nobody)."""
    return None if not math.isfinite(value) else round(value, 3)

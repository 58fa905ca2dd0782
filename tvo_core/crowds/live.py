"""A trip among the schedule's crowds as the console shows it: the frames of ``tvo simulate``
(pose, speed, status, route) with the people round the robot in each.

The robot and the people are those of ``tvo crowd`` (:func:`.trip.moments`: Nav2's zones round
its footprint, the social force model), so what the console shows is what the experiment
measures. People set off from the seed and the departure alone (:func:`.walkers.arrivals`), and
have walked for the warm-up before the robot sets off.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import replace
from datetime import datetime, timedelta, tzinfo

import numpy as np

from ..errors import NoPathError
from ..maps.grid import OccupancyGrid
from ..planning.planner import Point
from ..robot.model import RobotModel
from ..robot.simulate import Event, Frame, Mission, Status, check_ends
from ..schedules.closure import Closure
from ..schedules.crowd import Crowd
from .trip import RATE_HZ, Moment, moments, trip_limit_s, warm_up
from .walkers import Walkers, WalkingSite, arrivals, walking_site, warmup_for


def crowds_open(crowds: Sequence[Crowd], at: datetime, tz: tzinfo) -> tuple[Crowd, ...]:
    """The crowds walking at ``at``."""
    return tuple(c for c in crowds if c.active_at(at, tz))


def among_people(
    grid: OccupancyGrid,
    closures: Sequence[Closure],
    tz: tzinfo,
    depart: datetime,
    start: Point,
    goal: Point,
    robot: RobotModel,
    crowds: Sequence[Crowd],
    *,
    seed: int = 0,
    site: WalkingSite | None = None,
) -> Iterator[Frame]:
    """Drive from ``start`` to ``goal`` leaving at ``depart`` among ``crowds``; a frame per control
    step, each with the people's positions (pixels) in ``people``. ``site``: the map as these
    crowds walk it (:func:`walking_site`), made once for many trips; the trip ends as the
    experiment's does (twice its time on an empty route, and three minutes)."""
    mission = Mission(grid, tuple(closures), goal, robot)
    check_ends(grid, mission, start, goal)
    crowds = tuple(crowds)
    site = site or walking_site(grid, crowds)
    limit_s = trip_limit_s(grid, start, goal, robot)
    warmup = warmup_for(site, crowds)
    plan = arrivals(site, crowds, seed, depart - timedelta(seconds=warmup), warmup + limit_s, tz)
    people = Walkers(site, plan)
    steps = moments(grid, mission, tuple(closures), tz, depart, start, people, warmup, limit_s=limit_s)
    return _frames(grid.resolution, mission, steps, depart, limit_s)


def _frames(res: float, mission: Mission, steps: Iterator[Moment], depart: datetime, limit_s: float) -> Iterator[Frame]:
    """The trip's moments as the console's frames."""
    distance = 0.0
    dt = 1.0 / RATE_HZ
    path = np.zeros((0, 2), np.int64)
    planned_for: tuple[str, ...] | None = None
    first = True
    for moment in steps:
        robot = moment.robot
        distance += robot.v * dt
        x, y = robot.pixel()
        ids = tuple(c.id for c in moment.active)
        if ids != planned_for and not robot.done:  # the route it follows, drawn (it replans when they change)
            planned_for = ids
            try:
                path = mission.route((x, y), moment.active).cells
            except NoPathError:
                pass
        status: Status = "arrived" if robot.done else ("stopped" if moment.t > limit_s else "driving")
        events: tuple[Event, ...] = (Event(0.0, "depart", "among people"),) if first else ()
        if robot.done:
            events = (Event(moment.t, "arrived", f"{distance:.1f} m"),)
        elif moment.t > limit_s:
            events = (Event(moment.t, "timeout", f"not there after {limit_s / 3600:g} h"),)
        first = False
        yield Frame(
            t_s=moment.t,
            at=depart + timedelta(seconds=moment.t),
            x=x,
            y=y,
            theta=(-robot.theta) % (2 * np.pi),
            speed=robot.v,
            status=status,
            active=ids,
            path=path,
            distance_m=distance,
            events=events,
            people=moment.people.pos / res if len(moment.people.ids) else np.zeros((0, 2)),
        )


#: People are drawn from their arrivals this far ahead at a time, as the walk goes on.
PLAN_AHEAD_S = 1800.0


def people_walking(
    grid: OccupancyGrid,
    crowds: Sequence[Crowd],
    tz: tzinfo,
    at: datetime,
    *,
    seed: int = 0,
    site: WalkingSite | None = None,
) -> Iterator[tuple[datetime, np.ndarray]]:
    """The schedule's crowds walking with no robot, from ``at`` (after the warm-up) on: each
    control step's instant and the people's positions (pixels). Their arrivals are drawn half
    an hour ahead at a time, each stretch from the seed and its own start, so it never ends."""
    crowds = tuple(crowds)
    site = site or walking_site(grid, crowds)
    dt = 1.0 / RATE_HZ
    warmup = warmup_for(site, crowds)
    origin = at - timedelta(seconds=warmup)
    people = Walkers(site, arrivals(site, crowds, seed, origin, PLAN_AHEAD_S, tz))
    planned = PLAN_AHEAD_S
    t = warm_up(people, warmup, dt)
    while True:
        if t + 2 * dt >= planned:  # the next stretch of arrivals, numbered on from the last
            more = arrivals(site, crowds, seed, origin + timedelta(seconds=planned), PLAN_AHEAD_S, tz)
            first = len(people.plan)
            people.plan.extend(replace(a, person=first + a.person, t_s=planned + a.t_s) for a in more)
            planned += PLAN_AHEAD_S
        people.step(t, dt)
        t += dt
        yield origin + timedelta(seconds=t), people.pos / grid.resolution

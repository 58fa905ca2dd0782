"""The paper's two experiments, recomputed from the shipped maps and schedules.

Experiment 1 (lab): the obstacle is placed at t = 0 for 20 minutes; at t = 5 min the shortest
path goes round it, at t = 25 min it has expired and the path takes the short way on the left.
Experiment 2 (building): the cafeteria closure, 11:30-13:30 daily, turns the 2038-unit path
S -> n5 -> n1 -> n2 -> G into the 2450-unit S -> n5 -> n4 -> n3 -> n2 -> G (Table 1).
"""

from __future__ import annotations

from dataclasses import dataclass
from datetime import datetime, timedelta
from pathlib import Path
from typing import Any

from .data import SCHEDULES
from .errors import TvoError
from .maps.mapio import load_map
from .planning.places import places_passed
from .planning.with_closures import plan_at
from .schedules.checking import load_schedule
from .schedules.schedule import Schedule
from .schedules.timeparse import parse_instant
from .schedules.windows import OneOffWindow

PAPER_TABLE_1 = {
    "without": {"nodes": ["S", "n5", "n1", "n2", "G"], "length": 2038},
    "with": {"nodes": ["S", "n5", "n4", "n3", "n2", "G"], "length": 2450},
}


@dataclass(frozen=True)
class Route:
    at: datetime
    length: float
    nodes: list[str]
    active: tuple[str, ...]
    cells: int

    def as_json(self) -> dict[str, Any]:
        return {
            "at": self.at.isoformat(),
            "length": round(self.length, 3),
            "nodes": self.nodes,
            "active": list(self.active),
            "cells": self.cells,
        }


def _route(schedule: Schedule, at: datetime) -> Route:
    if schedule.map_path is None:
        raise TvoError(f"{schedule.path}: the schedule names no map")
    grid = load_map(schedule.map_path)
    places = schedule.place_cells()
    result = plan_at(grid.blocked(), schedule.closures, at, places["S"], places["G"], schedule.tz)
    nodes = places_passed(result.path.cells, places)
    return Route(at.astimezone(schedule.tz), result.path.length, nodes, result.active, len(result.path.cells))


def experiment1(folder: Path = SCHEDULES) -> dict[str, Any]:
    schedule = load_schedule(folder / "experiment1.yaml")
    window = schedule.closure("left-corridor").windows[0]
    if not isinstance(window, OneOffWindow):
        raise TvoError(f"{schedule.path}: Experiment 1's closure must be a one-off window (the paper's t = 0)")
    placed = window.start  # t = 0
    at5 = _route(schedule, placed + timedelta(minutes=5))
    at25 = _route(schedule, placed + timedelta(minutes=25))
    places = schedule.place_cells()
    return {
        "start": list(places["S"]),
        "goal": list(places["G"]),
        "placed": placed.astimezone(schedule.tz).isoformat(),
        "t5": at5.as_json(),
        "t25": at25.as_json(),
    }


def experiment2(folder: Path = SCHEDULES, day: str = "2026-12-14") -> dict[str, Any]:
    schedule = load_schedule(folder / "lunch.yaml")
    without = _route(schedule, parse_instant(f"{day}T10:00", schedule.tz))
    with_ = _route(schedule, parse_instant(f"{day}T12:00", schedule.tz))
    places = schedule.place_cells()
    return {
        "start": list(places["S"]),
        "goal": list(places["G"]),
        "without": {"length": round(without.length, 3), "nodes": without.nodes, "at": without.at.isoformat()},
        "with": {
            "length": round(with_.length, 3),
            "nodes": with_.nodes,
            "at": with_.at.isoformat(),
            "active": list(with_.active),
        },
        "ratio": round(with_.length / without.length, 4),
        "paper": {**PAPER_TABLE_1, "ratio": round(2450 / 2038, 4)},
    }


def reproduce(folder: Path = SCHEDULES) -> dict[str, Any]:
    return {"experiment1": experiment1(folder), "experiment2": experiment2(folder)}

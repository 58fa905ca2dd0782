"""Closures, windows and shapes as the YAML nodes a schedule file holds, written so they read back
as the same values (instants with their offset, windows in the operator's words)."""

from __future__ import annotations

from datetime import datetime, tzinfo

from ruamel.yaml.comments import CommentedMap, CommentedSeq
from ruamel.yaml.scalarstring import DoubleQuotedScalarString

from ..maps.geometry import Rect
from ..maps.polygon import Shape
from .closure import Closure
from .timeparse import UTC, format_duration, localize
from .windows import (
    DAY_NAMES,
    DAY_PRESETS,
    BetweenWindow,
    CronWindow,
    IcalWindow,
    OneOffWindow,
    Window,
)


def instant_text(at: datetime, tz: tzinfo) -> str:
    """How to write ``at`` so that it reads back as the same instant: the wall-clock time in the
    schedule's zone (to the minute, or the second if it has one), with the UTC offset added only
    where the wall-clock time alone would be another instant (the repeated hour of a fall-back day)."""
    local = at.astimezone(tz)
    spec = "seconds" if local.second or local.microsecond else "minutes"
    naive = local.replace(tzinfo=None, microsecond=0)
    if localize(naive, tz).astimezone(UTC) == at.astimezone(UTC).replace(microsecond=0):
        return naive.isoformat(timespec=spec)
    return local.replace(microsecond=0).isoformat(timespec=spec)


def window_to_yaml(window: Window, tz: tzinfo) -> CommentedMap:
    out = CommentedMap()
    if isinstance(window, CronWindow):
        out["cron"] = window.cron
        out["duration"] = format_duration(window.duration)
    elif isinstance(window, BetweenWindow):
        # Quoted, so YAML 1.1 readers never mistake it for a base-60 number.
        out["between"] = DoubleQuotedScalarString(f"{window.start:%H:%M}-{window.end:%H:%M}")
        if window.days != DAY_PRESETS["daily"]:  # every day is the default: written as nothing
            out["days"] = DAY_NAMES.get(window.days, window.days)
    elif isinstance(window, OneOffWindow):
        out["start"] = instant_text(window.start, tz)
        out["duration"] = format_duration(window.end - window.start)
    elif isinstance(window, IcalWindow):
        out["ical"] = window.source
        if window.match is not None:
            out["match"] = window.match
    else:
        out["always"] = True
    skip = getattr(window, "skip", None)
    if skip is not None:
        written = CommentedMap()
        for key, value in skip.as_yaml().items():
            if isinstance(value, list):
                seq = CommentedSeq(value)
                seq.fa.set_flow_style()
                written[key] = seq
            else:
                written[key] = value
        out["except"] = written
    return out


def shape_key(shape: Shape) -> str:
    return "rect" if isinstance(shape, Rect) else "polygon"


def shape_to_yaml(shape: Shape) -> CommentedSeq:
    """``[x1, y1, x2, y2]`` on one line, or a polygon's vertices, one ``[x, y]`` each."""
    if isinstance(shape, Rect):
        flat = CommentedSeq(shape.as_list())
        flat.fa.set_flow_style()
        return flat
    vertices = CommentedSeq()
    for pair in shape.as_list():
        vertex = CommentedSeq(pair)
        vertex.fa.set_flow_style()
        vertices.append(vertex)
    vertices.fa.set_flow_style()
    return vertices


def closure_to_yaml(closure: Closure, tz: tzinfo) -> CommentedMap:
    out = CommentedMap()
    out["id"] = closure.id
    if closure.label:
        out["label"] = closure.label
    out[shape_key(closure.shape)] = shape_to_yaml(closure.shape)
    if closure.limit is not None:
        out["limit"] = closure.limit.yaml_value()
    windows = CommentedSeq(window_to_yaml(w, tz) for w in closure.windows)
    out["windows"] = windows
    if not closure.enabled:
        out["enabled"] = False
    if closure.note:
        out["note"] = closure.note
    return out

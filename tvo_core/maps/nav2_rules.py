"""How Nav2's ``map_server`` turns an image's pixels into cells: the two rule sets, by release.

Read from ``nav2_map_server/src/map_io.cpp`` (ros-navigation/navigation2), ``loadMapFromFile``:

``humble`` (Humble, Iron, and Jazzy up to 1.3.6): each pixel read through GraphicsMagick as 16-bit
quanta (8-bit values times 257), ``shade = mean(R, G, B[, alpha]) / 65535`` in double, the alpha
channel joining the mean in ``trinary`` mode only; ``occ = 1 - shade`` (``shade`` when negated);
strict thresholds (``occupied_thresh < occ`` occupied, ``occ < free_thresh`` free); ``scale``
rounds half to even (``std::rint``) and makes every pixel that is not opaque unknown; ``raw`` is
``std::round(shade * 255)``, unknown outside 0..100.

``current`` (Jazzy from 1.3.7, the sync of 2025-05-29, navigation2 PR #5071; Kilted, Lyrical,
Rolling): the image is converted to grey by GraphicsMagick (``gray.type(GrayscaleType)``, then
``write("I", CharPixel)``), ``normalized = grey / 255.0f`` in float32 (``1 - normalized`` unless
negated), compared with the thresholds cast to float32 and *inclusive* (``>= occupied_thresh``
occupied, then ``<= free_thresh`` free, so free wins where both hold); ``scale`` puts
``round(((n - free) / (occ - free)) * 100)`` (half away from zero, float32) strictly between the
thresholds; then every pixel whose alpha is below 255 is unknown, in ``trinary`` and ``scale``.
``raw`` is the grey value as ``int8``, unknown outside 0..100, and ignores alpha.

GraphicsMagick's grey (GraphicsMagick 1.3, ``magick/colorspace.c``, ``RGBTransformImage`` to
``GRAYColorspace``, in the Q16 build Ubuntu and Debian ship): Rec. 601 luma from per-channel tables
of float32 products, ``0.299f * R + 0.587f * G + 0.114f * B`` on 16-bit quanta, summed in float32,
plus 0.5 and floored; the 8-bit grey is that quantum divided by 257, truncated
(``ScaleQuantumToChar``). Grey images are left as they are (their R = G = B).
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from .grid import FREE, OCCUPIED, UNKNOWN

Rules = Literal["current", "humble"]
RULES: tuple[Rules, ...] = ("current", "humble")
DEFAULT_RULES: Rules = "current"
#: Which Nav2 releases read maps by each rule set, in words for help texts and ``tvo map info``.
RELEASES: dict[Rules, str] = {
    "current": "Jazzy 1.3.7 and later, Kilted, Lyrical, Rolling",
    "humble": "Humble, Iron, Jazzy up to 1.3.6",
}


def in_force(*chosen: Rules | None) -> Rules:
    """The rules that apply: the first one chosen (the command line's ``--nav2``, then the
    schedule's ``nav2:``), else :data:`DEFAULT_RULES`."""
    return next((rules for rules in chosen if rules is not None), DEFAULT_RULES)


#: GraphicsMagick's 16-bit quanta: an 8-bit value v is v * 257.
Q16 = 65535
_LUMA = (np.float32(0.299), np.float32(0.587), np.float32(0.114))


def _luma_tables() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """GraphicsMagick's three float32 tables for 8-bit inputs (``coef * (float) quantum``)."""
    quanta = (np.arange(256, dtype=np.float32) * np.float32(257)).astype(np.float32)
    return tuple((coef * quanta).astype(np.float32) for coef in _LUMA)  # type: ignore[return-value]


_TABLES: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None


def grey_of_rgb(rgb: np.ndarray) -> np.ndarray:
    """The 8-bit grey GraphicsMagick makes of 8-bit ``rgb`` pixels (``[..., 3]``, uint8)."""
    global _TABLES
    if _TABLES is None:
        _TABLES = _luma_tables()
    tr, tg, tb = _TABLES
    total = (tr[rgb[..., 0]] + tg[rgb[..., 1]]).astype(np.float32)
    total = (total + tb[rgb[..., 2]]).astype(np.float32)
    quantum = np.floor(np.minimum(total.astype(np.float64) + 0.5, Q16))
    return np.asarray((quantum.astype(np.uint32) // 257).astype(np.uint8))


def grey_of_16bit(values: np.ndarray) -> np.ndarray:
    """The 8-bit grey of 16-bit grey samples (``ScaleQuantumToChar``: divided by 257, truncated)."""
    return np.asarray((np.clip(values, 0, Q16).astype(np.uint32) // 257).astype(np.uint8))


def current_table(mode: str, negate: bool, occupied_thresh: float, free_thresh: float) -> np.ndarray:
    """The cell for each 8-bit grey value (256 int8 entries) by the current rules."""
    grey = np.arange(256, dtype=np.float32)
    if mode == "raw":
        out = np.full(256, UNKNOWN, dtype=np.int8)
        out[:101] = np.arange(101, dtype=np.int8)  # int8 of 128..255 is negative: unknown too
        return out
    normalized = (grey / np.float32(255.0)).astype(np.float32)
    if not negate:
        normalized = (np.float32(1.0) - normalized).astype(np.float32)
    occ, free = np.float32(occupied_thresh), np.float32(free_thresh)
    out = np.full(256, UNKNOWN, dtype=np.int8)
    out[normalized >= occ] = OCCUPIED
    out[normalized <= free] = FREE
    if mode == "scale":
        between = (normalized > free) & (normalized < occ)
        span = np.float32(occupied_thresh - free_thresh)
        # Thresholds closer than float32 tells apart leave no value between them: the quotient's
        # infinities are never used.
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            scaled = (((normalized - free) / span).astype(np.float32) * np.float32(100.0)).astype(np.float32)
            wide = scaled.astype(np.float64)
            rounded = np.trunc(wide + np.copysign(0.5, wide))  # std::round: half away from zero
        out[between] = np.clip(rounded[between], -128, 127).astype(np.int8)
    return out


def humble_table(
    channels: int, maxval: int, mode: str, negate: bool, occupied_thresh: float, free_thresh: float
) -> np.ndarray:
    """The cell for every sum of ``channels`` samples of depth ``maxval`` (255 or 65535), by the
    Humble rules: one entry per possible sum, so decoding is one gather."""
    total = np.arange(channels * maxval + 1, dtype=np.float64)
    quanta = total * (Q16 // maxval)  # GraphicsMagick's 16-bit quanta
    shade = (quanta / channels) / Q16
    if mode == "raw":
        percent = np.floor(shade * 255.0 + 0.5)  # std::round: half away from zero (all >= 0)
        out = np.full(total.shape, UNKNOWN, dtype=np.int8)
        keep = (percent >= 0) & (percent <= 100)
        out[keep] = percent[keep].astype(np.int8)
        return out
    occ = shade if negate else 1.0 - shade
    out = np.full(occ.shape, UNKNOWN, dtype=np.int8)
    if mode == "scale":
        span = occupied_thresh - free_thresh
        with np.errstate(over="ignore"):  # a span near 0 overflows to inf: clipped, as int8 holds it
            out[:] = np.clip(np.rint((occ - free_thresh) / span * 100.0), -128, 127).astype(np.int8)
    out[occ < free_thresh] = FREE
    out[occupied_thresh < occ] = OCCUPIED
    return out

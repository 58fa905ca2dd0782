"""Sensing: a simulated laser and the paper's Algorithm 1 grid mapping."""

from ..jit_cache import ensure

ensure()  # before the laser's kernel imports numba: a cache folder numba can write

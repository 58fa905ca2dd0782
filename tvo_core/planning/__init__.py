"""Planning: exact 8-connected shortest paths, with closures and blame; points and places."""

from ..jit_cache import ensure

ensure()  # before any kernel here imports numba: a cache folder numba can write

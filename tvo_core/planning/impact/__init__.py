"""What closures do to a whole site: every route between its places, rooms cut off, places
shut in (see :mod:`.site` for how the work is shared)."""

from .effects import Effect, EffectKind, effects_of
from .findings import CutOff, Findings, ImpactStretch, PairChange, square_metre_cells
from .site import MAX_PAIRS, SiteImpact

__all__ = [
    "MAX_PAIRS",
    "CutOff",
    "Effect",
    "EffectKind",
    "Findings",
    "ImpactStretch",
    "PairChange",
    "SiteImpact",
    "effects_of",
    "square_metre_cells",
]

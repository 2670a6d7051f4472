"""Generalized-plant builders: mixed sensitivity (more design procedures follow)."""

from .loopshaping import ncfsyn
from .mixsyn import mixsyn, mixsyn_plant
from .weights import performance_weight

__all__ = ["mixsyn", "mixsyn_plant", "ncfsyn", "performance_weight"]

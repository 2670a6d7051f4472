"""Generalized-plant builders: mixed sensitivity (more design procedures follow)."""

from .loopshaping import lsdp_2dof, ncfsyn
from .mixsyn import mixsyn, mixsyn_plant
from .weights import performance_weight

__all__ = ["lsdp_2dof", "mixsyn", "mixsyn_plant", "ncfsyn", "performance_weight"]

"""Generalized-plant builders: mixed sensitivity, loop shaping, D-K iteration (more design procedures follow)."""

from .loopshaping import lsdp_2dof, ncfsyn
from .mixsyn import mixsyn, mixsyn_plant
from .dk_iteration import musyn
from .weights import performance_weight

__all__ = ["lsdp_2dof", "mixsyn", "mixsyn_plant", "musyn", "ncfsyn", "performance_weight"]

"""Structured singular value: D-scaling upper bound, power-iteration lower bound, frequency sweeps."""

from ..blocks import BlockStructure, as_structure
from .bounds import MU_TOL, mu_lower_bound, mu_upper_bound
from .sweep import frequency_grid, mu_sweep, robust_performance, robust_stability

__all__ = ["BlockStructure", "as_structure", "mu_upper_bound", "mu_lower_bound", "MU_TOL", "mu_sweep",
           "frequency_grid", "robust_stability", "robust_performance"]

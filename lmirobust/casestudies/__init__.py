"""Case-study plants of the thesis (IFAC 1993 benchmark, the textbook distillation column for μ; glass tube and jet engine to come)."""

from .distillation import MuProblem, distillation_robust_performance
from .ifac1993 import NOMINAL_PARAMETERS, ifac1993_nominal, ifac1993_nominal_continuous, ifac1993_uncertain

__all__ = ["ifac1993_nominal", "ifac1993_nominal_continuous", "ifac1993_uncertain", "distillation_robust_performance", "MuProblem"]

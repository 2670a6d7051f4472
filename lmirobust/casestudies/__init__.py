"""Case-study plants of the thesis (IFAC 1993 benchmark; glass tube and jet engine to come)."""

from .ifac1993 import ifac1993_nominal, ifac1993_nominal_continuous

__all__ = ["ifac1993_nominal", "ifac1993_nominal_continuous"]

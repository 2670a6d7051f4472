"""The IFAC 1993 benchmark plant (Graebe 1993; thesis §4.2.3, eq. 4.1).

The nominal plant is

.. math::

    G(s) = \\frac{K (−T_2 s + 1)\\, ω_0^2}{(s^2 + 2ζω_0 s + ω_0^2)(T_1 s + 1)},
    \\qquad T_1 = 5,\\ T_2 = 0.4,\\ ω_0 = 5,\\ ζ = 0.3,\\ K = 1,

a lightly damped, non-minimum-phase third-order process.  (The OCR of (4.1) is
garbled; the form and the nominal values are those printed under it and in
the benchmark's original statement.)
"""

from __future__ import annotations

import control

from ..systems import c2d

__all__ = ["ifac1993_nominal_continuous", "ifac1993_nominal", "NOMINAL_PARAMETERS", "DEFAULT_SAMPLE_TIME"]

#: Nominal parameters of (4.1).
NOMINAL_PARAMETERS = {"T1": 5.0, "T2": 0.4, "w0": 5.0, "zeta": 0.3, "K": 1.0}
#: Sample time used by lmirobust's examples (about 1/12 of the 1.2 s period of the resonance).
DEFAULT_SAMPLE_TIME = 0.1


def ifac1993_nominal_continuous(T1: float = 5.0, T2: float = 0.4, w0: float = 5.0, zeta: float = 0.3,
                                K: float = 1.0) -> control.TransferFunction:
    """The continuous nominal plant (4.1) as a transfer function."""
    num = [-K * T2 * w0**2, K * w0**2]
    den = control.tf([1, 2 * zeta * w0, w0**2], [1]) * control.tf([T1, 1], [1])
    return control.tf(num, den.num[0][0])


def ifac1993_nominal(dt: float = DEFAULT_SAMPLE_TIME, method: str = "zoh", **parameters) -> control.StateSpace:
    """The nominal plant (4.1) discretised with sample time ``dt``.

    ``method="zoh"`` (default) models the plant as it is seen through a D/A
    converter with hold; ``"bilinear"`` is available for comparison.
    """
    return c2d(ifac1993_nominal_continuous(**parameters), dt, method=method)

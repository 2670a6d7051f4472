"""Weighting functions designed in s and mapped to z by the bilinear transform (thesis §4.4.3)."""

from __future__ import annotations

import control

from .. import _validation as checks
from ..systems import discretize_weight

__all__ = ["performance_weight"]


def performance_weight(M: float, wb: float, A: float, dt, *, prewarp: bool = False) -> control.StateSpace:
    """``W(s) = (s/M + ω_b)/(s + ω_b A)`` discretised with the bilinear map.

    The usual sensitivity weight (Skogestad & Postlethwaite eq. 2.72; the form
    of the thesis's (4.24)): ``1/|W|`` bounds ``|S|`` by ``A`` at low frequency
    (``A ≪ 1`` is a near-integrator: the pole at ``−ω_b A`` maps to
    ``z ≈ 1 − ω_b A T``), crosses 1 near ``ω_b`` and allows a peak ``M`` at high
    frequency.

    Parameters
    ----------
    M : float
        High-frequency bound on ``|S|`` (> 0, typically ≈ 2).
    wb : float
        Bandwidth in rad/s (below the Nyquist frequency π/dt).
    A : float
        Low-frequency bound on ``|S|`` (> 0; 1e-4 in Skogestad's examples).
    dt : float
        Sample time.
    prewarp : bool
        Prewarp the bilinear map at ``ω_b``.

    Returns
    -------
    StateSpace
        The discrete first-order weight, sample time ``dt``.
    """
    M = checks.positive_float(M, "M")
    wb = checks.positive_float(wb, "wb")
    A = checks.positive_float(A, "A")
    W = control.tf([1.0 / M, wb], [1.0, wb * A])
    return discretize_weight(W, dt, method="bilinear", prewarp_frequency=wb if prewarp else None, name="W1")

"""Skogestad's LV distillation column with input uncertainty: the textbook robust-performance problem.

Skogestad & Postlethwaite, *Multivariable Feedback Control* (2nd ed., 2005), §8.12:
G(s) = 1/(75s + 1)·[[87.8, −86.4], [108.2, −109.6]] (time in minutes), diagonal
input uncertainty with w_I(s) = (s + 0.2)/(0.5s + 1) (20 % at low frequency,
200 % at high), and the performance weight w_P(s) = (s/2 + 0.05)/s. The book's
continuous-time D-K iteration reaches μ_RP ≈ 0.97; these are continuous numbers
and are *not* claimed for the discrete problem built here.

Discretisation (stated, not from the book): sample time T (default 0.1 min),
plant by zero-order hold, weights by the bilinear map (thesis §4.4.3); the
integrator of w_P is moved to −ω_B·A with A = 10⁻⁴ (Skogestad's own device, eq.
2.72), because a pole on the unit circle violates the H∞ assumptions.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np

from ..design.weights import performance_weight
from ..systems import c2d, discretize_weight, minreal, tf2ss

__all__ = ["MuProblem", "distillation_robust_performance"]


@dataclass(frozen=True)
class MuProblem:
    """A generalized plant with its uncertainty structure, ready for μ analysis and D-K iteration.

    Attributes
    ----------
    plant : control.StateSpace
        Inputs [w_Δ; w_P; u], outputs [z_Δ; z_P; y].
    nmeas, ncon : int
    blocks : ndarray
        The full structure, uncertainty blocks first and the performance block last.
    uncertainty_blocks : ndarray
        The uncertainty alone.
    nperf_in, nperf_out : int
        Sizes of w_P and z_P.
    description : str
    """

    plant: control.StateSpace
    nmeas: int
    ncon: int
    blocks: np.ndarray
    uncertainty_blocks: np.ndarray
    nperf_in: int
    nperf_out: int
    description: str


def distillation_robust_performance(dt: float = 0.1) -> MuProblem:
    """The LV column robust-performance plant, discretised with sample time ``dt`` (minutes).

    Interconnection (negative feedback folded into y, so ``u = K y``):
    z_Δ = w_I·u, plant input u + w_Δ, e = G(u + w_Δ) + w_P, z_P = w_P·e, y = −e.
    The closed loop is N = [[−w_I T_I, −w_I K S], [w_P S G, w_P S]] (S&P eq. 8.32).
    Structure: Δ_I = diag(δ₁, δ₂) and a full 2×2 performance block.
    """
    G = c2d(tf2ss(control.tf([[[87.8], [-86.4]], [[108.2], [-109.6]]],
                             [[[75.0, 1.0], [75.0, 1.0]], [[75.0, 1.0], [75.0, 1.0]]])), dt, method="zoh")
    G = minreal(G)
    wi = discretize_weight(control.tf([1.0, 0.2], [0.5, 1.0]), dt, name="w_I")
    wp = performance_weight(2.0, 0.05, 1e-4, dt)
    W_I = control.append(wi, wi)
    W_P = control.append(wp, wp)
    I2, Z2 = np.eye(2), np.zeros((2, 2))
    static = lambda M: control.ss(np.zeros((0, 0)), np.zeros((0, M.shape[1])), np.zeros((M.shape[0], 0)), M, dt)  # noqa: E731
    S1 = static(np.block([[Z2, Z2, I2], [Z2, I2, Z2], [Z2, -I2, Z2]]))
    S2 = static(np.vstack([Z2, I2, -I2]))
    S3 = static(np.hstack([I2, Z2, I2]))
    H = S1 + S2 * G * S3
    P = control.append(W_I, W_P, static(I2)) * H
    blocks = np.array([[1, 1], [1, 1], [2, 2]])
    return MuProblem(plant=P, nmeas=2, ncon=2, blocks=blocks, uncertainty_blocks=blocks[:2], nperf_in=2,
                     nperf_out=2, description=f"LV distillation column, input uncertainty, T = {dt} min")

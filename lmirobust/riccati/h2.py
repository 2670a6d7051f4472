r"""Closed-form route for discrete-time H2 / LQG synthesis (thesis §2.3, eqs. 2.19–2.34).

For the plant of :mod:`lmirobust.riccati.hinf` with ``D22 = 0`` (loop-shift
otherwise), and with ``w`` unit-intensity white noise (equivalently: the sum
over unit impulses in each ``w`` channel), the optimal controller follows from
two DAREs (the LQ control and Kalman filter equations of 2.24–2.25):

.. math::

    X = AᵀXA + C_1ᵀC_1 − L_xᵀ R_x⁻¹ L_x,\quad R_x = D_{12}ᵀD_{12} + B_2ᵀXB_2,\quad
    L_x = B_2ᵀXA + D_{12}ᵀC_1,

.. math::

    Y = AYAᵀ + B_1B_1ᵀ − L_y R_y⁻¹ L_yᵀ,\quad R_y = D_{21}D_{21}ᵀ + C_2YC_2ᵀ,\quad
    L_y = AYC_2ᵀ + B_1D_{21}ᵀ.

Derivation of the controller (discrete time has a feedthrough ``D_K``):
completing the square with ``X``,
``|z_k|² + x_{k+1}ᵀXx_{k+1} − x_kᵀXx_k = |R_x^{1/2}(u_k − u_k^*)|² + (terms
in w_k that no controller changes)`` with ``u_k^* = F x_k − R_x⁻¹ L_w w_k``,
``F = −R_x⁻¹L_x``, ``L_w = D_{12}ᵀD_{11} + B_2ᵀXB_1``.  The best causal ``u_k``
is the estimate of ``u_k^*`` given ``y_0..y_k``: ``x̂_{k|k} = x̂ + YC_2ᵀR_y⁻¹e`` and
``ŵ_{k|k} = D_{21}ᵀR_y⁻¹e`` with ``e = y − C_2x̂`` and the Kalman predictor
``x̂⁺ = Ax̂ + B_2u + L_yR_y⁻¹e``.  Hence

.. math::

    D_K = F Y C_2ᵀR_y⁻¹ − R_x⁻¹L_w D_{21}ᵀR_y⁻¹,\ C_K = F − D_KC_2,\
    A_K = A + B_2C_K − L_yR_y⁻¹C_2,\ B_K = L_yR_y⁻¹ + B_2D_K.

The optimal cost is the closed-loop H2 norm, computed from the closed loop by
the Gramian (not from a formula), so that the check is independent.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ._dare import solve_dare

__all__ = ["H2Controller", "h2_controller", "lqr_gain", "kalman_gains"]


@dataclass
class H2Controller:
    """Controller matrices of the optimal H2 controller and its certificates."""

    Ak: np.ndarray
    Bk: np.ndarray
    Ck: np.ndarray
    Dk: np.ndarray
    certificates: dict = field(default_factory=dict)


def lqr_gain(A, B, Q, R, S=None):
    """``(F, X, residual)`` of the LQ problem: ``u = F x`` minimises Σ xᵀQx + 2xᵀSu + uᵀRu.

    Returns ``None`` for ``F`` when the DARE has no stabilizing solution
    (with the reason as the third item).
    """
    sol = solve_dare(A, B, Q, R, S)
    return (sol.F, sol.X, sol.residual) if sol.ok else (None, None, sol.reason)


def kalman_gains(A, C, W, V, S=None):
    """``(L, Y, R_y)`` of the Kalman predictor ``x̂⁺ = Ax̂ + L(y − Cx̂)`` (``None`` if no solution)."""
    sol = solve_dare(A.T, C.T, W, V, S)
    if not sol.ok:
        return None, None, sol.reason
    return -sol.F.T, sol.X, sol.Delta


def h2_controller(gp) -> H2Controller:
    """The optimal H2 controller of a plant with ``D22 = 0`` (module docstring).

    Raises
    ------
    ValueError
        One of the DAREs has no stabilizing solution (the caller turns this
        into an ``AssumptionError`` naming the violated assumption).
    """
    A, B1, B2, C1, C2, D11, D12, D21 = gp.A, gp.B1, gp.B2, gp.C1, gp.C2, gp.D11, gp.D12, gp.D21
    xs = solve_dare(A, B2, C1.T @ C1, D12.T @ D12, C1.T @ D12)
    if not xs.ok:
        raise ValueError(f"the H2 control Riccati equation: {xs.reason}")
    ys = solve_dare(A.T, C2.T, B1 @ B1.T, D21 @ D21.T, B1 @ D21.T)
    if not ys.ok:
        raise ValueError(f"the H2 filter Riccati equation: {ys.reason}")
    X, Y, F, Rx, Ry = xs.X, ys.X, xs.F, xs.Delta, ys.Delta
    Lw = D12.T @ D11 + B2.T @ X @ B1
    Ly = A @ Y @ C2.T + B1 @ D21.T
    Ry_inv = np.linalg.inv(Ry)
    Dk = F @ Y @ C2.T @ Ry_inv - np.linalg.solve(Rx, Lw) @ D21.T @ Ry_inv
    Ck = F - Dk @ C2
    G = Ly @ Ry_inv
    Ak = A + B2 @ Ck - G @ C2
    Bk = G + B2 @ Dk
    certificates = {"X": X, "Y": Y, "F": F, "L": G, "residuals": {"X": xs.residual, "Y": ys.residual}}
    return H2Controller(Ak, Bk, Ck, Dk, certificates)

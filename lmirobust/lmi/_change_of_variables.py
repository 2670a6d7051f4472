r"""The change of variables of Scherer, Gahinet & Chilali (1997) for discrete output feedback, shared by
the H2 (:mod:`lmirobust.lmi.h2`) and the multi-objective (:mod:`lmirobust.lmi.multiobjective`) LMIs.

With the closed-loop Lyapunov matrix ``P = [[Y, N], [Nᵀ, •]]``, ``P⁻¹ = [[X, M], [Mᵀ, •]]`` (so
``MNᵀ = I − XY``), ``Π₁ = [[X, I], [Mᵀ, 0]]`` and ``PΠ₁ = Π₂ = [[I, Y], [0, Nᵀ]]``, the new variables

``Â = N A_K Mᵀ + N B_K C₂ X + Y B₂ C_K Mᵀ + Y(A + B₂ D_K C₂)X``, ``B̂ = N B_K + Y B₂ D_K``,
``Ĉ = C_K Mᵀ + D_K C₂ X``, ``D̂ = D_K``

make ``Π₁ᵀPΠ₁ = [[X, I], [I, Y]]``, ``Π₂ᵀA_clΠ₁``, ``Π₂ᵀB_cl`` and ``C_clΠ₁`` affine (:func:`blocks`).
"""

from __future__ import annotations

import cvxpy as cp
import numpy as np

from ..exceptions import SolverError

__all__ = ["blocks", "output_blocks", "rebuild", "lyapunov_matrix"]


def blocks(gp, X, Y, Ah, Bh, Ch, Dh):
    """``(Π₁ᵀPΠ₁, Π₂ᵀA_clΠ₁, Π₂ᵀB_cl)`` as cvxpy expressions."""
    A, B1, B2, C2, D21 = gp.A, gp.B1, gp.B2, gp.C2, gp.D21
    eye = np.eye(gp.nx)
    XI = cp.bmat([[X, eye], [eye, Y]])
    PiA = cp.bmat([[A @ X + B2 @ Ch, A + B2 @ Dh @ C2], [Ah, Y @ A + Bh @ C2]])
    PiB = cp.vstack([B1 + B2 @ Dh @ D21, Y @ B1 + Bh @ D21])
    return XI, PiA, PiB


def output_blocks(gp, rows, X, Ch, Dh):
    """``(C_clΠ₁, D_cl)`` of the performance outputs ``rows`` of ``z``."""
    C1, D11, D12 = gp.C1[rows], gp.D11[rows], gp.D12[rows]
    return cp.hstack([C1 @ X + D12 @ Ch, C1 + D12 @ Dh @ gp.C2]), D11 + D12 @ Dh @ gp.D21


def rebuild(gp, Xv, Yv, Ahv, Bhv, Chv, Dhv, what: str = "LMI"):
    """Invert the change of variables with ``M, N`` from an SVD of ``I − XY``.

    Returns
    -------
    (Ak, Bk, Ck, Dk, M, N)
    """
    n = gp.nx
    A, B2, C2 = gp.A, gp.B2, gp.C2
    U, sv, Vt = np.linalg.svd(np.eye(n) - Xv @ Yv)
    if sv[-1] <= 1e-13 * max(1.0, sv[0]):
        raise SolverError(f"I − XY is singular at the {what} optimum: cannot rebuild the controller")
    M, N = U * np.sqrt(sv), Vt.T * np.sqrt(sv)
    Dk = Dhv
    Ck = np.linalg.solve(M, (Chv - Dk @ C2 @ Xv).T).T
    Bk = np.linalg.solve(N, Bhv - Yv @ B2 @ Dk)
    rest = Ahv - N @ Bk @ C2 @ Xv - Yv @ B2 @ Ck @ M.T - Yv @ (A + B2 @ Dk @ C2) @ Xv
    Ak = np.linalg.solve(M, np.linalg.solve(N, rest).T).T
    return Ak, Bk, Ck, Dk, M, N


def lyapunov_matrix(Xv, Yv, M, N) -> np.ndarray:
    """The closed-loop ``P = Π₂Π₁⁻¹`` (plant states first, then the rebuilt controller's)."""
    n = Xv.shape[0]
    Pi1 = np.block([[Xv, np.eye(n)], [M.T, np.zeros((n, n))]])
    Pi2 = np.block([[np.eye(n), Yv], [np.zeros((n, n)), N.T]])
    P = np.linalg.solve(Pi1.T, Pi2.T).T
    return (P + P.T) / 2

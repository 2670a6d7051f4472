r"""LMI route for discrete-time H2 output-feedback synthesis (change of variables).

The closed-loop H2 norm satisfies ``‖T‖₂² < trace W`` iff there is ``P ≻ 0`` with
``P ≻ A_clᵀPA_cl + C_clᵀC_cl`` and ``W ≻ B_clᵀPB_cl + D_clᵀD_cl`` (observability
Gramian bound; in discrete time ``D_cl = D11 + D12 D_K D21`` counts).  As LMIs
(Schur complements):

.. math::

    \begin{bmatrix} P & A_{cl}ᵀP & C_{cl}ᵀ\\ PA_{cl} & P & 0 \\ C_{cl} & 0 & I\end{bmatrix} ≻ 0,\qquad
    \begin{bmatrix} W & B_{cl}ᵀP & D_{cl}ᵀ\\ PB_{cl} & P & 0 \\ D_{cl} & 0 & I\end{bmatrix} ≻ 0.

The change of variables of Scherer, Gahinet & Chilali (1997) linearises them:
with ``P = [[Y, N], [Nᵀ, •]]``, ``P⁻¹ = [[X, M], [Mᵀ, •]]``, ``MNᵀ = I − XY``,
``Π₁ = [[X, I], [Mᵀ, 0]]`` (so ``PΠ₁ = Π₂ = [[I, Y], [0, Nᵀ]]``) and the new
variables ``Â = N A_K Mᵀ + N B_K C_2 X + Y B_2 C_K Mᵀ + Y(A + B_2 D_K C_2)X``,
``B̂ = N B_K + Y B_2 D_K``, ``Ĉ = C_K Mᵀ + D_K C_2 X``, ``D̂ = D_K``, the
congruences ``diag(Π₁, Π₁, I)`` and ``diag(I, Π₁, I)`` give

.. math::

    Π₂ᵀA_{cl}Π₁ = \begin{bmatrix} AX + B_2Ĉ & A + B_2D̂C_2 \\ Â & YA + B̂C_2\end{bmatrix},\quad
    C_{cl}Π₁ = [C_1X + D_{12}Ĉ,\ C_1 + D_{12}D̂C_2],\quad
    Π₂ᵀB_{cl} = \begin{bmatrix} B_1 + B_2D̂D_{21}\\ YB_1 + B̂D_{21}\end{bmatrix},

and ``Π₁ᵀPΠ₁ = [[X, I], [I, Y]]`` (each product verified entry by entry in the
derivation; see the tests for the numerical check).  The controller is rebuilt
by inverting the change of variables with ``M, N`` from an SVD of ``I − XY``.
"""

from __future__ import annotations

import cvxpy as cp
import numpy as np

from ._change_of_variables import blocks, output_blocks, rebuild
from ._core import posdef, solve, sym
from .hinf import _lmi_balanced

__all__ = ["h2_output_feedback", "h2_state_feedback_lmi"]


def h2_output_feedback(gp, *, solver: str | None = None, margin: float = 1e-9):
    """Optimal H2 output feedback by the LMIs of the module docstring.

    The SDP is solved twice, the second time in the state coordinates that
    balance the first solution's ``X`` (a block of ``P⁻¹``) and ``Y`` (a block of
    ``P``), as for H∞ (:func:`lmirobust.lmi.hinf._lmi_balanced`): measured on
    random plants, the first solve's cost can be off by 1e-5, the second agrees
    with the Riccati optimum to 1e-8.

    Returns
    -------
    (Ak, Bk, Ck, Dk, cost, certificates, solver_info)
        ``cost = sqrt(trace W)`` at the optimum.
    """
    first = _solve(gp, solver, margin)
    gp = _lmi_balanced(gp, first[0], first[1])
    return _rebuild(gp, *_solve(gp, solver, margin))


def _solve(gp, solver, margin):
    n, nw, nz, nu, ny = gp.nx, gp.nw, gp.nz, gp.nu, gp.ny
    X = cp.Variable((n, n), symmetric=True)
    Y = cp.Variable((n, n), symmetric=True)
    Ah, Bh, Ch, Dh = cp.Variable((n, n)), cp.Variable((n, ny)), cp.Variable((nu, n)), cp.Variable((nu, ny))
    W = cp.Variable((nw, nw), symmetric=True)
    Z = np.zeros
    XI, PiA, PiB = blocks(gp, X, Y, Ah, Bh, Ch, Dh)
    CPi, Dcl = output_blocks(gp, slice(None), X, Ch, Dh)
    gram = cp.bmat([[XI, PiA.T, CPi.T], [PiA, XI, Z((2 * n, nz))], [CPi, Z((nz, 2 * n)), np.eye(nz)]])
    cost = cp.bmat([[W, PiB.T, Dcl.T], [PiB, XI, Z((2 * n, nz))], [Dcl, Z((nz, 2 * n)), np.eye(nz)]])
    info = solve(cp.Problem(cp.Minimize(cp.trace(W)), [posdef(gram, margin), posdef(cost, margin)]), solver=solver,
                 margin=margin, what="discrete H2 synthesis LMI")
    return sym(X.value), sym(Y.value), Ah.value, Bh.value, Ch.value, Dh.value, sym(W.value), info


def _rebuild(gp, Xv, Yv, Ahv, Bhv, Chv, Dhv, Wv, info):
    """Invert the change of variables (:func:`lmirobust.lmi._change_of_variables.rebuild`)."""
    Ak, Bk, Ck, Dk, _, _ = rebuild(gp, Xv, Yv, Ahv, Bhv, Chv, Dhv, what="H2 LMI")
    value = float(np.sqrt(max(np.trace(Wv), 0.0)))
    return Ak, Bk, Ck, Dk, value, {"X": Xv, "Y": Yv, "W": Wv}, info


def h2_state_feedback_lmi(A, B1, B2, C1, D11, D12, *, solver: str | None = None, margin: float = 1e-9):
    r"""Optimal H2 static state feedback ``u = Kx`` by LMIs (controllability-Gramian form).

    With ``Q ≻ A_clQA_clᵀ + B1B1ᵀ`` (``Q`` bounds the closed-loop Gramian) and
    ``W ≻ C_clQC_clᵀ``, ``‖T‖₂² = min trace W + ‖D11‖_F²`` (a static ``K`` cannot act
    on ``D11``).  With ``Y = KQ`` both are LMIs:
    ``[[Q − B1B1ᵀ, AQ + B2Y], [•, Q]] ≻ 0`` and ``[[W, C1Q + D12Y], [•, Q]] ≻ 0``.

    Returns
    -------
    (K, cost, certificates, solver_info)
    """
    n, nu, nz = A.shape[0], B2.shape[1], C1.shape[0]
    Q = cp.Variable((n, n), symmetric=True)
    Y = cp.Variable((nu, n))
    W = cp.Variable((nz, nz), symmetric=True)
    gram = cp.bmat([[Q - B1 @ B1.T, A @ Q + B2 @ Y], [(A @ Q + B2 @ Y).T, Q]])
    out = cp.bmat([[W, C1 @ Q + D12 @ Y], [(C1 @ Q + D12 @ Y).T, Q]])
    info = solve(cp.Problem(cp.Minimize(cp.trace(W)), [posdef(gram, margin), posdef(out, margin)]), solver=solver,
                 margin=margin, what="discrete H2 state-feedback LMI")
    Qv = sym(Q.value)
    K = np.linalg.solve(Qv.T, Y.value.T).T
    cost = float(np.sqrt(max(np.trace(W.value), 0.0) + np.sum(D11 * D11)))
    return K, cost, {"Q": Qv, "W": sym(W.value)}, info

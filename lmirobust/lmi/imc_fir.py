"""Convex Youla-Q (IMC) design: an FIR Q = Σ_k Q_k z^{−k} whose weighted H∞ criterion is one SDP.

For a stable model the IMC criteria are affine in Q, F(Q) = T₁ + T₂ Q T₃
(:mod:`lmirobust.design.imc.syn`). With Q FIR of length L, write
Q = Σ_{k,i,j} θ_{kij} z^{−k} eᵢeⱼᵀ; then

    F(Q) = T₁ + Σ_{k,i,j} θ_{kij} · z^{−k} Hᵢⱼ,   Hᵢⱼ = (T₂eᵢ)(eⱼᵀT₃),

a fixed bank of systems with *scalar* gains (a scalar commutes through T₂).
Realising each Hᵢⱼ once with a delay line on its output gives one state-space
model whose A and B do not depend on θ and whose C and D are affine in θ.
The bounded-real lemma in the form

    [[AᵀPA − P, AᵀPB, Cᵀ], [BᵀPA, BᵀPB − γI, Dᵀ], [C, D, −γI]] ≺ 0,  P ≻ 0

is then an LMI in (P, θ, γ) (KYP lemma), so min γ over all FIR Q of length L is
a convex problem: γ(L) is the exact optimum over that class, non-increasing in L
(an FIR of length L is one of length L + 1), and tends to the rational optimum
from above. The problem is transposed first when that makes the delay lines
shorter (‖F‖∞ = ‖Fᵀ‖∞). Its size grows like m·p·(L·min(n_z, n_w)): meant for
SISO and small MIMO plants.

Step-response constraints are linear in θ too (the response of each channel is
a fixed sequence), so overshoot and control-amplitude bounds enter as linear
inequalities (SISO plants).
"""

from __future__ import annotations

import control
import cvxpy as cp
import numpy as np

from .._balance import balancing_transform
from ..exceptions import SolverError
from ._core import DEFAULT_MARGIN, solve

__all__ = ["fir_model_matching"]

_OPTIONS = {"tol_gap_abs": 1e-9, "tol_gap_rel": 1e-9, "tol_feas": 1e-9, "tol_ktratio": 1e-7,
            "chordal_decomposition_enable": False}
#: clarabel's own defaults, the retry when the tighter solve stalls (it does on some of these SDPs)
_CLARABEL_DEFAULTS = {"tol_gap_abs": 1e-8, "tol_gap_rel": 1e-8, "tol_feas": 1e-8, "tol_ktratio": 1e-6, "max_iter": 200,
                      "chordal_decomposition_enable": False}


def _bank(T1, T2, T3, length: int):
    """The fixed bank (A, B, C0, D0, C_k, D_k) with z = (C0 + Σθ C_l) x + (D0 + Σθ D_l) w."""
    m, p = T2.ninputs, T3.noutputs
    parts, index = [], []
    for i in range(m):
        for j in range(p):
            H = control.ss(T2[:, i] * T3[j, :])
            parts.append(H)
            index.append((i, j))
    nz, nw = T1.noutputs, T1.ninputs
    blocks_A, blocks_B, out_C, out_D = [np.asarray(T1.A, float)], [np.asarray(T1.B, float)], [], []
    C0 = [np.asarray(T1.C, float)]
    for H in parts:
        nh, dl = H.nstates, nz * (length - 1)
        A = np.zeros((nh + dl, nh + dl))
        A[:nh, :nh] = H.A
        B = np.zeros((nh + dl, nw))
        B[:nh] = H.B
        if dl:
            # first delay slot takes the output of H, each slot the previous one
            A[nh:nh + nz, :nh] = H.C
            B[nh:nh + nz] = H.D
            A[nh + nz:, nh:nh + dl - nz] = np.eye(dl - nz)
        taps_C = [np.hstack([np.asarray(H.C, float), np.zeros((nz, dl))])]
        taps_D = [np.asarray(H.D, float)]
        for k in range(1, length):
            c = np.zeros((nz, nh + dl))
            c[:, nh + (k - 1) * nz: nh + k * nz] = np.eye(nz)
            taps_C.append(c)
            taps_D.append(np.zeros((nz, nw)))
        blocks_A.append(A)
        blocks_B.append(B)
        out_C.append(taps_C)
        out_D.append(taps_D)
    n_total = sum(a.shape[0] for a in blocks_A)
    A = np.zeros((n_total, n_total))
    B = np.vstack(blocks_B)
    offsets = np.cumsum([0] + [a.shape[0] for a in blocks_A])
    for a, off in zip(blocks_A, offsets[:-1]):
        A[off:off + a.shape[0], off:off + a.shape[0]] = a
    C0_full = np.zeros((nz, n_total))
    C0_full[:, :T1.nstates] = C0[0]
    C_taps, D_taps = {}, {}
    for (i, j), taps_C, taps_D, off, a in zip(index, out_C, out_D, offsets[1:-1], blocks_A[1:]):
        for k in range(length):
            c = np.zeros((nz, n_total))
            c[:, off:off + a.shape[0]] = taps_C[k]
            C_taps[(k, i, j)] = c
            D_taps[(k, i, j)] = taps_D[k]
    return A, B, C0_full, np.asarray(T1.D, float), C_taps, D_taps


def fir_model_matching(T1, T2, T3, length: int, *, step_constraints=None, solver: str | None = None):
    """min γ over FIR Q of ``length`` taps of ‖T₁ + T₂ Q T₃‖∞ < γ (one SDP).

    Parameters
    ----------
    T1, T2, T3 : control.StateSpace
        Stable, same sample time; T₂ has m inputs, T₃ has p outputs (Q is m×p).
    length : int
    step_constraints : list of (coefficients, upper) pairs, optional
        Extra linear constraints Σ coefficients[k, i, j]·θ_{kij} ≤ upper (built by the caller,
        e.g. from step responses).

    Returns
    -------
    taps : ndarray, shape (length, m, p)
    gamma : float
    info : SolverInfo
    """
    transpose = T1.noutputs > T1.ninputs
    if transpose:
        T1, T2, T3 = _tr(T1), _tr(T3), _tr(T2)
    m, p = T2.ninputs, T3.noutputs
    A, B, C0, D0, C_taps, D_taps = _bank(T1, T2, T3, length)
    # Precondition: balance (A, B, [C0; every tap's C]) by one state similarity, so that the slow
    # modes of near-integrating weights do not make P span decades (without it clarabel stalls).
    keys = list(C_taps)
    T, Ti, _ = balancing_transform(A, B, np.vstack([C0] + [C_taps[k] for k in keys]), rtol=1e-13)
    A, B, C0 = Ti @ A @ T, Ti @ B, C0 @ T
    C_taps = {k: C_taps[k] @ T for k in keys}
    theta = cp.Variable((length, m * p))
    gamma = cp.Variable(nonneg=True)
    n, nz, nw = A.shape[0], C0.shape[0], B.shape[1]
    C = C0 + sum(theta[k, i * p + j] * C_taps[(k, i, j)] for (k, i, j) in C_taps)
    D = D0 + sum(theta[k, i * p + j] * D_taps[(k, i, j)] for (k, i, j) in D_taps)
    P = cp.Variable((n, n), symmetric=True)
    lmi = cp.bmat([[A.T @ P @ A - P, A.T @ P @ B, C.T],
                   [B.T @ P @ A, B.T @ P @ B - gamma * np.eye(nw), D.T],
                   [C, D, -gamma * np.eye(nz)]])
    margin = DEFAULT_MARGIN
    constraints = [(lmi + lmi.T) / 2 << -margin * np.eye(n + nw + nz), P >> margin * np.eye(n)]
    for coefficients, upper in step_constraints or []:
        coeff = np.asarray(coefficients, dtype=float).reshape(length, m, p)
        if transpose:
            coeff = np.transpose(coeff, (0, 2, 1))
        constraints.append(cp.sum(cp.multiply(coeff.reshape(length, m * p), theta)) <= upper)
    problem = cp.Problem(cp.Minimize(gamma), constraints)
    # clarabel's default-strength tolerances: the library's tighter ones stall on this SDP (measured);
    # the caller recomputes the achieved norm of the returned Q by the pencil anyway.
    what = f"FIR Youla-Q SDP (L = {length})"
    try:
        info = solve(problem, solver=solver, what=what, options=_OPTIONS)
    except SolverError:
        if solver not in (None, "CLARABEL"):
            raise
        info = solve(problem, solver=solver, what=what, options=_CLARABEL_DEFAULTS)
    taps = np.asarray(theta.value).reshape(length, m, p)
    if transpose:
        taps = np.transpose(taps, (0, 2, 1))
    return taps, float(gamma.value), info


def _tr(sys):
    return control.StateSpace(np.asarray(sys.A, float).T, np.asarray(sys.C, float).T, np.asarray(sys.B, float).T,
                              np.asarray(sys.D, float).T, sys.dt)

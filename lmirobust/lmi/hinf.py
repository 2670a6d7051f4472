r"""LMI route for discrete-time H∞ synthesis: output feedback and state feedback.

Output feedback: projection (elimination) form
----------------------------------------------
Gahinet & Apkarian (1994), discrete time.  A full-order controller with
``‖T_zw‖∞ < γ`` exists iff there are symmetric ``R, S`` with

.. math::

    \begin{bmatrix}N_R & 0\\0 & I\end{bmatrix}^T
    \begin{bmatrix} ARAᵀ − R & ARC_1ᵀ & B_1\\ C_1RAᵀ & C_1RC_1ᵀ − γI & D_{11}\\ B_1ᵀ & D_{11}ᵀ & −γI\end{bmatrix}
    \begin{bmatrix}N_R & 0\\0 & I\end{bmatrix} ≺ 0,

.. math::

    \begin{bmatrix}N_S & 0\\0 & I\end{bmatrix}^T
    \begin{bmatrix} AᵀSA − S & AᵀSB_1 & C_1ᵀ\\ B_1ᵀSA & B_1ᵀSB_1 − γI & D_{11}ᵀ\\ C_1 & D_{11} & −γI\end{bmatrix}
    \begin{bmatrix}N_S & 0\\0 & I\end{bmatrix} ≺ 0,
    \qquad \begin{bmatrix} R & I\\ I & S\end{bmatrix} ⪰ 0,

where ``N_R`` spans ``ker [B2ᵀ D12ᵀ]`` and ``N_S`` spans ``ker [C2 D21]``: the
bounded-real lemma of the closed loop in its dual (``R`` = the plant block of
``X_cl⁻¹``) and primal (``S`` = the plant block of ``X_cl``) forms, with the
controller eliminated.  This form is chosen over the change-of-variables form
because it scales better: its unknowns are ``R`` and ``S`` only
(``n(n+1)`` scalars, against ``2n² + n(n_u + n_y) + n_u n_y + n(n+1)``) and its
LMIs have size ``n + n_z + n_w − n_u`` and ``n + n_w + n_z − n_y`` (against
``4n + n_w + n_z``); interior-point cost grows with both.

Controller reconstruction
-------------------------
1. ``γ`` is minimised, and controllers are rebuilt at ``γ_r = (1 + δ)γ`` from the
   minimiser's own ``R, S`` first (no further SDP); a re-solve in balanced
   coordinates, and a solve at fixed ``γ_r`` that maximises the margin ``t`` in
   ``LMIs ⪯ −t I`` (bounded by ``‖R‖, ‖S‖ ≤ bound``, so the reconstruction works on
   strictly feasible data), are spent only when those do not verify
   (:func:`hinf_output_feedback`, Notes).
2. ``X_cl`` from ``R, S``: ``I − RS = M Nᵀ`` by an SVD, and ``X_cl`` solves
   ``X_cl [[R, I], [Mᵀ, 0]] = [[I, S], [0, Nᵀ]]``.
3. With ``X_cl`` fixed the closed-loop bounded-real lemma reads
   ``[[A_cl, B_cl], [C_cl, D_cl]]ᵀ diag(X_cl, I/γ) [[A_cl, B_cl], [C_cl, D_cl]] ≺ diag(X_cl, γI)``,
   i.e. ``‖Pl [[A_cl, B_cl], [C_cl, D_cl]] Pr‖ < 1`` with
   ``Pl = diag(X_cl^{1/2}, γ^{-1/2}I)``, ``Pr = diag(X_cl^{-1/2}, γ^{-1/2}I)``.
   The closed-loop matrix is affine in the controller
   ``Θ = [[A_K, B_K], [C_K, D_K]]``: ``M0 + M1ΘM2`` with
   ``M0 = [[A, 0, B1], [0, 0, 0], [C1, 0, D11]]``,
   ``M1 = [[0, B2], [I, 0], [0, D12]]``, ``M2 = [[0, I, 0], [C2, 0, D21]]``.
   A norm bound on an affine matrix is a Parrott problem, solved in closed form
   (:func:`_controller_parrott`); the projection LMIs are precisely its two
   solvability conditions.  Only if that completion fails the bound (measured: 4
   times in the test suite, NCF plants with cond(X_cl) ≈ 1e15) an SDP in ``Θ``
   maximises the margin of the Schur form
   ``Ψ + ΓΘΛ + (ΓΘΛ)ᵀ ≺ 0`` (size ``4n + n_w + n_z``) after the congruence
   ``diag(X_cl^{1/2}, X_cl^{-1/2}, I, I)``.  The controller is then verified on the
   closed loop by the pencil routine, independently of all this.

State feedback
--------------
``u = Kx``: ``‖T‖∞ < γ`` iff there are ``Q ≻ 0`` and ``Y`` with

.. math::

    \begin{bmatrix} −Q & AQ + B_2Y & B_1 & 0\\ • & −Q & 0 & (C_1Q + D_{12}Y)ᵀ\\
    • & • & −γI & D_{11}ᵀ\\ • & • & • & −γI\end{bmatrix} ≺ 0,\qquad K = YQ⁻¹

(the bounded-real lemma of ``(A + B2K, B1, C1 + D12K, D11)`` with
``Q = γP⁻¹``, Schur complement and congruence).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

import cvxpy as cp
import numpy as np
import scipy.linalg as sla

from .._coordinates import StateSimilarity
from ..exceptions import InfeasibleError, SolverError
from ._core import negdef, solve, sym

__all__ = ["HinfLmiSolution", "hinf_output_feedback", "hinf_state_feedback_lmi", "reconstruct_controllers"]


@dataclass
class HinfLmiSolution:
    """Controller matrices, γ and certificates from the LMI route."""

    gamma: float
    gamma_lmi: float
    Ak: np.ndarray
    Bk: np.ndarray
    Ck: np.ndarray
    Dk: np.ndarray
    certificates: dict = field(default_factory=dict)
    solver: object = None


def _solvability(gp, gamma, margin):
    """cvxpy variables and constraints of the projection conditions (``gamma``: number or Variable)."""
    n, nw, nz = gp.nx, gp.nw, gp.nz
    A, B1, C1, D11 = gp.A, gp.B1, gp.C1, gp.D11
    NR = sla.null_space(np.hstack([gp.B2.T, gp.D12.T]))
    NS = sla.null_space(np.hstack([gp.C2, gp.D21]))
    R = cp.Variable((n, n), symmetric=True)
    S = cp.Variable((n, n), symmetric=True)
    dual = cp.bmat([[A @ R @ A.T - R, A @ R @ C1.T, B1],
                    [C1 @ R @ A.T, C1 @ R @ C1.T - gamma * np.eye(nz), D11],
                    [B1.T, D11.T, -gamma * np.eye(nw)]])
    primal = cp.bmat([[A.T @ S @ A - S, A.T @ S @ B1, C1.T],
                      [B1.T @ S @ A, B1.T @ S @ B1 - gamma * np.eye(nw), D11.T],
                      [C1, D11, -gamma * np.eye(nz)]])
    TR = sla.block_diag(NR, np.eye(nw))
    TS = sla.block_diag(NS, np.eye(nz))
    coupling = cp.bmat([[R, np.eye(n)], [np.eye(n), S]])
    blocks = [TR.T @ dual @ TR, TS.T @ primal @ TS]
    return R, S, blocks, coupling


def _closed_loop_data(gp, Xcl, gamma):
    """``Ψ, Γ, Λ`` of the closed-loop bounded-real LMI with ``X_cl`` fixed (module docstring)."""
    n, nw, nz, nu, ny = gp.nx, gp.nw, gp.nz, gp.nu, gp.ny
    A0 = sla.block_diag(gp.A, np.zeros((n, n)))
    B0w = np.vstack([gp.B1, np.zeros((n, nw))])
    C0z = np.hstack([gp.C1, np.zeros((nz, n))])
    Xi = np.linalg.inv(Xcl)
    Z = np.zeros
    Psi = np.block([
        [-sym(Xi), A0, B0w, Z((2 * n, nz))],
        [A0.T, -Xcl, Z((2 * n, nw)), C0z.T],
        [B0w.T, Z((nw, 2 * n)), -gamma * np.eye(nw), gp.D11.T],
        [Z((nz, 2 * n)), C0z, gp.D11, -gamma * np.eye(nz)],
    ])
    B0 = np.block([[Z((n, n)), gp.B2], [np.eye(n), Z((n, nu))]])
    C0 = np.block([[Z((n, n)), np.eye(n)], [gp.C2, Z((ny, n))]])
    D0w = np.vstack([Z((n, nw)), gp.D21])
    D12b = np.hstack([Z((nz, n)), gp.D12])
    Gamma = np.vstack([B0, Z((2 * n, n + nu)), Z((nw, n + nu)), D12b])
    Lam = np.hstack([Z((n + ny, 2 * n)), C0, D0w, Z((n + ny, nz))])
    return sym(Psi), Gamma, Lam


def _sqrt_pair(Xcl):
    """``(X^{1/2}, X^{-1/2})`` of the closed-loop certificate, or ``SolverError`` when it is not positive definite."""
    w, V = np.linalg.eigh(Xcl)
    if not np.min(w) > 0:
        raise SolverError(f"the closed-loop certificate X_cl from R, S is not positive definite (min eigenvalue "
                          f"{np.min(w):.3g}): R, S are outside the LMIs' interior")
    return (V * np.sqrt(w)) @ V.T, (V / np.sqrt(w)) @ V.T


def _closed_loop_affine(gp, Xcl, gamma):
    """``F0, F1, F2`` with ``Pl·[[A_cl, B_cl], [C_cl, D_cl]]·Pr = F0 + F1 Θ F2`` (module docstring, step 3)."""
    n, nw, nz, nu, ny = gp.nx, gp.nw, gp.nz, gp.nu, gp.ny
    Z = np.zeros
    M0 = np.block([[gp.A, Z((n, n)), gp.B1], [Z((n, 2 * n + nw))], [gp.C1, Z((nz, n)), gp.D11]])
    M1 = np.block([[Z((n, n)), gp.B2], [np.eye(n), Z((n, nu))], [Z((nz, n)), gp.D12]])
    M2 = np.block([[Z((n, n)), np.eye(n), Z((n, nw))], [gp.C2, Z((ny, n)), gp.D21]])
    Xh, Xih = _sqrt_pair(Xcl)
    left = sla.block_diag(Xh, np.eye(nz) / np.sqrt(gamma))
    right = sla.block_diag(Xih, np.eye(nw) / np.sqrt(gamma))
    return left @ M0 @ right, left @ M1, M2 @ right


def _controller_parrott(F0, F1, F2):
    """``Θ`` with ``‖F0 + F1ΘF2‖ < 1`` by Parrott's theorem, central completion; returns ``(Θ, α)``.

    ``F1 = U₁G`` and ``F2 = HV₁ᵀ`` (QR), ``U = [U₁ U₂]``, ``V = [V₁ V₂]``
    orthogonal; in ``UᵀF0V = [[B11, B12], [B21, B22]]`` the controller moves only
    ``B11 → B11 + GΘH =: Y``.  Parrott: the least norm over ``Y`` is
    ``α = max(‖[B21 B22]‖, ‖[B12; B22]‖)``, which the projection LMIs make < 1
    (they are exactly these two conditions).  For any level ``ρ`` in ``(α, 1)``
    the central (Davis–Kahan–Weinberger) completion
    ``Y = −B12(ρ²I − B22ᵀB22)⁻¹B22ᵀB21`` has ``‖·‖ ≤ ρ``; ``ρ² = (1 + α²)/2``
    splits the margin evenly between the completion and the bound.  When the
    solver's ``R, S`` leave ``α`` a hair above 1, ``ρ`` just above ``α`` gives the
    least-norm ``Θ`` for the caller to judge on its closed loop.  Written by
    hand: scipy has no Parrott/dilation routine.  It replaces the central formula
    of Iwasaki & Skelton (1994), whose scaling parameter reached 1e9 near the
    optimum, and an SDP in ``Θ`` whose dense PSD cone of size ``4n + n_w + n_z``
    cost 7 of 13 s at 16 states (measured).
    """
    p, q = F1.shape[1], F2.shape[0]
    U, G = np.linalg.qr(F1, mode="complete")
    V, Ht = np.linalg.qr(F2.T, mode="complete")
    G, H = G[:p], Ht[:q].T
    B = U.T @ F0 @ V
    B12, B21, B22 = B[:p, q:], B[p:, :q], B[p:, q:]
    alpha = max(np.linalg.norm(B[p:], 2), np.linalg.norm(B[:, q:], 2))
    rho2 = max(0.5 * (1.0 + alpha ** 2), alpha ** 2 * (1.0 + 1e-9))     # α ≥ 1: the least-norm Θ, to be judged
    Y = -B12 @ np.linalg.solve(rho2 * np.eye(B22.shape[1]) - B22.T @ B22, B22.T @ B21)
    Theta = np.linalg.solve(G, np.linalg.solve(H.T, (Y - B[:p, :q]).T).T)
    return Theta, alpha


def _controller_sdp(Psi, Gamma, Lam, solver):
    """``Θ`` maximising ``t`` in ``Ψ + ΓΘΛ + (ΓΘΛ)ᵀ ⪯ −tI`` (with ``‖Θ‖`` bounded); returns ``(Θ, λ_max)``."""
    Theta = cp.Variable((Gamma.shape[1], Lam.shape[0]))
    t = cp.Variable()
    term = Gamma @ Theta @ Lam
    size = Psi.shape[0]
    bound = 1e3 * max(1.0, np.linalg.norm(Psi, 2))
    constraints = [sym(Psi + term + term.T) << -t * np.eye(size), t <= 1.0, cp.norm(Theta, "fro") <= bound]
    solve(cp.Problem(cp.Maximize(t), constraints), solver=solver, what="controller reconstruction LMI")
    return Theta.value, _violation(Psi, Gamma, Lam, Theta.value)


def _violation(Psi, Gamma, Lam, Theta):
    """Largest eigenvalue of ``Ψ + ΓΘΛ + (ΓΘΛ)ᵀ`` (negative: the bounded-real LMI holds)."""
    closed = Gamma @ Theta @ Lam
    return float(np.max(np.linalg.eigvalsh(sym(Psi + closed + closed.T))))


def reconstruct_controllers(gp, R, S, gamma, solver=None, *, fallback: bool = True):
    """Candidate controllers ``(A_K, B_K, C_K, D_K, X_cl, violation)`` from solvability data ``R, S`` at ``gamma``.

    The Parrott completion comes first; the margin-maximising SDP in ``Θ`` follows
    only when the completion cannot certify the bound (``R, S`` from the solver
    are slightly infeasible, or ``X_cl`` is too ill-conditioned for the bound to
    be read off: measured cond(X_cl) ≈ 1e15 on NCF plants at the optimum).
    ``violation`` is how far the bounded-real LMI is from holding (< 0: it holds);
    the caller verifies every candidate on its closed loop.  ``fallback=False``
    skips the SDP.

    Raises
    ------
    SolverError
        ``I − RS`` is singular: ``R, S`` are on the boundary of the LMIs.
    """
    n = gp.nx
    Xcl = _closed_loop_certificate(R, S)
    F0, F1, F2 = _closed_loop_affine(gp, Xcl, gamma)
    Theta, alpha = _controller_parrott(F0, F1, F2)
    yield (*_split(Theta, n), Xcl, np.linalg.norm(F0 + F1 @ Theta @ F2, 2) - 1.0)
    if alpha < 1.0 or not fallback:
        return
    Psi, Gamma, Lam = _closed_loop_data(gp, Xcl, gamma)
    # Congruence W = diag(X^{1/2}, X^{-1/2}, I, I) turns the ±X blocks into ∓I (same LMI, entries of unit size).
    Xh, Xih = _sqrt_pair(Xcl)
    W = sla.block_diag(Xh, Xih, np.eye(Psi.shape[0] - 4 * n))
    Theta, worst = _controller_sdp(sym(W.T @ Psi @ W), W.T @ Gamma, Lam @ W, solver)
    yield (*_split(Theta, n), Xcl, worst)


def _split(Theta, n):
    return Theta[:n, :n], Theta[:n, n:], Theta[n:, :n], Theta[n:, n:]


def _closed_loop_certificate(R, S):
    """``X_cl`` with ``R`` the plant block of ``X_cl⁻¹`` and ``S`` that of ``X_cl`` (module docstring, step 2)."""
    n = R.shape[0]
    U, sv, Vt = np.linalg.svd(np.eye(n) - R @ S)
    if not sv[-1] > 1e-15 * sv[0]:
        raise SolverError("I − RS is singular: the LMI solution is on the boundary; cannot rebuild the controller")
    M, N = U * np.sqrt(sv), Vt.T * np.sqrt(sv)
    Pi1 = np.block([[R, np.eye(n)], [M.T, np.zeros((n, n))]])
    Pi2 = np.block([[np.eye(n), S], [np.zeros((n, n)), N.T]])
    return sym(np.linalg.solve(Pi1.T, Pi2.T).T)


# The constants below were chosen by measurement; the figures are on the "How verification works" page
# (section "Tuned constants of the LMI synthesis pipeline").
#: Relative back-offs at which a controller is rebuilt from each minimisation's own ``(R, S)``.
RAW_BACKOFFS = (1e-6, 1e-5, 3e-5, 6e-5, 1e-4)
#: A centred solve is spent only if no raw pair verifies within this (relative) of the SDP optimum.
CENTRED_TRIGGER = 2e-5
#: Iteration cap of the first minimisation (it converges in 20–40; one that grinds on at clarabel's residual
#: floor is stopped and its last point judged).
FIRST_MAX_ITER = 100
#: Iteration cap of the re-solve in balanced coordinates (its last iterate is judged like any other); twice
#: that for the further re-solves.
BALANCED_MAX_ITER = 60
#: Iteration cap of the centred and least-trace solves at a fixed level (they converge in 20–40).  The last
#: iterate is kept: what it rebuilds is judged on the closed loop like any other candidate.
FIXED_LEVEL_MAX_ITER = 120
#: ``refine=True``: the third minimisation bounds ``R, S`` by this times the first solve's certificates.
LOOSE_BOUND = 1e3
#: Re-solve in coordinates balanced by the last solution while it lowered γ by more than this (relative).
REBALANCE_TRIGGER = 1e-4
#: At most this many balanced re-solves.
MAX_REBALANCES = 3
#: Clarabel's tolerances for the first γ minimisation (the balanced re-solve and the library's other LMIs
#: use 1e-10).  The first solve only has to find the coordinates that balance ``R`` and ``S``, and
#: clarabel's last iterations towards 1e-10 are where it stalls (``optimal_inaccurate``).
MINIMISATION_TOLERANCES = {"tol_gap_abs": 1e-7, "tol_gap_rel": 1e-7, "tol_feas": 1e-7}


def hinf_output_feedback(gp, gamma: float | None = None, *, solver: str | None = None, margin: float = 1e-9,
                         backoffs=(1e-5, 3e-5, 6e-5, 1e-3), refine: bool = False):
    """Candidate full-order H∞ controllers from the projection LMIs (module docstring), lowest level first.

    Parameters
    ----------
    gp : GeneralizedPlant
        The plant (``D22`` is handled by the caller through loop shifting).
    gamma : float, optional
        ``None``: minimise γ; a number: controllers at that level
        (``InfeasibleError`` if the LMIs are infeasible there).
    solver : str, optional
        cvxpy solver (default clarabel).
    margin : float
        Strictness margin of the minimisation's LMIs.
    backoffs : sequence of float
        Relative back-offs ``δ`` above the optimum for the centred and least-trace
        reconstructions of the fallback (stage 4 below); the last, 1e-3, is a last
        resort which the caller reports in the result.
    refine : bool
        With ``gamma=None``: a third minimisation, in balanced coordinates with
        ``R, S ⪯ bound·I`` (``bound`` :data:`LOOSE_BOUND` times the first solve's
        certificates), for callers that need the SDP optimum itself to 1e-5 rather
        than a controller within 1e-4 (:func:`lmirobust.ncf_gamma_opt`).

    Yields
    ------
    HinfLmiSolution
        ``gamma`` is the level of the reconstruction, ``gamma_lmi`` the SDP
        optimum.  The caller keeps the first whose closed loop verifies, so the
        order is the ranking: a lower level first.

    Notes
    -----
    With ``gamma=None`` (:func:`_minimised_candidates`), each stage runs only if the
    caller has verified none of the earlier candidates:

    1. a minimisation in the given coordinates at :data:`MINIMISATION_TOLERANCES`,
       then a re-solve at the library's tolerances in the coordinates that balance
       its ``R`` and ``S`` (:func:`_lmi_balanced`), capped at
       :data:`BALANCED_MAX_ITER` iterations (its last iterate is judged by what it
       rebuilds), repeated from the last solution while a re-solve lowers γ by more than
       :data:`REBALANCE_TRIGGER` (:func:`_minimisations`).  The second solve is always spent: a first solve reported optimal
       can stand 1e-4–2.6e-4 above the optimum while the complementarity of its
       duals promises 4e-7–1e-5 (random 4-DOF plants of the control-diagnostic
       tests), so nothing cheaper tells when one solve suffices;
       With ``refine``, a third solve in the same coordinates under the loose bound:
       where the optimum is approached only as a certificate grows without bound (the
       NCF problem: ``S ∝ X∞ ~ 1/(γ − γ_o)``) a bound inactive at the solution makes
       the SDP better posed (measured on two NCF plants: 1.1e-5 and 2.2e-5 above γ_o
       without it), and elsewhere it makes clarabel fail (random plants of 12 and 16
       states) or stop further from the optimum (an IMC plant: 2e-4 instead of 7e-5);
    2. Parrott completions from each minimiser's own ``(R, S)`` at ``γ_i(1 + δ)`` for
       δ in :data:`RAW_BACKOFFS` (numpy only), offered by increasing level up to
       :data:`CENTRED_TRIGGER` above the optimum;
    3. one SDP centred at ``γ(1 + 1e-5)``, then the remaining raw candidates;
    4. centred and least-trace solves at the ``backoffs`` levels.

    Which coordinates give the more accurate solve depends on the plant, so neither is
    preferred: the SDP optimum reported is the smallest γ of the minimisations whose
    solution satisfies its LMIs (:func:`_ranked`).  The third solve of earlier
    versions (balanced coordinates with a loose bound on ``R, S``) is gone: on the
    benchmark plants of 16 and 30 states it ended in a solver failure and cost 10–20 %
    of the time.  A controller's input-output map does not depend on the plant's state
    coordinates.
    """
    if gamma is None:
        yield from _minimised_candidates(gp, solver, margin, backoffs, refine)
        return
    # the size bound on R, S is unknown without a minimisation: try tight to loose (a loose
    # bound alone makes clarabel fail on NCF-IMC plants)
    tries = [(gp, b * max(1.0, gamma)) for b in (1e2, 1e4, 1e8)]
    yield from _fallback_candidates(tries, [float(gamma)], None, solver, margin, raise_infeasible=True)


def _minimised_candidates(gp, solver, margin, backoffs, refine):
    """Stages 1–4 of :func:`hinf_output_feedback` (its Notes), each run only if the caller asks for more."""
    floor = 1e-7 * gp.gamma_scale()     # an optimal γ of 0 is rebuilt at this absolute level

    def level(g, b):
        return max(g * (1.0 + b), floor * (1.0 + 10 * b))
    solves, offered = _minimisations(gp, solver, margin, refine), set()
    best, plant0 = solves[0]
    yield from _raw_stage(solves, offered, level, level(best.gamma, CENTRED_TRIGGER), solver)
    yield from _fallback_candidates([(plant0, best.bound)], [level(best.gamma, 1e-5)], best, solver, margin)
    yield from _raw_stage(solves, offered, level, np.inf, solver)
    tries = [(plant, sol.bound) for sol, plant in solves]
    yield from _fallback_candidates(tries, [level(best.gamma, b) for b in backoffs], best, solver, margin)


def _minimisations(gp, solver, margin, refine):
    """Stage 1 of :func:`hinf_output_feedback`: ``[(_Minimum, plant it was solved on), ...]`` in
    :func:`_ranked`.

    The first solve in the given coordinates, then re-solves in the coordinates balanced by the last
    solution (:func:`_lmi_balanced`): one always, and another (up to :data:`MAX_REBALANCES` in all) while
    the last re-solve lowered γ by more than :data:`REBALANCE_TRIGGER` — its coordinates were balanced
    on a point far from the optimum, so the next are better (the MIT mixed-sensitivity example needs
    two re-solves; the random bench plants one).
    """
    first = _minimise_gamma(gp, solver, margin, max_iter=FIRST_MAX_ITER)
    solves = [(first, gp)]
    last = first
    for k in range(MAX_REBALANCES):
        balanced = _lmi_balanced(solves[-1][1], last.R, last.S)
        try:    # the later re-solves run where the first was far off: a looser cap
            current = _minimise_gamma(balanced, solver, margin, tolerances={},
                                      max_iter=BALANCED_MAX_ITER * (1 if k == 0 else 2))
        except (SolverError, InfeasibleError):
            break
        solves.append((current, balanced))
        if not current.gamma < last.gamma * (1.0 - REBALANCE_TRIGGER):
            break
        last = current
    if refine:
        try:     # a failed refinement leaves the solves before it
            solves.append((_minimise_gamma(balanced, solver, margin, tolerances={}, max_iter=BALANCED_MAX_ITER,
                                           bound=LOOSE_BOUND * first.bound / 10.0), balanced))
        except (SolverError, InfeasibleError):
            pass
    return _ranked(solves)


def _raw_stage(solves, offered, level, limit, solver):
    """Parrott completions from each minimiser's own ``(R, S)`` at ``γ_k(1 + δ)``, δ in :data:`RAW_BACKOFFS`,
    up to ``limit`` and not ``offered`` before, by increasing level (numpy only, no SDP)."""
    best = solves[0][0]
    for lvl, k, b in sorted((level(sol.gamma, b), k, b) for k, (sol, _) in enumerate(solves) for b in RAW_BACKOFFS):
        sol, plant = solves[k]
        if lvl > limit or (id(sol), b) in offered:
            continue
        offered.add((id(sol), b))
        if sol.gamma >= lvl:
            continue
        R = _coupled(sol.R, sol.S)
        for Ak, Bk, Ck, Dk, Xcl, worst in _rebuilt(plant, R, sol.S, lvl, solver, fallback=False):
            if worst < 1e-5:
                yield HinfLmiSolution(lvl, best.gamma, Ak, Bk, Ck, Dk,
                                      {"R": R, "S": sol.S, "X_cl": Xcl, "lmi_violation": worst}, sol.info)


def _coupled(R, S):
    """``R`` lifted by the least multiple of ``I`` that makes ``[[R, I], [I, S]] ≻ 0`` (``R ≻ S⁻¹``), if needed.

    At the optimum the coupling constraint is active (``I − RS`` singular) and a solver's point may
    violate it by round-off (measured: ``λmin(R − S⁻¹) = −1.5e-4`` with ``‖R‖ = 3.3e3`` on a
    random 12-state plant), so ``X_cl`` comes out indefinite and nothing can be rebuilt.  The lift
    ``τ = −λmin(R − S⁻¹) + 10⁻⁹‖R‖`` enters the dual LMI as ``τ·N_Rᵀ[[AAᵀ − I, AC₁ᵀ], [C₁Aᵀ,
    C₁C₁ᵀ]]N_R``, which the slack of a level ``γ(1 + δ)`` absorbs when τ is small; whether it did is
    decided on the closed loop.  ``R`` is returned unchanged when ``S`` is not positive definite.
    """
    try:
        L = np.linalg.cholesky(sym(S))
    except np.linalg.LinAlgError:
        return R
    S_inv = sym(sla.cho_solve((L, True), np.eye(len(S))))
    gap = float(np.min(np.linalg.eigvalsh(sym(R - S_inv))))
    if gap > 0:
        return R
    return R + (1e-9 * np.linalg.norm(R, 2) - gap) * np.eye(len(R))


def _fallback_candidates(tries, levels, trusted, solver, margin, *, raise_infeasible=False):
    """Controllers from certificate pairs re-solved at each level (:func:`_certificate_pairs`).

    ``trusted``: the most trusted :class:`_Minimum`, whose γ and solver report the candidates
    carry, or ``None`` at a prescribed level.
    """
    gamma_lmi, info = (levels[0], None) if trusted is None else (trusted.gamma, trusted.info)
    infeasible = None
    for level in levels:
        for plant, bound in tries:
            try:   # candidates are judged on their closed loop by the caller
                for R, S, fallback, pair_info in _certificate_pairs(plant, level, bound, solver, margin):
                    for Ak, Bk, Ck, Dk, Xcl, worst in _rebuilt(plant, R, S, level, solver, fallback):
                        if worst < 1e-5:
                            yield HinfLmiSolution(level, gamma_lmi, Ak, Bk, Ck, Dk,
                                                  {"R": R, "S": S, "X_cl": Xcl, "lmi_violation": worst},
                                                  info if info is not None else pair_info)
            except InfeasibleError as exc:
                infeasible = exc
    if raise_infeasible and infeasible is not None:
        raise infeasible


def _certificate_pairs(plant, level, bound, solver, margin):
    """``(R, S, fallback, SolverInfo or None)`` to rebuild a controller from at ``level``, cheapest first.

    The margin-maximising solution under ``R, S ⪯ bound·I`` (strictly feasible data, on
    which the Parrott completion is well conditioned), then the least-trace one with half
    its margin (a better-conditioned ``X_cl`` when the first fails).  ``InfeasibleError``
    propagates.
    """
    try:
        R, S, t_star, info = _centred_solution(plant, level, solver, margin, bound)
    except SolverError:
        return
    yield R, S, True, info
    try:
        R, S, info = _small_solution(plant, level, solver, margin, t_star)
        yield R, S, True, info
    except (SolverError, InfeasibleError):
        return


def _rebuilt(plant, R, S, level, solver, fallback):
    """:func:`reconstruct_controllers`, with a singular ``I − RS`` or a failed SDP giving no candidate."""
    try:
        yield from reconstruct_controllers(plant, R, S, level, solver, fallback=fallback)
    except (SolverError, InfeasibleError, np.linalg.LinAlgError):
        return


def _minimise_gamma(gp, solver, margin, tolerances=MINIMISATION_TOLERANCES, max_iter=None, bound=None):
    """The :class:`_Minimum` of the projection LMIs; clarabel's ``tolerances`` (``{}``: the library's), stopped
    after ``max_iter`` iterations if given."""
    g = cp.Variable()
    R, S, blocks, coupling = _solvability(gp, g, margin)
    constraints = [negdef(b, margin) for b in blocks] + [sym(coupling) >> 0]
    if bound is not None:
        constraints += [R << bound * np.eye(gp.nx), S << bound * np.eye(gp.nx)]
    options = None
    if (solver or "CLARABEL").upper() == "CLARABEL":
        options = dict(tolerances, **({} if max_iter is None else {"max_iter": max_iter}))
    info = solve(cp.Problem(cp.Minimize(g), constraints), solver=solver, margin=margin, options=options,
                 what="H∞ synthesis LMI (projection form)", accept_limit=max_iter is not None)
    violation = max([_relative_violation(b.value) for b in blocks] + [_relative_violation(-coupling.value)])
    accurate = not tolerances and info.status == cp.OPTIMAL      # converged at the library's tolerances
    return _Minimum(float(g.value), sym(R.value), sym(S.value), info, violation, accurate, not tolerances)


class _Minimum(NamedTuple):
    """A γ minimisation: its optimum, certificates, solver report, relative LMI violation, whether it
    converged at the library's (accurate) tolerances, and whether it ran at them."""

    gamma: float
    R: np.ndarray
    S: np.ndarray
    info: object
    violation: float
    accurate: bool
    library_tolerances: bool

    @property
    def bound(self) -> float:
        """Size bound on ``R, S`` for a centred re-solve: ten times this solve's certificates."""
        return 10.0 * max(np.linalg.norm(self.R, 2), np.linalg.norm(self.S, 2), 1.0)


def _relative_violation(M):
    """``λmax(M)/max(1, ‖M‖)`` (> 0: the constraint ``M ⪯ 0`` fails, relative to the matrix's size)."""
    M = sym(np.asarray(M, dtype=float))
    return float(np.max(np.linalg.eigvalsh(M)) / max(1.0, np.linalg.norm(M, 2)))


#: A solve whose LMIs hold to this relative violation certifies its γ (up to that tolerance).
TRUSTED_VIOLATION = 1e-7


def _ranked(solves):
    """The minimisations ``[(_Minimum, plant), ...]``, most trusted first: solutions that satisfy their LMIs
    to :data:`TRUSTED_VIOLATION` (relative), then the *confident* ones, smaller γ first.

    Confident are the solves that converged (``optimal``) at the library's tolerances, and those at
    the library's tolerances that did not converge but lower the γ of a converged one.  Otherwise the
    status is no guide: clarabel's ``optimal`` vs ``optimal_inaccurate`` misleads both ways (measured
    on NCF plants: an ``optimal_inaccurate`` solve 1e-7 from γ_o beside an ``optimal`` one 2 % above it,
    and the reverse; on the MIT mixed-sensitivity example an ``optimal_inaccurate`` re-solve 3.6e-5
    above the Riccati optimum after an ``optimal`` one 4.3e-4 above).  Only a solve at the loose
    :data:`MINIMISATION_TOLERANCES` was seen to satisfy its LMIs to 2e-9 at a γ *below* the optimum
    (1.9e-4 below, with large certificates, on the IFAC level-3 mixed-sensitivity plant, whose weight
    has a pole at z = 1 − 1e-6), so it ranks after every confident solve.
    """
    converged = [m.gamma for m, _ in solves if m.accurate]

    def key(item):
        m = item[0]
        confident = m.accurate or (m.library_tolerances and bool(converged) and m.gamma < min(converged))
        return (not m.violation <= TRUSTED_VIOLATION, not confident, m.gamma)
    return sorted(solves, key=key)


def _lmi_balanced(gp, R, S):
    """The plant in state coordinates where the solvability matrices ``R`` and ``S`` are equal and diagonal
    (:func:`balancing_similarity`; the plant as it is when no such coordinates are safe)."""
    similarity = balancing_similarity(R, S)
    return gp if similarity is None else similarity.apply(gp)


def balancing_similarity(R, S) -> StateSimilarity | None:
    """``x = T x̃`` that makes the solvability matrices ``R`` and ``S`` equal and diagonal, or ``None``.

    ``R`` transforms as ``T⁻¹RT⁻ᵀ`` and ``S`` as ``TᵀST``; with ``R = LLᵀ`` and
    ``LᵀSL = UΣ²Uᵀ``, ``T = LUΣ^{-1/2}`` makes both ``Σ``.  Near the optimum
    the first solve's ``R`` and ``S`` spread over several decades in opposite
    directions, which stalls the interior-point method (measured: γ 3e-5 too
    high on a random 5-state plant); the same SDP in balanced coordinates
    reaches the Riccati optimum to 1e-8.  ``None`` when ``R``, ``S`` are not finite or ``T``
    would have a condition number above 1e10.
    """
    if not (np.all(np.isfinite(R)) and np.all(np.isfinite(S))):
        return None
    w, V = np.linalg.eigh(R)
    floor = 1e-12 * max(np.max(w), 1e-300)
    L = V * np.sqrt(np.clip(w, floor, None))
    s2, U = np.linalg.eigh(sym(L.T @ S @ L))
    s2 = np.clip(s2, 1e-12 * max(np.max(s2), 1e-300), None)
    T = L @ U * s2[None, :] ** -0.25
    if not np.all(np.isfinite(T)) or np.linalg.cond(T) > 1e10:
        return None
    return StateSimilarity(T, np.linalg.inv(T))


def _fixed_level_cap(solver):
    """``solve`` keywords capping a fixed-level solve at :data:`FIXED_LEVEL_MAX_ITER` (clarabel only)."""
    if (solver or "CLARABEL").upper() != "CLARABEL":
        return {}
    return {"options": {"max_iter": FIXED_LEVEL_MAX_ITER}, "accept_limit": True}


def _small_solution(gp, gamma, solver, margin, t_star):
    """``(R, S, SolverInfo)`` of least trace with half the best margin ``t_star``: a better-conditioned ``X_cl``.

    Maximising the margin alone lets ``R`` and ``S`` grow along directions that do
    not limit it (measured: ``I − RS`` with singular values from 1e-3 to 3e10);
    the least-trace solution keeps them as small as the LMIs allow.
    """
    R, S, blocks, coupling = _solvability(gp, gamma, margin)
    n = gp.nx
    t = 0.5 * t_star
    constraints = [sym(b) << -t * np.eye(b.shape[0]) for b in blocks] + [sym(coupling) >> t * np.eye(2 * n)]
    info = solve(cp.Problem(cp.Minimize(cp.trace(R) + cp.trace(S)), constraints), solver=solver, margin=margin,
                 gamma=gamma, what=f"least-trace H∞ synthesis LMI at γ = {gamma:.10g}", **_fixed_level_cap(solver))
    return sym(R.value), sym(S.value), info


def _centred_solution(gp, gamma, solver, margin, bound):
    """``(R, S, t, SolverInfo)`` at fixed γ: the largest margin ``t`` with ``R, S ⪯ bound·I``, or ``InfeasibleError``.

    The bound keeps ``X_cl`` well conditioned: without it the margin is bought
    with ``‖R‖ → ∞`` and ``I − RS`` spreads over nine decades.
    """
    t = cp.Variable()
    R, S, blocks, coupling = _solvability(gp, gamma, margin)
    n = gp.nx
    constraints = [sym(b) << -t * np.eye(b.shape[0]) for b in blocks]
    constraints += [sym(coupling) >> t * np.eye(2 * n), R << bound * np.eye(n), S << bound * np.eye(n), t <= 1.0]
    info = solve(cp.Problem(cp.Maximize(t), constraints), solver=solver, margin=margin, gamma=gamma,
                 what=f"H∞ synthesis LMI at γ = {gamma:.10g}", **_fixed_level_cap(solver))
    if t.value is None or t.value <= 0:
        raise InfeasibleError(f"the H∞ synthesis LMIs are infeasible at γ = {gamma:.10g} (best margin {t.value})",
                              gamma=gamma, status="infeasible")
    return sym(R.value), sym(S.value), float(t.value), info


def hinf_state_feedback_lmi(A, B1, B2, C1, D11, D12, gamma: float | None = None, *, solver: str | None = None,
                            margin: float = 1e-9):
    """Static H∞ state feedback ``u = Kx`` by the LMI of the module docstring.

    Returns
    -------
    (K, gamma, certificates, solver_info)
        ``gamma`` is the level the LMI certifies (minimised if ``None``).
    """
    n, nw, nz, nu = A.shape[0], B1.shape[1], C1.shape[0], B2.shape[1]
    Q = cp.Variable((n, n), symmetric=True)
    Y = cp.Variable((nu, n))
    g = cp.Variable() if gamma is None else float(gamma)
    Z = np.zeros
    lmi = cp.bmat([
        [-Q, A @ Q + B2 @ Y, B1, Z((n, nz))],
        [(A @ Q + B2 @ Y).T, -Q, Z((n, nw)), (C1 @ Q + D12 @ Y).T],
        [B1.T, Z((nw, n)), -g * np.eye(nw), D11.T],
        [Z((nz, n)), C1 @ Q + D12 @ Y, D11, -g * np.eye(nz)],
    ])
    constraints = [negdef(lmi, margin), sym(Q) >> margin * np.eye(n)]
    objective = cp.Minimize(g) if gamma is None else cp.Minimize(cp.trace(Q))
    info = solve(cp.Problem(objective, constraints), solver=solver, margin=margin, gamma=gamma,
                 what="H∞ state-feedback LMI")
    Qv = sym(Q.value)
    K = np.linalg.solve(Qv.T, Y.value.T).T
    return K, (float(g.value) if gamma is None else float(gamma)), {"Q": Qv, "P": np.linalg.inv(Qv)}, info

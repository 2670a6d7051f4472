r"""LMI route for analysis: discrete bounded-real lemma, H2 norm, Lyapunov stability.

Bounded-real lemma (discrete)
-----------------------------
``A`` is stable and ``‖C (zI − A)⁻¹ B + D‖∞ < γ`` iff there is ``P ≻ 0`` with

.. math::

    \begin{bmatrix} AᵀPA − P & AᵀPB & Cᵀ \\ BᵀPA & BᵀPB − γI & Dᵀ \\ C & D & −γI \end{bmatrix} ≺ 0 .

(The usual form with ``γ²`` and ``Pᵀ = P/γ``, after a Schur complement on the
last block; it is linear in ``(P, γ)``, so minimising ``γ`` is one SDP.)

H2 norm (discrete)
------------------
With the controllability Gramian bounded from above,
``‖G‖₂² = min trace(W)`` subject to

.. math::

    \begin{bmatrix} P & AP & B \\ PAᵀ & P & 0 \\ Bᵀ & 0 & I \end{bmatrix} ≻ 0,\qquad
    \begin{bmatrix} W & CP & D \\ PCᵀ & P & 0 \\ Dᵀ & 0 & I \end{bmatrix} ≻ 0,

i.e. ``P ≻ APAᵀ + BBᵀ`` (so ``P ⪰`` the Gramian) and ``W ≻ CPCᵀ + DDᵀ``.

Conditioning
------------
Interior-point solvers lose accuracy when the certificate spans many
decades, which is what poles near the unit circle or badly scaled ``B``/``C``
cause.  Before solving, the outputs are divided by ``s = max σ̄(G(e^{jθ}))``
over a few frequencies (0, π, the pole angles), so the optimal γ is of order
one, and the system is put in square-root balanced form
(:func:`lmirobust._balance.balanced_realization`), so the Gramians - and the
certificates - are the Hankel singular values.  States with Hankel value below
``1e-12·σ₁`` are removed; their H∞ contribution ``2·Σσ_tail`` is *added* to the
reported bound, so the value stays an upper bound for the system as given.
Stability is decided from the eigenvalues of ``A`` (``|λ| < 1 − 1e-10``; the
LMIs are feasible exactly for stable systems).  The certificate is checked by
``eigvalsh`` before the value is returned; a solution that does not certify
its γ raises ``SolverError`` instead of being returned.

Lyapunov coordinates for the bounded-real LMI
---------------------------------------------
Balancing is not enough near the unit circle.  In balanced form a mode at radius ``ρ``
has certificate entries of unit size, so the decrease block ``AᵀPA − P`` of the LMI is
only about ``−2(1 − ρ)`` along it: the solver has to resolve a margin of ``1 − ρ``
relative to its data, and with ``ρ = 1 − 1e-6`` that is below what an interior-point
method reaches (clarabel refused 28 of 30 such plants).  The SDP is therefore posed in
the coordinates ``x = T x̃``, ``T = X^{1/2}``, where ``X`` solves the Stein equation
``X − AᵀXA = I`` (``X ≻ 0`` for stable ``A``; its eigenvalues grow like ``1/(1 − ρ²)``
along slow modes).  In them a certificate ``P̃ = TᵀPT`` is stretched by ``X`` along the
slow modes, and the same decrease ``Tᵀ(AᵀPA − P)T`` has the size of the stretched
certificate instead of ``1 − ρ`` (measured at ``ρ = 1 − 1e-4``: the smallest eigenvalue of
``AᵀPA − P`` relative to its largest went from 1e-4 to 3e-2–9e-2, and the LMI's own margin
at a level 0.1 % above the optimum from 1e-7 to 2e-5).  A similarity changes neither the
feasible set nor γ; the certificate returned is ``P̃`` with the realization it holds for.

Certified near the attained σ̄
------------------------------
The value returned must lie within :data:`HINF_BRACKET` above the largest σ̄ that a frequency sweep attains
(:func:`frequency_lower_bound`, independent of the SDP), and never below it.  When the γ-minimisation stops
short of that (several resonances of very different sharpness), the level ``σ̄(1 + δ)`` is known, and one
feasibility SDP there — minimise λ with ``BRL(P, σ̄(1 + δ)) ⪯ λI`` — finds a certificate
(:func:`_certified_near`).  Either way the value is what the returned ``P`` proves by ``eigvalsh``.
"""

from __future__ import annotations

from typing import NamedTuple

import cvxpy as cp
import numpy as np
import scipy.linalg as sla
import scipy.optimize

from .. import _validation as V
from .._frequency import balanced_matrices, max_sigma_over, not_stable, peak_candidates, sigma_max, sigma_max_batch
from .._balance import balanced_realization
from .._coordinates import StateSimilarity
from ..exceptions import SolverError
from ..results import NormResult
from ._core import ParametricProblem, negdef, posdef, solve

__all__ = ["hinf_norm_lmi", "h2_norm_lmi", "lyapunov_stability_lmi", "brl_matrix"]


def brl_matrix(A, B, C, D, P, gamma):
    """The bounded-real-lemma matrix (numpy or cvxpy operands), ≺ 0 iff the bound holds."""
    bmat = cp.bmat if isinstance(P, cp.Expression) else np.block
    m, p = B.shape[1], C.shape[0]
    return bmat([
        [A.T @ P @ A - P, A.T @ P @ B, C.T],
        [B.T @ P @ A, B.T @ P @ B - gamma * np.eye(m), D.T],
        [C, D, -gamma * np.eye(p)],
    ])


class _Prepared(NamedTuple):
    """The normalised problem of :func:`_prepare`."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    scale: float            # s: the LMIs are posed for G/s
    tail: float             # 2·Σσ of the removed states (of G/s)
    hsv: np.ndarray         # Hankel values of the kept states: both Gramians of (A, B, C) are diag(hsv)
    exact: tuple            # the system as given, states scaled by powers of 2 only (for σ̄)


def _prepare(ss, rtol: float = 1e-12) -> _Prepared | None:
    """The balanced realization of ``G/s`` (module docstring), or ``None`` if unstable."""
    A, B, C, D, _ = balanced_matrices(ss.A, ss.B, ss.C, ss.D)
    if not_stable(A):
        return None
    scale, _ = max_sigma_over(A, B, C, D, peak_candidates(A))
    scale = scale if scale > 0 else 1.0
    Ab, Bb, Cb, Db, hsv, tail = balanced_realization(A, B, C / scale, D / scale, rtol)
    return _Prepared(Ab, Bb, Cb, Db, scale, tail, hsv[:Ab.shape[0]], (A, B, C, D))


def _certified_level(A, B, C, D, P, gamma) -> float:
    """Smallest of ``γ·(1 + δ)``, δ ∈ {0, 1e-10, ..., 1e-6}, that the solver's ``P`` certifies."""
    if np.min(np.linalg.eigvalsh(P)) <= 0:
        raise SolverError("the bounded-real LMI solution has P not positive definite: the solver did not "
                          "converge; use hinf_norm(method='pencil')")
    for delta in (0.0, 1e-10, 1e-9, 1e-8, 1e-7, 1e-6):
        level = gamma * (1 + delta)
        if np.max(np.linalg.eigvalsh(sym_np(brl_matrix(A, B, C, D, P, level)))) <= 0:
            return level
    raise SolverError(f"the solver's bounded-real certificate does not prove γ = {gamma:.12g} (not even with a "
                      "1e-6 relative slack): the problem is too ill-conditioned for the SDP solver; use "
                      "hinf_norm(method='pencil')")


def sym_np(M):
    """Symmetric part of a numpy matrix."""
    return (M + M.T) / 2


def hinf_norm_lmi(sys, *, solver: str | None = None, margin: float = 0.0) -> NormResult:
    """H∞ norm by minimising γ in the discrete bounded-real LMI.

    Parameters
    ----------
    sys : system
        Discrete-time system.
    solver : str, optional
        cvxpy solver (default clarabel).
    margin : float
        Strictness margin of the LMIs on the normalised problem.  The default
        0 is deliberate: the infimum of γ is the same for the strict and the
        non-strict LMI, and a fixed margin biases γ by about
        ``margin/(1 − ρ(A)²)`` (5e-3 relative for the bilinear image of
        ``1/(s + 1e-6)``).  Strictness is established afterwards: the returned
        value is the smallest ``γ(1 + δ)``, ``δ ≤ 1e-6``, at which the solver's
        ``P`` makes the LMI negative semidefinite by ``eigvalsh``.

    Returns
    -------
    NormResult
        ``value`` = certified γ (``inf`` when the system is not stable);
        ``certificate = {"P", "realization", "truncation_bound", "gamma"}``: ``P``
        satisfies the bounded-real LMI for ``realization = (A, B, C, D)`` (the
        balanced form of the system) at ``γ − truncation_bound``.
        ``frequency`` is ``None``: the LMI does not locate the peak.

    Raises
    ------
    SolverError
        The solver failed, or its answer does not certify its γ.
    """
    ss = V.discrete_system(sys)
    prepared = _prepare(ss)
    if prepared is None:
        return NormResult(np.inf, None, "lmi", {"reason": "not stable: no bounded-real certificate exists"},
                          "hinf", ss)
    A, B, C, D, scale, tail = prepared[:6]
    n = A.shape[0]
    if n == 0:
        value = (float(np.linalg.norm(D, 2)) + tail) * scale
        return NormResult(value, None, "lmi", {"P": np.zeros((0, 0)), "realization": (A, B, C * scale, D * scale),
                                               "truncation_bound": tail * scale, "gamma": value}, "hinf", ss)
    lower, theta = frequency_lower_bound(*prepared.exact)
    found = _minimised(A, B, C, D, scale, tail, lower, solver, margin)
    if found is None:
        found = _certified_near(A, B, C, D, scale, tail, lower, solver)
    if found is None:
        rho = float(np.max(np.abs(np.linalg.eigvals(A))))
        raise SolverError(f"the bounded-real LMI certifies no γ within {HINF_BRACKET:.0e} of σ̄ = {lower:.10g} "
                          f"(θ = {theta:.6g}): the SDP did not reach its optimum (spectral radius {rho:.10g}); use "
                          "hinf_norm(method='pencil')")
    value, (A, B, C, D), P, info = found
    certificate = {"P": P * scale, "realization": (A, B, C * scale, D * scale),
                   "truncation_bound": tail * scale, "gamma": value, "lower": lower, "theta": theta}
    return NormResult(value, None, "lmi", certificate, "hinf", ss, info)


def _minimised(A, B, C, D, scale, tail, lower, solver, margin):
    """``(value, realization, P, info)`` of the γ-minimisation in Lyapunov coordinates, or None if it is not
    within :data:`HINF_BRACKET` of ``lower`` (or the solver fails on the realization and on its dual)."""
    A, B, C = lyapunov_coordinates(A).apply_abc(A, B, C)
    realization = (A, B, C, D)
    try:
        level, P, info = _minimise_brl(*realization, solver, margin)
    except SolverError:
        # The dual realization (Aᵀ, Cᵀ, Bᵀ, Dᵀ) has the same norm and an equivalent, differently rounded SDP;
        # with poles within 1e-5 of the circle the solver fails on one of a pair of realizations that
        # differ only in signs, so one retry on the dual is worth it.
        realization = (A.T, C.T, B.T, D.T)
        try:
            level, P, info = _minimise_brl(*realization, solver, margin)
        except SolverError:
            return None
    # Multiplying the LMI for G/s by s shows that s·P certifies ‖G_r‖ < s·level.
    value = _checked_value((level + tail) * scale, lower)
    return None if lower < value * (1 - HINF_BRACKET) else (value, realization, P, info)


def _certified_near(A, B, C, D, scale, tail, lower, solver):
    """``(value, realization, P, info)`` certified at ``σ̄·(1 + δ)`` by a feasibility SDP, or None.

    When the γ-minimisation stops short of the optimum (several resonances of very different sharpness: a
    minimisation 3e-2 above σ̄, measured), the level the frequency sweep attains is known; one SDP that minimises
    the largest eigenvalue of the bounded-real matrix at ``σ̄(1 + δ)`` then finds a certificate there, in the
    balanced realization or its dual (in Lyapunov coordinates this feasibility SDP stops at λ ≈ 0.1: the
    coordinates that condition the minimisation do not condition it, measured).
    """
    for realization in ((A, B, C, D), (A.T, C.T, B.T, D.T)):
        correction = _BrlCorrection(realization[0], realization[1], realization[2].shape[0], solver)
        for delta in (5e-7, 1e-6):
            level = lower * (1 + delta) / scale - tail
            try:
                P, info = _feasible_brl(*realization, level, solver)
                P, certified = _refined_certificate(*realization, P, level, correction)
            except SolverError:
                continue
            value = _checked_value((certified + tail) * scale, lower)
            if lower >= value * (1 - HINF_BRACKET):
                return value, realization, P, info
    return None


#: Correction SDPs of a fixed-level bounded-real certificate (:func:`_refined_certificate`).
BRL_REFINEMENTS = 2


def _refined_certificate(A, B, C, D, P, level, correction):
    """``(P, certified level)``: the solver's ``P`` at ``level``, corrected by up to :data:`BRL_REFINEMENTS` SDPs.

    Iterative refinement, as for the H2 bound (:class:`_Refinement`): with ``M₀ = BRL(P, level)`` and
    ``s = ‖M₀‖``, the bounded-real matrix of ``P + s·Δ`` is ``s·(M₀/s + L(Δ))`` with ``L`` the part linear in
    ``P`` (``[[AᵀΔA − Δ, AᵀΔB, 0], [BᵀΔA, BᵀΔB, 0], [0, 0, 0]]``), so minimising the largest eigenvalue of
    ``M₀/s + L(Δ)`` — data of unit size — applies the solver's relative accuracy to the correction, not to
    ``P``.  Near the circle the fixed-level SDP leaves ``λmax(M₀)`` at a few 1e-12 *above* 0 in the
    Lyapunov block, where raising γ does not help; one correction takes it below 0 (three resonances at
    1 − 5e-7: +2.4e-12 → −4.7e-13).  ``‖Δ‖ ≤ 10‖P‖/s`` keeps the correction a correction.  ``correction``:
    a :class:`_BrlCorrection` of ``(A, B)``, compiled once for every level and refinement.
    """
    for _ in range(BRL_REFINEMENTS):
        try:
            return P, _certified_level(A, B, C, D, P, level)
        except SolverError:
            pass
        M0 = sym_np(brl_matrix(A, B, C, D, P, level))
        s = float(np.linalg.norm(M0, 2))
        P = sym_np(P + s * correction.solve(M0 / s, 10 * np.linalg.norm(P, 2) / s))
    return P, _certified_level(A, B, C, D, P, level)


class _BrlCorrection:
    """The correction SDP of :func:`_refined_certificate` for ``(A, B)``, compiled once (``M₀/s`` and the bound on
    ``‖Δ‖`` are cvxpy Parameters, DPP)."""

    def __init__(self, A, B, p, solver):
        n, m = A.shape[0], B.shape[1]
        self.delta, lam = cp.Variable((n, n), symmetric=True), cp.Variable()
        self.residual = cp.Parameter((n + m + p, n + m + p), symmetric=True)
        self.bound = cp.Parameter(nonneg=True)
        linear = cp.bmat([[A.T @ self.delta @ A - self.delta, A.T @ self.delta @ B, np.zeros((n, p))],
                          [B.T @ self.delta @ A, B.T @ self.delta @ B, np.zeros((m, p))],
                          [np.zeros((p, n)), np.zeros((p, m)), np.zeros((p, p))]])
        M = self.residual + linear
        problem = cp.Problem(cp.Minimize(lam), [(M + M.T) / 2 << lam * np.eye(n + m + p),
                                                cp.norm(self.delta, 2) <= self.bound])
        self.problem = ParametricProblem(problem, {"residual": self.residual, "bound": self.bound}, solver=solver,
                                         margin=0.0, what="bounded-real certificate correction")

    def solve(self, residual, bound) -> np.ndarray:
        """The correction ``Δ`` for the scaled residual ``M₀/s`` with ``‖Δ‖ ≤ bound``."""
        self.problem.solve(residual=sym_np(residual), bound=float(bound), warm_start=False)
        return sym_np(self.delta.value)


def _feasible_brl(A, B, C, D, level, solver):
    """``(P, info)`` minimising λ with ``BRL(P, level) ⪯ λI``, ``P ⪰ 0``: a certificate at ``level`` when λ ≤ 0."""
    n = A.shape[0]
    P = cp.Variable((n, n), symmetric=True)
    lam = cp.Variable()
    M = brl_matrix(A, B, C, D, P, level)
    constraints = [(M + M.T) / 2 << lam * np.eye(M.shape[0]), P >> 0]
    info = solve(cp.Problem(cp.Minimize(lam), constraints), solver=solver, margin=0.0,
                 what="discrete bounded-real LMI at a fixed level")
    return sym_np(P.value), info


def _checked_value(value, lower):
    """``value`` unless it is below the attained σ̄: by rounding (``max``), or by a wrong certificate (error)."""
    if value < lower * (1 - CERTIFICATE_ROUNDING):
        raise SolverError(f"the bounded-real LMI 'certifies' γ = {value:.10g} below the attained σ̄ = {lower:.10g}: "
                          "the certificate is wrong (an ill-posed SDP); use hinf_norm(method='pencil')")
    # below σ̄ by less than the eigvalsh rounding of the check: the bound is σ̄ itself (attained, so exact)
    return max(value, lower)


def lyapunov_coordinates(A):
    """The state similarity ``T = X^{1/2}``, ``X − AᵀXA = I`` (module docstring), or the identity if it is ill-posed."""
    n = A.shape[0]
    try:
        X = sla.solve_discrete_lyapunov(A.T, np.eye(n))
        T = psd_sqrt(X)
        Ti = np.linalg.inv(T)
    except (np.linalg.LinAlgError, ValueError):
        return StateSimilarity(np.eye(n), np.eye(n))
    if not (np.all(np.isfinite(T)) and np.all(np.isfinite(Ti))) or np.linalg.cond(T) > 1e12:
        return StateSimilarity(np.eye(n), np.eye(n))
    return StateSimilarity(T, Ti)


def psd_sqrt(X) -> np.ndarray:
    """The symmetric square root of a symmetric positive definite ``X`` (eigendecomposition)."""
    w, V = np.linalg.eigh(sym_np(X))
    if w[0] <= 0:
        raise np.linalg.LinAlgError("not positive definite")
    return (V * np.sqrt(w)) @ V.T


#: A certified γ below the attained σ̄ by less than this (relative) is the rounding of the eigvalsh check of
#: the certificate (measured: 2e-9 at γ = 1e6 on the bilinear image of 1/(s + 1e-6)); the value returned is
#: then σ̄.  By more, the certificate is wrong and the value is refused.
CERTIFICATE_ROUNDING = 1e-7
#: The LMI's certified γ is returned only when σ̄ reaches it to within this (relative).
HINF_BRACKET = 2e-6


def frequency_lower_bound(A, B, C, D, points: int = 512) -> tuple[float, float]:
    """``(max σ̄(G(e^{jθ})), θ)`` over a grid, the pole angles, 0 and π, refined locally: a lower bound of ``‖G‖∞``.

    The largest few candidates are refined by bounded Brent searches (``scipy.optimize``)
    within one grid spacing, or within ``20·(1 − |λ|)`` of a lightly damped pole's angle.
    Independent of the LMI: it is the bound's other side.
    """
    lam = np.linalg.eigvals(A) if A.size else np.zeros(0)
    spacing = np.pi / points
    grid = np.concatenate([np.linspace(0.0, np.pi, points), np.abs(np.angle(lam))])
    widths = np.concatenate([np.full(points, spacing), np.clip(20.0 * (1.0 - np.abs(lam)), 1e-12, spacing)])
    values = sigma_max_batch(A, B, C, D, grid)
    best, best_theta = float(np.max(values)), float(grid[int(np.argmax(values))])
    for k in np.argsort(values)[::-1][:6]:
        lo, hi = max(grid[k] - widths[k], 0.0), min(grid[k] + widths[k], np.pi)
        found = scipy.optimize.minimize_scalar(lambda t: -sigma_max(A, B, C, D, t), bounds=(lo, hi),
                                               method="bounded", options={"xatol": 1e-15 + 1e-12 * widths[k]})
        if -found.fun > best:
            best, best_theta = float(-found.fun), float(found.x)
    return best, best_theta


def _minimise_brl(A, B, C, D, solver, margin):
    """``(certified level, P, solver info)`` of the bounded-real LMI's γ-minimisation."""
    n = A.shape[0]
    P = cp.Variable((n, n), symmetric=True)
    g = cp.Variable()
    constraints = [posdef(P, margin), negdef(brl_matrix(A, B, C, D, P, g), margin)]
    info = solve(cp.Problem(cp.Minimize(g), constraints), solver=solver, margin=margin,
                 what="discrete bounded-real LMI")
    return _certified_level(A, B, C, D, sym_np(P.value), float(g.value)), sym_np(P.value), info


def h2_norm_lmi(sys, *, solver: str | None = None, margin: float = 0.0) -> NormResult:
    """H2 norm by the Gramian-bound LMIs (module docstring).

    The LMIs are posed on the *input-normal* form of the balanced realization
    (``A ↦ Σ^{-1/2} A Σ^{1/2}``, ``B ↦ Σ^{-1/2} B``, ``C ↦ C Σ^{1/2}``), in which the
    controllability Gramian is ``I``: the optimal ``P`` is of unit size in every
    direction, where in balanced form it spans the decades of the Hankel values
    (2 % high with poles at ``1 − 1e-6`` in balanced form, measured).  The value is
    not the solver's ``trace W`` but the bound the solver's ``P`` proves:
    ``P_c = P + ε·X`` with ``ε = max(0, −λ_min(P − APAᵀ − BBᵀ))`` and ``X − AXAᵀ = I``
    satisfies ``P_c − A P_c Aᵀ − BBᵀ ⪰ 0``, so ``P_c ⪰ W_c`` and
    ``‖G‖₂² ≤ trace(C P_c Cᵀ + DDᵀ)`` — an upper bound whatever the solver's accuracy.

    Returns
    -------
    NormResult
        ``value = sqrt(trace(C P_c Cᵀ + DDᵀ))`` plus the bound ``sqrt(min(m, p))·2Σσ_tail``
        of the removed states; ``inf`` if not stable.
        ``certificate = {"P", "realization", "truncation_bound", "lower", "upper"}`` with
        ``P = P_c``: ``lower ≤ ‖G‖₂ ≤ upper = value`` (``lower`` a partial sum of the impulse response).

    Raises
    ------
    SolverError
        The solver failed, or the certified value is not within :data:`H2_BRACKET` of the lower bound
        ``sqrt(Σ_{k<N} ‖CA^kB‖² + ‖D‖²)`` (``N ≤ 2^``:data:`IMPULSE_DOUBLINGS`): near the circle the
        LMI is conditioned like ``1/(1 − ρ²)`` and the solver's accuracy is not enough.
    """
    ss = V.discrete_system(sys)
    prepared = _prepare(ss)
    if prepared is None:
        return NormResult(np.inf, None, "lmi", {"reason": "not stable: no Gramian bound exists"}, "h2", ss)
    A, B, C, D, scale, tail = prepared[:6]
    n, m, p = A.shape[0], B.shape[1], C.shape[0]
    tail_h2 = np.sqrt(min(m, p)) * tail
    if n == 0:
        value = (float(np.linalg.norm(D, "fro")) + tail_h2) * scale
        return NormResult(value, None, "lmi", {"P": np.zeros((0, 0)), "realization": (A, B, C * scale, D * scale),
                                               "truncation_bound": tail_h2 * scale}, "h2", ss)
    A, B, C = _input_normal(A, B, C, prepared.hsv)
    P = cp.Variable((n, n), symmetric=True)
    W = cp.Variable((p, p), symmetric=True)
    gramian = cp.bmat([[P, A @ P, B], [P @ A.T, P, np.zeros((n, m))], [B.T, np.zeros((m, n)), np.eye(m)]])
    output = cp.bmat([[W, C @ P, D], [P @ C.T, P, np.zeros((n, m))], [D.T, np.zeros((m, n)), np.eye(m)]])
    info = solve(cp.Problem(cp.Minimize(cp.trace(W)), [posdef(gramian, margin), posdef(output, margin)]),
                 solver=solver, margin=margin, what="discrete H2 LMI")
    Pc = _gramian_bound(A, B, sym_np(P.value))
    upper = float(np.sqrt(np.trace(C @ Pc @ C.T) + np.sum(D * D)))
    lower = _impulse_lower_bound(A, B, C, D, upper)
    refinement = None
    for _ in range(H2_REFINEMENTS):
        if lower >= upper * (1 - H2_BRACKET):
            break
        refinement = refinement or _Refinement(A, C, solver)
        Pc = refinement.bound(A, B, Pc)
        upper = min(upper, float(np.sqrt(np.trace(C @ Pc @ C.T) + np.sum(D * D))))
        lower = _impulse_lower_bound(A, B, C, D, upper)
    if lower < upper * (1 - H2_BRACKET):
        rho = float(np.max(np.abs(np.linalg.eigvals(A))))
        raise SolverError(f"the H2 LMI solution does not bound the Gramian to within {H2_BRACKET:.0e}: its certified "
                          f"bound {upper * scale:.10g} stays above the impulse-response lower bound "
                          f"{lower * scale:.10g} after {H2_REFINEMENTS} refinements: "
                          f"with poles at |z| = {rho:.10g} the Gramian-bound LMI is conditioned like "
                          f"1/(1 − ρ²) = {1 / (1 - rho**2):.3g}; use h2_norm(method='gramian')")
    value = (upper + tail_h2) * scale
    certificate = {"P": Pc, "realization": (A, B, C * scale, D * scale), "truncation_bound": tail_h2 * scale,
                   "lower": max(lower - tail_h2, 0.0) * scale, "upper": value}
    return NormResult(value, None, "lmi", certificate, "h2", ss, info)


#: The H2 LMI value is returned only when it is within this (relative) of a proven lower bound.
H2_BRACKET = 1e-6

#: Refinement SDPs for the correction of the Gramian bound (:class:`_Refinement`).
H2_REFINEMENTS = 4


class _Refinement:
    """The correction SDP of the Gramian bound, compiled once and re-solved for each residual.

    Iterative refinement: with ``P = Pc + s·Δ`` for a certified ``Pc`` (``R = Pc − A Pc Aᵀ − BBᵀ
    ⪰ 0``) and ``s = ‖R‖``, the H2 LMI becomes ``min trace(CΔCᵀ)`` subject to
    ``Δ − AΔAᵀ + R/s ⪰ 0`` — data of unit size again, whose optimum ``Δ = (W_c − Pc)/s`` is
    small.  The solver's relative accuracy ``tol·κ`` (``κ ~ 1/(1 − ρ²)``) now applies to the
    *correction*, so each step divides the error of the bound by about ``1/(tol·κ)``: near
    the circle one SDP of the Gramian-bound LMI leaves 1e-4 (margin 1e-4, measured), the
    refinement brings it to the 1e-6 bracket.  ``R/s`` is a cvxpy Parameter (DPP).
    """

    def __init__(self, A, C, solver):
        n = A.shape[0]
        self.delta = cp.Variable((n, n), symmetric=True)
        self.residual = cp.Parameter((n, n), symmetric=True)
        constraint = self.delta - A @ self.delta @ A.T + self.residual
        problem = cp.Problem(cp.Minimize(cp.trace(C @ self.delta @ C.T)), [(constraint + constraint.T) / 2 >> 0])
        self.problem = ParametricProblem(problem, {"residual": self.residual}, solver=solver, margin=0.0,
                                         what="H2 LMI refinement")

    def bound(self, A, B, Pc) -> np.ndarray:
        """The refined certified bound (shifted to bound the Gramian exactly, :func:`_gramian_bound`)."""
        R = sym_np(Pc - A @ Pc @ A.T - B @ B.T)
        s = float(np.linalg.norm(R, 2))
        if s == 0.0:
            return Pc
        self.problem.solve(residual=R / s, warm_start=False)
        return _gramian_bound(A, B, Pc + s * sym_np(self.delta.value))


#: The impulse response is summed over at most 2**IMPULSE_DOUBLINGS steps for the H2 lower bound.
IMPULSE_DOUBLINGS = 40


def _impulse_lower_bound(A, B, C, D, upper: float) -> float:
    """``sqrt(Σ_{k<N} ‖C A^k B‖_F² + ‖D‖_F²)``, ``N = 2^j``: a lower bound of ``‖G‖₂`` (a partial sum of its definition).

    The partial sums double: with ``Q_N = Σ_{k<N} A^kᵀCᵀCA^k``, ``Q_{2N} = Q_N + A^Nᵀ Q_N A^N`` and
    ``A^{2N} = A^N·A^N`` (every term a sum of positive semidefinite matrices: nothing cancels).  It
    stops when within :data:`H2_BRACKET` of ``upper`` or after 2**:data:`IMPULSE_DOUBLINGS` steps; the
    result is reduced by 1e-12 relative for the rounding of the sums.  (The same doubling solves the
    Stein equation in the limit — squared Smith — but here only a finite, certified sum is used.)
    """
    Q, P = C.T @ C, A.copy()
    target = (upper * (1 - H2_BRACKET)) ** 2
    for _ in range(IMPULSE_DOUBLINGS):
        total = float(np.trace(B.T @ Q @ B)) + float(np.sum(D * D))
        if total >= target or not np.any(P):
            break
        Q = Q + P.T @ Q @ P
        Q = (Q + Q.T) / 2
        P = P @ P
    return float(np.sqrt(max(total, 0.0))) * (1 - 1e-12)


def _input_normal(A, B, C, hsv):
    """Input-normal form of a balanced realization with Hankel values ``hsv`` (controllability Gramian ``I``)."""
    h = np.sqrt(np.clip(hsv, np.finfo(float).tiny, None))
    return A * (1.0 / h)[:, None] * h[None, :], B / h[:, None], C * h[None, :]


def _gramian_bound(A, B, P) -> np.ndarray:
    """``P`` shifted so that it bounds the Gramian: ``P_c − A P_cAᵀ − BBᵀ ⪰ 0``.

    With the residual ``R = P − APAᵀ − BBᵀ = R₊ − R₋`` (its positive and negative parts), ``E`` with
    ``E − AEAᵀ = R₋`` gives ``(P + E) − A(P + E)Aᵀ − BBᵀ = R₊ ⪰ 0``: the shift fills exactly the directions
    the solver's point violates.  The isotropic shift ``ε·X`` (``X − AXAᵀ = I``, ``ε = ‖R₋‖``) of
    earlier versions spreads ``ε`` over every direction at the gain ``‖X‖ ~ 1/(1 − ρ²)``, which near
    the circle buried the refinement's progress (measured: three resonances at 1 − 1.1e-6, the bound
    stuck 4.9e-4 above the norm).  ``E`` comes from a Stein solve, whose rounding is covered by the
    factor 1.01 and checked; if the check fails the isotropic shift is used.
    """
    R = sym_np(P - A @ P @ A.T - B @ B.T)
    w, V = np.linalg.eigh(R)
    if w[0] >= 0.0:
        return P
    negative = sym_np((V * np.clip(-w, 0.0, None)) @ V.T)
    shifted = P + 1.01 * sym_np(sla.solve_discrete_lyapunov(A, negative))
    if np.min(np.linalg.eigvalsh(sym_np(shifted - A @ shifted @ A.T - B @ B.T))) >= 0.0:
        return shifted
    X = sym_np(sla.solve_discrete_lyapunov(A, np.eye(A.shape[0])))
    return P + 1.01 * float(-w[0]) * X


def lyapunov_stability_lmi(A, *, solver: str | None = None, margin: float = 1e-7):
    """A Lyapunov certificate ``P ⪰ I`` with ``AᵀPA − P ⪯ −margin·I``, or ``InfeasibleError``.

    ``A`` is Schur stable iff such a ``P`` exists.

    Returns
    -------
    ndarray
        The certificate ``P``.

    Raises
    ------
    InfeasibleError
        No certificate: ``A`` is not Schur stable.
    """
    A = V.real_matrix(A, "A", square=True)
    n = A.shape[0]
    P = cp.Variable((n, n), symmetric=True)
    problem = cp.Problem(cp.Minimize(cp.trace(P)), [P >> np.eye(n), negdef(A.T @ P @ A - P, margin)])
    solve(problem, solver=solver, margin=margin, what="Lyapunov stability LMI")
    return P.value

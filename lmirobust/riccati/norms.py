r"""Closed-form route for system norms: symplectic pencil (H∞) and Lyapunov Gramians (H2).

H∞ norm by the discrete symplectic pencil
-----------------------------------------
For ``G(z) = C (zI − A)⁻¹ B + D`` and ``γ > 0``, ``γ`` is a singular value of
``G(e^{jθ})`` exactly when ``z = e^{jθ}`` is a generalized eigenvalue of the
pencil ``M − zN`` below.  Derivation: ``G u = γ v`` and ``G~ v = γ u`` with
``G~(z) = Bᵀ(z⁻¹I − Aᵀ)⁻¹Cᵀ + Dᵀ`` (``= G(z)*`` on the unit circle).  Put
``x = (zI − A)⁻¹B u`` and ``q = (z⁻¹I − Aᵀ)⁻¹Cᵀ v``, i.e.

.. math::

    z x = A x + B u, \quad q = z (Aᵀ q + Cᵀ v), \quad
    C x + D u − γ v = 0, \quad Bᵀ q + Dᵀ v − γ u = 0,

which is ``(M − zN) ξ = 0`` for ``ξ = [x; q; u; v]`` with

.. math::

    M = \begin{bmatrix} A & 0 & B & 0\\ 0 & I & 0 & 0\\ C & 0 & D & −γI\\
        0 & Bᵀ & −γI & Dᵀ \end{bmatrix},\qquad
    N = \begin{bmatrix} I & 0 & 0 & 0\\ 0 & Aᵀ & 0 & Cᵀ\\ 0&0&0&0\\ 0&0&0&0\end{bmatrix}.

This *extended* pencil (size ``2n + m + p``) needs no inverse of
``γ²I − DᵀD`` and no inverse of ``A``, so ``D ≠ 0`` and poles at ``z = 0``
(singular ``A``, infinite eigenvalues of the pencil) need no special case.

The peak is found by the Bruinsma–Steinbuch iteration transposed to the unit
circle (as in SLICOT AB13DD): start from the largest ``σ̄(G(e^{jθ}))`` over
``θ ∈ {0, π}`` and the pole angles; at ``γ = (1 + 2·tol)·γ_lb`` take the
unit-circle eigenvalues ``e^{jθ_i}`` of the pencil; ``σ̄`` exceeds ``γ`` between
consecutive crossings, so the midpoints give a better lower bound.  The
iteration converges quadratically and stops when the pencil has no eigenvalue
on the unit circle, which proves ``γ_lb ≤ ‖G‖∞ ≤ (1 + 2·tol)·γ_lb``.

A system whose state matrix has an eigenvalue on or outside the unit circle
(``|λ| ≥ 1 − 1e-10``, see :func:`lmirobust._frequency.not_stable`) has an infinite
H∞ norm (its realization is not stable); such systems return
``inf``.  (MATLAB's ``norm(sys, inf)`` returns the L∞ norm of an unstable
system instead.)

H2 norm by the observability Gramian
------------------------------------
``‖G‖₂² = Σ_k ‖G_k‖_F² = trace(Bᵀ W_o B + DᵀD)`` with ``AᵀW_oA − W_o + CᵀC = 0``
(the impulse response of a discrete system includes ``G_0 = D``).
"""

from __future__ import annotations

import warnings

import numpy as np
import scipy.linalg as sla

from .. import _validation as V
from .._balance import balanced_realization
from .._frequency import balanced_matrices, max_sigma_over, not_stable, peak_candidates, sigma_max
from ..exceptions import IterationLimitError, LmiRobustWarning
from ..results import NormResult

__all__ = ["hinf_norm_pencil", "hinf_bracket", "hinf_norm_below", "h2_norm_gramian", "pencil_eigenvalues", "circle_angles",
           "unit_circle_crossings", "UNIT_CIRCLE_TOL", "SUSPECT_TOL"]

#: An eigenvalue λ of the pencil counts as on the unit circle when ||λ| − 1| < this.
UNIT_CIRCLE_TOL = 1e-6


#: Eigenvalues this close to the circle (``||λ| − 1| <``) are checked by σ̄ before a level is accepted: an
#: ill-conditioned pencil moves a true crossing off the circle by more than :data:`UNIT_CIRCLE_TOL`.
SUSPECT_TOL = 1e-2


def pencil_eigenvalues(A, B, C, D, gamma: float) -> np.ndarray:
    """Finite generalized eigenvalues of the extended symplectic pencil of ``G/γ`` (module docstring)."""
    n, m, p = A.shape[0], B.shape[1], C.shape[0]
    Cg, Dg = C / gamma, D / gamma
    In, Im, Ip = np.eye(n), np.eye(m), np.eye(p)
    Z = np.zeros
    M = np.block([
        [A, Z((n, n)), B, Z((n, p))],
        [Z((n, n)), In, Z((n, m)), Z((n, p))],
        [Cg, Z((p, n)), Dg, -Ip],
        [Z((m, n)), B.T, -Im, Dg.T],
    ])
    N = np.block([
        [In, Z((n, n)), Z((n, m)), Z((n, p))],
        [Z((n, n)), A.T, Z((n, m)), Cg.T],
        [Z((p + m, 2 * n + m + p))],
    ])
    alpha, beta = sla.eig(M, N, right=False, homogeneous_eigvals=True)
    finite = np.abs(beta) > 1e-12 * np.abs(alpha)
    return alpha[finite] / beta[finite]


def circle_angles(lam, uc_tol: float = UNIT_CIRCLE_TOL) -> np.ndarray:
    """Angles θ ∈ [0, π] (sorted, unique) of the eigenvalues ``lam`` with ``||λ| − 1| < uc_tol``."""
    on_circle = lam[np.abs(np.abs(lam) - 1.0) < uc_tol]
    return np.unique(np.round(np.abs(np.angle(on_circle)), 14))


def unit_circle_crossings(A, B, C, D, gamma: float, uc_tol: float = UNIT_CIRCLE_TOL) -> np.ndarray:
    """Angles θ ∈ [0, π] (sorted) at which ``γ`` is a singular value of ``G(e^{jθ})``.

    Computed from the QZ eigenvalues of the extended symplectic pencil of the
    module docstring, built for ``G/γ`` (so the pencil's entries are of unit size).
    """
    return circle_angles(pencil_eigenvalues(A, B, C, D, gamma), uc_tol)


def hinf_norm_below(A, B, C, D, gamma: float) -> bool:
    """``‖G‖∞ ≤ γ`` for a discrete ``(A, B, C, D)``: one pencil test instead of the norm itself.

    True when ``A`` is stable, ``σ̄(G(1)) < γ`` and ``γ`` is a singular value of
    ``G(e^{jθ})`` at no θ (no unit-circle eigenvalue of the pencil at ``γ``): by continuity
    ``σ̄(G(e^{jθ}))`` then stays below ``γ`` on the whole circle.  Eigenvalues within
    :data:`UNIT_CIRCLE_TOL` of the circle are candidate crossings, a superset of the true
    ones; σ̄ at the midpoints between candidates then decides.  The γ-iteration uses it to
    accept a level at the cost of one QZ (the norm takes several).
    """
    A, B, C, D = (np.asarray(M, dtype=float) for M in (A, B, C, D))
    if not_stable(A):
        return False
    A, B, C, D, _ = balanced_matrices(A, B, C, D)
    if not sigma_max(A, B, C, D, 0.0) < gamma:
        return False
    if A.shape[0] == 0:
        return True
    lam = pencil_eigenvalues(A, B, C, D, gamma)
    crossings = circle_angles(lam)
    if crossings.size == 0:
        return max_sigma_over(A, B, C, D, circle_angles(lam, SUSPECT_TOL))[0] < gamma
    # Candidates include eigenvalues that are near the circle only because a lightly damped pole is
    # (a weight pole at 1 − 1e-7, measured): between consecutive candidates σ̄ − γ keeps its sign, so
    # the midpoints decide.
    points = np.unique(np.concatenate([crossings, [0.0, np.pi]]))
    return max_sigma_over(A, B, C, D, 0.5 * (points[:-1] + points[1:]))[0] < gamma


def hinf_norm_pencil(sys, tol: float = 1e-9, max_iter: int = 60) -> NormResult:
    """H∞ norm of a discrete system by the symplectic-pencil iteration.

    The pencil is built on a *balanced* realization: the states are first scaled by
    :func:`lmirobust._frequency.system_balance` and then, when the coordinates are still
    ill-conditioned (:func:`_needs_gramian_balancing`), Gramian-balanced by the square-root
    method with Hammarling factors (:func:`lmirobust._balance.balanced_realization`), so the
    value does not depend on the state coordinates the system was given in (tested under
    similarities of condition number 1e8 and ``B → kB, C → C/k``).  States with Hankel value
    below ``1e-13·σ₁`` are removed; their bound ``2·Σσ_tail`` widens the bracket.

    Parameters
    ----------
    sys : system
        Discrete-time system (see :func:`lmirobust.as_discrete`).
    tol : float
        Relative accuracy, ``0 < tol < 0.01``: ``value ≤ ‖G‖∞ ≤ (1 + 2·tol)·value``.
    max_iter : int
        Iteration bound (the iteration converges quadratically; a handful of
        steps is typical).

    Returns
    -------
    NormResult
        ``value`` (``inf`` when unstable) is ``σ̄`` of the given realization at
        ``frequency`` (rad/s); ``certificate = {"lower", "upper", "iterations", "theta",
        "truncation_bound"}`` is a certified bracket ``lower ≤ ‖G‖∞ ≤ upper``: ``upper`` is a
        level at which the pencil has no unit-circle eigenvalue and σ̄ stays below it at
        every eigenvalue within :data:`SUSPECT_TOL` of the circle, plus the truncation bound.

    Raises
    ------
    IterationLimitError
        ``max_iter`` reached before the tolerance (the message gives the bounds reached).
    """
    ss = V.discrete_system(sys)
    tol = V.tolerance(tol, "tol")
    max_iter = V.count(max_iter, "max_iter")
    dt = V.sample_time(ss)
    A, B, C, D = (np.asarray(M, dtype=float) for M in (ss.A, ss.B, ss.C, ss.D))
    if not_stable(A):
        return NormResult(np.inf, None, "pencil", {"reason": "unstable"}, "hinf", ss)
    value, theta, upper, iterations, tail = hinf_bracket(A, B, C, D, tol=tol, max_iter=max_iter)
    certificate = {"lower": value, "upper": upper, "iterations": iterations, "theta": theta,
                   "truncation_bound": tail}
    return NormResult(value, theta / dt, "pencil", certificate, "hinf", ss)


def hinf_bracket(A, B, C, D, *, tol: float = 1e-9, max_iter: int = 60):
    """``(value, θ, upper, iterations, tail)`` for a stable ``(A, B, C, D)``.

    ``value = σ̄(G(e^{jθ}))`` is attained (evaluated on the given realization), so
    ``value ≤ ‖G‖∞ ≤ upper``; ``upper`` includes ``tail``, the bound ``2·Σσ`` of the states
    the pencil's balancing removed.
    """
    exact = balanced_matrices(A, B, C, D)[:4]
    tail = 0.0
    if not (np.any(B) and np.any(C)):   # G = D: no state is both reachable and observable
        pencil = (np.zeros((0, 0)), np.zeros((0, B.shape[1])), np.zeros((C.shape[0], 0)), D)
    elif _needs_gramian_balancing(*exact):
        *pencil, _, tail = balanced_realization(*exact, rtol=1e-13)
    else:
        pencil = exact
    if pencil[0].shape[0] == 0:
        value = float(np.linalg.norm(D, 2))
        return value, 0.0, value + tail, 0, tail
    value, theta, upper, iterations = _peak(exact, pencil, tol, max_iter)
    return value, theta, upper + tail, iterations, tail


#: Gramian balancing is used when ‖A‖ or ‖B‖‖C‖/σ̄(G − D) exceeds this (ill-conditioned state coordinates).
CONDITION_LIMIT = 1e3


def _needs_gramian_balancing(A, B, C, D) -> bool:
    """Whether the (power-of-2 scaled) realization is ill-conditioned enough to need Gramian balancing.

    In balanced coordinates ``‖A‖ ≤ 1`` and ``‖B‖‖C‖`` is of the size of the Hankel values,
    which ``σ̄(G − D)`` at the pole angles, 0 and π bounds from below up to a modest factor.  A
    realization far from that — a similarity of condition κ makes both grow like κ — gets the
    Gramian balancing (two Hammarling sweeps, which dominate the cost of a small system:
    2× the whole norm at n = 32, measured); the certified acceptance test of :func:`_peak`
    guards the rest either way.
    """
    if np.linalg.norm(A, 2) > CONDITION_LIMIT:
        return True
    dynamic = max_sigma_over(A, B, C, np.zeros_like(D), peak_candidates(A))[0]
    return np.linalg.norm(B, 2) * np.linalg.norm(C, 2) > CONDITION_LIMIT * max(dynamic, np.finfo(float).tiny)


def _peak(exact, pencil, tol: float, max_iter: int):
    """``(lower, θ, upper, iterations)``: the Bruinsma–Steinbuch iteration of the module docstring.

    ``exact`` is the given realization up to a power-of-2 state scaling (its σ̄ is the
    transfer function's, to rounding); ``pencil`` its Gramian-balanced truncation, whose
    pencil is well conditioned.  ``lower = σ̄(G(e^{jθ}))`` is evaluated on ``exact`` and
    attained; ``upper = (1 + 2·tol)·lower`` is accepted only when the pencil at that level
    has no unit-circle eigenvalue *and* σ̄ stays below it at the angles of all eigenvalues
    within :data:`SUSPECT_TOL` of the circle (an ill-conditioned pencil moves true crossings
    off the circle by more than :data:`UNIT_CIRCLE_TOL`).  σ̄ is never evaluated on the
    balanced realization: its ``T⁻¹AT`` is rounded, which moves a pole at ``1 − 1e-7`` by
    an ulp and the DC gain by 1e-9 relative (measured on a Tustin near-integrator).
    """
    A, B, C, D = exact
    lower, theta = max_sigma_over(A, B, C, D, peak_candidates(A))
    # Absolute resolution of the data: a system whose σ̄ vanishes at every candidate (an exactly
    # cancelled error system) is tested at this level instead of at 0.
    floor = 1e-14 * (np.linalg.norm(pencil[1], 2) * np.linalg.norm(pencil[2], 2) + np.linalg.norm(D, 2))
    for iteration in range(1, max_iter + 1):
        level = max((1.0 + 2.0 * tol) * lower, floor)
        lam = pencil_eigenvalues(*pencil, level)
        crossings = circle_angles(lam)
        if crossings.size == 0:
            best, best_theta = max_sigma_over(A, B, C, D, circle_angles(lam, SUSPECT_TOL))
            if best <= level:
                return lower, theta, level, iteration
            lower, theta = best, best_theta
            continue
        points = np.unique(np.concatenate([crossings, [0.0, np.pi]]))
        best, best_theta = max_sigma_over(A, B, C, D, 0.5 * (points[:-1] + points[1:]))
        if best <= lower:
            # Crossings that no midpoint confirms are near-tangencies just above a sharp peak
            # (|λ| − 1 ~ sqrt(2·tol/curvature)): the peak is found; prove an upper level.
            return lower, theta, _proven_upper_level(exact, pencil, lower, tol), iteration
        lower, theta = best, best_theta
    raise IterationLimitError(f"H∞ pencil iteration reached max_iter={max_iter} with lower bound {lower:.12g}; "
                              "raise max_iter or tol")


def _proven_upper_level(exact, pencil, lower: float, tol: float) -> float:
    """Smallest level ``(1 + 2·tol·10^k)·lower``, k = 0..7, with no confirmed unit-circle crossing.

    A crossing at ``level`` means ``σ̄(G(e^{jθ})) ≥ level`` there; a candidate θ
    where ``σ̄ < (lower + level)/2`` is an eigenvalue within the unit-circle
    tolerance only because a lightly damped pole lies that close, not a
    crossing, and is discarded.
    """
    for k in range(0, 8):
        level = (1.0 + 2.0 * tol * 10.0**k) * lower
        half = 0.5 * (lower + level)
        if not any(sigma_max(*exact, t) >= half for t in unit_circle_crossings(*pencil, level)):
            return level
    warnings.warn(f"the pencil still has unit-circle eigenvalues at {level:.12g}; the H∞ value {lower:.12g} is "
                  "a lower bound attained at the reported frequency", LmiRobustWarning, stacklevel=3)
    return np.inf


def h2_norm_gramian(sys) -> NormResult:
    """H2 norm of a discrete system from its observability Gramian.

    ``‖G‖₂ = sqrt(trace(BᵀW_oB + DᵀD)) = sqrt(‖RB‖_F² + ‖D‖_F²)`` with ``W_o = RᵀR``,
    ``AᵀW_oA − W_o + CᵀC = 0``, the Cholesky factor by Hammarling's method
    (:func:`lmirobust.gramians.stein_cholesky`).  ``scipy.linalg.solve_discrete_lyapunov`` (Kronecker
    solve below 10 states) lost 1.3e-5 of the norm of a 6-state loop in state coordinates of condition
    1e3, enough to fail the verification of a correct H2 controller; the factor keeps 4e-12.
    The equation is solved on the realization scaled by :func:`balanced_matrices` (an exact
    power-of-2 diagonal similarity): the Schur form's backward error ``eps·‖A‖`` is otherwise
    amplified by the state scaling.  Unbalanced, a pole at ``|λ| = 0.999`` in coordinates
    ``Q·diag(2^k)`` of condition 2.6e5 lost 1.2e-6 of the norm (against a 50-digit Kronecker solve,
    which gives the same norm to 2e-13 in both coordinates), and 300 random draws of condition up to
    1e8 lost up to 6.7 %; balanced, the worst of the same draws is 1.6e-12 (tests/test_invariance.py).
    ``inf`` for an unstable system.

    Returns
    -------
    NormResult
        ``certificate = {"Wo": W_o}``.
    """
    ss = V.discrete_system(sys)
    A, B, C, D = (np.asarray(M, dtype=float) for M in (ss.A, ss.B, ss.C, ss.D))
    if not_stable(A):
        return NormResult(np.inf, None, "gramian", {"reason": "unstable"}, "h2", ss)
    if A.shape[0] == 0:
        return NormResult(float(np.linalg.norm(D, "fro")), None, "gramian", {"Wo": np.zeros((0, 0))}, "h2", ss)
    from ..gramians import stein_cholesky

    Ab, Bb, Cb, _, t = balanced_matrices(A, B, C, D)
    R = stein_cholesky(Ab, Cb)
    Wo = (R.T @ R) / np.outer(t, t)           # back to the given coordinates: W_o = T⁻ᵀ W_b T⁻¹, T = diag(t)
    RB = R @ Bb
    value = float(np.sqrt(np.sum(RB * RB) + np.sum(D * D)))
    return NormResult(value, None, "gramian", {"Wo": Wo}, "h2", ss)

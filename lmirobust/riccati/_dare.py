"""Stabilizing solutions of discrete algebraic Riccati equations, with their checks.

All DAREs of the closed-form route have the form

.. math::

    X = AᵀXA + Q − (AᵀXB + S)(R + BᵀXB)⁻¹(BᵀXA + Sᵀ),

with ``R`` possibly indefinite (the H∞ equations put ``−γ²I`` in it).  They are
solved by ``scipy.linalg.solve_discrete_are`` (extended symplectic pencil and
ordered QZ; it accepts an indefinite ``R``), and the outcome is checked here:
the gain ``F = −(R + BᵀXB)⁻¹(BᵀXA + Sᵀ)`` must make ``A + BF`` Schur stable
and the relative residual must be small.  A failure is returned as a reason,
not raised, because the γ-iteration probes infeasible levels on purpose.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

__all__ = ["DareSolution", "solve_dare", "sym", "sqrtm_psd"]


@dataclass(frozen=True)
class DareSolution:
    """A checked DARE solution.

    Attributes
    ----------
    X : ndarray or None
        The stabilizing solution (None if there is none).
    F : ndarray or None
        ``−(R + BᵀXB)⁻¹(BᵀXA + Sᵀ)``.
    Delta : ndarray or None
        ``R + BᵀXB``.
    residual : float
        Relative residual of the equation.
    closed_loop_radius : float
        Spectral radius of ``A + BF``.
    reason : str or None
        Why there is no solution (None when ``ok``).
    """

    X: np.ndarray | None
    F: np.ndarray | None
    Delta: np.ndarray | None
    residual: float
    closed_loop_radius: float
    reason: str | None = None

    @property
    def ok(self) -> bool:
        return self.reason is None


def sym(M):
    """Symmetric part of a matrix."""
    return (M + M.T) / 2


def sqrtm_psd(M) -> np.ndarray:
    """Symmetric square root of a symmetric positive definite matrix (eigendecomposition)."""
    w, U = np.linalg.eigh(sym(M))
    return (U * np.sqrt(np.clip(w, 0.0, None))) @ U.T


def _in_balanced_coordinates(A, B, Q, R, S):
    """The QZ solution in the balanced coordinates of ``(A, B, Q^{1/2})``, mapped back; ``None`` if not possible.

    The ordered QZ of :func:`scipy.linalg.solve_discrete_are` can fail to reorder ("too far from
    generalized Schur form") in coordinates of large condition number although the equation is well
    posed: measured on the shaped glass-tube plant of measure 3, Type 2 (double near-integrators,
    17 states), in coordinates of condition 2⁸ and 2¹² — it solves in the plant's own.  For a stable
    ``A`` the square-root balancing of ``(A, B, Q^{1/2})`` (:func:`lmirobust._balance.balancing_transform`)
    gives coordinates that do not depend on the ones given; with ``x = T x̃`` the equation has data
    ``T⁻¹AT, T⁻¹B, TᵀQT, R, TᵀS`` and solution ``X̃ = TᵀXT``.  The caller refines and checks ``X`` in the
    original coordinates, so the detour cannot pass a wrong solution.
    """
    from .._balance import balancing_transform, psd_factor

    n = A.shape[0]
    if n == 0 or np.max(np.abs(np.linalg.eigvals(A))) >= 1.0:
        return None
    try:
        T, Ti, _ = balancing_transform(A, B, psd_factor(Q).T, rtol=0.0)
        if T.shape[1] < n:
            return None
        Xt = sla.solve_discrete_are(Ti @ A @ T, Ti @ B, sym(T.T @ Q @ T), sym(R), s=T.T @ S)
    except (np.linalg.LinAlgError, ValueError):
        return None
    return sym(Ti.T @ Xt @ Ti)


def _gain_and_residual(A, B, Q, R, S, X):
    Delta = sym(R + B.T @ X @ B)
    L = B.T @ X @ A + S.T
    try:
        F = -np.linalg.solve(Delta, L)
    except np.linalg.LinAlgError:
        return Delta, None, np.inf
    res = A.T @ X @ A - X + Q + L.T @ F
    return Delta, F, float(np.linalg.norm(res, 1) / max(1.0, np.linalg.norm(X, 1), np.linalg.norm(Q, 1)))


def _refine(A, B, Q, R, S, X, residual_tol, steps: int = 4):
    """Newton (Hewer) steps on the DARE while they reduce the residual.

    Near the optimal γ the H∞ equations are ill-conditioned and the QZ
    solution has residuals of 1e-6 or worse; a Newton step solves the closed-loop
    Stein equation ``X = A_cᵀXA_c + Q + FᵀRF + SF + FᵀSᵀ`` (``A_c = A + BF``,
    ``scipy.linalg.solve_discrete_lyapunov``) and converges quadratically.
    """
    Delta, F, residual = _gain_and_residual(A, B, Q, R, S, X)
    for _ in range(steps):
        if F is None or residual <= 1e-3 * residual_tol:
            break
        Ac = A + B @ F
        if A.size and np.max(np.abs(np.linalg.eigvals(Ac))) >= 1.0:
            break
        try:
            with warnings.catch_warnings():   # an ill-conditioned step is simply not taken (residual test below)
                warnings.simplefilter("ignore", sla.LinAlgWarning)
                # scipy's bilinear route (n > 10) perturbs eigenvalue pairs λᵢλⱼ ≈ 1 and says so
                warnings.filterwarnings("ignore", message="Input \"a\" has an eigenvalue pair", category=RuntimeWarning)
                Xn = sym(sla.solve_discrete_lyapunov(Ac.T, sym(Q + F.T @ R @ F + S @ F + F.T @ S.T)))
        except (np.linalg.LinAlgError, ValueError):
            break
        Dn, Fn, rn = _gain_and_residual(A, B, Q, R, S, Xn)
        if Fn is None or not rn < residual:
            break
        X, Delta, F, residual = Xn, Dn, Fn, rn
    return X, Delta, F, residual


def solve_dare(A, B, Q, R, S=None, *, residual_tol: float = 1e-5) -> DareSolution:
    """Stabilizing solution of the DARE of the module docstring, checked.

    Parameters
    ----------
    A : (n, n)
    B : (n, m)
    Q : (n, n) symmetric
    R : (m, m) symmetric, possibly indefinite
    S : (n, m), optional
    residual_tol : float
        Largest accepted ``‖residual‖ / max(1, ‖X‖, ‖Q‖)``.
    """
    n, m = B.shape
    S = np.zeros((n, m)) if S is None else S
    if n == 0:                                  # no states (a static system): X is empty, LAPACK refuses n = 0
        X = np.zeros((0, 0))
        X, Delta, F, residual = _refine(A, B, Q, R, S, X, residual_tol)
        reason = None if F is not None else "R is singular"
        return DareSolution(X, F, Delta, 0.0, 0.0, reason)
    try:
        X = sym(sla.solve_discrete_are(A, B, sym(Q), sym(R), s=S))
    except (np.linalg.LinAlgError, ValueError) as exc:
        X = _in_balanced_coordinates(A, B, Q, R, S)
        if X is None:
            return DareSolution(None, None, None, np.inf, np.inf, f"no stabilizing solution ({exc})")
    if not np.all(np.isfinite(X)):
        return DareSolution(None, None, None, np.inf, np.inf, "the solution is not finite")
    X, Delta, F, residual = _refine(A, B, Q, R, S, X, residual_tol)
    if F is None:
        return DareSolution(X, None, Delta, np.inf, np.inf, "R + BᵀXB is singular")
    radius = float(np.max(np.abs(np.linalg.eigvals(A + B @ F)))) if n else 0.0
    reason = None
    if residual > residual_tol:
        reason = f"Riccati residual {residual:.1e} too large (ill-conditioned equation)"
    elif radius >= 1.0:
        reason = f"the solution is not stabilizing (spectral radius of A + BF = {radius:.6g})"
    return DareSolution(X, F, Delta, residual, radius, reason)

"""Balanced realization used to precondition the LMI route.

An SDP solver works on the numbers it is given: a stable system with poles
near the unit circle, or with ``B`` and ``C`` of very different sizes, makes
the bounded-real certificate ``P`` span many decades and the interior-point
method stalls or returns a wrong optimum.  In a *balanced* realization the
controllability and observability Gramians are both ``Σ`` (the Hankel singular
values), so the certificates of the norm LMIs are of the size of ``Σ``.

The square-root method (Laub, Heath, Paige & Ward 1987; Tombs & Postlethwaite
1987) is used: with Gramian factors ``Wc = Lc Lcᵀ``, ``Wo = Lo Loᵀ`` and the SVD
``Loᵀ Lc = U Σ Vᵀ``, ``T = Lc V Σ^{-1/2}`` and ``T⁻¹ = Σ^{-1/2} Uᵀ Loᵀ``.  States
whose Hankel singular value is below ``rtol·σ₁`` are removed; the H∞ error of
that removal is at most ``2·Σ σ_tail`` (returned), which the caller reports.

The Gramian factors come from Hammarling's method (:mod:`lmirobust.gramians`),
computed from ``B`` and ``C`` themselves, never from ``BBᵀ`` and ``CᵀC``, so tiny
Hankel values (non-minimal or nearly non-minimal states) are accurate and the
removal bound is a bound.
"""

from __future__ import annotations

import numpy as np

from .gramians import stein_factors

__all__ = ["balanced_realization", "balancing_transform", "lqg_balancing_transform", "psd_factor"]


def psd_factor(W) -> np.ndarray:
    """A factor ``L`` with ``L Lᵀ = W`` for a symmetric positive semidefinite ``W`` (eigendecomposition)."""
    w, U = np.linalg.eigh((W + W.T) / 2)
    return U * np.sqrt(np.clip(w, 0.0, None))[None, :]


def balanced_realization(A, B, C, D, rtol: float = 1e-12):
    """Square-root balanced realization of a stable system, without its negligible states.

    Parameters
    ----------
    A, B, C, D : ndarray
        A stable discrete-time realization.
    rtol : float
        States with Hankel singular value ``< rtol·σ₁`` are removed.

    Returns
    -------
    (Ab, Bb, Cb, D, hsv, tail_bound)
        The balanced realization, all Hankel singular values (descending) and
        ``2·Σ`` of the removed ones (H∞ bound on the removal error).
    """
    A, B, C, D = (np.asarray(M, dtype=float) for M in (A, B, C, D))
    T, Ti, hsv = balancing_transform(A, B, C, rtol)
    keep = T.shape[1]
    tail = float(2.0 * np.sum(hsv[keep:]))
    if keep == 0:
        return np.zeros((0, 0)), np.zeros((0, B.shape[1])), np.zeros((C.shape[0], 0)), D, hsv, tail
    return Ti @ A @ T, Ti @ B, C @ T, D, hsv, tail


def balancing_transform(A, B, C, rtol: float = 1e-12):
    """``(T, T⁻¹, hsv)`` of the square-root balancing of (A, B, C), restricted to σ > rtol·σ₁.

    ``T`` is n×r and ``T⁻¹`` r×n (a left inverse on the kept subspace); A ↦ T⁻¹AT, B ↦ T⁻¹B, C ↦ CT.
    The Gramian factors are Hammarling's (:func:`lmirobust.gramians.stein_factors`), so the Hankel
    values — and the truncation bound built from them — keep their relative accuracy far below
    ``sqrt(eps)·σ₁``, where factors of ``solve_discrete_lyapunov``'s Gramians are noise.
    """
    A, B, C = (np.asarray(M, dtype=float) for M in (A, B, C))
    Rc, Ro = stein_factors(A, B, C)
    Lc, Lo = Rc.T, Ro.T
    U, hsv, Vt = np.linalg.svd(Lo.T @ Lc)
    keep = int(np.sum(hsv > rtol * hsv[0])) if hsv.size and hsv[0] > 0 else 0
    root = 1.0 / np.sqrt(hsv[:keep])
    T = Lc @ Vt[:keep].T * root[None, :]
    Ti = root[:, None] * U[:, :keep].T @ Lo.T
    return T, Ti, hsv


def lqg_balancing_transform(A, B1, B2, C1, C2):
    """``(T, T⁻¹)`` that LQG-balances a generalized plant (Jonckheere & Silverman 1983), or ``None``.

    The synthesis LMIs of an unstable plant have no Gramians to balance; their certificates are close
    to the solutions of the control and filter Riccati equations instead.  With
    ``X`` = DARE(A, B₂, CᵀC, I) and ``Y`` = DARE(Aᵀ, C₂ᵀ, BBᵀ, I) (C = [C₁; C₂], B = [B₁ B₂], a relative
    ``1e-10`` added to both weights so they are definite), ``X = L_x L_xᵀ``, ``Y = L_y L_yᵀ`` and the
    SVD ``L_xᵀ L_y = U Σ Vᵀ``, the similarity ``T = L_y V Σ^{-1/2}`` makes ``T⁻¹ Y T⁻ᵀ = Tᵀ X T = Σ``.
    Apart from that regularisation the result does not depend on the coordinates the plant came in (up
    to the signs of the states), so an SDP posed in them sees the same numbers whatever the user's
    realization (what this buys is measured in :func:`lmirobust.synthesis._in_lmi_coordinates`).  The
    Riccati equations are solved
    by :func:`scipy.linalg.solve_discrete_are`.  ``None`` when a Riccati equation has no stabilizing
    solution or the factors are singular: the caller then keeps the plant as it is.
    """
    import scipy.linalg as sla

    A, B1, B2, C1, C2 = (np.asarray(M, dtype=float) for M in (A, B1, B2, C1, C2))
    n = A.shape[0]
    if n == 0:
        return None
    B, C = np.hstack([B1, B2]), np.vstack([C1, C2])
    Q, W = C.T @ C, B @ B.T
    Q = Q + 1e-10 * max(np.linalg.norm(Q, 2), 1e-300) * np.eye(n)
    W = W + 1e-10 * max(np.linalg.norm(W, 2), 1e-300) * np.eye(n)
    try:
        X = sla.solve_discrete_are(A, B2, Q, np.eye(B2.shape[1]))
        Y = sla.solve_discrete_are(A.T, C2.T, W, np.eye(C2.shape[0]))
        Lx, Ly = np.linalg.cholesky((X + X.T) / 2), np.linalg.cholesky((Y + Y.T) / 2)
    except (np.linalg.LinAlgError, ValueError):
        return None
    U, sigma, Vt = np.linalg.svd(Lx.T @ Ly)
    if not np.all(np.isfinite(sigma)) or sigma[-1] <= 1e-14 * sigma[0]:
        return None
    root = 1.0 / np.sqrt(sigma)
    return Ly @ Vt.T * root[None, :], (U * root[None, :]).T @ Lx.T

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

__all__ = ["balanced_realization", "balancing_transform", "psd_factor"]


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

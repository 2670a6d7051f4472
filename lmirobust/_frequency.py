"""Frequency-response evaluation and state scaling shared by both routes.

These are plain numerical helpers (no LMI, no Riccati), so ``lmi/`` and
``riccati/`` may both use them without importing each other.
"""

from __future__ import annotations

import numpy as np

__all__ = ["MARGINAL_TOL", "not_stable", "system_balance", "balanced_matrices", "frequency_response", "sigma_max",
           "peak_candidates", "max_sigma_over", "sigma_max_batch"]


#: A pole with ``|λ| ≥ 1 − MARGINAL_TOL`` counts as on the unit circle (rounding puts the poles of a
#: sampled undamped oscillator at ``|λ| = 1 − 1e-16``).
MARGINAL_TOL = 1e-10


def not_stable(A) -> bool:
    """True when ``A`` has an eigenvalue with ``|λ| ≥ 1 − MARGINAL_TOL`` (on or outside the unit circle)."""
    A = np.asarray(A, dtype=float)
    return A.size > 0 and float(np.max(np.abs(np.linalg.eigvals(A)))) >= 1.0 - MARGINAL_TOL


def system_balance(A, B, C, max_sweeps: int = 60) -> np.ndarray:
    """Diagonal state scaling ``t`` (powers of 2) that balances the whole realization.

    The rows and columns of the system matrix ``[[A, B], [C, 0]]`` that belong to the
    states are balanced (2-norms, diagonal of ``A`` excluded) by sweeps
    of the Osborne/Parlett–Reinsch iteration (in its vectorised Jacobi form: all states at
    once, damped), as SLICOT ``TB01ID`` does in Gauss–Seidel form; inputs and
    outputs are not scaled, so the transfer function — and every norm of it — is
    unchanged.  Balancing ``A`` alone (``scipy.linalg.matrix_balance``) leaves
    ``B = [[1e6], [0]], C = [[0, 1e-6]]`` as it is, and the symplectic pencil of such a
    realization then misses unit-circle crossings (35 % low, measured).  Powers of 2
    make the scaling exact in floating point.  Written by hand: scipy balances square
    matrices only and would scale the inputs and outputs too.
    """
    A, B, C = (np.abs(np.asarray(M, dtype=float)) for M in (A, B, C))
    off2 = A * A
    np.fill_diagonal(off2, 0.0)
    b2, c2 = np.sum(B * B, axis=1), np.sum(C * C, axis=0)
    e = np.zeros(A.shape[0])
    for _ in range(max_sweeps):
        t2 = np.exp2(2 * e)
        # squared 2-norms of state i's column (A and C) and row (A and B) after the scaling t
        col = t2 * (off2.T @ (1.0 / t2) + c2)
        row = (off2 @ t2 + b2) / t2
        with np.errstate(divide="ignore", invalid="ignore"):
            k = np.where((col > 0) & (row > 0), np.round(0.25 * np.log2(row / col)), 0.0)
        if not np.any(k):
            break
        # a half step for all states at once (Jacobi form of the Osborne iteration): full steps can
        # oscillate between two coupled states
        e += np.where(np.abs(k) >= 2, np.trunc(k / 2), k)
    return np.exp2(e)


def balanced_matrices(A, B, C, D):
    """The realization scaled by :func:`system_balance` (a diagonal similarity ``T = diag(t)``).

    Returns ``(T⁻¹AT, T⁻¹B, CT, D, t)``; the transfer function is unchanged and
    the entries of ``A``, ``B`` and ``C`` are of comparable size, which both QZ and
    interior-point solvers need.
    """
    A, B, C, D = (np.asarray(M, dtype=float) for M in (A, B, C, D))
    if A.size == 0:
        return A, B, C, D, np.ones(0)
    t = system_balance(A, B, C)
    return A * (1.0 / t)[:, None] * t[None, :], B / t[:, None], C * t[None, :], D, t


def frequency_response(A, B, C, D, theta: float) -> np.ndarray:
    """``G(e^{jθ}) = C (e^{jθ} I − A)⁻¹ B + D`` (θ in rad/sample)."""
    n = A.shape[0]
    if n == 0:
        return np.asarray(D, dtype=complex)
    z = np.exp(1j * theta)
    return C @ np.linalg.solve(z * np.eye(n) - A, B) + D


def sigma_max(A, B, C, D, theta: float) -> float:
    """Largest singular value of ``G(e^{jθ})``."""
    return float(np.linalg.norm(frequency_response(A, B, C, D, theta), 2))


def peak_candidates(A) -> np.ndarray:
    """Frequencies (rad/sample, in [0, π]) where a peak is likely: 0, π and the pole angles."""
    angles = np.abs(np.angle(np.linalg.eigvals(A))) if A.size else np.zeros(0)
    return np.unique(np.concatenate([[0.0, np.pi], angles]))


def max_sigma_over(A, B, C, D, thetas) -> tuple[float, float]:
    """``(max σ̄, argmax θ)`` of ``G(e^{jθ})`` over ``thetas`` (``(-inf, 0.0)`` for no θ).

    One batched solve and one batched SVD for all ``thetas``: the per-frequency calls
    cost more in numpy's overhead than in arithmetic for the sizes met here.
    """
    thetas = np.asarray(thetas, dtype=float)
    if thetas.size == 0:
        return -np.inf, 0.0
    values = sigma_max_batch(A, B, C, D, thetas)
    k = int(np.argmax(values))
    return float(values[k]), float(thetas[k])


def sigma_max_batch(A, B, C, D, thetas) -> np.ndarray:
    """``σ̄(G(e^{jθ}))`` for every θ of ``thetas`` (batched :func:`sigma_max`)."""
    thetas = np.asarray(thetas, dtype=float)
    n = A.shape[0]
    if n == 0:
        return np.full(thetas.shape, float(np.linalg.norm(D, 2)) if np.size(D) else 0.0)
    z = np.exp(1j * thetas)
    X = np.linalg.solve(z[:, None, None] * np.eye(n) - A[None, :, :], np.broadcast_to(B, (thetas.size,) + B.shape))
    return np.linalg.svd(C @ X + D, compute_uv=False)[:, 0]

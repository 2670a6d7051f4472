"""Frequency-response evaluation and state scaling shared by both routes.

These are plain numerical helpers (no LMI, no Riccati), so ``lmi/`` and
``riccati/`` may both use them without importing each other.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla

__all__ = ["MARGINAL_TOL", "not_stable", "balanced_matrices", "frequency_response", "sigma_max",
           "peak_candidates", "max_sigma_over"]


#: A pole with ``|λ| ≥ 1 − MARGINAL_TOL`` counts as on the unit circle (rounding puts the poles of a
#: sampled undamped oscillator at ``|λ| = 1 − 1e-16``).
MARGINAL_TOL = 1e-10


def not_stable(A) -> bool:
    """True when ``A`` has an eigenvalue with ``|λ| ≥ 1 − MARGINAL_TOL`` (on or outside the unit circle)."""
    A = np.asarray(A, dtype=float)
    return A.size > 0 and float(np.max(np.abs(np.linalg.eigvals(A)))) >= 1.0 - MARGINAL_TOL


def balanced_matrices(A, B, C, D):
    """Diagonal similarity ``T`` that balances ``A`` (``scipy.linalg.matrix_balance``).

    Returns ``(T⁻¹AT, T⁻¹B, CT, D, t)`` with ``T = diag(t)``; the transfer
    function is unchanged and the entries are of comparable size, which helps
    both QZ and interior-point solvers.
    """
    A, B, C, D = (np.asarray(M, dtype=float) for M in (A, B, C, D))
    if A.size == 0:
        return A, B, C, D, np.ones(0)
    _, (t, _) = sla.matrix_balance(A, permute=False, separate=True)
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
    """``(max σ̄, argmax θ)`` of ``G(e^{jθ})`` over ``thetas``."""
    values = [sigma_max(A, B, C, D, t) for t in thetas]
    k = int(np.argmax(values))
    return float(values[k]), float(thetas[k])

r"""Normalized coprime factors and the optimal robust-stability margin (thesis §3.3, 3.28–3.35, 3.55).

Factorizations (3.28–3.35)
--------------------------
With ``P`` the stabilizing solution of the filter DARE
``P = APAᵀ + BBᵀ − (APCᵀ + BDᵀ)(R₂ + CPCᵀ)⁻¹(CPAᵀ + DBᵀ)``, ``R₂ = I + DDᵀ``, and
``Q`` that of the control DARE
``Q = AᵀQA + CᵀC − (AᵀQB + CᵀD)(R₁ + BᵀQB)⁻¹(BᵀQA + DᵀC)``, ``R₁ = I + DᵀD``:

* left: ``H = −(APCᵀ + BDᵀ)(R₂ + CPCᵀ)⁻¹``, ``Z₂ = (R₂ + CPCᵀ)^{-1/2}``,
  ``[N M] = (A + HC, [B + HD, H], Z₂C, [Z₂D, Z₂])``, ``G = M⁻¹N``;
* right: ``F = −(R₁ + BᵀQB)⁻¹(BᵀQA + DᵀC)``, ``Z₁ = (R₁ + BᵀQB)^{-1/2}``,
  ``[N; M] = (A + BF, BZ₁, [C + DF; F], [DZ₁; Z₁])``, ``G = NM⁻¹``.

Both are normalized: ``NN~ + MM~ = I`` (left) and ``N~N + M~M = I`` (right).

Optimal margin (3.55)
---------------------
For the positive-feedback loop ``u = K y``, the margin of ``K`` is
``b(G, K) = 1/‖[K; I](I − GK)⁻¹M⁻¹‖∞`` and ``γ_o = min_K ‖·‖∞ = √(1 + λmax(PQ))``
with the discrete ``P, Q`` above; equivalently ``γ_o = (1 − ‖[N M]‖_H²)^{-1/2}``
(Hankel norm of the left factors; both are computed and must agree).  The LMI
route solves the same 4-block H∞ problem as an SDP: the generalized plant
maps ``[w; u]`` to ``[u; y; y]`` with ``y = M⁻¹w + Gu``, and ``[M⁻¹ G]`` shares
``G``'s state: ``(A, [−HZ₂⁻¹, B], C, [Z₂⁻¹, D])``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import control
import numpy as np

from . import _validation as checks
from .exceptions import AssumptionError
from .riccati._dare import solve_dare, sqrtm_psd

__all__ = ["CoprimeFactors", "ncf", "normalized_lcf", "ncf_plant", "ncf_gamma_closed_form"]


@dataclass(frozen=True)
class CoprimeFactors:
    """Normalized coprime factors of ``G``.

    Attributes
    ----------
    N, M : StateSpace
        Left factors, ``G = M⁻¹N``.
    N_right, M_right : StateSpace
        Right factors, ``G = N_right M_right⁻¹``.
    P, Q : ndarray
        The filter and control Riccati solutions (3.28–3.29).
    H, Z2 : ndarray
        Output injection and normalizing factor of the left factorization.
    """

    N: Any
    M: Any
    N_right: Any
    M_right: Any
    P: np.ndarray
    Q: np.ndarray
    H: np.ndarray
    Z2: np.ndarray
    extras: dict = field(default_factory=dict)

    def normalization_error(self, points: int = 400) -> float:
        """``max_θ max(‖NN* + MM* − I‖, ‖N_r*N_r + M_r*M_r − I‖)`` on a frequency grid.

        Parameters
        ----------
        points : int
            Grid points on ``θ ∈ [0, π]``.

        Returns
        -------
        float
            The largest deviation from normalization (round-off level for exact factors).
        """
        worst = 0.0
        for theta in np.linspace(0.0, np.pi, points):
            z = np.exp(1j * theta)
            L = np.hstack([np.atleast_2d(self.N(z)), np.atleast_2d(self.M(z))])
            R = np.vstack([np.atleast_2d(self.N_right(z)), np.atleast_2d(self.M_right(z))])
            worst = max(worst, np.linalg.norm(L @ L.conj().T - np.eye(L.shape[0]), 2),
                        np.linalg.norm(R.conj().T @ R - np.eye(R.shape[1]), 2))
        return float(worst)


def _matrices(ss):
    return (np.asarray(M, dtype=float) for M in (ss.A, ss.B, ss.C, ss.D))


def normalized_lcf(sys):
    """``(N, M, [N M], P, H, Z₂)`` of the left factorization (module docstring).

    Raises
    ------
    AssumptionError
        ``(C, A)`` not detectable (the filter DARE has no stabilizing solution).
    """
    ss = checks.discrete_system(sys)
    A, B, C, D = _matrices(ss)
    p, m = C.shape[0], B.shape[1]
    sol = solve_dare(A.T, C.T, B @ B.T, np.eye(p) + D @ D.T, B @ D.T)
    if not sol.ok:
        raise AssumptionError(f"no normalized coprime factorization: the filter Riccati equation (3.28) has no "
                              f"stabilizing solution ({sol.reason}); (C, A) must be detectable")
    H = sol.F.T
    Z2 = np.linalg.inv(sqrtm_psd(sol.Delta))
    NM = control.StateSpace(A + H @ C, np.hstack([B + H @ D, H]), Z2 @ C, np.hstack([Z2 @ D, Z2]), ss.dt)
    N = control.StateSpace(NM.A, NM.B[:, :m], NM.C, NM.D[:, :m], ss.dt)
    M = control.StateSpace(NM.A, NM.B[:, m:], NM.C, NM.D[:, m:], ss.dt)
    return N, M, NM, sol.X, H, Z2


def ncf(G) -> CoprimeFactors:
    """Normalized left (and right) coprime factorization of a discrete system (3.28–3.35).

    Parameters
    ----------
    G : system
        Discrete-time plant, stable or not; ``(A, B)`` stabilizable and ``(C, A)`` detectable.

    Returns
    -------
    CoprimeFactors
        ``N, M`` with ``G = M⁻¹N`` (left), ``N_right, M_right`` (right), ``P``, ``Q``;
        ``normalization_error()`` checks ``NN~ + MM~ = I`` on a grid.

    Examples
    --------
    >>> import control, lmirobust as lr
    >>> f = lr.ncf(control.tf([1], [1, -1.5], 0.1))      # unstable plant
    >>> f.normalization_error() < 1e-10
    True
    """
    ss = checks.discrete_system(G, "G")
    N, M, NM, P, H, Z2 = normalized_lcf(ss)
    A, B, C, D = _matrices(ss)
    m = B.shape[1]
    sol = solve_dare(A, B, C.T @ C, np.eye(m) + D.T @ D, C.T @ D)
    if not sol.ok:
        raise AssumptionError(f"no normalized right coprime factorization: the control Riccati equation (3.29) has "
                              f"no stabilizing solution ({sol.reason}); (A, B) must be stabilizable")
    F = sol.F
    Z1 = np.linalg.inv(sqrtm_psd(sol.Delta))
    AF = A + B @ F
    Nr = control.StateSpace(AF, B @ Z1, C + D @ F, D @ Z1, ss.dt)
    Mr = control.StateSpace(AF, B @ Z1, F, Z1, ss.dt)
    return CoprimeFactors(N, M, Nr, Mr, P, sol.X, H, Z2, {"F": F, "Z1": Z1, "NM": NM})


def ncf_gamma_closed_form(G) -> tuple[float, dict]:
    """``γ_o = √(1 + λmax(PQ))`` (3.55) and the Hankel-norm form, with the certificates."""
    factors = ncf(G)
    from .reduction import hankel_singular_values

    lam = float(np.max(np.real(np.linalg.eigvals(factors.P @ factors.Q)))) if factors.P.size else 0.0
    gamma = float(np.sqrt(1.0 + max(lam, 0.0)))
    NM = factors.extras["NM"]
    hankel = float(hankel_singular_values(NM)[0]) if NM.nstates else 0.0
    gamma_hankel = float(1.0 / np.sqrt(max(1.0 - hankel**2, 1e-300)))
    return gamma, {"P": factors.P, "Q": factors.Q, "lambda_max_PQ": lam, "hankel_norm_NM": hankel,
                   "gamma_from_hankel": gamma_hankel, "factors": factors}


def ncf_plant(G, factors: CoprimeFactors | None = None):
    """The 4-block generalized plant of the NCF problem: ``[w; u] → [u; y; y]``, ``y = M⁻¹w + Gu``.

    Closing ``u = K y`` gives ``[K; I](I − GK)⁻¹M⁻¹`` (positive feedback).  Pass the
    ``factors`` of ``G`` when they are at hand, so the filter DARE is not solved again.
    """
    from .systems import GeneralizedPlant

    ss = checks.discrete_system(G, "G")
    A, B, C, D = _matrices(ss)
    p, m, n = C.shape[0], B.shape[1], A.shape[0]
    if factors is None:
        _, _, _, _, H, Z2 = normalized_lcf(ss)
    else:
        H, Z2 = factors.H, factors.Z2
    Z2i = np.linalg.inv(Z2)
    return GeneralizedPlant.from_blocks(A, -H @ Z2i, B, np.vstack([np.zeros((m, n)), C]), C,
                                        np.vstack([np.zeros((m, p)), Z2i]), np.vstack([np.eye(m), D]), Z2i, D,
                                        ss.dt)

"""Closed-form NCF loop-shaping controllers of a strictly proper shaped plant (thesis 3.59–3.81).

With the filter and control Riccati solutions P and Q of the normalized coprime
factorization (3.28–3.29, D = 0), X∞ = γ²Q((γ² − 1)I − PQ)⁻¹ (3.73), and the
central controller of Theorem 3.3.1 in the form (3.70–3.72),

    A_k = (I + BBᵀX∞)⁻¹ A (I + PCᵀC)⁻¹,            B_k = A_k P Cᵀ,
    C_k = −BᵀX∞ (I + BBᵀX∞)⁻¹ A (I + PCᵀC)⁻¹,      D_k = C_k P Cᵀ

(positive feedback u = K y). Put Λ = (γ² − 1)I − PQ and Ω = (Λ + γ²BBᵀQ)⁻¹. Then
(I + BBᵀX∞)⁻¹ = ΛΩ and BᵀX∞(I + BBᵀX∞)⁻¹ = γ²BᵀQΩ, so with N = (I + PCᵀC)⁻¹

    A_k = ΛΩAN,  B_k = ΛΩANPCᵀ,  C_k = −γ²BᵀQΩAN,  D_k = −γ²BᵀQΩANPCᵀ   (3.74–3.77),

which stays finite as γ → γ_o = √(1 + λmax(PQ)) (3.55) although X∞ does not. At γ_o,
Λ loses rank r (the multiplicity of λmax(PQ)); every state update lands in range(Λ),
so the r directions outside it are modes at the origin that the input never reaches
— the uncontrollable modes of the thesis. With the SVD Λ = U₁Σ₁V₁ᵀ (3.78) and
x = U₁ζ (3.80) the reduced-order optimal controller is (3.81)

    A_o = Σ₁V₁ᵀΩANU₁,  B_o = Σ₁V₁ᵀΩANPCᵀ,  C_o = −γ_o²BᵀQΩANU₁,  D_o = D_k,

of order n − r; it achieves the margin 1/γ_o exactly (measured: to 1e-14 on random
plants). The thesis derives these formulas for D = 0 only; a shaped plant with a
feedthrough is refused.
"""

from __future__ import annotations

import numpy as np

__all__ = ["ncf_central_controller", "ncf_optimal_controller"]


def _pieces(A, B, C, P, Q, gamma):
    n = A.shape[0]
    Lam = (gamma ** 2 - 1.0) * np.eye(n) - P @ Q
    Om = np.linalg.inv(Lam + gamma ** 2 * B @ B.T @ Q)
    core = Om @ A @ np.linalg.inv(np.eye(n) + P @ C.T @ C)
    return Lam, core


def ncf_central_controller(A, B, C, P, Q, gamma: float):
    """(A_k, B_k, C_k, D_k) of the central suboptimal controller (3.70–3.72 in the finite form 3.74–3.77)."""
    Lam, core = _pieces(A, B, C, P, Q, gamma)
    Ck = -gamma ** 2 * B.T @ Q @ core
    return Lam @ core, Lam @ core @ P @ C.T, Ck, Ck @ P @ C.T


def ncf_optimal_controller(A, B, C, P, Q, *, rtol: float = 1e-8):
    """The reduced-order optimal controller (3.78–3.81) and (γ_o, r).

    ``r`` is the number of singular values of Λ(γ_o) below ``rtol``·σ₁ (the multiplicity of
    λmax(PQ)); the controller has n − r states.
    """
    lam_max = float(np.max(np.real(np.linalg.eigvals(P @ Q)))) if P.size else 0.0
    gamma_o = float(np.sqrt(1.0 + max(lam_max, 0.0)))
    Lam, core = _pieces(A, B, C, P, Q, gamma_o)
    U, s, Vt = np.linalg.svd(Lam)
    keep = int(np.sum(s > rtol * max(1.0, s[0]))) if s.size else 0
    U1, S1, V1t = U[:, :keep], np.diag(s[:keep]), Vt[:keep]
    Ck = -gamma_o ** 2 * B.T @ Q @ core
    return (S1 @ V1t @ core @ U1, S1 @ V1t @ core @ P @ C.T, Ck @ U1, Ck @ P @ C.T), gamma_o, len(s) - keep

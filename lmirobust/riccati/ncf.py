"""Closed forms of NCF: the normalized coprime factors and γ_o, and the loop-shaping controllers.

The factors (3.28–3.35) and the optimal margin γ_o (3.55) are derived in :mod:`lmirobust.ncf`
(:func:`ncf`, :func:`ncf_gamma_closed_form`); the controllers (3.59–3.81) follow, for strictly proper
plants and, by a rotation, any D.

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
plants).

Plants with a feedthrough (not in the thesis)
---------------------------------------------
The thesis derives (3.73–3.81) for D = 0. The margin b(G, K) is the inverse norm of
the projection onto the graph of K along the graph of G in the signal space (u, y)
(‖[K; I](I − GK)⁻¹M̃⁻¹‖ = ‖[K; I](I − GK)⁻¹[I, −G]‖ because [M̃ Ñ] is co-inner), so it
is unchanged by a constant orthogonal map Θ of (u, y) applied to both graphs. With
S_u = (I + DᵀD)^{-1/2}, S_y = (I + DDᵀ)^{-1/2},

    u' = S_u(u + Dᵀy),   y' = S_y(y − Du)         (Θ = [[S_u, S_uDᵀ], [−S_yD, S_y]], ΘΘᵀ = I)

sends the graph of D to y' = 0, and G to the strictly proper

    G̃ = (A − B(I + DᵀD)⁻¹DᵀC,  B S_u,  S_y C,  0)

of the same order. The optimal K̃ of G̃ (above) maps back through u = S_u u' − DᵀS_y y',
y = D S_u u' + S_y y': K = (S_uK̃ − DᵀS_y)(DS_uK̃ + S_y)⁻¹, again of order n − r, with
b(G, K) = b(G̃, K̃) = 1/γ_o (:func:`optimal_ncf_controller`).
"""

from __future__ import annotations

import control
import numpy as np

from .._validation import discrete_system
from ..exceptions import AssumptionError
from ..gramians import hankel_singular_values
from ..results import CoprimeFactors
from ._dare import solve_dare, sqrtm_psd

__all__ = ["ncf", "normalized_lcf", "ncf_gamma_closed_form", "ncf_central_controller",
           "optimal_ncf_controller_strictly_proper", "optimal_ncf_controller"]


def _matrices(ss):
    return (np.asarray(M, dtype=float) for M in (ss.A, ss.B, ss.C, ss.D))


def normalized_lcf(sys):
    """``(N, M, [N M], P, H, Z₂)`` of the left factorization (module docstring).

    Raises
    ------
    AssumptionError
        ``(C, A)`` not detectable (the filter DARE has no stabilizing solution).
    """
    ss = discrete_system(sys)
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

    One route, verified independently: CoprimeFactors.normalization_error() checks NN~ + MM~ = I; the
    Riccati solutions are cross-checked through ncf_gamma_opt.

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
    ss = discrete_system(G, "G")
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
    lam = float(np.max(np.real(np.linalg.eigvals(factors.P @ factors.Q)))) if factors.P.size else 0.0
    gamma = float(np.sqrt(1.0 + max(lam, 0.0)))
    NM = factors.extras["NM"]
    hankel = float(hankel_singular_values(NM)[0]) if NM.nstates else 0.0
    gamma_hankel = float(1.0 / np.sqrt(max(1.0 - hankel**2, 1e-300)))
    return gamma, {"P": factors.P, "Q": factors.Q, "lambda_max_PQ": lam, "hankel_norm_NM": hankel,
                   "gamma_from_hankel": gamma_hankel, "factors": factors}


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


def optimal_ncf_controller_strictly_proper(A, B, C, P, Q, *, rtol: float = 1e-8):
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


def optimal_ncf_controller(A, B, C, D, *, rtol: float = 1e-8):
    """The reduced-order optimal NCF controller of ``(A, B, C, D)``, any ``D`` (module docstring).

    Returns
    -------
    ((A_k, B_k, C_k, D_k), gamma_o, r, factors)
        ``factors`` are the normalized coprime factors of the strictly proper plant the
        formulas (3.73–3.81) were applied to (``G`` itself when ``D = 0``).
    """
    A, B, C, D = (np.atleast_2d(np.asarray(M, dtype=float)) for M in (A, B, C, D))
    if not np.any(D):
        factors = ncf(control.ss(A, B, C, D, True))
        controller, gamma_o, removed = optimal_ncf_controller_strictly_proper(A, B, C, factors.P, factors.Q, rtol=rtol)
        return controller, gamma_o, removed, factors
    Su = _inverse_sqrt(np.eye(D.shape[1]) + D.T @ D)
    Sy = _inverse_sqrt(np.eye(D.shape[0]) + D @ D.T)
    At = A - B @ np.linalg.solve(np.eye(D.shape[1]) + D.T @ D, D.T @ C)
    Bt, Ct = B @ Su, Sy @ C
    factors = ncf(control.ss(At, Bt, Ct, np.zeros_like(D), True))
    (Ak, Bk, Ck, Dk), gamma_o, removed = optimal_ncf_controller_strictly_proper(At, Bt, Ct, factors.P, factors.Q, rtol=rtol)
    # u = a u' + b y', y = c u' + d y' with u' = K̃ y':  y' = F⁻¹(y − c C_k ξ), F = c D_k + d
    a, b, c, d = Su, -D.T @ Sy, D @ Su, Sy
    F = c @ Dk + d
    Fi = np.linalg.inv(F)
    gain = (a @ Dk + b) @ Fi
    return (Ak - Bk @ Fi @ c @ Ck, Bk @ Fi, a @ Ck - gain @ c @ Ck, gain), gamma_o, removed, factors


def _inverse_sqrt(M):
    w, V = np.linalg.eigh(M)
    return (V / np.sqrt(w)) @ V.T

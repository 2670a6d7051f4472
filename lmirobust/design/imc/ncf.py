"""NCF loop shaping in the IMC scheme (thesis §5.4.2–5.4.3, eqs. 5.62–5.71), both routes.

With the shaped model G_s = W₂ G_m W₁ = M̃⁻¹Ñ (normalized left coprime, stable
because G_s is) and the positive-feedback loop u = K y, the IMC controller
Q = K (I − G_s K)⁻¹ turns the robust-stabilization criterion into a
*model-matching* problem:

    [K; I](I − G_s K)⁻¹ M̃⁻¹ = [Q; I + G_s Q] M̃⁻¹,

affine in Q (since (I − G_s K)⁻¹ = I + G_s Q and K (I − G_s K)⁻¹ = Q). So

    P = [[0, I], [M̃⁻¹, G_s], [M̃⁻¹, 0]]     (inputs [w; u], outputs [z₁; z₂; y]),

which carries the states of G_s twice (the two A_p blocks of 5.65–5.66). Every
stabilizing K of the stable G_s is such a Q and vice versa, so the optimum is
γ_o = √(1 + λmax(PQ)) of (3.55): the closed form checks both routes.

Routes: ``"lmi"`` — :func:`lmirobust.hinf_syn` on P; ``"riccati"`` — the measurement
is y = M̃⁻¹w with M̃⁻¹ biproper and minimum phase (its zeros are the poles of the
stable M̃), so the disturbance-feedforward closed form of :mod:`lmirobust.riccati.imc`
applies to Q̃ = Q M̃⁻¹, and Q = Q̃ M̃. Neither depends on Conjecture 5.4.1; it is
checked separately by :func:`conjecture_5_4_1`.

The final IMC controller for G_m is Q_m = W₁ Q W₂ (from K = W₁ K∞ W₂:
Q_m = K (I − G_m K)⁻¹ = W₁ K∞ (I − G_s K∞)⁻¹ W₂).
"""

from __future__ import annotations

import dataclasses

import control
import numpy as np

from ... import _validation as V
from ..._frequency import not_stable
from ...exceptions import AssumptionError, DimensionError, InfeasibleError
from ...ncf import ncf
from ...results import CrossCheck, ImcResult, SynthesisResult
from ...riccati.hinf import full_information
from ...riccati.imc import df_controller
from ...robust_stabilization import ncf_margin
from ...synthesis import hinf_syn
from ...systems import lft
from ...verify import SYNTHESIS_TOL, compare_routes, enforce, verify
from ..loopshaping import suboptimality_factor
from .loop import feedback_from_imc, stable_model
from .syn import biproper_inverse, gain_system

__all__ = ["imc_ncfsyn", "ncf_imc_plant", "conjecture_5_4_1"]


def _gamma_o(factors) -> float:
    """γ_o = √(1 + λmax(PQ)) (3.55) from the Riccati solutions of the factorization."""
    lam = float(np.max(np.real(np.linalg.eigvals(factors.P @ factors.Q)))) if factors.P.size else 0.0
    return float(np.sqrt(1.0 + max(lam, 0.0)))


def _weight_or_gain(W, size: int, dt, name: str):
    """A weight as a discrete system: ``None`` → I, a scalar → scalar·I, a vector → diag, a matrix → static gain."""
    if W is None:
        return gain_system(np.eye(size), dt)
    if np.isscalar(W) or isinstance(W, (list, tuple, np.ndarray)):
        D = np.asarray(W, dtype=float)
        D = D * np.eye(size) if D.ndim == 0 else (np.diag(D) if D.ndim == 1 else D)
        if D.shape[0 if name == "W1" else 1] != size:
            raise DimensionError(f"{name} is {D.shape[0]}×{D.shape[1]}; the plant side it weights has {size} channels "
                                 f"(W1: {size} rows, W2: {size} columns)")
        return gain_system(D, dt)
    return V.discrete_system(W, name)


def shaped_model(Gm, W1, W2):
    G = stable_model(Gm)
    dt = G.dt
    W1s = _weight_or_gain(W1, G.ninputs, dt, "W1")
    W2s = _weight_or_gain(W2, G.noutputs, dt, "W2")
    for W, name in ((W1s, "W1"), (W2s, "W2")):
        if W.nstates and not_stable(W.A):
            raise AssumptionError(f"{name} has poles on or outside the unit circle: the IMC scheme needs a stable shaped "
                                  "plant Gs = W2·Gm·W1, so integral action must come from near-integrators "
                                  "(e.g. 1/(s + 1e-4)); with exact integrators use lmirobust.ncfsyn")
    return G, W1s, W2s, W2s * G * W1s


def ncf_imc_plant(Gs):
    """The model-matching plant (5.64–5.66) of the NCF-IMC problem, with M̃⁻¹ and the factors."""
    factors = ncf(Gs)
    M_inv = biproper_inverse(factors.M)
    p, m, dt = Gs.noutputs, Gs.ninputs, Gs.dt
    Z, I = np.zeros, np.eye
    # outputs [u; M̃⁻¹w + Gs u; M̃⁻¹w] from inputs [w; u]
    left = gain_system(np.vstack([Z((m, p)), I(p), I(p)]), dt) * M_inv * gain_system(np.hstack([I(p), Z((p, m))]), dt)
    right = gain_system(np.vstack([Z((m, p)), I(p), Z((p, p))]), dt) * Gs * gain_system(np.hstack([Z((m, p)), I(m)]), dt)
    direct = gain_system(np.vstack([np.hstack([Z((m, p)), I(m)]), Z((2 * p, p + m))]), dt)
    return left + right + direct, factors, M_inv


def imc_ncfsyn(Gm, W1=None, W2=None, method: str = "lmi", factor: float = 1.1, *, check=True,
               strict: bool = True) -> ImcResult:
    """NCF robust-stabilization IMC controller of the shaped model (thesis Theorem 5.4.1, 5.67–5.71).

    Parameters
    ----------
    Gm : system
        Stable discrete model.
    W1, W2 : system, optional
        Stable pre- and post-compensators (Gs = W2 Gm W1).
    method : {"lmi", "riccati"}
    factor : float
        γ = factor·γ_o ≥ 1. ``factor > 1``: the central suboptimal controller (5.68–5.71);
        ``factor = 1``: the optimal one, Q = K_o(I − G_s K_o)⁻¹ from the reduced-order optimal
        NCF controller K_o of (3.73–3.81) (a G_s with a feedthrough is rotated to a strictly proper one
        first, see :mod:`lmirobust.riccati.ncf`), realised with states (ζ, x_G) as in the
        thesis's reduced-state form (5.73–5.76): A_Q = [[A_o, B_oC], [BC_o, A + BD_oC]],
        B_Q = [B_o; BD_o], C_Q = [C_o, D_oC], D_Q = D_o, of order 2n − r (strictly proper G_s;
        the garbled OCR read this way matches entry by entry, see the tests).
    check : bool
        Also minimise γ by the LMI route on the IMC plant and compare the optimum with the closed
        form γ_o (relative 1e-4; a disagreement is a ``VerificationError``).
    strict : bool
        A failed verification raises ``VerificationError`` (``False``: a ``VerificationWarning``).

    Returns
    -------
    ImcResult
        ``controller`` = Q_m = W₁ Q W₂ (the IMC controller for G_m, sign +1), ``feedback`` =
        K = W₁ K∞ W₂, ``gamma``, ``gamma_opt`` = γ_o (closed form), ``closed_loop`` (of the shaped
        problem, w → [Q; I + G_s Q]M̃⁻¹w), ``extras``: ``q_shaped`` (Q for Gs), ``margin`` =
        b(Gs, K∞), ``shaped_plant``.
    """
    factor = suboptimality_factor(factor, "5.72–5.76", allow_optimal=True)
    V.choice(method, "method", ("lmi", "riccati"))
    G, W1s, W2s, Gs = shaped_model(Gm, W1, W2)
    P, factors, M_inv = ncf_imc_plant(Gs)
    gamma_o = _gamma_o(factors)
    gamma = factor * gamma_o
    p, m = Gs.noutputs, Gs.ninputs
    routes = {"lmi": lambda: hinf_syn(P, p, m, method="lmi", gamma=gamma, check=False),
              "riccati": lambda: _riccati(P, Gs, factors, M_inv, gamma)}
    primary = _optimal(P, Gs) if factor == 1 else routes[method]()
    crosscheck = _optimum_crosscheck(P, p, m, gamma_o) if check else None
    primary = enforce(primary, verify(primary, crosscheck=crosscheck), strict)
    Q = primary.controller
    K_inf = feedback_from_imc(Q, Gs, 1)
    margin = ncf_margin(Gs, K_inf, sign=+1)
    fields = {f.name: getattr(primary, f.name) for f in dataclasses.fields(primary)}
    fields["gamma_opt"] = gamma_o
    fields["controller"] = W1s * Q * W2s
    return ImcResult(**fields, feedback=W1s * K_inf * W2s, problem="ncf", sign=1,
                     extras={"q_shaped": Q, "margin": margin, "shaped_plant": Gs, "gamma_o": gamma_o})


def _optimal(P, Gs) -> SynthesisResult:
    """Q of the reduced-order optimal NCF controller (3.73–3.81): Q = K_o (I − G_s K_o)⁻¹, ‖·‖ = γ_o."""
    from ...riccati.ncf import optimal_ncf_controller

    (Ak, Bk, Ck, Dk), gamma_o, removed, _ = optimal_ncf_controller(Gs.A, Gs.B, Gs.C, Gs.D)
    Q = control.feedback(control.ss(Ak, Bk, Ck, Dk, Gs.dt), Gs, sign=1)
    return SynthesisResult(Q, lft(P, Q, Gs.noutputs, Gs.ninputs), gamma_o, "riccati",
                           {"modes_removed": removed}, norm="hinf", gamma_opt=gamma_o)


def _optimum_crosscheck(P, p, m, gamma_o) -> CrossCheck:
    """The LMI optimum of the IMC model-matching problem against the closed form γ_o (3.55)."""
    lmi = hinf_syn(P, p, m, method="lmi", check=False)
    return compare_routes(lmi, gamma_o, tol=SYNTHESIS_TOL, quantity="optimal γ_o", route="closed form (3.55)")


def _riccati(P, Gs, factors, M_inv, gamma) -> SynthesisResult:
    Q_tilde, level, fi, history = df_controller(*_df_matrices(Gs, M_inv), Gs.dt, gamma)
    Q = Q_tilde * factors.M
    closed = lft(P, Q, Gs.noutputs, Gs.ninputs)
    return SynthesisResult(Q, closed, level, "riccati", {"X": fi["X"]}, norm="hinf", gamma_opt=level)


def _df_matrices(Gs, M_inv):
    """z = [u; M̃⁻¹w + Gs u] with y = w, states [x_M; x_G]."""
    p, m, dt = Gs.noutputs, Gs.ninputs, Gs.dt
    Z, I = np.zeros, np.eye
    H = (gain_system(np.vstack([Z((m, p)), I(p)]), dt) * M_inv * gain_system(np.hstack([I(p), Z((p, m))]), dt)
         + gain_system(np.vstack([Z((m, p)), I(p)]), dt) * Gs * gain_system(np.hstack([Z((m, p)), I(m)]), dt)
         + gain_system(np.vstack([np.hstack([Z((m, p)), I(m)]), Z((p, p + m))]), dt))
    A, B, C, D = (np.asarray(M, dtype=float) for M in (H.A, H.B, H.C, H.D))
    return A, B[:, :p], B[:, p:], C, D[:, :p], D[:, p:]


def conjecture_5_4_1(Gs, factor: float = 1.1) -> dict:
    """Test the thesis's Conjecture 5.4.1 on one shaped plant: is X∞ = diag(X∞11, 0)?

    X∞ is the full-information Riccati solution of the plant (5.66) at γ = factor·γ_o. It is
    expressed in coordinates ξ = (ξ₁, ξ₂) where ξ₂ spans the states that never reach z (the
    unobservable subspace of (C₁, A), found by an SVD of the observability matrix) — the
    split of the thesis's realization, where the second block is the copy that z does not
    see. Returns the block sizes relative to ‖X∞‖: ``x12`` and ``x22`` at round-off means the
    conjecture holds; ``observable_states`` should equal the order of G_s.

    Why it holds (observed numerically, then seen in the structure): both copies have the state
    matrix A of G_s (M̃⁻¹ = (A, −H, C, I) for the left factorization), and z = [u; M̃⁻¹w + G_s u]
    depends on the states only through C(x_M + x_G). The difference state never reaches z, so
    the cost-to-go X∞ vanishes on it: ξ₁ evolves as ξ₁⁺ = Aξ₁ − Hw + Bu on its own.
    """
    Gs = stable_model(Gs, "Gs")
    _, factors, M_inv = ncf_imc_plant(Gs)
    gamma = factor * _gamma_o(factors)
    A, B1, B2, C1, D11, D12 = _df_matrices(Gs, M_inv)
    fi, reason = full_information(A, B1, B2, C1, D11, D12, gamma, 1e-10)
    if fi is None:
        raise InfeasibleError(f"no X∞ at γ = {gamma:.6g}: {reason}", gamma=gamma, status="riccati")
    X = fi["X"]
    scale = max(np.linalg.norm(X, 2), 1e-300)
    # ξ coordinates: ξ₂ spans the states that never reach z (unobservable from (C₁, A)), ξ₁ the rest
    n = A.shape[0]
    O = np.vstack([C1 @ np.linalg.matrix_power(A, k) for k in range(n)])
    _, sv, Vt = np.linalg.svd(O)
    rank = int(np.sum(sv > 1e-10 * sv[0]))
    T = Vt.T                              # columns: observable directions first, then the kernel
    X_xi = T.T @ X @ T
    n_m = rank
    return {"gamma": gamma, "X": X, "X_xi": X_xi, "observable_states": rank, "states": n,
            "x12": float(np.linalg.norm(X_xi[:n_m, n_m:], 2) / scale),
            "x22": float(np.linalg.norm(X_xi[n_m:, n_m:], 2) / scale),
            "x11": float(np.linalg.norm(X_xi[:n_m, :n_m], 2) / scale)}

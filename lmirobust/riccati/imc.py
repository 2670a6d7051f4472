"""Closed-form route of the 1- and 2-block IMC problems: the disturbance-feedforward H∞ controller.

In the sensitivity and mixed IMC problems (thesis 5.50–5.57) the controller sees
only the weighted disturbance d̂ = W_i w. With Q̃ = Q W_i (W_i biproper and
minimum phase, so Q = Q̃ W_i⁻¹ is stable when Q̃ is) the plant becomes

    x⁺ = A x + B₁ w + B₂ u,  z = C₁ x + D₁₁ w + D₁₂ u,  y = w,

a *disturbance-feedforward* problem (C₂ = 0, D₂₁ = I, A stable). Its H∞
output-feedback solution is exact with a copy of the plant as observer: the
controller knows w = y and u, so x̂⁺ = A x̂ + B₁ y + B₂ u reproduces x, and the
full-information central law u = K_x x + K_w w (thesis 3.20, from the X-Riccati
equation alone) can be applied to x̂:

    Q̃ = (A + B₂K_x, B₁ + B₂K_w, K_x, K_w).

The closed loop w → z equals the full-information closed loop (the error
x − x̂ is identically zero and its dynamics are those of A, stable), so γ is
achievable exactly when the full-information conditions hold. This avoids the
filter Riccati equation, whose pencil for C₂ = 0 carries the (near-unit-circle)
modes of the weights and fails for near-integrating weights (measured: the
generic route returned γ up to 10³× the optimum).
"""

from __future__ import annotations

import numpy as np

from .hinf import full_information, gamma_iteration
from .norms import hinf_norm_pencil

__all__ = ["disturbance_feedforward", "df_gamma_iteration", "df_controller", "is_disturbance_feedforward",
           "df_output_feedback"]


def disturbance_feedforward(A, B1, B2, C1, D11, D12, gamma: float, tol: float = 1e-10):
    """Controller matrices (Ak, Bk, Ck, Dk) of Q̃ at level γ, or (None, reason): the case y = w
    (C₂ = 0, D₂₁ = I) of :func:`df_output_feedback`."""
    nw = B1.shape[1]
    return df_output_feedback(A, B1, B2, C1, np.zeros((nw, A.shape[0])), D11, D12, np.eye(nw), gamma, tol)


def df_gamma_iteration(A, B1, B2, C1, D11, D12, dt, *, lower: float = 0.0, rtol: float = 1e-6,
                       progress: bool | None = None):
    """Bisection on γ for the disturbance-feedforward problem, accepting a level only on a verified loop."""
    import control

    nx = A.shape[0]

    def accept(gamma):
        out, reason = disturbance_feedforward(A, B1, B2, C1, D11, D12, gamma)
        if out is None:
            return None, reason
        Ak, Bk, Ck, Dk, fi = out
        # closed loop with the plant copy: states [x; x̂]
        Acl = np.block([[A, B2 @ Ck], [np.zeros((Ak.shape[0], nx)), Ak]])
        Bcl = np.vstack([B1 + B2 @ Dk, Bk])
        Ccl = np.hstack([C1, D12 @ Ck])
        Dcl = D11 + D12 @ Dk
        closed = control.StateSpace(Acl, Bcl, Ccl, Dcl, dt)
        value = hinf_norm_pencil(closed).value
        if not np.isfinite(value) or value > gamma * (1 + 1e-9):
            return None, f"the closed-loop norm {value:.10g} exceeds γ"
        return (Ak, Bk, Ck, Dk, fi), None

    return gamma_iteration(accept, lower, rtol=rtol, progress=progress, label="IMC γ-iteration")


def df_controller(A, B1, B2, C1, D11, D12, dt, gamma: float | None = None):
    """Q̃ at level ``gamma`` (or at the bisection's optimum when None), as ``(Q̃, γ, fi, history)``.

    Raises
    ------
    InfeasibleError
        ``gamma`` is below the optimum.
    """
    import control

    from ..exceptions import InfeasibleError

    if gamma is None:
        it = df_gamma_iteration(A, B1, B2, C1, D11, D12, dt)
        (Ak, Bk, Ck, Dk, fi), level, history = it.controller, it.gamma, it.history
    else:
        out, reason = disturbance_feedforward(A, B1, B2, C1, D11, D12, gamma)
        if out is None:
            raise InfeasibleError(f"γ = {gamma:.10g} is not achievable: {reason}", gamma=gamma, status="riccati")
        (Ak, Bk, Ck, Dk, fi), level, history = out, float(gamma), ()
    return control.StateSpace(Ak, Bk, Ck, Dk, dt), level, fi, history


def is_disturbance_feedforward(A, B1, C2, D21, margin: float = 1e-9) -> bool:
    """True when w can be rebuilt from y by a stable observer: D₂₁ square invertible and A − B₁D₂₁⁻¹C₂ stable."""
    if D21.shape[0] != D21.shape[1] or D21.size == 0 or np.linalg.cond(D21) > 1e10:
        return False
    Aw = A - B1 @ np.linalg.solve(D21, C2)
    return A.size == 0 or float(np.max(np.abs(np.linalg.eigvals(Aw)))) < 1.0 - margin


def df_output_feedback(A, B1, B2, C1, C2, D11, D12, D21, gamma: float, tol: float = 1e-10):
    """The general disturbance-feedforward output-feedback controller at γ (D₂₂ = 0), or (None, reason).

    With E = D₂₁⁻¹ the observer x̂⁺ = A x̂ + B₁ŵ + B₂u, ŵ = E(y − C₂x̂) reproduces w exactly
    (the error obeys e⁺ = (A − B₁EC₂)e, stable by assumption), so the full-information law
    u = K_x x̂ + K_w ŵ achieves the full-information closed loop:

        C_k = K_x − K_w E C₂,  D_k = K_w E,  A_k = A − B₁EC₂ + B₂C_k,  B_k = B₁E + B₂D_k.

    (the disturbance-feedforward problem of Zhou, Doyle & Glover 1996, there in continuous time;
    the algebra is the same.)
    The module's :func:`disturbance_feedforward` is the case C₂ = 0, D₂₁ = I.
    """
    fi, reason = full_information(A, B1, B2, C1, D11, D12, gamma, tol)
    if fi is None:
        return None, reason
    nw = B1.shape[1]
    Kw = -np.linalg.solve(fi["D22"], fi["Delta"][nw:, :nw])
    Kx = fi["F2"] - Kw @ fi["F1"]
    E = np.linalg.inv(D21)
    Ck = Kx - Kw @ E @ C2
    Dk = Kw @ E
    return (A - B1 @ E @ C2 + B2 @ Ck, B1 @ E + B2 @ Dk, Ck, Dk, fi), None

"""LQ implicit model following in the IMC scheme (thesis §5.3, eqs. 5.26–5.41): the industrial baseline.

The model x⁺ = A_m x + B_m u, y = C_m x (D_m = 0) should behave like the implicit
reference model y⁺ = A_r y. The one-step model-following error is
y⁺ − A_r y = (C_m A_m − A_r C_m) x + C_m B_m u, so the cost
Σ (y⁺ − A_r y)ᵀ Q_w (y⁺ − A_r y) + uᵀ R u is the LQ cost with (5.32)

    W₁₁ = (C_mA_m − A_rC_m)ᵀ Q_w (C_mA_m − A_rC_m),  W₁₂ = (C_mA_m − A_rC_m)ᵀ Q_w C_mB_m,
    W₂₂ = (C_mB_m)ᵀ Q_w C_mB_m + R,

whose optimal state feedback u = F x (5.34–5.35) is computed as an H2 state-feedback
problem with z = [Q_w^{1/2}(C_mA_m − A_rC_m) x + Q_w^{1/2}C_mB_m u; R^{1/2} u] (x₀ white,
unit intensity, as the thesis assumes), so :func:`lmirobust.h2_state_feedback` solves it by
both routes (DARE and LMI) and cross-checks them. The static decoupler S = [(C_m + D_mF)(I −
A_m − B_mF)⁻¹B_m + D_m]⁻¹ (5.37) makes the controlled model Type 1, and the IMC
controller is (5.40–5.41)

    Q(z) = (A_m + B_mF, B_m S, F, S),   Q_imf = Q·G_f,

with the optional first-order filter G_f of (5.13–5.14) on the error r − d̂. The loop is
the classical IMC one (sign −1): u = Q_imf (r − d̂).
"""

from __future__ import annotations

import dataclasses

import control
import numpy as np
import scipy.linalg as sla

from ... import _validation as V
from ...exceptions import AssumptionError, DimensionError
from ...results import ImcResult
from ...synthesis import h2_state_feedback
from .loop import detuning_filter, feedback_from_imc, stable_model

__all__ = ["lq_imf"]


def lq_imf(Gm, Ar, Qw=None, R=None, method: str = "riccati", *, filter_time_constant: float | None = None,
           check=True) -> ImcResult:
    """The LQ implicit-model-following IMC controller (thesis 5.26–5.41).

    Parameters
    ----------
    Gm : system
        Stable, square model with D_m = 0 (p outputs = m inputs).
    Ar : (p, p) array
        Implicit reference model y⁺ = A_r y (e.g. diag(e^{−T/τᵢ})).
    Qw, R : arrays, optional
        Weights on the model-following error and on u (default I and 10⁻²·I).
    method : {"riccati", "lmi"}
        Route of the LQ gain; with ``check=True`` the other route must agree.
    filter_time_constant : float, optional
        τ_f of the error filter G_f (5.13–5.14); none by default.
    check : bool
        Also compute the LQ gain by the other route and require agreement (1e-6).

    Returns
    -------
    ImcResult
        ``controller`` = Q_imf (sign −1: u = Q(r − d̂)), ``gamma`` = the LQ (H2) cost,
        ``feedback`` = K = Q(I − G_m Q)⁻¹, ``extras``: ``F``, ``S``.
    """
    G = stable_model(Gm)
    A, B, C, D = (np.asarray(M, dtype=float) for M in (G.A, G.B, G.C, G.D))
    p, m = C.shape[0], B.shape[1]
    if p != m:
        raise DimensionError(f"LQ implicit model following needs a square model, got {p}x{m}")
    if np.any(D):
        raise AssumptionError("LQ implicit model following assumes D_m = 0 (y⁺ would involve u⁺); use a "
                              "strictly proper model (zero-order-hold discretisation gives one)")
    Ar = V.real_matrix(Ar, "Ar", shape=(p, p))
    Qw = np.eye(p) if Qw is None else V.real_matrix(Qw, "Qw", shape=(p, p))
    R = 1e-2 * np.eye(m) if R is None else V.real_matrix(R, "R", shape=(m, m))
    Qh, Rh = _root(Qw, "Qw"), _root(R, "R")
    error_x, error_u = C @ A - Ar @ C, C @ B
    C1 = np.vstack([Qh @ error_x, np.zeros((m, A.shape[0]))])
    D12 = np.vstack([Qh @ error_u, Rh])
    n = A.shape[0]
    plant = control.ss(A, np.hstack([np.eye(n), B]), C1, np.hstack([np.zeros((p + m, n)), D12]), G.dt)
    lq = h2_state_feedback(plant, m, method=method, check="full" if check else False)
    F = np.asarray(lq.controller.D, dtype=float)
    Acl = A + B @ F
    dc = (C + D @ F) @ np.linalg.solve(np.eye(n) - Acl, B) + D
    if np.linalg.cond(dc) > 1e12:
        raise AssumptionError("the controlled model has a singular steady-state gain: no static decoupler (5.37)")
    S = np.linalg.inv(dc)
    Q = control.ss(Acl, B @ S, F, S, G.dt)
    if filter_time_constant is not None:
        Q = Q * detuning_filter(filter_time_constant, G.dt, size=p)
    fields = {f.name: getattr(lq, f.name) for f in dataclasses.fields(lq)}
    fields["controller"] = Q
    return ImcResult(**fields, feedback=feedback_from_imc(Q, G, -1), problem="lq-imf", sign=-1,
                     extras={"F": F, "S": S, "Ar": Ar, "lq": lq})


def _root(M, name):
    M = (M + M.T) / 2
    w = np.linalg.eigvalsh(M)
    if np.min(w) < -1e-12 * max(1.0, np.max(np.abs(w))):
        raise AssumptionError(f"{name} must be positive semidefinite")
    return np.real(sla.sqrtm(M))

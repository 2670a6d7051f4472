"""Convex Youla-Q IMC design with an FIR controller; the SDP is in :mod:`lmirobust.lmi.imc_fir`.

The criteria are those of :func:`lmirobust.design.imc.syn.imc_syn` (without the
1-block regularisation, which an FIR Q does not need). Because the optimum over
FIR controllers of length L is computed *exactly* (a convex problem), γ(L) is a
certified upper bound on the rational optimum that decreases with L — a check on
``imc_syn`` that neither the Riccati route nor the full-order LMI provides.

Time-domain constraints (SISO models): the nominal reference-step response of
the 1-DOF loop, y = T r with T = −sign·G_m Q, and its control signal
u = −sign·Q r are linear in the taps, so ``overshoot`` (y_t ≤ 1 + overshoot),
``undershoot`` (y_t ≥ −undershoot) and ``u_max`` (``|u_t| ≤ u_max``) are linear
inequalities over a ``horizon``; they imply the Type-1 equality Σθ_k = 1/(−sign·G_m(1)).
"""

from __future__ import annotations

import dataclasses

import control
import numpy as np

from ... import _validation as V
from ...analysis import hinf_norm
from ...exceptions import DimensionError, InvalidOptionError
from ...lmi.imc_fir import fir_model_matching
from ...reduction import balred
from ...results import ImcResult, SynthesisResult
from ...systems import lft
from ...verify import enforce, verify
from .loop import feedback_sign, feedback_from_imc, static_gain, stable_model
from .syn import imc_plant

__all__ = ["imc_fir_syn", "fir_system"]


def fir_system(taps: np.ndarray, dt) -> control.StateSpace:
    """Q(z) = Σ_k taps[k] z^{−k} as a state-space system (a delay line on the input)."""
    taps = np.asarray(taps, dtype=float)
    L, m, p = taps.shape
    n = p * (L - 1)
    A = np.zeros((n, n))
    if n:
        A[p:, :-p] = np.eye(n - p)
    B = np.zeros((n, p))
    if n:
        B[:p] = np.eye(p)
    C = np.hstack([taps[k] for k in range(1, L)]) if L > 1 else np.zeros((m, 0))
    return control.ss(A, B, C, taps[0], dt)


def _minimal(sys):
    if sys.nstates == 0:
        return sys
    return balred(sys, method="truncate", tol=1e-12 * max(1.0, float(np.max(np.abs(sys.D))) if sys.D.size else 1.0)).reduced


def imc_fir_syn(Gm, Wo=None, Wi=None, problem: str = "mixed", length: int = 20, *, sign: int = 1,
                overshoot: float | None = None, undershoot: float | None = None, u_max: float | None = None,
                horizon: int | None = None, solver: str | None = None, strict: bool = True) -> ImcResult:
    """The H∞-optimal FIR IMC controller of ``length`` taps for an IMC criterion (one SDP).

    One route, verified independently: a convex FIR bound on the rational optimum, verified on its
    closed loop.

    Parameters
    ----------
    Gm, Wo, Wi, problem, sign
        As in :func:`lmirobust.design.imc.syn.imc_syn`.
    length : int
        Number of taps L (Q = Σ_{k<L} Q_k z^{−k}).
    overshoot, undershoot, u_max : float, optional
        Step-response bounds (SISO models only; see the module docstring).
    horizon : int, optional
        Samples over which the step bounds are imposed (default 4·L).
    solver : str, optional
        cvxpy solver of the FIR SDP (default clarabel).
    strict : bool
        A failed verification raises ``VerificationError`` (``False``: a ``VerificationWarning``).

    Returns
    -------
    ImcResult
        ``controller`` = the FIR Q, ``gamma`` = its verified criterion, ``gamma_opt`` = the SDP
        optimum, ``extras["taps"]`` (L×m×p).
    """
    sign = feedback_sign(sign)
    G = stable_model(Gm)
    if not isinstance(length, (int, np.integer)) or length < 1:
        raise InvalidOptionError(f"length must be a positive integer, got {length!r}")
    P, nmeas, ncon = imc_plant(G, Wo, Wi, problem, sign, epsilon=0.0)
    nz, nw = P.noutputs - nmeas, P.ninputs - ncon
    T1, T2, T3 = (_minimal(P[:nz, :nw]), _minimal(P[:nz, nw:]), _minimal(P[nz:, :nw]))
    constraints = _step_constraints(G, sign, length, overshoot, undershoot, u_max, horizon)
    taps, gamma_sdp, info = fir_model_matching(T1, T2, T3, int(length), step_constraints=constraints, solver=solver)
    Q = fir_system(taps, G.dt)
    closed = lft(P, Q, nmeas, ncon)
    achieved = hinf_norm(closed, method="pencil").value
    result = SynthesisResult(Q, closed, max(achieved * (1 + 1e-9), gamma_sdp), "lmi", {}, info, norm="hinf",
                             gamma_opt=gamma_sdp)
    result = enforce(result, verify(result), strict)
    fields = {f.name: getattr(result, f.name) for f in dataclasses.fields(result)}
    return ImcResult(**fields, feedback=feedback_from_imc(Q, G, sign), problem=f"fir-{problem}", sign=sign,
                     extras={"taps": taps, "length": int(length)})


def _step_constraints(G, sign, L, overshoot, undershoot, u_max, horizon):
    if overshoot is None and undershoot is None and u_max is None:
        return []
    if G.ninputs != 1 or G.noutputs != 1:
        raise DimensionError("step-response constraints are implemented for SISO models only")
    N = 4 * L if horizon is None else int(horizon)
    steps = np.arange(N)
    s = control.step_response(G, T=steps * (1.0 if G.dt is True else G.dt)).outputs.reshape(-1)
    s = s * (-sign)
    rows = []
    # y_t = Σ_k θ_k s_{t−k}
    for t in range(N):
        coeff = np.zeros(L)
        for k in range(min(L, t + 1)):
            coeff[k] = s[t - k]
        if overshoot is not None:
            rows.append((coeff, 1.0 + V.positive_float(overshoot, "overshoot", allow_zero=True)))
        if undershoot is not None:
            rows.append((-coeff, V.positive_float(undershoot, "undershoot", allow_zero=True)))
        if u_max is not None:
            cu = np.zeros(L)
            cu[: min(L, t + 1)] = -sign
            bound = V.positive_float(u_max, "u_max")
            rows += [(cu, bound), (-cu, bound)]
    # Type 1: Σθ_k = 1/(−sign·G(1)) (so that the bounds are about a response that settles at 1)
    level = 1.0 / float(-sign * static_gain(G)[0, 0])
    rows += [(np.ones(L), level), (-np.ones(L), -level)]
    return [(c.reshape(L, 1, 1), u) for c, u in rows]

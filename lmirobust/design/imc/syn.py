"""Weighted model-matching IMC synthesis (thesis §5.4.1, eqs. 5.43–5.61): the controller is Q itself.

For a stable model G_m (p×m) the nominal IMC loop maps are affine in Q
(S = I + sign·G_m Q, see :mod:`lmirobust.design.imc`), so every weighted H∞
criterion is a *model-matching* problem F_l(P, Q) = P₁₁ + P₁₂ Q P₂₁ with
P₂₂ = 0 (5.45–5.46). With output weight W_o (p×p) and input weight W_i (p×p):

* ``"sensitivity"`` (1-block, 5.50–5.53): ‖W_o S W_i‖∞;
  P₁₁ = W_o W_i, P₁₂ = sign·W_o G_m, P₂₁ = W_i.
* ``"mixed"`` (2-block, 5.54–5.57): ‖[W_o S W_i; Q W_i]‖∞ (disturbance rejection and
  robustness to additive error); P₁₁ = [W_o W_i; 0], P₁₂ = [sign·W_o G_m; I], P₂₁ = W_i.
* ``"four_block"`` (5.58–5.61): ‖[[W_o S W_i, W_o S G_m], [Q W_i, Q G_m]]‖∞ (output and
  input perturbations; S G_m = G_m + sign·G_m Q G_m needs G_m twice, as the two A_p
  blocks of 5.61 show); P₁₁ = [[W_o W_i, W_o G_m], [0, 0]], P₁₂ = [sign·W_o G_m; I],
  P₂₁ = [W_i, G_m].

Since P₂₂ = 0 the closed-loop state matrix is block triangular with the blocks of P
and of Q, so the verified closed-loop stability of ``hinf_syn`` proves Q stable.

The 1-block problem is *singular* when G_m is strictly proper (D₁₂ = W_o G_m(∞) = 0,
always so for a zero-order-hold model): the Riccati route needs D₁₂ of full column
rank. It is regularised by the extra output ε·Q W_i (``epsilon``, default
10⁻³ times the size of the weights), which changes γ by O(ε) and is reported; both
routes solve the same regularised problem.
"""

from __future__ import annotations

import dataclasses

import control
import numpy as np

from ... import _validation as V
from ..._frequency import not_stable
from ...analysis import hinf_norm
from ...exceptions import AssumptionError, DimensionError
from ...results import ImcResult, SynthesisResult
from ...riccati.imc import df_controller
from ...synthesis import route_crosscheck, hinf_syn
from ...systems import discretize_weight, lft
from ...verify import SYNTHESIS_TOL, enforce, verify
from .loop import feedback_sign, feedback_from_imc, stable_model

__all__ = ["imc_plant", "imc_syn"]

_PROBLEMS = ("sensitivity", "mixed", "four_block")


def gain_system(M, dt, rows_offset: int = 0) -> control.StateSpace:
    """A static gain (with ``rows_offset`` zero rows on top)."""
    M = np.atleast_2d(np.asarray(M, dtype=float))
    if rows_offset:
        M = np.vstack([np.zeros((rows_offset, M.shape[1])), M])
    return control.ss(np.zeros((0, 0)), np.zeros((0, M.shape[1])), np.zeros((M.shape[0], 0)), M, dt)


def _weight(W, dt, size, name):
    if W is None:
        return gain_system(np.eye(size), dt)
    Wd = discretize_weight(W, dt, name=name)
    if Wd.ninputs == 1 and Wd.noutputs == 1 and size > 1:
        Wd = control.append(*([Wd] * size))
    if (Wd.noutputs, Wd.ninputs) != (size, size):
        raise DimensionError(f"{name} is {Wd.noutputs}x{Wd.ninputs}; it must be {size}x{size} (or SISO, repeated)")
    return Wd


def imc_plant(Gm, Wo=None, Wi=None, problem: str = "mixed", sign: int = 1, epsilon: float | None = None):
    """The model-matching generalized plant of an IMC problem and its (nmeas, ncon).

    Returns
    -------
    P : control.StateSpace
        Inputs [w; u], outputs [z; y] with y = P₂₁ w (the controller's input is d̂ = W_i·w).
    nmeas, ncon : int
    """
    V.choice(problem, "problem", _PROBLEMS)
    sign = feedback_sign(sign)
    G = stable_model(Gm)
    p, m, dt = G.noutputs, G.ninputs, G.dt
    if problem == "sensitivity" and p != m:
        raise DimensionError(f"the 1-block sensitivity problem needs a square model (thesis §5.4.1); Gm is {p}x{m}. "
                             "Use problem='mixed' or 'four_block'")
    W_o, W_i = _weight(Wo, dt, p, "Wo"), _weight(Wi, dt, p, "Wi")
    # One realization of each weight, shared by every channel it acts on (two copies of a
    # near-integrating W_o, one of them uncontrollable from u, break both routes):
    # P = diag(W_o, I, I) · H · diag(W_i, I) with a static-or-G inner map H.
    Ip, Im = np.eye(p), np.eye(m)
    if problem == "four_block":
        # inputs [W_i w1; w2; u] → outputs [d̂ + G(w2 + sign·u) ; u ; d̂ + G w2], d̂ = W_i w1
        G_twice = control.append(G, G)
        left = np.array([[1, 0], [0, 0], [0, 1]])
        H = (gain_system(np.kron(left, Ip), dt) * G_twice
             * gain_system(np.block([[np.zeros((m, p)), Im, sign * Im], [np.zeros((m, p)), Im, np.zeros((m, m))]]), dt)
             + gain_system(np.block([[Ip, np.zeros((p, 2 * m))], [np.zeros((m, p + m)), Im], [Ip, np.zeros((p, 2 * m))]]),
                       dt))
        P = control.append(W_o, gain_system(Im, dt), gain_system(Ip, dt)) * H * control.append(W_i, gain_system(np.eye(2 * m), dt))
        return P, p, m
    eps = 1.0
    if problem == "sensitivity":
        eps = _default_epsilon(W_o, W_i) if epsilon is None else V.positive_float(epsilon, "epsilon", allow_zero=True)
    # inputs [W_i w; u] → outputs [W_i w + sign·G u; eps·u; W_i w]
    H = (gain_system(np.vstack([Ip, np.zeros((m, p)), np.zeros((p, p))]), dt) * G * gain_system(np.hstack([np.zeros((m, p)),
                                                                                                     sign * Im]), dt)
         + gain_system(np.block([[Ip, np.zeros((p, m))], [np.zeros((m, p)), eps * Im], [Ip, np.zeros((p, m))]]), dt))
    P = control.append(W_o, gain_system(Im, dt), gain_system(Ip, dt)) * H * control.append(W_i, gain_system(Im, dt))
    return P, p, m


def _default_epsilon(W_o, W_i) -> float:
    scale = hinf_norm(W_o, method="pencil").value * hinf_norm(W_i, method="pencil").value
    return 1e-3 * max(scale, 1e-12)


def imc_syn(Gm, Wo=None, Wi=None, problem: str = "mixed", method: str = "lmi", *, sign: int = 1,
            epsilon: float | None = None, check=True, gamma: float | None = None, strict: bool = True) -> ImcResult:
    """H∞-optimal IMC controller for a weighted model-matching criterion (thesis 5.50–5.61).

    Parameters
    ----------
    Gm : system
        Stable discrete model (p×m).
    Wo, Wi : system or array, optional
        Output and input weights (p×p, or SISO repeated; continuous ones are discretised
        by the bilinear map); default identity. Stable; ``Wi`` also biproper and minimum
        phase (5.49).
    problem : {"sensitivity", "mixed", "four_block"}
    method : {"lmi", "riccati"}
        ``"lmi"``: :func:`lmirobust.hinf_syn`'s projection LMIs on the model-matching plant;
        ``"riccati"``: the disturbance-feedforward closed form (:mod:`lmirobust.riccati.imc`) for
        the 1- and 2-block problems, the two-Riccati central controller for the 4-block one.
    sign : {+1, -1}
        Loop convention of Q (see :mod:`lmirobust.design.imc`).
    epsilon : float, optional
        Regularisation of the 1-block problem (ignored by the others).
    check : bool
        Also run the other route; the optimal γ must agree to 1e-4 (``VerificationError``).
    strict : bool
        A failed verification raises ``VerificationError`` (``False``: a ``VerificationWarning``).
    gamma : float, optional
        A fixed level instead of the optimum.

    Returns
    -------
    ImcResult
        ``controller`` = Q (stable, verified), ``feedback`` = K, ``gamma``, ``gamma_opt``,
        ``problem``, ``extras["epsilon"]``.

    Raises
    ------
    AssumptionError
        Unstable G_m (use :func:`lmirobust.ncfsyn` for unstable plants), weights that are
        unstable, a W_i that is not biproper and minimum phase.
    DimensionError
        Non-square model for the 1-block problem; weights of the wrong size.
    """
    V.choice(method, "method", ("lmi", "riccati"))
    G = stable_model(Gm)
    P, nmeas, ncon = imc_plant(G, Wo, Wi, problem, sign, epsilon)
    eps = None
    if problem == "sensitivity":
        eps = _default_epsilon(_weight(Wo, G.dt, G.noutputs, "Wo"), _weight(Wi, G.dt, G.noutputs, "Wi")) \
            if epsilon is None else float(epsilon)
    routes = {"lmi": lambda: _lmi_route(P, nmeas, ncon, gamma),
              "riccati": lambda: _riccati_route(G, Wo, Wi, problem, sign, eps, P, gamma)}
    primary = routes[method]()
    crosscheck = None
    if check:
        other = routes["riccati" if method == "lmi" else "lmi"]()
        crosscheck = route_crosscheck(primary, other, SYNTHESIS_TOL)
    primary = enforce(primary, verify(primary, crosscheck=crosscheck), strict)
    fields = {f.name: getattr(primary, f.name) for f in dataclasses.fields(primary)}
    return ImcResult(**fields, feedback=feedback_from_imc(primary.controller, G, sign), problem=problem, sign=sign,
                     extras={"epsilon": eps, "nmeas": nmeas, "ncon": ncon})


def _lmi_route(P, nmeas, ncon, gamma) -> SynthesisResult:
    return hinf_syn(P, nmeas, ncon, method="lmi", gamma=gamma, check=False)


def _riccati_route(G, Wo, Wi, problem, sign, eps, P, gamma) -> SynthesisResult:
    if problem == "four_block":
        return hinf_syn(P, G.noutputs, G.ninputs, method="riccati", gamma=gamma, check=False)
    dt, p, m = G.dt, G.noutputs, G.ninputs
    W_o, W_i = _weight(Wo, dt, p, "Wo"), _weight(Wi, dt, p, "Wi")
    W_i_inv = biproper_inverse(W_i)
    # z = [W_o (W_i w + sign·G u); eps·u], measurement y = w (Q̃ = Q W_i)
    second = 1.0 if eps is None else eps
    H = (gain_system(np.vstack([np.eye(p), np.zeros((m, p))]), dt) * W_o * (W_i * gain_system(np.hstack([np.eye(p),
         np.zeros((p, m))]), dt) + sign * G * gain_system(np.hstack([np.zeros((m, p)), np.eye(m)]), dt))
         + gain_system(np.hstack([np.zeros((m, p)), second * np.eye(m)]), dt, rows_offset=p))
    A, B, C, D = (np.asarray(M, dtype=float) for M in (H.A, H.B, H.C, H.D))
    B1, B2, D11, D12 = B[:, :p], B[:, p:], D[:, :p], D[:, p:]
    Q_tilde, level, fi, history = df_controller(A, B1, B2, C, D11, D12, dt, gamma)
    Q = Q_tilde * W_i_inv
    closed = lft(P, Q, G.noutputs, G.ninputs)
    return SynthesisResult(Q, closed, level, "riccati", {"X": fi["X"]}, norm="hinf", gamma_opt=level,
                           history=history)


def biproper_inverse(W) -> control.StateSpace:
    D = np.asarray(W.D, dtype=float)
    if np.linalg.cond(D) > 1e12:
        raise AssumptionError("Wi must be biproper (invertible feedthrough): the IMC controller is Q = Q̃·Wi⁻¹")
    Dinv = np.linalg.inv(D)
    A = np.asarray(W.A, float) - np.asarray(W.B, float) @ Dinv @ np.asarray(W.C, float)
    if A.size and not_stable(A):
        raise AssumptionError("Wi has zeros on or outside the unit circle: weights must be minimum phase (thesis "
                              "5.49), otherwise Q = Q̃·Wi⁻¹ is unstable")
    return control.StateSpace(A, np.asarray(W.B, float) @ Dinv, -Dinv @ np.asarray(W.C, float), Dinv, W.dt)

"""2-DOF IMC model-following design (thesis §5.5, eqs. 5.77–5.102), both routes.

Start from the 2-DOF loop-shaping plant of (3.87–3.88) for the shaped model
G_s = G_m W₁ (inputs [r; φ; u], measurements β = ρr and y, see
:func:`lmirobust.design.loopshaping.lsdp_2dof_plant`) and replace the measured y by
the IMC signal d̂ = y − G_s u. This adds the on-line model (a second copy of the
states of G_s, driven by u: the two A_p blocks of 5.90–5.92) and makes P₂₂ = 0:
a model-matching problem whose controller is the 2-DOF IMC pair,

    u = Q₁' β + Q₂ d̂,   i.e.   u = Q₁ r + Q₂ d̂  with Q₁ = ρ Q₁'   (sign +1).

For a stable G_s the pairs (Q₁, Q₂) are exactly the stabilising 2-DOF controllers
(K₂ = Q₂(I + G_s Q₂)⁻¹, K₁ = (I − K₂G_s) Q₁), so the optimal γ equals that of
:func:`lmirobust.lsdp_2dof`: an independent check.

Routes: ``"lmi"`` — :func:`lmirobust.hinf_syn` on the IMC plant; ``"riccati"`` — the
measurement is [ρr; d̂] = diag(ρI, M̃⁻¹)·[r; φ] (d̂ = M̃⁻¹φ nominally), biproper and
minimum phase, so the disturbance-feedforward closed form applies (Q̃ = Q·diag(ρI, M̃⁻¹),
see :mod:`lmirobust.riccati.imc`). Type-1 prefilter scaling (5.10–5.11): Q₁ ← Q₁ S with
S = (G_s(1) Q₁(1))⁻¹, so that the nominal r → y map has unit steady-state gain.
For G_m the controller is Q₁,m = W₁ Q₁ S and Q₂,m = W₁ Q₂ (d̂ = y − G_m W₁u).
"""

from __future__ import annotations

import dataclasses

import control
import numpy as np

from ... import _validation as V
from ...exceptions import AssumptionError, DimensionError, InfeasibleError, InvalidOptionError
from ...results import ImcResult, SynthesisResult
from ...robust_stabilization import ncf_margin
from ...riccati.hinf import full_information
from ...riccati.imc import df_controller, df_gamma_iteration
from ...synthesis import hinf_syn
from ...systems import GeneralizedPlant, discretize_weight, lft
from ...verify import SYNTHESIS_TOL, compare_routes, enforce, verify
from ..loopshaping import lsdp_2dof_plant
from .loop import feedback_from_imc, stable_model, static_gain, type2_correction
from .ncf import shaped_model, ncf_imc_plant
from .syn import biproper_inverse, gain_system

__all__ = ["imc_2dof", "imc_2dof_plant", "conjecture_5_5_1"]


def imc_2dof_plant(Gs, Mo, rho: float) -> GeneralizedPlant:
    """The IMC form of (3.87–3.88): the y measurement replaced by d̂ = y − G_s u (model copy added)."""
    gp = lsdp_2dof_plant(Gs, Mo, rho)
    A, B, C, D = (np.asarray(X, dtype=float) for X in (Gs.A, Gs.B, Gs.C, Gs.D))
    n, p = A.shape[0], C.shape[0]
    N = gp.nx
    AP = np.block([[gp.A, np.zeros((N, n))], [np.zeros((n, N)), A]])
    B1 = np.vstack([gp.B1, np.zeros((n, gp.nw))])
    B2 = np.vstack([gp.B2, B])
    C1 = np.hstack([gp.C1, np.zeros((gp.nz, n))])
    C2 = np.hstack([gp.C2, np.vstack([np.zeros((p, n)), -C])])
    D22 = gp.D22 - np.vstack([np.zeros((p, D.shape[1])), D])
    return GeneralizedPlant.from_blocks(AP, B1, B2, C1, C2, gp.D11, gp.D12, gp.D21, D22, Gs.dt)


def imc_2dof(Gm, W1, Mo, rho: float = 1.0, method: str = "lmi", gamma: float | None = None, *, check=True,
             strict: bool = True, tracking_type: int = 1, W2=None, prefilter_type: int | None = None,
             internal_model=None) -> ImcResult:
    """2-DOF IMC controller that robustly follows the reference model M_o (thesis Theorem 5.5.1).

    Parameters
    ----------
    Gm : system
        Stable, square discrete model.
    W1 : system or None
        Stable precompensator (near-integrators for integral action).
    Mo : system
        Reference model (continuous ones are discretised by the bilinear map).
    rho : float
        Weight of model following against robust stability.
    method : {"lmi", "riccati"}
    gamma : float, optional
        ``None``: the optimum; a number: the controller at that level.
    check : bool
        Run the other route too; the optimal levels must agree to 1e-4.
    strict : bool
        A failed verification raises ``VerificationError`` (``False``: a ``VerificationWarning``).
    tracking_type : {1, 2}
        1: the prefilter is scaled statically for unit steady-state gain (5.11).  2 (§8.4): the
        conditions (5.12) are imposed exactly by the FIR correction of
        :func:`lmirobust.design.imc.type2_correction` on the feedback Q₂,m (ramp disturbances
        rejected, for perturbed plants too) and on the prefilter (ramps tracked nominally).  Pair it
        with a W1 holding stable approximations of double integrators, as the thesis does, so the
        correction stays close to I and the H∞ design is barely changed.
    prefilter_type : {1, 2}, optional
        The type of the reference path alone (default ``tracking_type``).  ``tracking_type=2,
        prefilter_type=1`` rejects ramp disturbances (Type-2 feedback) while the prefilter keeps its
        static Type-1 scaling: a Type-2 reference path has ∫(r − y)dt = 0 for a step, so its step
        response must overshoot by as much area as it lags (measured on the glass tube: 50 % OD
        overshoot), and nominal r → y = G_m Q₁,m does not depend on Q₂,m.
    W2 : system or array, optional
        Stable, minimum-phase output weight (thesis Fig. 8.18: a static diagonal one; a scalar, vector
        (diagonal) or matrix is a static gain).  The design
        runs on G_s = W₂ G_m W₁ in shaped coordinates; the implemented pair is Q₂,m = W₁ Q₂ W₂ and
        Q₁,m = W₁ Q₁ S W₂ with S = (G_s(1) Q₁(1))⁻¹, so r → y keeps unit steady-state gain:
        W₂(1)⁻¹·I·W₂(1) = I.
    internal_model : system, optional
        The model G̃ the implemented IMC loop holds (default G_m).  The H∞ design runs on G_m; the
        Type-2 corrections, ``feedback`` and ``model_margin`` are for G̃.  Give it when G_m leaves
        out output delays that the loop's model has (G̃ = D_out G_m, the glass tube of §8.4): the
        conditions (5.12) are on the loop's H = G̃Q, and with H = D_out H₀, H₀(1) = I,
        H₀'(1) = 0 the derivative is H'(1) = D_out'(1) = −diag(τᵢ), so a correction made on G_m
        leaves each delayed output a steady ramp error of slope·τᵢ samples — Type 1 in effect.
        G̃ must be stable, with G_m's dimensions, sample time and steady-state gain.

    Returns
    -------
    ImcResult
        ``controller`` = Q₂,m (feedback IMC controller for G̃, sign +1), ``prefilter`` = Q₁,m
        (Type-1 scaled, or Type-2 corrected), ``feedback`` = K₂ = Q₂,m(I + G̃ Q₂,m)⁻¹, ``gamma``, ``gamma_opt``,
        ``extras``: ``q1_shaped``, ``q2_shaped``, ``scaling`` (S), ``shaped_plant``, ``weights`` (W₁, W₂),
        ``input_maps`` (F₁, F₂ with Q₁,m = W₁Q₁F₁, Q₂,m = W₁Q₂F₂: S W₂ and W₂ for Type 1, W₂C₁ and W₂C₂ with the
        FIR corrections C of Type 2),
        ``tracking_type``, ``model_margin`` = b(G̃, K₂) (what the Type-2 correction costs in robustness).
    """
    rho = V.positive_float(rho, "rho")
    V.choice(method, "method", ("lmi", "riccati"))
    V.choice(tracking_type, "tracking_type", (1, 2))
    prefilter_type = tracking_type if prefilter_type is None else V.choice(prefilter_type, "prefilter_type", (1, 2))
    if prefilter_type > tracking_type:
        raise InvalidOptionError("prefilter_type=2 needs tracking_type=2 (the prefilter's correction is built on the "
                                 "Type-2 feedback)")
    G, W1s, W2s, Gs = shaped_model(Gm, W1, W2)
    loop_model = G if internal_model is None else _internal_model(internal_model, G)
    Mo_d = discretize_weight(Mo, Gs.dt, name="Mo")
    p = Gs.noutputs
    gp = imc_2dof_plant(Gs, Mo_d, rho)
    routes = {"lmi": lambda: hinf_syn(gp, 2 * p, Gs.ninputs, method="lmi", gamma=gamma, check=False),
              "riccati": lambda: _riccati(gp, Gs, rho, gamma)}
    primary = routes[method]()
    crosscheck = None
    if check:
        other = routes["riccati" if method == "lmi" else "lmi"]()
        lmi, cf = (primary, other) if method == "lmi" else (other, primary)
        crosscheck = compare_routes(lmi, cf, tol=SYNTHESIS_TOL)
    primary = enforce(primary, verify(primary, crosscheck=crosscheck), strict)
    Qboth = primary.controller
    Q1 = rho * control.StateSpace(Qboth.A, Qboth.B[:, :p], Qboth.C, Qboth.D[:, :p], Gs.dt)
    Q2 = control.StateSpace(Qboth.A, Qboth.B[:, p:], Qboth.C, Qboth.D[:, p:], Gs.dt)
    S = np.linalg.inv(static_gain(Gs) @ static_gain(Q1))
    maps = (control.ss(gain_system(S, Gs.dt) * W2s), W2s)               # Q₁,m = W₁Q₁F₁, Q₂,m = W₁Q₂F₂
    if tracking_type == 2:
        C2 = type2_correction(W1s * Q2 * W2s, loop_model, sign=1, return_filter=True)
        F1 = maps[0]
        if prefilter_type == 2:
            C1 = type2_correction(control.ss(W1s * Q2 * W2s * C2), loop_model, Q1=W1s * Q1 * W2s,
                                  return_filter=True)
            F1 = control.ss(W2s * C1)
        maps = (F1, control.ss(W2s * C2))
    Q1m, Q2m = control.ss(W1s * Q1 * maps[0]), control.ss(W1s * Q2 * maps[1])
    fields = {f.name: getattr(primary, f.name) for f in dataclasses.fields(primary)}
    fields["controller"] = Q2m
    K2 = feedback_from_imc(Q2m, loop_model, 1)
    return ImcResult(**fields, feedback=K2, problem="2dof", sign=1, prefilter=Q1m,
                     extras={"q1_shaped": Q1, "q2_shaped": Q2, "scaling": S, "shaped_plant": Gs, "rho": rho,
                             "weights": (W1s, W2s), "input_maps": maps,
                             "tracking_type": tracking_type, "prefilter_type": prefilter_type, "model_margin": ncf_margin(loop_model, K2, sign=+1)})


def _internal_model(internal_model, G):
    """The loop's model G̃, checked against the design model G (dimensions, sample time, DC gain)."""
    Gt = stable_model(internal_model, "internal_model")
    if (Gt.noutputs, Gt.ninputs) != (G.noutputs, G.ninputs) or Gt.dt != G.dt:
        raise DimensionError(f"internal_model is {Gt.noutputs}×{Gt.ninputs} with dt={Gt.dt}, Gm "
                             f"{G.noutputs}×{G.ninputs} with dt={G.dt}: give the loop's model of the same plant")
    if not np.allclose(static_gain(Gt), static_gain(G), rtol=1e-8, atol=1e-12):
        raise AssumptionError("internal_model has another steady-state gain than Gm: it must be the same plant "
                              "with the dynamics the design leaves out (e.g. output delays)")
    return Gt


def _riccati(gp: GeneralizedPlant, Gs, rho, gamma) -> SynthesisResult:
    _, factors, M_inv = ncf_imc_plant(Gs)
    p = Gs.noutputs
    W = control.append(gain_system(rho * np.eye(p), Gs.dt), M_inv)       # [β; d̂] = W [r; φ]
    W_inv = biproper_inverse(W)
    Q_tilde, level, fi, history = df_controller(gp.A, gp.B1, gp.B2, gp.C1, gp.D11, gp.D12, gp.dt, gamma)
    Q = Q_tilde * W_inv
    return SynthesisResult(Q, lft(gp, Q), level, "riccati", {"X": fi["X"]}, norm="hinf", gamma_opt=level,
                           history=history)


def conjecture_5_5_1(Gm, W1, Mo, rho: float = 1.0, factor: float = 1.1) -> dict:
    """Conjecture 5.5.1 (the 2-DOF analogue of 5.4.1): X∞ vanishes on the states z does not see.

    X∞ (full-information Riccati solution of the IMC 2-DOF plant at γ = factor·γ_opt) is
    written in coordinates whose second block spans the unobservable subspace of (C₁, A);
    ``x12`` and ``x22`` (relative to ‖X∞‖) at round-off mean the conjecture holds, and
    ``hidden_states`` is the dimension of that block (the on-line model copy: the order of G_s).
    """
    G, W1s, _, Gs = shaped_model(Gm, W1, None)
    gp = imc_2dof_plant(Gs, discretize_weight(Mo, Gs.dt, name="Mo"), V.positive_float(rho, "rho"))
    g_opt = df_gamma_iteration(gp.A, gp.B1, gp.B2, gp.C1, gp.D11, gp.D12, gp.dt).gamma
    gamma = factor * g_opt
    fi, reason = full_information(gp.A, gp.B1, gp.B2, gp.C1, gp.D11, gp.D12, gamma, 1e-10)
    if fi is None:
        raise InfeasibleError(f"no X∞ at γ = {gamma:.6g}: {reason}", gamma=gamma, status="riccati")
    X, A, C1 = fi["X"], gp.A, gp.C1
    n = A.shape[0]
    O = np.vstack([C1 @ np.linalg.matrix_power(A, k) for k in range(n)])
    _, sv, Vt = np.linalg.svd(O)
    rank = int(np.sum(sv > 1e-10 * sv[0]))
    X_xi = Vt @ X @ Vt.T
    scale = max(np.linalg.norm(X, 2), 1e-300)
    return {"gamma": gamma, "X": X, "hidden_states": n - rank, "shaped_order": Gs.nstates,
            "x12": float(np.linalg.norm(X_xi[:rank, rank:], 2) / scale),
            "x22": float(np.linalg.norm(X_xi[rank:, rank:], 2) / scale)}

r"""The H∞ loop-shaping design procedure (thesis §3.3.3): ``G_s = W2 G W1``, ``K = W1 K∞ W2``.

1. Shape the open loop with stable, minimum-phase weights: ``G_s = W2 G W1``.
2. ``γ_o`` of ``G_s`` from the closed form (3.55); choose ``γ = factor·γ_o``.
3. ``K∞`` = the central controller at ``γ`` of the NCF 4-block plant (3.57–3.58),
   by the Riccati route (central controller of the two-Riccati formulas, which
   for this plant is the controller of Theorem 3.3.1, 3.59) or by the LMI route
   (the H∞ synthesis LMIs on the same plant).  ``b(G_s, K∞) ≥ 1/γ``.  With
   ``factor = 1``: the reduced-order optimal controller of (3.73–3.81), order n − r,
   ``b(G_s, K∞) = 1/γ_o`` (:mod:`lmirobust.riccati.ncf`).
4. ``K = W1 K∞ W2``, in the thesis's positive-feedback loop ``u = K y``.

The reference gain of (3.84–3.85) is computed exactly: with the reference fed
between ``K∞`` and ``W1`` through a static gain ``R``, ``y = (I − GK)⁻¹ G W1 R r``,
and ``R = [(I − GK)⁻¹ G W1](z = 1)⁻¹`` gives unit steady-state gain.
"""

from __future__ import annotations

import warnings

import control
import numpy as np

from .. import _validation as checks
from ..exceptions import AssumptionError, DimensionError, InvalidOptionError, LmiRobustWarning
from ..ncf import ncf_gamma_closed_form, ncf_plant
from ..results import CrossCheck, LoopShapingResult, SynthesisResult, TwoDofResult
from ..robust_stabilization import margin_on_plant, ncf_gamma_opt, ncf_margin
from ..systems import discretize_weight, feedback_loop, lft
from ..verify import SYNTHESIS_TOL, compare_routes, enforce, verify, with_crosscheck

__all__ = ["ncfsyn", "lsdp_2dof", "lsdp_2dof_plant"]


def _weight(W, size, dt, name):
    if W is None:
        return control.StateSpace([], [], [], np.eye(size), dt)
    Wd = discretize_weight(W, dt, name=name, allow_integrators=True)
    if Wd.ninputs == Wd.noutputs == 1 and size > 1:      # a scalar weight w means w·I, as MATLAB's loopsyn
        Wd = control.append(*([Wd] * size))
    if Wd.ninputs != size or Wd.noutputs != size:
        raise DimensionError(f"{name} is {Wd.noutputs}x{Wd.ninputs} but must be {size}x{size} (or a scalar weight, "
                             f"which means w·I): it is inverted implicitly, K = W1 K∞ W2")
    zeros = control.zeros(Wd) if Wd.nstates else np.zeros(0)
    # Zeros on the unit circle are allowed: the bilinear map sends the zeros at s = ∞ of a strictly proper
    # weight (extra poles for roll-off) to z = −1.
    if zeros.size and np.max(np.abs(zeros)) > 1.0 + 1e-4:    # a k-fold zero at −1 moves by ~eps^(1/k)
        raise AssumptionError(f"{name} has a zero at |z| = {np.max(np.abs(zeros)):.6g} > 1: loop-shaping weights "
                              "must be minimum phase, or the shaped plant hides an unstable cancellation")
    return Wd


def ncfsyn(G, W1=None, W2=None, method: str = "lmi", factor: float = 1.1, *, check=True, strict: bool = True,
           solver: str | None = None) -> LoopShapingResult:
    """Discrete H∞ loop-shaping design (thesis §3.3.3, Theorem 3.3.1).

    Parameters
    ----------
    G : system
        Discrete plant, ``p × m`` (square or not: the NCF robust-stabilization problem does not
        need a square plant; the reference gain does).
    W1, W2 : system, constant or None
        Pre- (``m × m``) and post-compensators (``p × p``; a SISO weight or a number ``w`` means
        ``w·I``) (minimum phase, no pole outside the unit
        circle - integrators are allowed, e.g. the PI form of the thesis's (4.46);
        continuous ones are discretised by the bilinear map).  ``None`` is the identity.
    method : {"lmi", "riccati"}
    factor : float
        ``γ = factor·γ_o``, ≥ 1. ``factor = 1`` gives the reduced-order optimal controller
        of 3.73–3.81 (closed form, :func:`lmirobust.riccati.ncf.optimal_ncf_controller`; a
        shaped plant with a feedthrough is first rotated to a strictly proper one with the same
        margins), whatever ``method``: the LMI route then supplies the check of γ_o (``check=True``).
    check, strict, solver
        As in :func:`lmirobust.hinf_syn`.

    Returns
    -------
    LoopShapingResult
        ``controller = W1 K∞ W2`` (positive feedback ``u = K y``), ``gamma``,
        ``gamma_opt``, ``margin = 1/γ``, ``achieved_margin``, ``shaped_plant``,
        ``kinf``, ``reference_gain``, ``verification``.  ``reference_gain`` is ``None`` for a
        non-square plant and, with a warning, when the closed-loop gain at ``z = 1`` is singular.
    """
    from ..synthesis import hinf_syn

    Gs = checks.discrete_system(G, "G")
    factor = suboptimality_factor(factor, "3.73–3.81", allow_optimal=True)
    W1d, W2d = _weight(W1, Gs.ninputs, Gs.dt, "W1"), _weight(W2, Gs.noutputs, Gs.dt, "W2")
    shaped = control.ss(W2d * Gs * W1d)
    gamma_opt, closed_form = ncf_gamma_closed_form(shaped)
    gamma = factor * gamma_opt
    plant = ncf_plant(shaped, closed_form["factors"])
    if factor == 1:
        res = optimal_ncf_result(shaped, plant, check, strict, solver)
        gamma = res.gamma
    else:
        res = hinf_syn(plant, plant.ny, plant.nu, method=method, gamma=gamma, check=False, strict=strict,
                       solver=solver)
        if (check is True and method == "lmi") or check == "full":
            report = with_crosscheck(res.verification, _gamma_o_crosscheck(shaped, gamma_opt, solver))
            res = enforce(res, report, strict)
    kinf = res.controller
    K = control.ss(W1d * kinf * W2d)
    # (I − GK)⁻¹ G W1: the reference enters between K∞ and W1. Built as the loop of G·W1 with K∞·W2, so that
    # an integrator in W1 stays inside the loop (a series realisation would have an uncancelled pole at z = 1).
    loop = feedback_loop(control.ss(Gs * W1d), control.ss(kinf * W2d), sign=1)
    reference_gain = _reference_gain(loop, Gs) if loop.stable else None
    return LoopShapingResult(K, res.closed_loop, gamma, method, res.certificates, res.solver, res.verification,
                             "hinf", gamma_opt, (), 1.0 / gamma, margin_on_plant(plant, kinf), shaped, kinf,
                             reference_gain, plant_margin=ncf_margin(Gs, K, sign=1))




def _reference_gain(loop, G):
    """``((I − GK)⁻¹GW1)(1)⁻¹`` (3.84–3.85), or ``None`` with a warning when it does not exist.

    It exists for a square plant whose closed-loop gain at ``z = 1`` is invertible; a
    non-square plant, or one with ``G(1)`` singular (a transmission zero at ``z = 1``),
    cannot track every constant reference, and the controller is returned without it.
    """
    if G.ninputs != G.noutputs:
        return None
    dc = np.atleast_2d(loop.GS(1.0)).real
    if np.linalg.matrix_rank(dc) < dc.shape[0]:
        warnings.warn("the closed-loop gain at z = 1 is singular (G has a transmission zero at z = 1): no static "
                      "reference gain (3.84–3.85) exists and reference_gain is None; the controller is unaffected",
                      LmiRobustWarning, stacklevel=3)
        return None
    return np.linalg.inv(dc)


def suboptimality_factor(factor, optimal_equations: str, *, allow_optimal: bool = False) -> float:
    """Check γ = factor·γ_o: factor ≥ 1 (factor = 1 only where the optimal controller is available)."""
    factor = checks.positive_float(factor, "factor")
    if factor < 1:
        raise InvalidOptionError(f"factor={factor} < 1 asks for γ below the optimum γ_o: no controller exists")
    if factor == 1 and not allow_optimal:
        raise InvalidOptionError(f"factor=1 (the reduced-order optimal controller, thesis {optimal_equations}) is not "
                                 "available yet; use factor > 1 (e.g. 1.0001 for a near-optimal design)")
    return factor


def _gamma_o_crosscheck(shaped, gamma_o, solver) -> CrossCheck:
    """γ_o by the 4-block LMI (:func:`lmirobust.ncf_gamma_opt`, ``method="lmi"``) against the closed form (3.55).

    At a prescribed ``γ = factor·γ_o`` both synthesis routes would only confirm that a controller
    exists at that level; what the result states that a second route can recompute is ``γ_o``.
    """
    lmi = ncf_gamma_opt(shaped, method="lmi", solver=solver)
    return compare_routes(lmi, gamma_o, tol=SYNTHESIS_TOL, quantity="optimal γ_o", route="closed form (3.55)")


def optimal_ncf_result(shaped, plant, check, strict, solver=None) -> SynthesisResult:
    """The reduced-order optimal NCF controller K∞ of ``shaped`` (3.73–3.81), verified.

    ``check`` (True or "full") also minimises γ by the LMI route on the NCF plant and compares it
    with the closed form γ_o.
    """
    from ..riccati.ncf import optimal_ncf_controller
    from ..synthesis import hinf_syn

    (Ak, Bk, Ck, Dk), gamma_o, removed, used = optimal_ncf_controller(shaped.A, shaped.B, shaped.C, shaped.D)
    kinf = control.ss(Ak, Bk, Ck, Dk, shaped.dt)
    closed = lft(plant, kinf)
    result = SynthesisResult(kinf, closed, gamma_o, "riccati",
                             {"P": used.P, "Q": used.Q, "modes_removed": removed}, norm="hinf",
                             gamma_opt=gamma_o)
    crosscheck = None
    if check in (True, "full"):
        lmi = hinf_syn(plant, plant.ny, plant.nu, method="lmi", check=False, solver=solver)
        crosscheck = compare_routes(lmi, result, tol=SYNTHESIS_TOL, quantity="optimal γ_o",
                                    route="closed form (3.55)")
    return enforce(result, verify(result, crosscheck=crosscheck), strict)


def lsdp_2dof_plant(Gs, Mo, rho: float):
    r"""The 2-DOF loop-shaping generalized plant (thesis 3.87–3.88; Hoyle, Hyde & Limebeer 1991).

    Inputs ``[r; φ; u]``, outputs ``[u; y; e; β; y]`` with ``y = M_s⁻¹φ + G_s u``,
    ``e = ρ y − ρ² M_o r`` and ``β = ρ r``; the controller ``u = K₁β + K₂y``
    (positive feedback) then gives

    .. math::
        T_{zw} = \begin{bmatrix} ρ(I − K_2G_s)^{-1}K_1 & K_2(I − G_sK_2)^{-1}M_s^{-1}\\
        ρ(I − G_sK_2)^{-1}G_sK_1 & (I − G_sK_2)^{-1}M_s^{-1}\\
        ρ^2[(I − G_sK_2)^{-1}G_sK_1 − M_o] & ρ(I − G_sK_2)^{-1}M_s^{-1}\end{bmatrix}.

    ``[M_s⁻¹ G_s]`` shares the shaped plant's state as in :func:`lmirobust.ncf.ncf_plant`.
    """
    from ..ncf import normalized_lcf
    from ..systems import GeneralizedPlant

    A, B, C, D = (np.asarray(X, dtype=float) for X in (Gs.A, Gs.B, Gs.C, Gs.D))
    Ar, Br, Cr, Dr = (np.asarray(X, dtype=float) for X in (Mo.A, Mo.B, Mo.C, Mo.D))
    n, m, p, nr = A.shape[0], B.shape[1], C.shape[0], Ar.shape[0]
    _, _, _, _, H, Z2 = normalized_lcf(Gs)
    Zi = np.linalg.inv(Z2)
    Z = np.zeros
    Ip, Im = np.eye(p), np.eye(m)
    AP = np.block([[A, Z((n, nr))], [Z((nr, n)), Ar]])
    B1 = np.block([[Z((n, p)), -H @ Zi], [Br, Z((nr, p))]])
    B2 = np.vstack([B, Z((nr, m))])
    C1 = np.block([[Z((m, n)), Z((m, nr))], [C, Z((p, nr))], [rho * C, -rho**2 * Cr]])
    D11 = np.block([[Z((m, p)), Z((m, p))], [Z((p, p)), Zi], [-rho**2 * Dr, rho * Zi]])
    D12 = np.vstack([Im, D, rho * D])
    C2 = np.block([[Z((p, n)), Z((p, nr))], [C, Z((p, nr))]])
    D21 = np.block([[rho * Ip, Z((p, p))], [Z((p, p)), Zi]])
    D22 = np.vstack([Z((p, m)), D])
    return GeneralizedPlant.from_blocks(AP, B1, B2, C1, C2, D11, D12, D21, D22, Gs.dt)


def lsdp_2dof(G, W1, Mo, rho: float = 1.0, method: str = "lmi", gamma: float | None = None, *, W2=None,
              check=True, strict: bool = True, solver: str | None = None) -> LoopShapingResult:
    """2-DOF loop-shaping model-following design (thesis §3.4, Theorem 3.4.1).

    Parameters
    ----------
    G : system
        Square discrete plant.
    W1 : system or constant
        Precompensator (integrators allowed); ``W2`` (keyword) the postcompensator.
    Mo : system
        Reference model to follow (continuous models are discretised by the bilinear map), ``p x p``.
    rho : float
        Weight on model following against robust stability (``ρ`` of 3.87).
    method : {"lmi", "riccati"}
    gamma : float, optional
        ``None``: the optimal γ; a number: the controller at that level.
    W2 : system or constant, optional
        Postcompensator (keyword), ``p × p``; ``None`` is the identity.
    check, strict, solver
        As in :func:`lmirobust.hinf_syn`.

    Returns
    -------
    TwoDofResult
        ``controller``: the implementable 2-DOF controller ``[r; y] → u = W1 [K₁ρS, K₂W2]``
        (one copy of ``W1``, inside the loop; positive feedback from ``y``); ``kinf = [K₁ K₂]`` of
        the shaped plant; ``prefilter = K₁ρS`` (it feeds ``W1`` together with the feedback path;
        ``S`` gives ``r → y`` the steady-state gain of ``Mo``); ``feedback = W1 K₂ W2`` (the loop
        to analyse); ``gamma``, ``gamma_opt``, ``model_error`` (≤ γ/ρ²).

    Raises
    ------
    InfeasibleError
        ``gamma`` at or below the optimum; the existence condition 1(i) of Theorem 3.4.1 - γ above
        the Parrott bound of ``D11`` in (3.88), ``max(σ̄(U⊥ᵀD11), σ̄(D11 V⊥))`` - is checked first.
    """
    from ..exceptions import InfeasibleError
    from ..riccati.hinf import parrott_lower_bound
    from ..synthesis import hinf_syn

    Gs0 = checks.discrete_system(G, "G")
    p = Gs0.noutputs
    if Gs0.ninputs != p:
        raise AssumptionError(f"the 2-DOF loop-shaping procedure needs a square plant, got {p}x{Gs0.ninputs}")
    rho = checks.positive_float(rho, "rho")
    W1d, W2d = _weight(W1, p, Gs0.dt, "W1"), _weight(W2, p, Gs0.dt, "W2")
    Mod = discretize_weight(Mo, Gs0.dt, name="Mo")
    if Mod.ninputs != p or Mod.noutputs != p:
        raise AssumptionError(f"the reference model Mo must be {p}x{p}")
    shaped = control.ss(W2d * Gs0 * W1d)
    plant = lsdp_2dof_plant(shaped, Mod, rho)
    bound = parrott_lower_bound(plant)
    if gamma is not None and gamma <= bound:
        raise InfeasibleError(f"γ = {gamma:.8g} violates condition 1(i) of Theorem 3.4.1: γ must exceed "
                              f"{bound:.8g} (the Parrott bound of D11 in 3.88)", gamma=gamma, status="1(i)")
    res = hinf_syn(plant, plant.ny, plant.nu, method=method, gamma=gamma, check=check, strict=strict, solver=solver)
    K = res.controller
    K1 = control.StateSpace(K.A, K.B[:, :p], K.C, K.D[:, :p], K.dt)
    K2 = control.StateSpace(K.A, K.B[:, p:], K.C, K.D[:, p:], K.dt)
    feedback = control.ss(W1d * K2 * W2d)
    # y = (I − G·feedback)⁻¹ G W1 K1 (ρ r): the loop of G·W1 with K2·W2, input where K1 enters, so that an
    # integrator in W1 stays inside the loop.
    inner = feedback_loop(control.ss(Gs0 * W1d), control.ss(K2 * W2d), sign=1)
    Try = control.ss(inner.GS * K1) * rho
    steady = np.atleast_2d(Try(1.0)).real
    scale = np.linalg.solve(steady, np.atleast_2d(Mod(1.0)).real) if inner.stable else np.eye(p)
    prefilter = control.ss(K1 * (rho * scale))
    from ..riccati.norms import hinf_norm_pencil
    model_error = hinf_norm_pencil(control.ss(Try) - control.ss(Mod)).value if inner.stable else np.inf
    # The implementable controller [r; y] → u = W1 [prefilter, K2 W2]: one copy of W1, inside the loop.
    two_dof = control.ss(W1d * control.ss(np.asarray(K.A), np.hstack([K.B[:, :p] @ (rho * scale), K.B[:, p:]]),
                                          np.asarray(K.C), np.hstack([K.D[:, :p] @ (rho * scale), K.D[:, p:]]),
                                          K.dt) * _block_diag_ss(np.eye(p), W2d))
    certificates = {**res.certificates, "parrott_bound": bound, "plant": plant}
    return TwoDofResult(two_dof, res.closed_loop, res.gamma, method, certificates, res.solver, res.verification,
                        "hinf", res.gamma_opt, res.history, 1.0 / res.gamma, 0.0, shaped, K, scale,
                        plant_margin=ncf_margin(Gs0, feedback, sign=1), prefilter=prefilter, feedback=feedback,
                        model_error=model_error)


def _block_diag_ss(D, W):
    """``diag(D, W)`` for a static ``D`` and a system ``W`` (same sample time)."""
    W = control.ss(W)
    n, p = W.nstates, D.shape[0]
    return control.StateSpace(W.A, np.hstack([np.zeros((n, p)), W.B]),
                              np.vstack([np.zeros((p, n)), W.C]),
                              np.block([[D, np.zeros((p, W.ninputs))], [np.zeros((W.noutputs, p)), W.D]]), W.dt)



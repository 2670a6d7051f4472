r"""The H∞ loop-shaping design procedure (thesis §3.3.3): ``G_s = W2 G W1``, ``K = W1 K∞ W2``.

1. Shape the open loop with stable, minimum-phase weights: ``G_s = W2 G W1``.
2. ``γ_o`` of ``G_s`` from the closed form (3.55); choose ``γ = factor·γ_o``.
3. ``K∞`` = the central controller at ``γ`` of the NCF 4-block plant (3.57–3.58),
   by the Riccati route (central controller of the two-Riccati formulas, which
   for this plant is the controller of Theorem 3.3.1, 3.59) or by the LMI route
   (the H∞ synthesis LMIs on the same plant).  ``b(G_s, K∞) ≥ 1/γ``.
4. ``K = W1 K∞ W2``, in the thesis's positive-feedback loop ``u = K y``.

The reference gain of (3.84–3.85) is computed exactly: with the reference fed
between ``K∞`` and ``W1`` through a static gain ``R``, ``y = (I − GK)⁻¹ G W1 R r``,
and ``R = [(I − GK)⁻¹ G W1](z = 1)⁻¹`` gives unit steady-state gain.
"""

from __future__ import annotations

import control
import numpy as np

from .. import _validation as checks
from ..exceptions import AssumptionError, InvalidOptionError
from ..ncf import ncf_gamma_closed_form, ncf_plant
from ..results import LoopShapingResult
from ..robust_stabilization import ncf_margin
from ..systems import discretize_weight, feedback_loop

__all__ = ["ncfsyn"]


def _weight(W, size, dt, name):
    if W is None:
        return control.StateSpace([], [], [], np.eye(size), dt)
    Wd = discretize_weight(W, dt, name=name, allow_integrators=True)
    if Wd.ninputs != size or Wd.noutputs != size:
        raise AssumptionError(f"{name} must be square {size}x{size} (it is inverted implicitly: K = W1 K∞ W2)")
    zeros = control.zeros(Wd) if Wd.nstates else np.zeros(0)
    if zeros.size and np.max(np.abs(zeros)) >= 1.0:
        raise AssumptionError(f"{name} has a zero at |z| = {np.max(np.abs(zeros)):.6g} >= 1: loop-shaping weights "
                              "must be minimum phase, or the shaped plant hides an unstable cancellation")
    return Wd


def ncfsyn(G, W1=None, W2=None, method: str = "lmi", factor: float = 1.1, *, check=True, strict: bool = True,
           solver: str | None = None) -> LoopShapingResult:
    """Discrete H∞ loop-shaping design (thesis §3.3.3, Theorem 3.3.1).

    Parameters
    ----------
    G : system
        Square discrete plant.
    W1, W2 : system, constant or None
        Pre- and post-compensators (minimum phase, no pole outside the unit
        circle - integrators are allowed, e.g. the PI form of the thesis's (4.46);
        continuous ones are discretised by the bilinear map).  ``None`` is the identity.
    method : {"lmi", "riccati"}
    factor : float
        ``γ = factor·γ_o``; must be > 1 (``factor = 1``, the reduced-order optimal
        controller of 3.73–3.81, is not available yet).
    check, strict, solver
        As in :func:`lmirobust.hinf_syn`.

    Returns
    -------
    LoopShapingResult
        ``controller = W1 K∞ W2`` (positive feedback ``u = K y``), ``gamma``,
        ``gamma_opt``, ``margin = 1/γ``, ``achieved_margin``, ``shaped_plant``,
        ``kinf``, ``reference_gain``, ``verification``.
    """
    from ..synthesis import hinf_syn

    Gs = checks.discrete_system(G, "G")
    if Gs.ninputs != Gs.noutputs:
        raise AssumptionError(f"the loop-shaping procedure needs a square plant, got {Gs.noutputs}x{Gs.ninputs}: "
                              "square it up with W1/W2 of the right shapes first")
    factor = checks.positive_float(factor, "factor")
    if factor < 1:
        raise InvalidOptionError(f"factor={factor} < 1 asks for γ below the optimum γ_o: no controller exists")
    if factor == 1:
        raise InvalidOptionError("factor=1 (the reduced-order optimal controller, thesis 3.73–3.81) is not "
                                 "available yet; use factor > 1 (e.g. 1.0001 for a near-optimal design)")
    p = Gs.noutputs
    W1d, W2d = _weight(W1, p, Gs.dt, "W1"), _weight(W2, p, Gs.dt, "W2")
    shaped = control.ss(W2d * Gs * W1d)
    gamma_opt, _ = ncf_gamma_closed_form(shaped)
    gamma = factor * gamma_opt
    plant = ncf_plant(shaped)
    res = hinf_syn(plant, plant.ny, plant.nu, method=method, gamma=gamma, check=check, strict=strict, solver=solver)
    kinf = res.controller
    K = control.ss(W1d * kinf * W2d)
    # (I − GK)⁻¹ G W1: the reference enters between K∞ and W1. Built as the loop of G·W1 with K∞·W2, so that
    # an integrator in W1 stays inside the loop (a series realisation would have an uncancelled pole at z = 1).
    loop = feedback_loop(control.ss(Gs * W1d), control.ss(kinf * W2d), sign=1)
    reference_gain = np.linalg.inv(np.atleast_2d(loop.GS(1.0)).real) if loop.stable else None
    return LoopShapingResult(K, res.closed_loop, gamma, method, res.certificates, res.solver, res.verification,
                             "hinf", gamma_opt, (), 1.0 / gamma, ncf_margin(shaped, kinf), shaped, kinf,
                             reference_gain)


ncfsyn.closed_form_method = "riccati"

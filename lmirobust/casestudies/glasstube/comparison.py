"""§8.3: the existing (Philips) LQ implicit-model-following IMC against the 2-DOF IMC design.

The baseline is :func:`lmirobust.lq_imf` (§5.3) on the nominal model with its delays (the
thesis's Philips design used the same nominal model as the new one), with the implicit reference
model A_r = e^{−T/τ}I (τ = 20, 25, 30 s for measures 1–3, :data:`BASELINE_TAU`: a fixed existing
controller, not one retuned with each trial of the new design's MOI) and the default weights Q_w = I, R = 10⁻²I; the thesis prints none of its tuning.  Both loops are the classical IMC
one with the model G̃ = G (delays included).

What §8.3 reports and what is compared here: the percentage interaction of a WT step on OD
(55 % nominal and perturbed with the LQ-IMF controller, ≥ 10 % nominal and 15 % perturbed with the
new one), the sensitivity S = I + G̃Q₂ and complementary sensitivity (Figs 8.15–8.16), and the
additive and output-multiplicative robust-stability bounds of Fig. 8.17: the IMC loop with a stable
plant G_p = G̃ + Δ_a stays stable for every ‖Δ_a‖∞ < 1/σ̄(Q₂(e^{jω})) (small-gain on the IMC
loop, thesis 5.17), and for G_p = (I + Δ_o)G̃ for σ̄(Δ_o) < 1/σ̄(G̃Q₂).
"""

from __future__ import annotations

import warnings

import control
import numpy as np

from ...design.imc import imc_loop
from ...design.imc.lqimf import lq_imf
from . import plant, specs
from .designs import bank, step_responses

__all__ = ["BASELINE_TAU", "baseline", "baseline_loop", "interaction_table", "sigma_curves", "robustness_bounds"]


#: τ (s) of the baseline's implicit reference model per measure: fixed, as the existing controller is.
BASELINE_TAU = {1: 20.0, 2: 25.0, 3: 30.0}


def baseline(measure: int, tau: float | None = None, R: float = 1e-2):
    """The LQ-IMF controller of §5.3 on the nominal model with delays (``ImcResult``, sign −1).

    ``tau`` defaults to :data:`BASELINE_TAU` (the rise-time bounds of §8.2.3 less the delays).

    The LQ gain comes from the Riccati route, verified by its closed-loop H2 norm; the LMI
    cross-check is off: on this 15-state model (gains from 0.02 to 65) clarabel's H2 state-feedback
    LMI stops 2 % above the DARE's cost (measured), a solver-accuracy limit, not a disagreement of
    the formulations.
    """
    G = plant.process(measure)
    tau = BASELINE_TAU[plant._measure(measure)] if tau is None else float(tau)
    Ar = np.exp(-plant.SAMPLE_TIME / tau) * np.eye(2)
    return lq_imf(G, Ar, R=R * np.eye(2), check=False)


def baseline_loop(result, measure: int, Gp=None):
    """The LQ-IMF IMC loop (u = Q(r − d̂)) with plant ``Gp`` (default: the true process)."""
    G = plant.process(measure)
    return imc_loop(result.controller, G, G if Gp is None else Gp, None, sign=-1)


def interaction_table(design, measure: int | None = None) -> dict:
    """Interaction (%) of a WT step on OD and of an OD step on WT, for both controllers, on every bank model.

    Returns
    -------
    dict
        model name → {"imc_2dof": (wt→od, od→wt), "lq_imf": (wt→od, od→wt)} (``None`` when unstable).
    """
    measure = design.measure if measure is None else measure
    lq = baseline(measure)
    out = {}
    for name, Gp in bank(measure).items():
        row = {}
        for label, loop in (("imc_2dof", design.loop(Gp)), ("lq_imf", baseline_loop(lq, measure, Gp))):
            if not loop.stable:
                row[label] = None
                continue
            t, responses = step_responses(loop, measure)
            row[label] = tuple(float(x) for x in specs.interaction_pct(specs.functionals(t, responses, measure)))
        out[name] = row
    return out


def sigma_curves(loop, omega) -> dict:
    """σ̄ and σ̲ of S (disturbance → output) and T = I − S, over ω (rad/s)."""
    S = loop.disturbance_to_output
    z = np.exp(1j * omega * S.dt)
    out = {"S": [], "T": []}
    for zk in z:
        Sk = np.asarray(control.evalfr(S, zk))
        for name, M in (("S", Sk), ("T", np.eye(Sk.shape[0]) - Sk)):
            sv = np.linalg.svd(M, compute_uv=False)
            out[name].append((sv[0], sv[-1]))
    return {k: np.array(v) for k, v in out.items()}


def robustness_bounds(Q, Gm, omega) -> dict:
    """Fig. 8.17: the largest additive and output-multiplicative perturbations the IMC loop tolerates.

    Returns
    -------
    dict
        ``additive`` = 1/σ̄(Q(e^{jωT})), ``multiplicative`` = 1/σ̄(G̃Q(e^{jωT})), arrays over ω.
    """
    z = np.exp(1j * omega * Gm.dt)
    GQ = Gm * Q
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        add = [1.0 / np.linalg.norm(np.asarray(control.evalfr(Q, zk)), 2) for zk in z]
        mul = [1.0 / np.linalg.norm(np.asarray(control.evalfr(GQ, zk)), 2) for zk in z]
    return {"additive": np.array(add), "multiplicative": np.array(mul)}

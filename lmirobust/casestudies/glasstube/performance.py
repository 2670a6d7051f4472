"""Tables 8.4 and 8.5: controller reduction and noise suppression of the glass-tube designs.

**Reduction (Table 8.4).**  What is reduced is the IMC controller [Q₁,m Q₂,m]: [r; d̂] → u
(:meth:`GlassTubeDesign.imc_controller`); the internal model G̃ stays as it is in the IMC structure of
Fig. 8.18 (:func:`~lmirobust.casestudies.glasstube.designs.implemented_controller`), because it is
the plant model — the delays of Table 8.3 among it — and not controller dynamics.  That is also
how the thesis counts: its high orders (58 for measure 1, Type 1) are those of the IMC controller
(57 here; 72 with G̃), and its measure-3 low order 18 is below the 42 states of that measure's G̃
alone.  The IMC controller is stable (its near-integrators from W₁ have poles at 1 − 2·10⁻⁶), so it
is reduced by balanced singular perturbation (:func:`lmirobust.balred`, chapter 6), which keeps its
gain at z = 1 — the steady state of the loop — with the internal model as output weight: with a
good model the loop's output is y ≈ G̃ Q r, so an error of Q matters as G̃(Q − Q_r), and G̃ is
ill-conditioned (Table 8.2: up to 451), which plain balancing ignores.  Measured on the stored
designs, largest step difference at 15 states: 0.02–0.19 % weighted against 0.95–40 % plain (at 20
states plain balancing still left 1.7 % on measure 3, Type 1); at 12 states 0.17–1.5 % weighted.
The unweighted error ‖Q − Q_r‖∞ is large (0.29 on measure 1, Type 1: directions G̃ does not pass),
yet every reduced controller stabilizes every model of the bank (tested), and the Type-2 ramp error
of measure 1 moves from 3.922·10⁻⁴ to 3.935·10⁻⁴ mm (measured).
Reducing the whole implemented controller by its coprime factors (:func:`lmirobust.ncf_reduce`, the
first route) gave 4 % to 14× the step on measures 2–3.  The reduced K_r = (reduced IMC controller,
G̃) is closed around the true process with its delays.  Reported: the largest difference of the
output and input step responses of §8.2.3 relative to the step, and the weighted and unweighted H∞
errors of the reduction (a weighted reduction has no a-priori bound).

**Noise (Table 8.5).**  The free-run output noise n = H e (:func:`~lmirobust.casestudies.glasstube.plant.noise_model`) enters at
the output; in closed loop y = S n with S the IMC loop's sensitivity (disturbance → output), so
the closed-loop standard deviations are the row norms of S H in H2 — exact, from one discrete
Lyapunov equation — and, as the thesis did, the standard deviation of a simulated free-run record
(seeded, 45 min as in §7.4) fed through S.
"""

from __future__ import annotations

import control
import numpy as np

from ...analysis import h2_norm
from ...reduction import balred
from . import plant, specs
from .designs import HORIZON_MIN, implemented_controller

__all__ = ["closed_loop", "full_reference", "reduce", "noise_suppression", "noise_ratios", "free_run", "trend_response",
           "TREND_SLOPE"]

#: Slow trend of Figs 8.26–8.28 (mm per minute, WT and OD): one open-loop noise σ a minute.
TREND_SLOPE = plant.OPEN_LOOP_NOISE


def closed_loop(K, Gp) -> control.StateSpace:
    """r → [y; u] of u = K[r; y], y = G_p u (G_p strictly proper)."""
    p, m = Gp.noutputs, Gp.ninputs
    Ak, Bk, Ck, Dk = (np.asarray(M, float) for M in (K.A, K.B, K.C, K.D))
    Ag, Bg, Cg = (np.asarray(M, float) for M in (Gp.A, Gp.B, Gp.C))
    Br, By, Dr, Dy = Bk[:, :p], Bk[:, p:], Dk[:, :p], Dk[:, p:]
    A = np.block([[Ag + Bg @ Dy @ Cg, Bg @ Ck], [By @ Cg, Ak]])
    B = np.vstack([Bg @ Dr, Br])
    C = np.block([[Cg, np.zeros((p, Ak.shape[0]))], [Dy @ Cg, Ck]])
    D = np.vstack([np.zeros((p, p)), Dr])
    return control.ss(A, B, C, D, Gp.dt)


def _steps(sys, measure):
    n = int(round(60.0 * HORIZON_MIN[measure] / plant.SAMPLE_TIME)) + 1
    t = np.arange(n) * plant.SAMPLE_TIME
    R = control.step_response(sys, T=t).outputs
    return np.stack([R[:, j, :] * specs.STEPS[j][j] for j in range(2)])    # (step, output, time)


def full_reference(design) -> tuple:
    """``(imc, Gp, steps)``: the IMC controller, the true process and the full loop's step responses —
    what :func:`reduce` compares with, computed once for all the orders tried."""
    imc, Gp = design.imc_controller(), plant.process(design.measure)
    full = closed_loop(implemented_controller(imc, design.internal_model), Gp)
    return imc, Gp, _steps(full, design.measure)


def reduce(design, order: int = 15, *, reference: tuple | None = None) -> dict:
    """Reduce the IMC controller to ``order`` states and compare the loops on the true process (module notes).

    Parameters
    ----------
    design : GlassTubeDesign
    order : int
    reference : tuple, optional
        :func:`full_reference` of ``design``, when several orders are tried.

    Returns
    -------
    dict
        ``full_order`` and ``reduced_order`` (of the IMC controller, as Table 8.4), ``internal_model_order``,
        ``reduction`` (ReductionResult of the IMC controller), ``reduced_imc`` (its reduction
        [r; d̂] → u), ``reduced`` (K_r: [r; y] → u with the internal model), ``max_step_diff``
        (largest ∣Δy∣ over the step size, both steps), ``max_input_diff`` (same for u, relative to the
        largest input), ``stable`` (the reduced loop).
    """
    imc, Gp, a = full_reference(design) if reference is None else reference
    reduction = balred(imc, order, output_weight=design.internal_model)
    Kr = implemented_controller(reduction.reduced, design.internal_model)
    red = closed_loop(Kr, Gp)
    stable = bool(np.max(np.abs(np.linalg.eigvals(red.A)), initial=0.0) < 1)
    out = {"full_order": imc.nstates, "reduced_order": reduction.reduced.nstates,
           "internal_model_order": design.internal_model.nstates, "reduction": reduction,
           "reduced_imc": reduction.reduced, "reduced": Kr, "stable": stable}
    if not stable:
        return {**out, "max_step_diff": np.inf, "max_input_diff": np.inf}
    b = _steps(red, design.measure)
    sizes = np.array([specs.STEPS[0][0], specs.STEPS[1][1]])[:, None, None]
    dy = np.max(np.abs(a[:, :2] - b[:, :2]) / sizes)
    du = np.max(np.abs(a[:, 2:] - b[:, 2:])) / np.max(np.abs(a[:, 2:]))
    return {**out, "max_step_diff": float(dy), "max_input_diff": float(du)}


def _output_std(sys) -> np.ndarray:
    """Standard deviation of each output of ``sys`` driven by unit white noise: the H2 norm of its row."""
    return np.array([h2_norm(sys[i, :]).value for i in range(sys.noutputs)])


def noise_ratios(design) -> tuple:
    """Closed- over open-loop noise standard deviation of WT and OD (exact, on the true process)."""
    H = plant.noise_model(design.measure)
    S = design.loop().disturbance_to_output
    return tuple(float(x) for x in _output_std(control.ss(S * H)) / _output_std(H))


def free_run(measure: int, samples: int = 1350, seed: int = 0) -> np.ndarray:
    """A free-run output-noise record n (2 × samples) of the surrogate (45 min at T = 2 s by default)."""
    H = plant.noise_model(measure)
    rng = np.random.default_rng(seed)
    e = rng.standard_normal((H.ninputs, samples + 500))
    n = control.forced_response(H, T=np.arange(samples + 500) * H.dt, U=e).outputs
    return n[:, 500:]


def noise_suppression(design, seed: int = 0) -> dict:
    """Table 8.5 for one design: open- and closed-loop standard deviations (mm) and the improvement (%).

    Returns
    -------
    dict
        ``wt_open``, ``wt_closed``, ``od_open``, ``od_closed`` (exact, H2), ``improvement_pct`` (WT, OD),
        ``record``: the same four from a simulated free-run record through S.
    """
    H = plant.noise_model(design.measure)
    S = design.loop().disturbance_to_output
    opened, closed = _output_std(H), _output_std(control.ss(S * H))
    n = free_run(design.measure, seed=seed)
    t = np.arange(n.shape[1]) * H.dt
    y = control.forced_response(S, T=t, U=n).outputs
    record = {"wt_open": float(np.std(n[0])), "wt_closed": float(np.std(y[0][200:])),
              "od_open": float(np.std(n[1])), "od_closed": float(np.std(y[1][200:]))}
    return {"wt_open": float(opened[0]), "wt_closed": float(closed[0]), "od_open": float(opened[1]),
            "od_closed": float(closed[1]), "improvement_pct": tuple(float(x) for x in 100 * (1 - closed / opened)),
            "record": record}


def trend_response(design, minutes: float | None = None) -> dict:
    """Figs 8.26–8.28: the outputs under a ramp output disturbance d(t) = :data:`TREND_SLOPE`·t, closed loop.

    The IMC loop's disturbance-to-output map S (true process) filters the ramp.  A Type-1 loop leaves
    an offset proportional to the slope; a Type-2 loop (the FIR correction of imc_2dof) drives it to
    zero on the process its internal model matches.

    Returns
    -------
    dict
        ``t`` (s), ``open`` (the ramp, 2 × N), ``closed`` (2 × N), ``final_error`` (∣y∣ at the end, mm),
        ``minutes``.
    """
    minutes = 3 * HORIZON_MIN[design.measure] if minutes is None else float(minutes)
    S = design.loop().disturbance_to_output
    t = np.arange(int(60 * minutes / plant.SAMPLE_TIME) + 1) * plant.SAMPLE_TIME
    ramp = TREND_SLOPE[:, None] * (t / 60.0)[None, :]
    y = control.forced_response(S, T=t, U=ramp).outputs
    return {"t": t, "open": ramp, "closed": y, "final_error": np.abs(y[:, -1]), "minutes": minutes}

"""The benchmark's time-varying simulation (thesis §4.2.2) and the numbers of Tables 4.1–4.3.

One run lasts 20 s: the set-point square wave steps from −1 to +1 at t = 0 (the loop starts at
its steady state for −1) and back to −1 at t = 10 s (period 20 s).  The complete plant (4.2) moves
as §4.2.3 says:

* stress level 1: each parameter drawn uniformly in its interval, a new draw at each set-point
  step (t = 0 and t = 10 s);
* stress levels 2 and 3: each parameter ``p₀ + a·sin(2πt/P + φ)`` with the table's amplitude a,
  a random phase φ per parameter and run, and period ``P = variation_period``.  The thesis gives
  no period; it says a representative picture needs "at least 300 seconds", or several shorter
  runs instead — so the variations are slow against one 20-s run and 15 runs with random phases
  sample them as a 300-s run would.  100 s is used (a 20-s run sees a fifth of a period).

The discrete controller sees ``y(t_k) + v_k`` with white Gaussian measurement noise v of standard
deviation ``noise`` (0.01 by default: the thesis says only "significant measurement noise"), and
its output is saturated at ±5 before the zero-order hold.  Between samples the plant is integrated
exactly for the parameters of that sample period (:func:`lmirobust.sampled_data.zoh_substeps`),
with the states of :func:`ifac1993_complete_continuous`, so a parameter change keeps the physical
state.

The gain-adaptive scheme of Fig. 4.4 (``adaptive=True``) runs the nominal model (4.1) on the
applied input and multiplies the controller output by ``ŷ_n/ŷ``, the ratio of the model's to the
plant's output, limited to [0.75, 16].  The thesis divides the instantaneous outputs; both cross
zero at every set-point change and the measurement is noisy, so here ŷ are the RMS values over the
last ``adaptive_window`` seconds (2 s) — written by hand, there is no library for it.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np

from ... import _validation as V
from ...exceptions import DimensionError
from ...sampled_data import zoh_substeps
from .plant import (EXTRA_LAG, NOMINAL_PARAMETERS, STRESS_LEVELS, complete_matrices, ifac1993_complete_continuous,
                    parameter_box)

__all__ = ["simulate_benchmark", "BenchmarkResult", "step_metrics", "NOISE_STD", "SATURATION", "HARD_LIMIT"]

NOISE_STD = 0.01
SATURATION = 5.0
HARD_LIMIT = 1.5
SOFT_LIMIT = 1.2
ADAPTIVE_LIMITS = (0.75, 16.0)


@dataclass(frozen=True, repr=False)
class BenchmarkResult:
    """Runs of the time-varying benchmark and the row of Tables 4.1–4.3.

    Attributes
    ----------
    stress : int
    t : ndarray
        Fine time grid of each run (``oversample`` points per sample).
    y, u, r : ndarray
        ``(runs, len(t))`` output, saturated plant input, set-point.
    max_overshoot, max_undershoot, max_rise_time, max_settling_time, max_abs_y, max_abs_u : float
        Worst values over the runs and both steps of each run.  Rise time as the thesis's tables
        measure it (§4.5: the time the output takes from −0.8 to +0.8); ``max_rise_time_from_step``
        is (4.38)'s, from the step instant to 0.8; settling: last time the output is 0.05 away from
        the set-point, from the step.  ``max_abs_u`` is the controller's demand before the ±5
        saturation (``u`` holds the saturated input).
    within_limit : bool
        ``|y| ≤ 1.5`` at all times in every run.
    """

    stress: int
    t: np.ndarray
    y: np.ndarray
    u: np.ndarray
    r: np.ndarray
    max_overshoot: float
    max_undershoot: float
    max_rise_time: float
    max_settling_time: float
    max_abs_y: float
    max_abs_u: float
    within_limit: bool
    max_rise_time_from_step: float

    @property
    def runs(self) -> int:
        """Number of runs."""
        return self.y.shape[0]

    def row(self, method: str) -> dict:
        """The JSON row of ``lmirobust ifac93 --json`` without the controller."""
        return {"method": method, "max_overshoot": self.max_overshoot, "max_undershoot": self.max_undershoot,
                "max_rise_time": self.max_rise_time, "max_settling_time": self.max_settling_time,
                "max_abs_y": self.max_abs_y, "max_abs_u": self.max_abs_u, "runs": self.runs}

    def __repr__(self) -> str:
        return (f"BenchmarkResult(stress {self.stress}, {self.runs} runs: overshoot {self.max_overshoot:.3g}, "
                f"undershoot {self.max_undershoot:.3g}, rise {self.max_rise_time:.3g} s, settling "
                f"{self.max_settling_time:.3g} s, max|y| {self.max_abs_y:.3g}, max|u| {self.max_abs_u:.3g})")


def step_metrics(t, y, r) -> dict:
    """Overshoot, undershoot, rise and settling time of every set-point step in one run.

    For a step to ``s = ±1``: overshoot = ``max(s·y)``, undershoot = ``max(−s·y)`` over the
    interval until the next step; ``rise`` is the thesis's table definition (§4.5: from the last
    time ``s·y ≤ −0.8`` to the first time ``s·y ≥ 0.8``), ``rise_from_step`` that of (4.38);
    settling measured from the step.

    Parameters
    ----------
    t, y, r : ndarray
        One run on a common grid.

    Returns
    -------
    dict
        Worst values over the steps.
    """
    edges = np.flatnonzero(np.diff(np.r_[-r[0], r]) != 0)      # the first sample is a step from −r[0]
    out = {"overshoot": -np.inf, "undershoot": -np.inf, "rise": 0.0, "rise_from_step": 0.0, "settling": 0.0}
    for i, k in enumerate(edges):
        end = edges[i + 1] if i + 1 < len(edges) else len(t)
        tt, sy = t[k:end] - t[k], np.sign(r[k]) * y[k:end]
        out["overshoot"] = max(out["overshoot"], float(sy.max()))
        out["undershoot"] = max(out["undershoot"], float((-sy).max()))
        reach = np.flatnonzero(sy >= 0.8)
        out["rise_from_step"] = max(out["rise_from_step"], float(tt[reach[0]]) if reach.size else np.inf)
        if reach.size:
            below = np.flatnonzero(sy[:reach[0]] <= -0.8)
            out["rise"] = max(out["rise"], float(tt[reach[0]] - (tt[below[-1]] if below.size else 0.0)))
        else:
            out["rise"] = np.inf
        outside = np.flatnonzero(np.abs(sy - 1) > 0.05)
        out["settling"] = max(out["settling"], float(tt[outside[-1]]) if outside.size else 0.0)
    return out


def _schedule(stress, rng, times, period, step_times):
    box, amp = parameter_box(stress), STRESS_LEVELS[stress]
    names = list(NOMINAL_PARAMETERS)
    if stress == 1:
        draws = {k: rng.uniform(*box[k], size=len(step_times)) for k in names}
        index = np.searchsorted(step_times, times, side="right") - 1
        return [{k: float(draws[k][max(i, 0)]) for k in names} for i in index]
    phase = {k: rng.uniform(0, 2 * np.pi) for k in names}
    return [{k: NOMINAL_PARAMETERS[k] + amp[k] * np.sin(2 * np.pi * t / period + phase[k]) for k in names}
            for t in times]


def _steady_state(G, K, dt, r0):
    """The loop's steady state for a constant set-point (plant and controller states)."""
    from ...sampled_data import closed_loop_at_samples
    loop = closed_loop_at_samples(G, K)
    A = np.asarray(loop.A)
    xi = np.linalg.lstsq(np.eye(A.shape[0]) - A, np.asarray(loop.B) @ np.array([r0]), rcond=None)[0]
    return xi[:G.nstates], xi[G.nstates:]


def simulate_benchmark(controller, stress: int, *, runs: int = 15, seed=0, duration: float = 20.0,
                       noise: float = NOISE_STD, extra_lag: float = EXTRA_LAG, oversample: int = 5,
                       variation_period: float = 100.0, adaptive: bool = False, adaptive_window: float = 2.0,
                       vary: bool = True, executor=None) -> BenchmarkResult:
    """Simulate the benchmark ``runs`` times with a discrete controller ``[r; y] → u``.

    Parameters
    ----------
    controller : StateSpace
        Discrete, 2 inputs (set-point, measurement), 1 output.
    stress : {1, 2, 3}
    runs : int
        Number of 20-s runs (the benchmark asks for at least 15).
    seed : int or numpy.random.Generator
        Parameter draws, phases and noise; run i uses the i-th child of ``numpy.random.SeedSequence(seed)``,
        so a run does not depend on the others (or on the executor).
    duration : float
        Length of a run (s).
    noise : float
        Standard deviation of the measurement noise (0: none).
    extra_lag : float
        ``T_a`` of the complete plant (4.2).
    oversample : int
        Output points per sample period (for the curves and the metrics).
    variation_period : float
        Period of the sinusoidal variations at stress levels 2 and 3.
    adaptive : bool
        Add the gain-adaptive scheme of Fig. 4.4.
    adaptive_window : float
        RMS window of the gain estimate (s).
    vary : bool
        ``False``: the nominal parameters throughout (for checks).
    executor : concurrent.futures.Executor, optional
        Runs the runs in parallel (``executor.map``); the result equals the serial one.

    Returns
    -------
    BenchmarkResult
    """
    K = V.discrete_system(controller, "controller")
    if K.ninputs != 2 or K.noutputs != 1:
        raise DimensionError(f"the benchmark controller maps [r; y] to u (2 inputs, 1 output); got "
                             f"{K.noutputs}x{K.ninputs}")
    parameter_box(stress)
    runs = V.count(runs, "runs")
    seed = V.seed(seed)
    if isinstance(seed, np.random.Generator):
        seed = int(seed.integers(2**63))
    seeds = np.random.SeedSequence(seed).spawn(runs)
    dt = float(K.dt)
    steps = int(round(duration / dt))
    times = np.arange(steps) * dt
    r = np.where((times % 20.0) < 10.0, 1.0, -1.0)
    from ..._parallel import portable
    job = (portable(K), stress, r, noise, extra_lag, oversample, variation_period, adaptive, adaptive_window, vary)
    mapper = map if executor is None else executor.map
    outputs = list(mapper(_seeded_run, seeds, [job] * runs))
    Y = np.array([o[0] for o in outputs])
    U = np.array([o[1] for o in outputs])
    demand = max(o[2] for o in outputs)
    t = np.arange(steps * oversample) * dt / oversample
    R = np.repeat(r, oversample)
    metrics = [step_metrics(t, Y[i], R) for i in range(runs)]
    worst = {k: max(m[k] for m in metrics) for k in metrics[0]}
    return BenchmarkResult(stress, t, Y, U, np.tile(R, (runs, 1)), worst["overshoot"], worst["undershoot"],
                           worst["rise"], worst["settling"], float(np.abs(Y).max()), demand,
                           bool(np.abs(Y).max() <= HARD_LIMIT), worst["rise_from_step"])


def _seeded_run(seed, job):
    """One run from its own seed (a module-level function, so executors can run it)."""
    K, stress, r, noise, extra_lag, oversample, period, adaptive, window, vary = job
    K = control.StateSpace(*K[1:])
    rng = np.random.default_rng(seed)
    dt = float(K.dt)
    times = np.arange(len(r)) * dt
    step_times = times[np.flatnonzero(np.diff(np.r_[-1.0, r]) != 0)]
    params = _schedule(stress, rng, times, period, step_times) if vary else [dict(NOMINAL_PARAMETERS)] * len(r)
    noise_k = noise * rng.standard_normal(len(r)) if noise else np.zeros(len(r))
    return _one_run(K, params, r, noise_k, extra_lag, oversample, adaptive, window)


def _one_run(K, params, r, noise, extra_lag, oversample, adaptive, window):
    Ak, Bk, Ck, Dk = (np.asarray(M, float) for M in (K.A, K.B, K.C, K.D))
    dt = float(K.dt)
    h = dt / oversample
    G0 = ifac1993_complete_continuous(extra_lag, **params[0])
    x, xk = _steady_state(G0, K, dt, -1.0)
    model = control.c2d(control.ss(ifac1993_complete_continuous(0.0)), dt, "zoh") if adaptive else None
    xm = None
    if adaptive:
        xm = np.linalg.solve(np.eye(model.nstates) - np.asarray(model.A), np.asarray(model.B)[:, 0]) * (-1.0)
    hist_y, hist_m = [], []
    span = max(1, int(round(window / dt)))
    y_out, u_out, peak = [], [], 0.0
    mats = [complete_matrices(extra_lag, **p) for p in params]
    Phis, Gammas = zoh_substeps(np.stack([m[0] for m in mats]), np.stack([m[1] for m in mats]), h, oversample)
    for k, p in enumerate(params):
        C, Phi, Gamma = mats[k][2], Phis[k], Gammas[k]
        y = float((C @ x)[0])
        meas = y + noise[k]
        e = np.array([r[k], meas])
        u = float((Ck @ xk + Dk @ e)[0])
        if adaptive:
            ym = float((np.asarray(model.C) @ xm)[0])
            hist_y.append(meas)
            hist_m.append(ym)
            num, den = np.sqrt(np.mean(np.square(hist_m[-span:]))), np.sqrt(np.mean(np.square(hist_y[-span:])))
            gain = np.clip(num / den, *ADAPTIVE_LIMITS) if den > 0 else 1.0
            u = u * gain
        peak = max(peak, abs(u))
        u = float(np.clip(u, -SATURATION, SATURATION))
        if adaptive:
            xm = np.asarray(model.A) @ xm + np.asarray(model.B)[:, 0] * u
        xs = np.einsum("jab,b->ja", Phi[:-1], x) + Gamma[:-1, :, 0] * u
        y_out.append(xs @ C[0])
        u_out.append(np.full(oversample, u))
        x = Phi[-1] @ x + Gamma[-1][:, 0] * u
        xk = Ak @ xk + Bk @ e
    return np.concatenate(y_out), np.concatenate(u_out), peak

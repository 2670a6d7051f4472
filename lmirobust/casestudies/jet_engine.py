r"""The jet-engine example of thesis §9.6.2: single-step 4-DOF control and diagnostics (surrogate).

The thesis takes its 3-input, 3-output engine model from its reference [64] and prints only that it is
stable, minimum phase, with poles at ``−4.8 ± ?j``, ``−10.5`` and ``−78.7`` (the imaginary part is lost in
the OCR), sampled at ``Ts = 0.02 s``.  The model here is a **documented surrogate** with exactly those
properties; what is assumed:

* four states in real modal form, the complex pair at ``−4.8 ± 2.0j`` (the ``2.0`` is a choice);
* input and output matrices chosen for a coupled engine (every input moves every output; DC gain
  condition number 2.85) with one transmission zero, at ``s = −73.8`` (minimum phase); the fast mode
  (−78.7, an actuator-like lag) has a small residue, so the gain rolls off above 10 rad/s (with a
  ten times larger residue the plant is almost flat between 10 and 78 rad/s and no weight in the
  search below reached the −20 dB roll-off of ``T_i`` at 30 rad/s: measured, best −12.5 dB);
* the plant is discretised by ZOH at 0.02 s (weights by the bilinear map, as the thesis).

The weights have the thesis's structure (step 1–4 of §9.6.2): ``W = w(s)·K_a`` with ``w(s) = (s + z)/s ·
(p/(s + p))^k`` (integral action and extra poles) and ``K_a`` the real approximate inverse of
``G w`` at the alignment frequency (step 2: :func:`align_gain`); ``M_o = diag(1/(τs + 1))``; the failure
reference ``W_d = diag(1/(s/ω_d + 1))`` and a constant diagnostic weight ``W_c``.  The thesis's own
numbers (``γ = 4.355``, 32 states reduced to 13) are for its model; the values in :data:`WEIGHTS` were
found for the surrogate by the method of inequalities (:func:`tune_weights`, chapter 4) against the
§9.6.2 specifications with margins (:data:`TUNED_SPECS`) and one more inequality: the controller must
reduce to 15 states within 0.8 % of the failure scenario (:data:`TUNED_REDUCTION`).  The thesis reports
its reduction as a result; on the surrogate it is not one: weights meeting every specification gave a
28-state controller whose Hankel values of the coprime factors stay above 0.008 up to the 23rd (2.5 %
at 15 states, measured), so reducibility is designed for.  ``python -m lmirobust.casestudies.jet_engine``
reruns the search (≈ 5 min) and prints the values to store; :func:`specifications` prints what the design
achieves, pass or fail.
"""

from __future__ import annotations

import control
import numpy as np

from ..design.control_diagnostics import control_diagnostic_syn, failure_signal, nominal_maps
from ..design.moi.cases import REJECTED
from ..exceptions import AssumptionError, InvalidOptionError
from ..systems import c2d, spectral_radius

__all__ = ["SAMPLE_TIME", "WEIGHTS", "jet_engine_continuous", "jet_engine", "align_gain", "design_weights",
           "design", "specifications", "failure_scenario", "reduce_controller", "SCENARIO", "tune_weights",
           "TUNED_SPECS", "TUNED_REDUCTION", "TUNING_BOUNDS", "TUNING_START"]

SAMPLE_TIME = 0.02

#: Weight parameters of the stored design: the result of ``python -m lmirobust.casestudies.jet_engine``
#: (:func:`tune_weights` from :data:`TUNING_START`, seed 0: admissible after 187 evaluations).
WEIGHTS = {"align_frequency": 7.051048447627652, "zero": 0.5626708075473983, "pole": 6.521162473459353,
           "extra_poles": 2, "tau": 0.09578548041350851, "rho": 0.9320150272578432,
           "diagnostic_weight": 29.73742585669503, "diagnostic_bandwidth": 24.25959165622316}

#: Start of the stored search: the point earlier searches reached.  A random search of 550 designs and MOI
#: runs without the ``command_transient`` and ``reduction`` inequalities gave weights meeting every
#: specification whose controller needed 24 states for < 1 % (2.5 % at 15); an MOI run of 800
#: evaluations with the reduction inequality and tighter margins (−21.5 dB, 2.5 dB) stopped at 0.94 %,
#: and a Rosenbrock search from there moved it to this point (0.94 %, margins binding).
TUNING_START = {"align_frequency": 6.8783613732352995, "zero": 0.5437332856864738, "pole": 6.6752443400267145,
                "extra_poles": 2, "tau": 0.09963429776650584, "rho": 0.8625944707066117,
                "diagnostic_weight": 29.407976122112448, "diagnostic_bandwidth": 27.646242993164762}

#: The scenario of Figs 9.15–9.16: a step command on channel 2, an abrupt failure of actuator 1, a ramp
#: failure of actuator 3 (times in s; sizes in the units of the shaped-plant input).
SCENARIO = {"duration": 8.0, "command_time": 0.5, "command_channel": 1, "command_size": 1.0,
            "step_failure_time": 3.0, "step_failure_actuator": 0, "step_failure_size": 0.5,
            "ramp_failure_time": 5.0, "ramp_failure_actuator": 2, "ramp_failure_rate": 0.25}


def jet_engine_continuous() -> control.StateSpace:
    """The continuous surrogate engine model, ``3 × 3``, four states (module docstring)."""
    A = np.array([[-4.8, 2.0, 0.0, 0.0], [-2.0, -4.8, 0.0, 0.0], [0.0, 0.0, -10.5, 0.0], [0.0, 0.0, 0.0, -78.7]])
    B = np.array([[1.0, 0.4, -0.3], [0.2, 1.2, 0.5], [0.6, -0.2, 1.0], [4.0, 3.0, -2.0]])
    C = 4.0 * np.array([[1.0, 0.3, 0.5, 0.05], [0.2, 1.0, -0.4, 0.1], [-0.3, 0.4, 1.0, 0.08]])
    return control.StateSpace(A, B, C, np.zeros((3, 3)))


def jet_engine(dt: float = SAMPLE_TIME) -> control.StateSpace:
    """The surrogate sampled by ZOH (the thesis: ``Ts = 0.02 s``)."""
    return c2d(jet_engine_continuous(), dt)


def align_gain(M, iterations: int = 200) -> np.ndarray:
    """A real ``K`` with ``M K ≈ diag(e^{jθ})``: the real approximate inverse of a complex matrix (step 2).

    Kouvaritakis' ALIGN, written by hand (python-control and scipy have none): alternate the least-squares
    real ``K`` for fixed phases, ``K = Re(MᴴM)⁻¹ Re(MᴴΦ)``, and the phases ``Φ`` of ``diag(MK)``.
    """
    M = np.asarray(M, dtype=complex)
    Phi = np.eye(M.shape[0], dtype=complex)
    for _ in range(iterations):
        K = np.linalg.solve(np.real(M.conj().T @ M), np.real(M.conj().T @ Phi))
        d = np.diag(M @ K)
        Phi = np.diag(d / np.abs(d))
    return K


def _diagonal(tf, size=3):
    return control.ss(control.append(*(control.ss(tf),) * size))


def design_weights(G_continuous=None, **weights) -> dict:
    """``W``, ``Mo``, ``Wd``, ``Wc`` (continuous) for the parameters ``weights`` (defaults: :data:`WEIGHTS`)."""
    values = {**WEIGHTS, **weights}
    unknown = set(weights) - set(WEIGHTS)
    if unknown:
        raise InvalidOptionError(f"unknown weight parameters {sorted(unknown)}; known: {sorted(WEIGHTS)}")
    G = jet_engine_continuous() if G_continuous is None else G_continuous
    s = control.tf("s")
    w = (s + values["zero"]) / s * (values["pole"] / (s + values["pole"])) ** int(values["extra_poles"])
    wI = _diagonal(w)
    jw = 1j * values["align_frequency"]
    Ka = align_gain(np.asarray(G(jw)) @ np.asarray(wI(jw)))
    return {"W": control.ss(wI * Ka), "Mo": _diagonal(1 / (values["tau"] * s + 1)),
            "Wd": _diagonal(1 / (s / values["diagnostic_bandwidth"] + 1)),
            "Wc": values["diagnostic_weight"] * np.eye(3), "rho": values["rho"], "align_gain": Ka}


def design(method: str = "riccati", check=True, **weights):
    """The 4-DOF design of §9.6.2 on the surrogate (:func:`~lmirobust.control_diagnostic_syn`)."""
    w = design_weights(**weights)
    return control_diagnostic_syn(jet_engine(), w["W"], w["Mo"], w["Wd"], w["Wc"], rho=w["rho"], method=method,
                                  check=check)


def _sv(sys, omega, dt):
    return np.array([np.linalg.svd(np.atleast_2d(sys(np.exp(1j * w * dt))), compute_uv=False) for w in omega])


def _spec(value, bound, passed):
    return {"value": float(value), "bound": float(bound), "pass": bool(passed)}


def specifications(result) -> dict:
    """Every §9.6.2 specification with its measured value, bound and pass/fail.

    ``steady_state_error``: largest entry of ``I − T_yp_wc(1)``; ``interaction``: largest off-diagonal
    step response over 3 s per unit command (< 10 %); ``tracking_bandwidth``: lowest ω where
    ``σ_min(T_yp_wc) < 1/√2`` (≥ 5 rad/s); ``Ti_rolloff_start_dB``: ``σ_max`` of the input complementary
    sensitivity at 10 rad/s (≤ 3 dB); ``Ti_at_30_dB``: at 30 rad/s (≤ −20 dB); ``diagnostic_tracking_dB``:
    largest distance of the singular values of ``T_ηn_a`` from 0 dB up to 10 rad/s (≤ 3 dB);
    ``command_rejection``: ``σ_max(T_ηw_c)`` up to 10 rad/s (≤ 0.1); ``command_transient``: the largest
    ``|η|`` after a unit step command over 3 s (≤ 0.2: my number for the thesis's "rejected with a small
    enough amplitude", Fig. 9.16).
    """
    maps, dt = result.maps, result.controller.dt
    p = result.controller.noutputs // 2
    Tr = maps["T_yp_wc"]
    ss_err = np.max(np.abs(np.eye(p) - np.atleast_2d(Tr(1.0)).real))
    t = np.arange(0.0, 3.0, dt)
    worst = leak = 0.0
    for j in range(p):
        u = np.zeros((p, t.size))
        u[j] = 1.0
        y = control.forced_response(Tr, T=t, U=u).outputs
        worst = max(worst, float(np.max(np.abs(np.delete(y, j, axis=0)))))
        leak = max(leak, float(np.max(np.abs(control.forced_response(maps["T_eta_wc"], T=t, U=u).outputs))))
    omega = np.linspace(0.05, 10.0, 200)
    grid = np.linspace(0.05, np.pi / dt * 0.95, 800)
    below = np.nonzero(_sv(Tr, grid, dt).min(axis=1) < 1 / np.sqrt(2))[0]
    bandwidth = float(grid[below[0]]) if below.size else np.pi / dt
    ti10 = 20 * np.log10(_sv(maps["Ti"], [10.0], dt).max())
    ti30 = 20 * np.log10(_sv(maps["Ti"], [30.0], dt).max())
    track = np.max(np.abs(20 * np.log10(_sv(maps["T_eta_na"], omega, dt))))
    reject = _sv(maps["T_eta_wc"], omega, dt).max()
    return {"steady_state_error": _spec(ss_err, 1e-6, ss_err <= 1e-6),
            "interaction": _spec(worst, 0.10, worst < 0.10),
            "tracking_bandwidth": _spec(bandwidth, 5.0, bandwidth >= 5.0),
            "Ti_rolloff_start_dB": _spec(ti10, 3.0, ti10 <= 3.0),
            "Ti_at_30_dB": _spec(ti30, -20.0, ti30 <= -20.0),
            "diagnostic_tracking_dB": _spec(track, 3.0, track <= 3.0),
            "command_rejection": _spec(reject, 0.10, reject <= 0.10),
            "command_transient": _spec(leak, 0.20, leak <= 0.20)}


def _scenario_inputs(t, p):
    sc = SCENARIO
    wc = np.zeros((p, t.size))
    wc[sc["command_channel"]] = sc["command_size"] * (t >= sc["command_time"])
    na = np.zeros((p, t.size))
    na[sc["step_failure_actuator"]] = failure_signal(t, sc["step_failure_time"], sc["step_failure_size"])
    na[sc["ramp_failure_actuator"]] = failure_signal(t, sc["ramp_failure_time"], 1.0, kind="ramp",
                                                     rate=sc["ramp_failure_rate"])
    return wc, na


def failure_scenario(result, controller=None) -> dict:
    """Simulate Figs 9.15–9.16 with the implemented controller (or ``controller``, e.g. a reduced one).

    The failures enter at the shaped-plant input, as in (9.55): at the engine's input they are ``W n_a``,
    which is what is injected here, so the same simulation runs any controller ``[w_c; y] → [η; u]``.

    Returns
    -------
    dict
        ``t``, ``w_c``, ``n_a`` (shaped-input failures), ``y_p``, ``u``, ``eta`` (arrays ``(3, len(t))``).

    Raises
    ------
    AssumptionError
        The controller does not stabilize the engine (the simulation would only show the divergence).
    """
    K = result.controller if controller is None else controller
    G = jet_engine(K.dt)
    p = G.noutputs
    t = np.arange(0.0, SCENARIO["duration"] + K.dt / 2, K.dt)
    wc, na = _scenario_inputs(t, p)
    physical = control.forced_response(result.weight, T=t, U=na).outputs
    system = nominal_maps(G, K, p)["system"]                  # [w_c; d; n_a; n_s] → [y_p; u; η]
    radius = spectral_radius(system.A)
    if radius >= 1.0:                                          # the responses would grow without bound
        raise AssumptionError(f"the {K.nstates}-state controller does not stabilize the engine (closed-loop "
                              f"spectral radius {radius:.6g}): for a reduced one, choose another order")
    U = np.vstack([wc, np.zeros((p, t.size)), np.atleast_2d(physical), np.zeros((p, t.size))])
    out = control.forced_response(system, T=t, U=U).outputs
    return {"t": t, "w_c": wc, "n_a": na, "y_p": out[:p], "u": out[p:2 * p], "eta": out[2 * p:]}


#: The inequalities of the weight search (φ ≤ ε): the §9.6.2 specifications that the design does not meet
#: by construction (the steady-state error is zero by the scalings), with margins.  ``tracking_bandwidth``
#: enters negated.
TUNED_SPECS = {"interaction": 0.08, "tracking_bandwidth": -5.5, "Ti_rolloff_start_dB": 2.0, "Ti_at_30_dB": -21.0,
               "diagnostic_tracking_dB": 2.75, "command_rejection": 0.08, "command_transient": 0.15}
# (tighter than the specifications, so that the LMI route's controller, suboptimal at its own γ, meets them
# too: its T_i at 30 rad/s is −20.4 dB against the Riccati route's −21.0, measured; with −21.5 dB and
# 2.5 dB here the reduction inequality was not met)

#: Search box of :func:`tune_weights` (``extra_poles`` stays at its value in :data:`WEIGHTS`).
TUNING_BOUNDS = {"align_frequency": (3.0, 12.0), "zero": (0.3, 6.0), "pole": (5.0, 60.0), "tau": (0.03, 0.2),
                 "rho": (0.8, 8.0), "diagnostic_weight": (1.0, 30.0), "diagnostic_bandwidth": (10.0, 80.0)}


#: The reduction inequality of the weight search: the thesis reduced its 32-state controller to 13 states
#: "with indistinguishable responses"; here the controller must reduce to ``order`` states by
#: :func:`reduce_controller` within ``max_response_diff`` of the failure scenario (the 1 % target, with a
#: margin).  Without it the search's weights gave 2.5 % at 15 states and needed 24 for < 1 % (measured).
TUNED_REDUCTION = {"order": 15, "max_response_diff": 0.008}


def _spec_values(cache, params):
    key = tuple(sorted(params.items()))
    if key not in cache:
        try:
            result = design(method="riccati", check=False, **params)
            specs = specifications(result)
            cache[key] = {name: specs[name]["value"] * (-1 if name == "tracking_bandwidth" else 1)
                          for name in TUNED_SPECS}
            cache[key]["reduction"] = reduce_controller(result, TUNED_REDUCTION["order"])[1]
        except REJECTED:                              # a failed design (or reduction) is a rejected trial
            cache[key] = {name: np.inf for name in (*TUNED_SPECS, "reduction")}
    return cache[key]


def tune_weights(start=None, max_evaluations: int = 400, seed: int = 0, progress=None):
    """Tune the weight parameters by the method of inequalities (chapter 4) against the §9.6.2 specifications.

    The inequalities are :data:`TUNED_SPECS` and the reduction of :data:`TUNED_REDUCTION`.  Each trial
    is a Riccati-route design, its :func:`specifications` and :func:`reduce_controller` (≈ 1.5 s in
    all); the result's parameters are what :data:`WEIGHTS` stores
    (``python -m lmirobust.casestudies.jet_engine [EVALUATIONS]``, ≈ 5 min).

    Returns
    -------
    MoiResult
    """
    from ..design.moi import Inequality, moi

    cache: dict = {}
    start = {k: float(v) for k, v in ({**WEIGHTS, **(start or {})}).items() if k in TUNING_BOUNDS}
    start = {k: min(max(v, TUNING_BOUNDS[k][0]), TUNING_BOUNDS[k][1]) for k, v in start.items()}
    bounds = {**TUNED_SPECS, "reduction": TUNED_REDUCTION["max_response_diff"]}
    inequalities = [Inequality(name, (lambda p, n=name: _spec_values(cache, p)[n]), bound)
                    for name, bound in bounds.items()]
    return moi(inequalities, start, TUNING_BOUNDS, stability=lambda p: 0.0 if np.isfinite(
        _spec_values(cache, p)["interaction"]) else np.inf, log_scale=True, max_evaluations=max_evaluations,
        seed=seed, progress=progress)


def reduce_controller(result, order: int = 15):
    """Reduce the implemented controller by its normalized coprime factors (chapter 6, ``ncf_reduce``).

    Returns
    -------
    tuple
        ``(ReductionResult, max_response_difference)``: the largest difference of ``y_p`` and ``η`` in
        the failure scenario between the full and reduced controllers, relative to the largest full
        response.

    Raises
    ------
    AssumptionError
        The reduced controller does not stabilize the engine (the stored design: 13 and 14 states,
        measured; raised by :func:`failure_scenario`).
    """
    from ..reduction import ncf_reduce

    reduction = ncf_reduce(result.controller, order)
    full = failure_scenario(result)
    reduced = failure_scenario(result, reduction.reduced)
    scale = max(np.max(np.abs(full["y_p"])), np.max(np.abs(full["eta"])))
    diff = max(np.max(np.abs(full["y_p"] - reduced["y_p"])), np.max(np.abs(full["eta"] - reduced["eta"])))
    return reduction, float(diff / scale)


if __name__ == "__main__":                                           # pragma: no cover - a maintenance command
    import json
    import sys

    result = tune_weights(TUNING_START, max_evaluations=int(sys.argv[1]) if len(sys.argv) > 1 else 500, progress=True)
    print(result.report())
    print(json.dumps({**WEIGHTS, **result.parameters}, indent=1))

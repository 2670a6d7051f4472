r"""What the study measures: the §9.6.2 specifications, the failure scenario, the reduced controller."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import control
import numpy as np

from ...design.control_diagnostics import failure_signal, nominal_maps
from ...exceptions import AssumptionError
from ...systems import spectral_radius
from .designs import design
from .plant import SAMPLE_TIME, jet_engine

__all__ = ["SCENARIO", "specifications", "failure_scenario", "reduce_controller", "JetEngineStudy", "run_study",
           "synthesis_crosscheck", "stored_crosscheck", "CROSSCHECK"]

#: The scenario of Figs 9.15–9.16: a step command on channel 2, an abrupt failure of actuator 1, a ramp
#: failure of actuator 3 (times in s; sizes in the units of the shaped-plant input).
SCENARIO = {"duration": 8.0, "command_time": 0.5, "command_channel": 1, "command_size": 1.0,
            "step_failure_time": 3.0, "step_failure_actuator": 0, "step_failure_size": 0.5,
            "ramp_failure_time": 5.0, "ramp_failure_actuator": 2, "ramp_failure_rate": 0.25}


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
    from ...reduction import ncf_reduce

    reduction = ncf_reduce(result.controller, order)
    full = failure_scenario(result)
    reduced = failure_scenario(result, reduction.reduced)
    scale = max(np.max(np.abs(full["y_p"])), np.max(np.abs(full["eta"])))
    diff = max(np.max(np.abs(full["y_p"] - reduced["y_p"])), np.max(np.abs(full["eta"] - reduced["eta"])))
    return reduction, float(diff / scale)


#: The stored cross-check of the stored design: its H∞ problem solved by the LMI and the Riccati route
#: (``python -m lmirobust.casestudies.jet_engine.regenerate --crosscheck`` recomputes it).
CROSSCHECK = Path(__file__).with_name("data") / "crosscheck.json"


def synthesis_crosscheck(riccati=None) -> dict:
    """The stored design's 4-DOF H∞ problem solved now by both routes: ``{"lmi_gamma", "riccati_gamma",
    "rel_gap", "seconds"}`` (``seconds``: the LMI route's γ-iteration, 1–5 min).  ``riccati``: the Riccati
    route's design when it is at hand (not solved again)."""
    import time

    from ...verify import SYNTHESIS_TOL, compare_routes

    start = time.perf_counter()
    lmi = design(method="lmi", check=False)
    seconds = time.perf_counter() - start
    riccati = design(method="riccati", check=False) if riccati is None else riccati
    check = compare_routes(lmi, riccati, tol=SYNTHESIS_TOL)
    return check.record(seconds)


def stored_crosscheck() -> dict:
    """The cross-check stored beside the design (:data:`CROSSCHECK`)."""
    return json.loads(CROSSCHECK.read_text(encoding="utf-8"))


#: The first line of the report (the CLI prints it before the design runs).
HEADER = (f"Jet engine (thesis §9.6.2, surrogate model): single-step 4-DOF H∞ control and diagnostics, "
          f"Ts = {SAMPLE_TIME} s")


@dataclass(frozen=True)
class JetEngineStudy:
    """The study of §9.6.2 on the surrogate: the design, its specifications and its reduced controller.

    Attributes
    ----------
    result : ControlDiagnosticResult
        The 4-DOF design (by ``method``; with ``method="lmi"`` cross-checked by the Riccati route).
    method : str
    crosscheck : dict
        ``{"lmi_gamma", "riccati_gamma", "rel_gap", "seconds"}``: the design's H∞ problem by both routes (run
        now with ``method="lmi"`` or ``recomputed``, else the stored one).
    recomputed : bool
        Whether ``crosscheck`` was computed in this run.
    specs : dict
        :func:`specifications` of the design.
    reduction : ReductionResult
        The coprime-factor reduction of the controller.
    reduction_diff : float
        Its largest response difference in the failure scenario (:func:`reduce_controller`).
    """

    result: object
    method: str
    crosscheck: dict
    recomputed: bool
    specs: dict
    reduction: object
    reduction_diff: float

    @property
    def gamma_lmi(self) -> float:
        """γ of the LMI route (of this run, or of the stored cross-check)."""
        return float(self.crosscheck["lmi_gamma"])

    @property
    def gamma_riccati(self) -> float:
        """γ of the Riccati route (of this run's design when it is by that route)."""
        return float(self.result.gamma_opt if self.method == "riccati" else self.crosscheck["riccati_gamma"])

    def report(self) -> list[str]:
        """The lines ``lmirobust jetengine`` prints (the first is :data:`HEADER`)."""
        check = self.crosscheck
        where = "" if self.recomputed else "; stored cross-check, --crosscheck recomputes it"
        lines = [HEADER,
                 f"γ: LMI {self.gamma_lmi:.8g}, Riccati {self.gamma_riccati:.8g} (relative gap {check['rel_gap']:.1e}, "
                 f"LMI route {check['seconds']:.0f} s{where}); design by the {self.method} route; thesis 4.355 for "
                 "its own model"]
        for name, spec in self.specs.items():
            lines.append(f"  {name:<24} {spec['value']:>10.4g}  bound {spec['bound']:>8.4g}  "
                         f"{'pass' if spec['pass'] else 'FAIL'}")
        lines.append(f"controller: {self.result.controller.nstates} states (thesis 32), reduced to "
                     f"{self.reduction.reduced.nstates} by coprime factors (thesis 13): largest response difference "
                     f"in the failure scenario {100 * self.reduction_diff:.2f} %")
        return lines

    def to_json(self) -> dict:
        """The ``lmirobust jetengine --json`` payload (keys read by tests outside this repository)."""
        return {"gamma_lmi": self.gamma_lmi, "gamma_riccati": self.gamma_riccati,
                "controller_order": int(self.result.controller.nstates),
                "reduced_order": int(self.reduction.reduced.nstates),
                "reduction_max_response_diff": self.reduction_diff, "specs": self.specs,
                "crosscheck": dict(self.crosscheck)}


def run_study(method: str = "riccati", order: int = 15, crosscheck: bool = False) -> JetEngineStudy:
    """Design (by ``method``), measure, reduce; the design's H∞ problem by both routes.

    Parameters
    ----------
    method : {"riccati", "lmi"}
        ``"riccati"`` (default, seconds): the Riccati route, with the stored cross-check of the LMI route;
        ``"lmi"``: the LMI γ-iteration (2–5 min), cross-checked by the Riccati route in this run.
    order : int
        States of the reduced controller (default 15, :data:`~.regenerate.TUNED_REDUCTION`).
    crosscheck : bool
        With ``method="riccati"``: solve the LMI route now instead of reading the stored cross-check.

    Returns
    -------
    JetEngineStudy
    """
    import time

    if method == "lmi":
        start = time.perf_counter()
        result = design(method="lmi", check=True)
        cross = result.verification.crosscheck
        check = {"lmi_gamma": float(cross.gamma_lmi), "riccati_gamma": float(cross.gamma_closed_form),
                 "rel_gap": float(cross.rel_gap), "seconds": round(time.perf_counter() - start, 1)}
    else:
        result = design(method="riccati", check=False)
        check = synthesis_crosscheck(result) if crosscheck else stored_crosscheck()
    reduction, diff = reduce_controller(result, order)
    return JetEngineStudy(result, method, check, method == "lmi" or crosscheck, specifications(result), reduction,
                          diff)

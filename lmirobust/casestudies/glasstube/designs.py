"""2-DOF IMC designs of the glass-tube process (thesis §8.4–8.5, Fig. 8.18), their loops and their MOI.

**The controller** (Fig. 8.18): Q = [Q₁ Q₂] from :func:`lmirobust.design.imc.two_dof.imc_2dof` on the
shaped model G_s = W₂ G_d W₁, cascaded with the weights, u = Q₁,m r + Q₂,m d̂ with
d̂ = y − G̃ u (positive IMC sign, as in imc_2dof).  The weights have the thesis's structure, in
the units of the identification data (§7.4: unit-variance signals, :func:`scalings`):

* Type 1: W₁ = D_u·diag(w₁ᵢ/((s + 10⁻⁶)(s + w₂ᵢ))) (a stable near-integrator and an extra pole),
  W₂ = diag(w_WT, w_OD)·D_y⁻¹ (static);
* Type 2: W₁ = D_u·diag(w₁ᵢ(s + zᵢ)/((s + 10⁻⁴)²(s + w₂ᵢ))) (a double near-integrator, the zero
  moderating it), W₂ = diag(w_WT, w_OD)(s + 0.1)/(s + 1)·D_y⁻¹ (the lag–lead of §8.5.1) and the
  exact Type-2 FIR correction of imc_2dof on the feedback only (``tracking_type=2,
  prefilter_type=1``), computed for the loop's internal model G̃ (``internal_model=``, with the
  output delays; computed on G_d it left each delayed output a steady ramp error of slope × delay —
  1.35·10⁻³ and 5.08·10⁻³ mm on measure 2, 4.45·10⁻³ and 1.69·10⁻² mm on measure 3, exactly those
  products, measured): slow trends are *disturbances* here (§8.2.3 objective 3, Figs 8.26–8.28);
  a Type-2 reference path would make every product-changeover step overshoot (its step error
  integrates to zero; measured: 50 % on OD, against the bound's 0 %);
* M_o = diag(1/(τs + 1)) by zero-order hold, the weights by the bilinear map (§8.4 step 4).

**Delays — the two schemes of §8.4.**  G = D_out·G₀·D_in with D_in = diag(z⁻¹, 1) (MP one sample
later) and D_out the output delays (:mod:`~lmirobust.casestudies.glasstube.plant`).  The design model is always G_d = G₀D_in
(the "model without delays" plus the one-sample MP shift, which no output block can express;
without it the WT→OD interaction is 270 % even on the nominal process, measured) and the
internal model is G̃ = D_out G_d = G.

* ``"output_delay"`` (Fig. 8.18, measures 1–2): M_o as it is; the output-delay block D_out is
  added to the internal model only.
* ``"factorized"`` (measure 3, §8.2.2): the reference model is M_o·G₊D_out⁻¹, where G₊ =
  diag(z^{−τⱼ}) is the delay factorization (8.3–8.4) of the whole G: the best response any
  controller can give is G₊ (8.7).  Because D_out is diagonal and inner and commutes with the
  diagonal M_o, ‖ρ(G Q₁ − M_oG₊)‖ = ‖ρ(G_d Q₁ − M_oG₊D_out⁻¹)‖: the model-matching part of the
  factorized design on G is exactly this design on G_d, at a ninth of the states.

**The MOI** (§8.4 steps 1–5, (8.8)–(8.10)): the functionals φ₁…φ₁₀ of (8.12)–(8.21)
(:mod:`~lmirobust.casestudies.glasstube.specs`), each the worst over the bank (the true process and G_p1…G_p6, all with their
delays), against the §8.2.3 bounds; a design that leaves any bank model unstable is refused.
Two inequalities are added that the thesis checked only afterwards (Table 8.5): the closed-loop
noise standard deviations of WT and OD at most 95 % of open loop — without them the search
finds designs whose OD→WT coupling carries the OD noise (nine times the WT noise) into WT and
raises its standard deviation (measured: +13 %).  And two that §8.3 reports as the point of the
new design: its interaction (WT step on OD, OD step on WT) at most 90 % of the LQ-IMF baseline's
(:mod:`~lmirobust.casestudies.glasstube.comparison`) on every perturbed model — the §8.2.3 bound on the WT-step
interaction, 0.08 mm (40 % of the step), is looser than the baseline (40–75 % perturbed, 7 %
nominal, measured), and designs inside it can couple more than the controller they replace.
Trials use the Riccati route (≈ 0.5 s a design); the stored designs are rebuilt from their
parameters and verified by the independent recomputation of the closed-loop norm.  **The LMI
cross-check** of each stored design (:func:`synthesis_crosscheck`: the optimal γ of its H∞ problem,
32–44 states with near-integrators at z = 1 − 2·10⁻⁶ or 1 − 2·10⁻⁵, by both routes; 1–7 min by the LMI
route) is stored beside it (``python -m lmirobust.casestudies.glasstube.regenerate --crosscheck``).
"""

from __future__ import annotations

import dataclasses
import json
import warnings
from pathlib import Path

import control
import numpy as np

from ...delays import add_delays, delay_factorization
from ...design.imc import imc_loop
from ... import _validation as V
from ...design.imc.two_dof import imc_2dof
from ..._parallel import from_portable, portable
from ...exceptions import InvalidOptionError, LmiRobustError
from ...systems import discretize_weight
from . import plant, specs

__all__ = ["GlassTubeDesign", "PARAMETERS", "BOUNDS", "SCHEME", "START", "design", "stored_parameters", "scalings",
           "weights", "evaluate", "evaluate_model", "step_responses", "DESIGNS", "implemented_controller",
           "synthesis_crosscheck", "stored_crosscheck"]

DESIGNS = Path(__file__).with_name("data") / "designs.json"
#: Scheme per measure (§8.4: the output-delay block for measures 1–2, the factorization for 3).
SCHEME = {1: "output_delay", 2: "output_delay", 3: "factorized"}
#: Design parameters per type (names as in Fig. 8.18's w¹…w^k; W1 gains/poles/zeros by input).
PARAMETERS = {1: ("w1_mp", "w1_ds", "w2_mp", "w2_ds", "w_wt", "w_od", "tau", "rho"),
              2: ("w1_mp", "w1_ds", "w2_mp", "w2_ds", "z_mp", "z_ds", "w_wt", "w_od", "tau", "rho")}
#: Search box (log-scaled): the weights stable and minimum phase by construction (§8.4 step 3).
BOUNDS = {"w1_mp": (1e-3, 1.0), "w1_ds": (1e-3, 1.0), "w2_mp": (0.05, 5.0), "w2_ds": (0.05, 5.0),
          "z_mp": (1e-3, 0.3), "z_ds": (1e-3, 0.3), "w_wt": (0.1, 100.0), "w_od": (0.1, 100.0),
          "tau": (5.0, 80.0), "rho": (0.5, 30.0)}
#: The thesis's final weights (§8.5.1–8.5.3, read from the OCR) as MOI start points; ρ is not printed (1).
START = {
    (1, 1): {"w1_mp": 1.5, "w1_ds": 0.5, "w2_mp": 20.0, "w2_ds": 30.0, "w_wt": 15.0, "w_od": 1.5, "tau": 16.0,
             "rho": 1.0},
    (1, 2): {"w1_mp": 1.5, "w1_ds": 0.5, "w2_mp": 20.0, "w2_ds": 30.0, "z_mp": 1e-2, "z_ds": 1e-2, "w_wt": 15.0,
             "w_od": 1.5, "tau": 25.0, "rho": 1.0},
    (2, 1): {"w1_mp": 3.5, "w1_ds": 0.58, "w2_mp": 20.0, "w2_ds": 45.0, "w_wt": 13.0, "w_od": 1.077, "tau": 20.0,
             "rho": 1.0},
    (2, 2): {"w1_mp": 3.5, "w1_ds": 0.58, "w2_mp": 20.0, "w2_ds": 43.0, "z_mp": 1e-2, "z_ds": 1e-2, "w_wt": 13.0,
             "w_od": 1.077, "tau": 33.0, "rho": 1.0},
    (3, 1): {"w1_mp": 13.0, "w1_ds": 0.62, "w2_mp": 20.0, "w2_ds": 45.0, "w_wt": 7.0, "w_od": 1.072, "tau": 40.0,
             "rho": 1.0},
    (3, 2): {"w1_mp": 18.0, "w1_ds": 0.62, "w2_mp": 20.0, "w2_ds": 45.0, "z_mp": 1e-2, "z_ds": 1e-2, "w_wt": 7.0,
             "w_od": 1.072, "tau": 58.0, "rho": 1.0},
}
#: Simulation horizon of the step functionals (minutes), well past every rise time and the slowest mode.
HORIZON_MIN = {1: 30.0, 2: 40.0, 3: 60.0}
#: Near-integrator poles (rad/s) of W₁ by type.  Type 2's double pole at 10⁻⁶ (z = 1 − 2·10⁻⁶, twice) is
#: beyond the Riccati route: it claimed γ = 147 for a loop whose norm is 3376, which the verification
#: refused (measured on measure 1); at 10⁻⁴ it verifies, and the FIR correction makes the loop exactly
#: Type 2 whatever the pole.
NEAR_INTEGRATOR = {1: 1e-6, 2: 1e-4}
#: Two more inequalities of the search: closed- over open-loop noise standard deviation (Table 8.5), WT and OD.
NOISE_NAMES = ("wt_noise_ratio", "od_noise_ratio")
NOISE_BOUND = 0.95
#: Two more: the 2-DOF design's interaction over the LQ-IMF baseline's (§8.3), worst over the perturbed models.
INTERACTION_NAMES = ("wt_interaction_ratio", "od_interaction_ratio")
INTERACTION_BOUND = 0.9


@dataclasses.dataclass(frozen=True)
class GlassTubeDesign:
    """One 2-DOF IMC design of the glass-tube process.

    Attributes
    ----------
    measure, tracking_type : int
    scheme : str
        ``"output_delay"`` or ``"factorized"``.
    parameters : dict
    result : ImcResult
        ``controller`` = Q₂,m, ``prefilter`` = Q₁,m (for the design model G_d).
    internal_model : StateSpace
        G̃ = D_out G_d, the model inside the IMC loop.
    reference_model : StateSpace
        The discrete reference model the design followed (M_o, or M_o G₊D_out⁻¹).
    """

    measure: int
    tracking_type: int
    scheme: str
    parameters: dict
    result: object
    internal_model: control.StateSpace
    reference_model: control.StateSpace

    @property
    def order(self) -> int:
        """States of the implemented controller [r; y] → u (:meth:`feedback_controller`): IMC controller + G̃."""
        return self.feedback_controller().nstates

    def loop(self, Gp=None):
        """The IMC loop with plant ``Gp`` (default: the true process with its delays).

        Returns
        -------
        ImcLoop
        """
        Gp = plant.process(self.measure) if Gp is None else Gp
        return imc_loop(self.result.controller, self.internal_model, Gp, self.result.prefilter, sign=1)

    def imc_controller(self) -> control.StateSpace:
        """The 2-DOF IMC controller [Q₁,m Q₂,m]: [r; d̂] → u (the thesis's "IMC controller" of Table 8.4)."""
        return _pair(self.result)

    def feedback_controller(self) -> control.StateSpace:
        """The implemented 2-DOF IMC controller as one system [r; y] → u (:func:`implemented_controller`).

        Returns
        -------
        StateSpace
            Inputs [r; y], outputs u; the states of the IMC controller and of G̃.
        """
        return implemented_controller(self.imc_controller(), self.internal_model)


def implemented_controller(pair, internal_model) -> control.StateSpace:
    """The IMC structure of Fig. 8.18 as one system [r; y] → u, for any IMC controller ``pair`` = [Q₁,m Q₂,m].

    [Q₁,m Q₂,m] shares its states between its two inputs; with d̂ = y − G̃u and G̃ strictly proper
    (x̃⁺ = Ãx̃ + B̃u, G̃u = C̃x̃): u = C_P x_P + D_r r + D_e(y − C̃x̃), x_P⁺ = A_P x_P + B_r r + B_e(y − C̃x̃),
    x̃⁺ = Ãx̃ + B̃u.

    Parameters
    ----------
    pair : StateSpace
        [r; d̂] → u.
    internal_model : StateSpace
        G̃, strictly proper.

    Returns
    -------
    StateSpace
        Inputs [r; y], outputs u; the states of ``pair`` and of G̃.
    """
    P, Gm = pair, internal_model
    p = Gm.noutputs
    if np.any(Gm.D):
        raise LmiRobustError("the internal model must be strictly proper (a ZOH model with delays is)")
    Ap, Bp, Cp, Dp = (np.asarray(M, float) for M in (P.A, P.B, P.C, P.D))
    Am, Bm, Cm = (np.asarray(M, float) for M in (Gm.A, Gm.B, Gm.C))
    Br, Be, Dr, De = Bp[:, :p], Bp[:, p:], Dp[:, :p], Dp[:, p:]
    A = np.block([[Ap, -Be @ Cm], [Bm @ Cp, Am - Bm @ De @ Cm]])
    B = np.block([[Br, Be], [Bm @ Dr, Bm @ De]])
    C = np.hstack([Cp, -De @ Cm])
    return control.ss(A, B, C, np.hstack([Dr, De]), Gm.dt)


def _pair(result) -> control.StateSpace:
    """[Q₁,m  Q₂,m] = W₁·Q·diag(ρF₁, F₂) as one system [r; d̂] → u, on the shared states of Q and W₁."""
    ex = result.extras
    q1, q2 = ex["q1_shaped"], ex["q2_shaped"]                       # q1 = ρ·Q[:, :p] on Q's states
    W1, _ = ex["weights"]
    F1, F2 = ex["input_maps"]
    Q = control.ss(q1.A, np.hstack([q1.B, q2.B]), q1.C, np.hstack([q1.D, q2.D]), q1.dt)
    return control.ss(W1 * Q * control.append(F1, F2))


def scalings(measure: int) -> tuple:
    """(D_u, D_y): the scaling of the thesis's unit-variance data (§7.4) — the input scaling a and the output
    standard deviations a slow binary input gives, √Σⱼ(Gᵢⱼ(1)aⱼ)² (that of :func:`~lmirobust.casestudies.glasstube.plant.condition_number`)."""
    Du = plant.input_scaling()
    K = plant.static_gain(plant.process(measure, delays=False))
    return Du, np.linalg.norm(K * Du[None, :], axis=1)


def weights(measure: int, parameters: dict, tracking_type: int = 1) -> tuple:
    """(W₁, W₂, M_o), discrete, in physical units (the module text gives the structure).

    Returns
    -------
    tuple of StateSpace
    """
    dt = plant.SAMPLE_TIME
    s = control.tf("s")
    p = parameters
    eps = NEAR_INTEGRATOR[tracking_type]
    Du, Dy = scalings(measure)
    if tracking_type == 1:
        w1 = [p[f"w1_{c}"] / ((s + eps) * (s + p[f"w2_{c}"])) for c in ("mp", "ds")]
        w2 = [p["w_wt"] + 0 * s, p["w_od"] + 0 * s]
    else:
        w1 = [p[f"w1_{c}"] * (s + p[f"z_{c}"]) / ((s + eps) ** 2 * (s + p[f"w2_{c}"])) for c in ("mp", "ds")]
        w2 = [p["w_wt"] * (s + 0.1) / (s + 1), p["w_od"] * (s + 0.1) / (s + 1)]
    W1 = _gain(np.diag(Du), dt) * _diagonal(w1, dt)
    W2 = _diagonal(w2, dt) * _gain(np.diag(1.0 / Dy), dt)
    lag = control.ss(control.c2d(control.tf(1, [p["tau"], 1]), dt, "zoh"))
    return W1, W2, control.append(lag, lag)


def _gain(D, dt) -> control.StateSpace:
    return control.ss(np.zeros((0, 0)), np.zeros((0, D.shape[1])), np.zeros((D.shape[0], 0)), D, dt)


def _diagonal(entries, dt) -> control.StateSpace:
    parts = []
    for e in entries:
        e = control.tf(e)
        if len(e.den[0][0]) == 1:
            parts.append(_gain(np.array([[e.num[0][0][-1] / e.den[0][0][0]]]), dt))
        else:
            parts.append(discretize_weight(control.ss(e), dt, allow_integrators=False))
    return control.append(*parts)


def design_model(measure: int) -> control.StateSpace:
    """G_d = G₀·diag(z⁻¹, 1): the process without its output delays."""
    return add_delays(plant.process(measure, delays=False), [1, 0], None)


def reference_model(measure: int, Mo, scheme: str) -> control.StateSpace:
    """M_o (output-delay scheme) or M_o·G₊D_out⁻¹ (factorized, see the module text)."""
    if scheme == "output_delay":
        return Mo
    extra = delay_factorization(plant.process(measure)).delays - _output_delays(measure)
    return add_delays(Mo, None, [int(k) for k in extra])


def _output_delays(measure: int) -> np.ndarray:
    return np.asarray(plant.element_parameters(measure)["output_delay"], dtype=int)


def design(measure: int, tracking_type: int = 1, parameters: dict | None = None, *, method: str = "riccati",
           check: bool = False, scheme: str | None = None, suboptimality: float = 1.05) -> GlassTubeDesign:
    """One 2-DOF IMC design (the stored parameters by default).

    Parameters
    ----------
    measure : {1, 2, 3}
    tracking_type : {1, 2}
    parameters : dict, optional
        Weight parameters (:data:`PARAMETERS`); default :func:`stored_parameters`.
    method : {"riccati", "lmi"}
    check : bool
        Cross-check the optimal γ by the other route (imc_2dof's ``check``).
    scheme : {"output_delay", "factorized"}, optional
        Default :data:`SCHEME`.
    suboptimality : float
        The controller is computed at this multiple of the optimal γ: at γ_opt itself the Riccati
        solution is singular and the near-integrators (poles 1 − 2·10⁻⁶) leave the achieved norm 1e-4 above the
        claimed one, which the verification rightly refuses.

    Returns
    -------
    GlassTubeDesign
    """
    measure = plant._measure(measure)
    V.choice(tracking_type, "tracking_type", (1, 2))
    parameters = stored_parameters(measure, tracking_type) if parameters is None else dict(parameters)
    missing = set(PARAMETERS[tracking_type]) - set(parameters)
    if missing:
        raise InvalidOptionError(f"parameters of a Type-{tracking_type} design miss {sorted(missing)} "
                                 f"(all of {PARAMETERS[tracking_type]})")
    scheme = SCHEME[measure] if scheme is None else V.choice(scheme, "scheme", ("output_delay", "factorized"))
    Gd, W1, M, rho, W2 = _problem(measure, tracking_type, parameters, scheme)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        optimum = imc_2dof(Gd, W1, M, rho=rho, method="riccati", check=False, strict=False, W2=W2)
    internal = add_delays(Gd, None, list(_output_delays(measure)))
    result = imc_2dof(Gd, W1, M, rho=rho, method=method, check=check, W2=W2,
                      gamma=suboptimality * optimum.gamma, tracking_type=tracking_type, prefilter_type=1,
                      internal_model=internal)
    result.extras["gamma_opt"] = optimum.gamma
    result.extras["optimum"] = optimum          # the Riccati route's optimum (synthesis_crosscheck reuses it)
    return GlassTubeDesign(measure, tracking_type, scheme, parameters, result, internal, M)


def _problem(measure: int, tracking_type: int, parameters: dict, scheme: str):
    """``(G_d, W₁, M, ρ, W₂)``: the H∞ problem of a design (:func:`design`)."""
    W1, W2, Mo = weights(measure, parameters, tracking_type)
    return design_model(measure), W1, reference_model(measure, Mo, scheme), parameters["rho"], W2


def synthesis_crosscheck(measure: int, tracking_type: int = 1, parameters: dict | None = None,
                         riccati=None) -> dict:
    """The optimal γ of a design's H∞ problem (the stored design by default) by the LMI and the Riccati route.

    The designs themselves are computed at 1.05 γ_opt by the Riccati route (:func:`design`); this
    compares the optimum both routes find, as the other studies' cross-checks do.  ``riccati``: the
    Riccati route's optimum when the caller has it (``design(...).result.extras["optimum"]``).

    Returns
    -------
    dict
        ``{"lmi_gamma", "riccati_gamma", "rel_gap", "seconds"}`` (``seconds``: the LMI route's time, 1–7 min).
    """
    import time

    from ...verify import SYNTHESIS_TOL, compare_routes

    measure = plant._measure(measure)
    parameters = stored_parameters(measure, tracking_type) if parameters is None else dict(parameters)
    Gd, W1, M, rho, W2 = _problem(measure, tracking_type, parameters, SCHEME[measure])
    with warnings.catch_warnings():       # the optimum's own verification: see design(suboptimality=)
        warnings.simplefilter("ignore")
        if riccati is None:
            riccati = imc_2dof(Gd, W1, M, rho=rho, method="riccati", check=False, strict=False, W2=W2)
        start = time.perf_counter()
        lmi = imc_2dof(Gd, W1, M, rho=rho, method="lmi", check=False, strict=False, W2=W2)
        seconds = time.perf_counter() - start
    check = compare_routes(lmi, riccati, tol=SYNTHESIS_TOL)
    return check.record(seconds)


def stored_crosscheck(measure: int, tracking_type: int = 1) -> dict | None:
    """The cross-check stored with the design in ``data/designs.json`` (``None`` if there is none)."""
    if not DESIGNS.exists():
        return None
    record = json.loads(DESIGNS.read_text()).get(f"{plant._measure(measure)}-{tracking_type}", {})
    return record.get("crosscheck")


def step_responses(loop, measure: int):
    """(t, [(y, u) for the WT step, (y, u) for the OD step]) of an IMC loop (the steps of §8.2.3)."""
    n = int(round(60.0 * HORIZON_MIN[measure] / plant.SAMPLE_TIME)) + 1
    t = np.arange(n) * plant.SAMPLE_TIME
    Y = control.step_response(loop.reference_to_output, T=t).outputs
    U = control.step_response(loop.reference_to_input, T=t).outputs
    out = []
    for k, step in enumerate(specs.STEPS):
        j = int(np.argmax(step))
        out.append((Y[:, j, :] * step[j], U[:, j, :] * step[j]))
    return t, out


def evaluate(d: GlassTubeDesign, models: dict | None = None, executor=None) -> dict:
    """Stability, functionals and interaction of a design on each model of the bank.

    Parameters
    ----------
    d : GlassTubeDesign
    models : dict, optional
        name → plant; default the true process and the bank (:func:`bank`).
    executor : concurrent.futures.Executor, optional
        Evaluates the models in parallel (``executor.map``); the rows equal the serial ones.

    Returns
    -------
    dict
        name → {"stable", "spectral_radius", "values", "violated" (name → (value, bound)), "specs_met",
        "interaction_pct"}.
    """
    models = bank(d.measure) if models is None else models
    names, plants = list(models), list(models.values())
    if executor is None:
        return dict(zip(names, (evaluate_model(d, Gp) for Gp in plants)))
    # python-control's StateSpace does not pickle (it holds a lambda): a process pool gets plain arrays
    loop_parts = [portable(X) for X in (d.result.controller, d.internal_model, d.result.prefilter)]
    count = len(plants)
    rows = executor.map(_evaluate_arrays, [d.measure] * count, [loop_parts] * count, [portable(G) for G in plants])
    return dict(zip(names, rows))


def _evaluate_arrays(measure, loop_parts, Gp) -> dict:
    """:func:`evaluate_model` from plain arrays (a module-level function, so that process pools can run it)."""
    Q2, Gm, Q1 = (from_portable(X) for X in loop_parts)
    return _evaluate_loop(imc_loop(Q2, Gm, from_portable(Gp), Q1, sign=1), measure)


def evaluate_model(d: GlassTubeDesign, Gp) -> dict:
    """One row of :func:`evaluate`: the design's loop on the plant ``Gp``."""
    return _evaluate_loop(d.loop(Gp), d.measure)


def _evaluate_loop(loop, measure: int) -> dict:
    row = {"stable": bool(loop.stable), "spectral_radius": float(loop.spectral_radius)}
    if not loop.stable:
        return {**row, "values": None, "violated": None, "specs_met": False, "interaction_pct": None}
    t, responses = step_responses(loop, measure)
    values = specs.functionals(t, responses, measure)
    violated = specs.met(values, measure)
    return {**row, "values": values, "violated": violated, "specs_met": not violated,
            "interaction_pct": list(specs.interaction_pct(values))}


def bank(measure: int) -> dict:
    """The true process and the perturbed models, all with their delays (the plants of (8.10))."""
    return {"true": plant.process(measure), **plant.model_bank(measure)}


def stored_parameters(measure: int, tracking_type: int = 1) -> dict:
    """The MOI result stored in ``data/designs.json`` (the thesis's start point when none is stored)."""
    key = f"{measure}-{tracking_type}"
    if DESIGNS.exists():
        stored = json.loads(DESIGNS.read_text())
        if key in stored:
            return dict(stored[key]["parameters"])
    return dict(START[(measure, tracking_type)])

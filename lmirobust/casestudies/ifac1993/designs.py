"""MOI design problems of the benchmark (thesis §4.5.1, (4.36)–(4.41)) and the stored designs.

For each method and stress level: the parameterisation of :mod:`lmirobust.design.moi.parameterisations`
on the nominal plant (4.1) (ZOH, 0.1 s), the six vertex plants of the complete plant (4.2)
(:func:`vertex_plants`), and the inequalities (4.41): overshoot, undershoot and ``max |u| ≤ 5``
(:data:`MAX_INPUT`) rigid, rise time ≤ ε₃ and settling time ≤ ε₄ relaxable per stress level,
stability on every corner of the parameter box (closed-loop poles of (4.2) at all 2^k corners),
plus the method's own bound on γ, γ_o, γ₁ or the μ peak.  The rise time here is (4.38), from the step instant to y = 0.8.

The thesis fixes ε₁ = ε₂ = 1.2 (§4.5.1) and then reports simulations whose over- and undershoots
reach 1.25–1.4 ("the undershoot bound was slightly exceeded").  On the vertex plants used here
(T₂ = 0.45 and ω₀ = 3.5 at level 1) the non-minimum-phase undershoot of a 1-DOF loop stays below
1.2 only with rise times (4.38) above 5 s (measured: PI, LSDP), so the bounds are 1.3 — the
benchmark's hard limit is ``|y| ≤ 1.5``, and 1.2 is its "preferable most of the time" (§4.2.1); 0.2
is left for noise and the time variation.  ``design_problem(..., peak=1.2)`` gives the thesis's
bounds.  PI and PID at level 1 have ε₁ = ε₂ = 1.4 and ε₄ = 15 s, μ at level 2 ε₁ = ε₂ = 1.4
(:data:`METHOD_BOUNDS` says why).

``design(method, stress)`` runs MOI and then *tightens* the rise-time bound by 10 % at a time from
the admissible point while an admissible point is found — the thesis's "ε₃ ... increased or reduced
depending on the stress level to obtain the best design", done by the program.

The inequalities see frozen vertex plants; the benchmark varies the parameters during a run and adds
noise, and at stress level 2 that costs up to 0.25 of output peak (measured: designs at the 1.3 bound
reached 1.53–1.55 in 15 runs of another seed).  So every point :func:`design` accepts is also
*validated* (:func:`validate`): :data:`VALIDATION` benchmark runs, drawn independently of the seed-0
runs the tables print, must keep ``|y| ≤ 1.5`` and the controller's demand within ±5.  A tightened
point that fails is rejected like an inadmissible one (the design steps back to the last validated
point); an admissible point that fails — the first or a tightened one — is searched again with
ε₁ = ε₂ lowered by :data:`PEAK_STEP` (at most :data:`MAX_LOWERINGS` times).  The designs found
so are stored in ``data/designs.json`` by ``python -m lmirobust.casestudies.ifac1993.regenerate``;
:func:`stored_design` rebuilds a controller from its stored parameters (one design step, by the
Riccati route) and checks that it still satisfies what was stored.
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass
from importlib import resources

import numpy as np

from ...design.moi import functionals as F
from ...design.moi import DesignValue, Inequality, moi, on_step
from ...design.moi.parameterisations import PARAMETERISATIONS
from ...exceptions import InvalidOptionError, VerificationError
from .methods import METHODS
from .plant import DEFAULT_SAMPLE_TIME, ifac1993_nominal, vertex_plants

#: Length (s) of the design step responses (longer than every settling bound).
DURATION = 30.0

__all__ = ["DURATION", "METHODS", "BOUNDS", "METHOD_BOUNDS", "VALIDATION", "DesignProblem", "design_problem", "design",
           "validate", "stored_design", "stored_designs", "synthesis_crosscheck"]


#: εᵢ per stress level: rigid (4.36), (4.37), (4.40); relaxable rise (4.38) and settling (4.39).
#: The rise-time bounds are a start: :func:`design` tightens them while admissible points exist.
BOUNDS = {1: {"rise_time": 5.0, "settling_time": 10.0}, 2: {"rise_time": 7.0, "settling_time": 16.0},
          3: {"rise_time": 12.0, "settling_time": 25.0}}

#: Bounds of one method at one level that differ from :data:`BOUNDS` and :data:`PEAK`.  PI and PID at
#: level 1: a PI that rises (table definition) within 2.7 s on every corner exists, but it undershoots
#: 1.31–1.34 and settles in 11–12 s (measured on a grid of ``kp``, ``ki``, e.g. ``kp = 2``, ``ki = 0.8``:
#: rise 2.46 s, undershoot 1.34, overshoot 1.34, max ∣u∣ 4.75, settling 11.6 s), so with ε₄ = 10 s the
#: search ended at 3.0 s, whatever the peak bound.  The thesis accepted an undershoot of 1.4 for its PI
#: (Table 4.1, "the undershoot was quite high") and varied ε₄ per design ("ε₃ and ε₄ were increased or
#: reduced ... to obtain the best design", §4.5.1): ε₁ = ε₂ = 1.4 and ε₄ = 15 s for these two.
#: μ at level 2: the thesis's μ design is the one that traded peaks for rise time (Table 4.2: 1.40 and 1.37
#: in the simulations, "the overshoot and undershoot bounds were exceeded ... but the important bound of
#: 1.5 was not"), so ε₁ = ε₂ = 1.4; validation still asks ∣y∣ ≤ 1.5 on the 30 independent runs.
METHOD_BOUNDS = {("pi", 1): {"peak": 1.4, "settling_time": 15.0}, ("pid", 1): {"peak": 1.4, "settling_time": 15.0},
                 ("mu", 2): {"peak": 1.4}}

#: The method's own design-level bound: name of the value, ε, rigid.
_DESIGN_BOUNDS = {"mixsyn": ("gamma", 1.5, False), "lsdp": ("gamma_o", 3.5, True),
                  "lsdp-prefilter": ("gamma_o", 3.5, True), "lsdp-2dof": ("gamma_1", 5.0, True),
                  "mu": ("mu_peak", 1.5, False)}


def _method(method):
    if method not in METHODS:
        raise InvalidOptionError(f"unknown method {method!r}; choose one of {', '.join(METHODS)}")
    return "mixsyn" if method == "adaptive" else method


#: ε₁ = ε₂ of the stored designs (see the module notes; the thesis's is 1.2).
PEAK = 1.3
#: ε₅: the actuator limit 5 of (4.40) less 0.2 for the measurement noise the simulations add.
MAX_INPUT = 4.8
#: Benchmark runs that validate an accepted design (:func:`validate`); the seed is not the tables' 0.
VALIDATION = {"runs": 30, "seed": 1993}
#: Held-out runs of a stored design (``regenerate --holdout``): a seed no design step has seen.
HOLDOUT = {"runs": 1000, "seed": 2026}
#: How much :func:`design` lowers ε₁ = ε₂ when an admissible point fails validation, and how often.
PEAK_STEP = 0.05
MAX_LOWERINGS = 3


class _CornerStable:
    """A parameterisation that also reports ``corner_radius``: the largest closed-loop pole modulus over
    every corner of the box (complete plant (4.2)) — robust stability of each trial on all 2^k corners,
    while the step functionals use the six vertices."""

    def __init__(self, parameterisation, corners):
        self.parameterisation, self.corners = parameterisation, corners

    def __getattr__(self, name):
        return getattr(self.parameterisation, name)

    def __call__(self, params):
        from ...sampled_data import closed_loop_at_samples
        from ...systems import spectral_radius
        built = self.parameterisation(params)
        radius = max(spectral_radius(closed_loop_at_samples(G, built.controller).A) for G in self.corners)
        return dataclasses.replace(built, values={**built.values, "corner_radius": radius})


def _default_bounds(method, stress) -> dict:
    """ε₁ = ε₂ (``peak``), ε₃ and ε₄ of a method at a level before any tightening."""
    return {"peak": PEAK, **BOUNDS[stress], **METHOD_BOUNDS.get((method, stress), {})}


@dataclass(frozen=True)
class DesignProblem:
    """One MOI design problem of the benchmark (thesis §4.5): what :func:`design` searches.

    Attributes
    ----------
    parameterisation : callable
        Parameters → :class:`~lmirobust.design.moi.Design` (also reports the corner radius).
    inequalities : tuple of Inequality
        The step functionals (4.36)–(4.40) and the design-level bounds, with their bounds ε.
    p0, bounds : dict
        Start point and search box of the parameters.
    log_scale : tuple of str
        Parameters searched on a log scale.
    plants : tuple of StateSpace
        The vertex plants the step functionals are worst-cased over (4.41).
    """

    parameterisation: object
    inequalities: tuple
    p0: dict
    bounds: dict
    log_scale: tuple
    plants: tuple


def design_problem(method: str, stress: int, *, rise_time: float | None = None, peak: float | None = None,
                   settling_time: float | None = None, dt: float = DEFAULT_SAMPLE_TIME):
    """The MOI problem of one method at one stress level.

    Parameters
    ----------
    method : str
        One of :data:`METHODS`.
    stress : {1, 2, 3}
    rise_time : float, optional
        ε₃ (default :data:`BOUNDS`).
    peak : float, optional
        ε₁ = ε₂, the bounds on overshoot and undershoot (default :data:`PEAK`, or the method's
        :data:`METHOD_BOUNDS`).
    settling_time : float, optional
        ε₄ (default :data:`BOUNDS`, or the method's :data:`METHOD_BOUNDS`).
    dt : float
        Controller sample time.

    Returns
    -------
    DesignProblem
    """
    par = _CornerStable(PARAMETERISATIONS[_method(method)](ifac1993_nominal(dt)), vertex_plants(stress, "corners"))
    eps = _default_bounds(method, stress)
    for key, value in (("rise_time", rise_time), ("peak", peak), ("settling_time", settling_time)):
        if value is not None:
            eps[key] = float(value)
    peak = eps["peak"]
    inequalities = [Inequality("overshoot", on_step(F.overshoot), peak),
                    Inequality("undershoot", on_step(F.undershoot), peak),
                    Inequality("rise_time", on_step(F.rise_time), eps["rise_time"], rigid=False),
                    Inequality("settling_time", on_step(F.settling_time), eps["settling_time"], rigid=False),
                    Inequality("max_abs_u", on_step(F.max_abs_input), MAX_INPUT),
                    Inequality("corner_radius", DesignValue("corner_radius"), 1 - 1e-6)]
    if par.name in _DESIGN_BOUNDS:
        key, bound, rigid = _DESIGN_BOUNDS[par.name]
        inequalities.append(Inequality(key, DesignValue(key), bound, rigid=rigid))
    return DesignProblem(par, tuple(inequalities), dict(par.p0), par.bounds(), tuple(par.log_scale()),
                         tuple(vertex_plants(stress)))


def design(method: str, stress: int, *, p0=None, max_evaluations: int = 400, tighten: int = 8, restarts: int = 2,
           seed: int = 0, executor=None, progress=None, scheme: str = "simplex", validation: bool = True):
    """Run MOI for a method at a stress level, then tighten ε₃ while validated admissible points exist.

    Parameters
    ----------
    method : str
    stress : {1, 2, 3}
    p0 : dict, optional
        Start point (default: the parameterisation's).
    max_evaluations : int
        Budget of each MOI run.
    tighten : int
        Number of tightenings of the rise-time bound tried after the first admissible point (10 %
        steps; after a failure, 3 % steps; a second failure ends the design).
    restarts : int
        Further MOI runs while the point is not admissible — from the point reached with a new seed
        (a new search orientation) for the first bound, from random points of the box (seeded) when a
        tightened bound fails: the designer's "try again with different initial values".
    seed, executor, progress, scheme
        As in :func:`lmirobust.design.moi.moi`.
    validation : bool
        Accept a point only if :func:`validate` passes (module notes).  An admissible point that fails
        (the first one, or a tightened one) is searched again with ε₁ = ε₂ lowered by
        :data:`PEAK_STEP` — trading peak bound for rise time — at most :data:`MAX_LOWERINGS` times in
        all; a tightened point still failing is dropped (the design steps back).

    Returns
    -------
    MoiResult
        The last accepted result (or the last run's, with its relaxation report); ``evaluations``
        counts every run; ``bounds`` holds the ε₁, ε₂ and ε₃ it was found with.
    """
    options = {"max_evaluations": max_evaluations, "seed": seed, "executor": executor, "progress": progress,
               "scheme": scheme}

    def accepted(result):
        return result.admissible and (not validation or validate(method, stress, result.design.controller)["passed"])

    peak, lowered = _default_bounds(method, stress)["peak"], 0
    start = dict(design_problem(method, stress).p0 if p0 is None else p0)
    best, total = _admissible(design_problem(method, stress, peak=peak), start, restarts, options)
    ok = accepted(best)
    while validation and best.admissible and not ok and lowered < MAX_LOWERINGS:
        peak, lowered = peak - PEAK_STEP, lowered + 1      # validation failed: lower the peak bounds, search again
        best, count = _admissible(design_problem(method, stress, peak=peak), best.parameters, restarts, options)
        total += count
        ok = accepted(best)
    factor, rng = 0.9, np.random.default_rng(seed)
    for _ in range(tighten if ok else 0):
        rise = best.values["rise_time"] * factor
        trial, count = _tightened(design_problem(method, stress, rise_time=rise, peak=peak), best.parameters,
                                  restarts, rng, options)
        total += count
        valid = accepted(trial)
        while trial.admissible and not valid and lowered < MAX_LOWERINGS:
            peak, lowered = peak - PEAK_STEP, lowered + 1   # fast but not valid: trade peak bound for rise time
            trial, count = _tightened(design_problem(method, stress, rise_time=rise, peak=peak), trial.parameters,
                                      restarts, rng, options)
            total += count
            valid = accepted(trial)
        if valid:
            best = trial
        elif factor < 0.95:
            factor = 0.97                      # one more, smaller step before giving up
        else:
            break                              # the last accepted point stays: the step back
    return dataclasses.replace(best, evaluations=total)


def _admissible(problem, start, restarts, options):
    """MOI from ``start``, then from where it stopped with new seeds while not admissible."""
    best = _run(problem, start, **options)
    total = best.evaluations
    for restart in range(restarts):            # a new orientation of the search from where it stopped
        if best.admissible:
            break
        best = _run(problem, best.parameters, **{**options, "seed": options["seed"] + restart + 1})
        total += best.evaluations
    return best, total


def _tightened(problem, start, restarts, rng, options):
    """MOI on a tightened problem from ``start``, then from random points while not admissible."""
    trial = _run(problem, start, **options)
    total = trial.evaluations
    for _ in range(0 if trial.admissible else restarts):         # a local search is stuck: start elsewhere
        trial = _run(problem, _random_point(problem, rng), **options)
        total += trial.evaluations
        if trial.admissible:
            break
    return trial, total


def validate(method: str, stress: int, controller, runs: int | None = None, seed: int | None = None) -> dict:
    """The benchmark's hard limits on :data:`VALIDATION` runs (or ``runs`` with ``seed``), independent of the
    tables' seed-0 runs.

    Parameters
    ----------
    method : str
        ``"adaptive"`` simulates with the gain adaptation of Fig. 4.4.
    stress : {1, 2, 3}
    controller : StateSpace
        ``[r; y] → u``.
    runs, seed : int, optional
        Default :data:`VALIDATION` (the runs the design step accepts on; :data:`HOLDOUT` for held-out ones).

    Returns
    -------
    dict
        ``max_abs_y``, ``max_abs_u`` (the demand before the ±5 saturation), ``runs``, ``seed`` and
        ``passed`` (``|y| ≤ 1.5`` in every run and ``max |u| ≤ 5``).
    """
    from .simulation import simulate_benchmark
    how = {"runs": VALIDATION["runs"] if runs is None else int(runs),
           "seed": VALIDATION["seed"] if seed is None else int(seed)}
    result = simulate_benchmark(controller, stress, adaptive=method == "adaptive", **how)
    return {"max_abs_y": float(result.max_abs_y), "max_abs_u": float(result.max_abs_u), **how,
            "passed": bool(result.within_limit and result.max_abs_u <= 5.0)}


def _random_point(problem, rng) -> dict:
    """A point drawn uniformly in the search box (log scales respected)."""
    from ...design.moi import ParameterBox
    box, _ = ParameterBox.from_bounds(problem.p0, problem.bounds, problem.log_scale)
    return box.as_dict(box.from_unit(rng.uniform(size=len(box.names))))


def _run(problem, p0, *, max_evaluations, seed, executor, progress, scheme):
    return moi(problem.inequalities, p0, problem.bounds, design=problem.parameterisation,
               plants=problem.plants, log_scale=problem.log_scale, max_evaluations=max_evaluations,
               seed=seed, executor=executor, progress=progress, scheme=scheme, duration=DURATION)


def stored_designs() -> dict:
    """The stored designs: ``{method: {stress: record}}`` from ``data/designs.json``."""
    text = resources.files(__package__).joinpath("data", "designs.json").read_text(encoding="utf-8")
    return json.loads(text)["designs"]


def stored_design(method: str, stress: int):
    """The stored MOI design of a method at a stress level, rebuilt and re-checked.

    Parameters
    ----------
    method : str
    stress : {1, 2, 3}

    Returns
    -------
    tuple
        ``(Design, record)``: the rebuilt design and its stored record (parameters, values,
        bounds, admissible, evaluations, ...).

    Raises
    ------
    InvalidOptionError
        No stored design for this method and level.
    VerificationError
        The rebuilt design's functionals differ from the stored ones by more than 1e-6.
    """
    from ...design.moi.cases import worst_over_plants
    problem, record = _stored_problem(method, stress)
    built = problem.parameterisation(record["parameters"])
    from ...design.moi.cases import stability_functional
    from ...design.moi.solver import STABILITY_NAME
    names = [q.name for q in problem.inequalities] + [STABILITY_NAME]
    funcs = [q.functional for q in problem.inequalities] + [stability_functional]
    values = dict(zip(names, worst_over_plants(built, problem.plants, funcs, DURATION, 10)))
    if set(values) != set(record["values"]):
        raise VerificationError(f"the stored {method} design at stress {stress} has inequalities "
                                f"{sorted(record['values'])}, the problem now {sorted(values)}; regenerate it")
    moved = {k: (values[k], record["values"][k]) for k in values
             if not np.isclose(values[k], record["values"][k], rtol=1e-6, atol=1e-6)}
    if moved:
        raise VerificationError(f"the stored {method} design at stress {stress} no longer gives its stored "
                                f"functionals (now, stored): {moved}; regenerate it")
    return built, record


def synthesis_crosscheck(method: str, stress: int) -> dict | None:
    """The stored design's synthesis step solved now by the LMI and the Riccati route.

    Returns
    -------
    dict or None
        ``{"lmi_gamma", "riccati_gamma", "rel_gap", "seconds"}``
        (:func:`lmirobust.design.moi.parameterisations.design_crosscheck`); ``None`` for PI and PID, which
        have no synthesis step.

    Raises
    ------
    InvalidOptionError
        No stored design for this method and level.
    """
    from ...design.moi.parameterisations import design_crosscheck

    problem, record = _stored_problem(method, stress)
    return design_crosscheck(problem.parameterisation, record["parameters"])


def _stored_problem(method: str, stress: int) -> tuple:
    """``(DesignProblem, record)`` of a stored design: the problem with the record's bounds, or ``InvalidOptionError``."""
    record = stored_designs().get(_method(method), {}).get(str(stress))
    if record is None:
        raise InvalidOptionError(f"no stored {method} design for stress level {stress}; run with --redesign")
    bounds = record["bounds"]
    problem = design_problem(method, stress, rise_time=bounds["rise_time"], peak=bounds["overshoot"],
                             settling_time=bounds["settling_time"])
    return problem, record

"""``moi``: the method of inequalities in two stages (thesis §4.3–4.4, (4.3)–(4.20)).

Stage 1 looks for a *stability point* (4.17)–(4.19), ``max |λᵢ| < 1`` over every plant, when the
start is not one; stage 2 runs the moving boundaries process on the performance inequalities
(4.20) from there, with the stability inequality kept.  A trial whose design step fails (an
infeasible γ, a violated assumption, a loop that does not close) is a *rejected trial*: every φ
is ``inf`` and the search goes on.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ... import _validation as V
from ..._parallel import REJECTED
from ..._progress import progress_bar
from ...exceptions import AssumptionError, InputTypeError, InvalidOptionError
from .cases import Design, stability_functional, worst_over_plants
from .inequalities import Inequality, ParameterBox
from .search import MovingBoundaries, SearchStop, rosenbrock_search, simplex_search

__all__ = ["moi", "MoiResult", "MoiMove", "Relaxation"]

#: Stage 1 ends when the largest closed-loop pole modulus is at most this (4.18 asks for < 1).
STABILITY_BOUND = 1.0 - 1e-6
#: Name of the stability inequality (4.18) that design mode adds to stage 2.
STABILITY_NAME = "max |closed-loop pole|"


@dataclass(frozen=True)
class MoiMove:
    """An accepted move of the MBP: after ``evaluation`` evaluations, in ``stage`` 1 or 2."""

    evaluation: int
    stage: int
    parameters: dict
    values: dict


@dataclass(frozen=True)
class Relaxation:
    """An inequality still violated at the end: ``value − bound = excess`` (> 0)."""

    name: str
    value: float
    bound: float
    excess: float
    rigid: bool

    def __str__(self) -> str:
        kind = "rigid" if self.rigid else "relaxable"
        return f"{self.name}: {self.value:.4g} > {self.bound:.4g} by {self.excess:.3g} ({kind})"


@dataclass(frozen=True, repr=False)
class MoiResult:
    """Result of :func:`moi`.

    Attributes
    ----------
    parameters : dict
        The final point p (name → value).
    values : dict
        φᵢ(p) of every inequality (worst case over the plants), stability included in design mode.
    bounds : dict
        εᵢ.
    admissible : bool
        Every φᵢ ≤ εᵢ.
    relaxation : tuple of Relaxation
        The inequalities left violated and by how much (relaxable first, then rigid): the bounds to
        relax, or the specifications this design structure cannot meet.
    history : tuple of MoiMove
        The accepted moves, stage 1 then stage 2.
    evaluations : int
        Trials evaluated (both stages); ``stage1_evaluations`` of them in stage 1.
    rejected : int
        Trials whose design step failed; ``last_rejection`` says why the last one did.
    stop_reason : str
    scheme : str
    design : Design or None
        The design at the final point (design mode).
    """

    parameters: dict
    values: dict
    bounds: dict
    admissible: bool
    relaxation: tuple
    history: tuple
    evaluations: int
    stage1_evaluations: int
    rejected: int
    stop_reason: str
    scheme: str
    design: object = None
    last_rejection: str = ""
    rigid: dict = field(default_factory=dict)

    @property
    def violations(self) -> dict:
        """``{name: φ − ε}`` of the violated inequalities."""
        return {r.name: r.excess for r in self.relaxation}

    @property
    def stability_point(self) -> bool:
        """The final point is a stability point (design mode; ``True`` when no stage 1 was asked)."""
        return self.values.get(STABILITY_NAME, 0.0) < 1.0

    def report(self) -> str:
        """Several lines: every inequality with its value and bound, then what is left violated.

        Returns
        -------
        str
        """
        lines = [f"method of inequalities ({self.scheme}): {'admissible' if self.admissible else 'not admissible'} "
                 f"after {self.evaluations} evaluations ({self.stop_reason})"]
        for name, value in self.values.items():
            ok = "ok " if value <= self.bounds[name] else "NO "
            lines.append(f"  {ok} {name:<24} {value:12.5g} ≤ {self.bounds[name]:<10.5g}")
        lines += [f"  relax: {r}" for r in self.relaxation]
        return "\n".join(lines)

    def summary(self) -> str:
        """One line: admissible or how many inequalities are violated, the parameters, the evaluations.

        Returns
        -------
        str
        """
        params = ", ".join(f"{k}={v:.4g}" for k, v in list(self.parameters.items())[:6])
        state = "admissible" if self.admissible else f"{len(self.relaxation)} violated"
        return f"MoiResult({state}, {params}, evaluations={self.evaluations}, scheme={self.scheme!r})"

    def __repr__(self) -> str:
        return self.summary()


class _Trials:
    """Counts evaluations, caches them, checks their values, runs the progress bar."""

    def __init__(self, box, functionals, names, design, plants, executor, budget, bar, response):
        self.box, self.functionals, self.names = box, functionals, names
        self.design, self.plants, self.executor = design, plants, executor
        self.budget, self.bar, self.response = budget, bar, response
        self.count = self.rejected = 0
        self.last_rejection = ""
        self.cache = {}
        self.stage = 1

    def designed(self, params):
        if self.design is None:
            return None
        try:
            result = self.design(params)
        except REJECTED as exc:
            self.rejected += 1
            self.last_rejection = f"{type(exc).__name__}: {exc}"
            return None
        return result if isinstance(result, Design) else Design(result)

    def key(self, z) -> bytes:
        return np.round(np.clip(z, 0, 1), 12).tobytes() + bytes([self.stage])

    def values(self, z, subset=None, names=None):
        """φ at the unit-box point ``z`` (cached); ``subset``: other functionals (stage 1)."""
        key = self.key(z)
        names = self.names if names is None else names
        if key in self.cache:
            return self.cache[key][1]
        if self.count >= self.budget:
            raise SearchStop(f"evaluation budget of {self.budget} spent")
        self.count += 1
        self.bar.update(1)
        params = self.box.as_dict(self.box.from_unit(z))
        design = self.designed(params)
        funcs = self.functionals if subset is None else subset
        if self.design is not None and design is None:
            phi = np.full(len(funcs), np.inf)
        elif self.design is None:
            phi = np.array([_finite_or_inf(f(params), name) for f, name in zip(funcs, names)])
        else:
            phi = worst_over_plants(design, self.plants, funcs, *self.response, executor=self.executor)
            phi = np.array([_finite_or_inf(v, n) for v, n in zip(phi, names)])
        self.cache[key] = (design, phi)
        return phi


def _finite_or_inf(value, name) -> float:
    value = float(value)
    if math.isnan(value):
        raise AssumptionError(f"the functional of inequality {name!r} returned NaN; a functional must return a "
                              "number, or inf for a trial that fails (an unstable loop, a failed design)")
    return value


def moi(inequalities, p0, bounds, *, design=None, plants=None, scheme: str = "simplex", log_scale=None,
        stability=None, max_evaluations: int = 2000, step: float = 0.1, min_step: float = 1e-3, delta: float = 0.01,
        duration: float = 20.0, oversample: int = 10, seed=None, executor=None,
        progress: bool | None = None) -> MoiResult:
    """Find p with φᵢ(p) ≤ εᵢ for every inequality: the moving boundaries process in two stages.

    Parameters
    ----------
    inequalities : sequence of Inequality
        The performance inequalities (4.20).
    p0 : dict or array_like
        Start point (inside ``bounds``).
    bounds : dict or sequence of (lower, upper)
        The parameter set 𝒫 (a dict keyed like ``p0``).
    design : callable, optional
        ``design(params: dict) -> Design`` (or a 2-input controller ``[r; y] → u``).  With it the
        functionals are called with a :class:`LoopCase` for each plant and the worst case counts
        (4.41); stage 1 uses the closed-loop poles (4.19).  Without it the functionals take the
        parameter dict.
    plants : sequence of StateSpace, optional
        Continuous plants the design is evaluated on (design mode; thesis: the vertex plants).
    scheme : {"simplex", "rosenbrock"}
        Trial-point generator (see :mod:`lmirobust.design.moi.search`).
    log_scale : bool or sequence of str, optional
        Parameters searched on a log scale (``True``: all).
    stability : callable, optional
        Without ``design``: ``φ₀(params)`` for stage 1 (a stability point has φ₀ < 1).
    max_evaluations : int
        Budget of trial evaluations for both stages.
    step, min_step : float
        Initial and smallest step, as fractions of the (unit) parameter box.
    delta : float
        δ of (4.13).
    duration, oversample : float, int
        Step-response length and grid density for design-mode functionals.
    seed : int or numpy.random.Generator, optional
        Orients the initial simplex / search directions; a seeded run is reproducible.
    executor : concurrent.futures.Executor, optional
        Evaluates one trial's plants in parallel (``executor.map``); a ``distributed.Client``'s
        ``get_executor()`` works too.  Results equal the serial ones.
    progress : bool or None
        tqdm bar over evaluations (``None``: when interactive).

    Returns
    -------
    MoiResult

    Raises
    ------
    InvalidOptionError
        Bounds with lower ≥ upper, ``p0`` outside the bounds, an unknown scheme.
    AssumptionError
        A functional returned NaN.
    """
    inequalities = _check_inequalities(inequalities)
    scheme = V.choice(scheme, "scheme", ("simplex", "rosenbrock"))
    max_evaluations = V.count(max_evaluations, "max_evaluations")
    step, min_step = V.positive_float(step, "step"), V.positive_float(min_step, "min_step")
    delta = V.positive_float(delta, "delta")
    rng = np.random.default_rng(V.seed(seed)) if seed is not None else None
    box, z0 = ParameterBox.from_bounds(p0, bounds, log_scale)
    if design is not None:
        plants = _check_plants(plants)
        stage1 = stability_functional
    else:
        if plants is not None:
            raise InvalidOptionError("plants are used with design=...; without a design the functionals take p")
        stage1 = stability
    names = [q.name for q in inequalities]
    functionals = [q.functional for q in inequalities]
    eps = [q.bound for q in inequalities]
    rigid = {q.name: q.rigid for q in inequalities}
    if design is not None:
        names, functionals, eps = names + [STABILITY_NAME], functionals + [stability_functional], eps + [STABILITY_BOUND]
        rigid[STABILITY_NAME] = True
    with progress_bar(progress, total=max_evaluations, desc="MOI", unit="trial", leave=False) as bar:
        trials = _Trials(box, functionals, names, design, plants or [None], executor, max_evaluations, bar,
                         (duration, oversample))
        history, z, stop1 = [], z0, ""
        if stage1 is not None:
            z, stop1 = _stage_one(trials, stage1, z0, history, scheme, step, min_step, delta, rng)
        stage1_evaluations = trials.count
        trials.stage = 2
        reason = stop1 or _stage_two(trials, eps, z, history, scheme, step, min_step, delta, rng)
        z_final = history[-1][0] if history and history[-1][2] == 2 else z
        trials.budget = max(trials.budget, trials.count + 1)        # the final point is always evaluated
        phi_final = trials.values(z_final)
        final_design = trials.cache[trials.key(z_final)][0]
    return _result(box, z_final, phi_final, names, eps, rigid, history, trials, stage1_evaluations, reason, scheme,
                   final_design)


def _stage_one(trials, stage1, z0, history, scheme, step, min_step, delta, rng):
    def phi0(z):
        return trials.values(z, subset=[stage1], names=["stability"])

    try:
        value = phi0(z0)
    except SearchStop as stop:
        return z0, f"stage 1 stopped: {stop.reason}"
    if value[0] <= STABILITY_BOUND:
        return z0, ""
    mbp = MovingBoundaries(phi0, [STABILITY_BOUND], delta, lambda z, phi: history.append((z, phi, 1, trials.count)))
    mbp.start(z0, value)
    reason = _run(mbp, scheme, step, min_step, rng)
    if reason == "admissible":
        return mbp.z, ""
    return mbp.z, f"stage 1 found no stability point ({reason})"


def _stage_two(trials, eps, z, history, scheme, step, min_step, delta, rng):
    try:
        phi = trials.values(z)
    except SearchStop as stop:
        return stop.reason
    mbp = MovingBoundaries(trials.values, eps, delta, lambda zz, pp: history.append((zz, pp, 2, trials.count)))
    mbp.start(z, phi)
    if mbp.admissible():
        return "admissible"
    return _run(mbp, scheme, step, min_step, rng)


def _run(mbp, scheme, step, min_step, rng):
    try:
        if scheme == "simplex":
            return simplex_search(mbp, step, min_step, rng)
        return rosenbrock_search(mbp, step, min_step, rng)
    except SearchStop as stop:
        return stop.reason


def _result(box, z, phi, names, eps, rigid, history, trials, stage1_evaluations, reason, scheme, design):
    values = dict(zip(names, map(float, phi)))
    bounds = dict(zip(names, map(float, eps)))
    left = [Relaxation(n, values[n], bounds[n], values[n] - bounds[n], rigid[n]) for n in names
            if values[n] > bounds[n]]
    left.sort(key=lambda r: (r.rigid, -r.excess))
    moves = tuple(MoiMove(count, stage, box.as_dict(box.from_unit(zz)),
                          dict(zip(names if stage == 2 else ["stability"], map(float, pp))))
                  for zz, pp, stage, count in history)
    return MoiResult(box.as_dict(box.from_unit(z)), values, bounds, not left, tuple(left), moves, trials.count,
                     stage1_evaluations, trials.rejected, reason, scheme, design, trials.last_rejection, rigid)


def _check_inequalities(inequalities):
    items = list(inequalities) if not isinstance(inequalities, Inequality) else [inequalities]
    if not items:
        raise InvalidOptionError("give at least one inequality")
    for q in items:
        if not isinstance(q, Inequality):
            raise InputTypeError(f"inequalities must be Inequality objects, got {type(q).__name__}")
    names = [q.name for q in items]
    if len(set(names)) != len(names):
        raise InvalidOptionError(f"inequality names must be distinct, got {names}")
    return items


def _check_plants(plants):
    if plants is None:
        raise InvalidOptionError("design mode needs plants: the continuous plants to evaluate each design on")
    plants = list(plants)
    if not plants:
        raise InvalidOptionError("plants is empty")
    return [V.as_statespace(P, f"plants[{i}]") for i, P in enumerate(plants)]

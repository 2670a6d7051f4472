"""Worst-case time-domain functionals over a box of frozen real parameters.

A design "robust over a box" must keep its time-domain specifications at every parameter of the box,
not at the vertices it was tuned on.  For frozen parameters the loop is LTI, and a functional of its
step response (overshoot, rise, settling, max |y|, max |u|, …) is a function ``f(θ)`` of the parameters;
:func:`worst_case_step` maximises it over the box:

1. every corner of the box (``2^k`` responses; the worst of a monotone functional is there);
2. a local search (Powell's derivative-free method with bounds — the functionals are maxima over time,
   not smooth) from the ``starts`` worst corners and from ``starts`` points of a scrambled Sobol
   sequence inside the box: a functional of a lightly damped loop can peak inside the box (the response
   at a given time oscillates with the natural frequency), where no corner sees it.

What is guaranteed: the value returned is *attained* — the response at the returned parameters has it,
and it is at least the worst corner; a frozen parameter whose sampled-data loop is unstable is found
as such (value ``inf``, its parameters returned).  What is not: that no point of the box is worse (a
global maximum of a non-concave function is not certified by a finite search); the result says how
many responses it evaluated.  Time-varying parameters are not covered (the benchmark's own simulation
does that).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import minimize
from scipy.stats import qmc

from .. import _validation as V
from ..exceptions import AssumptionError, DimensionError
from ..results import _ReprMixin
from ..sampled_data import SampledResponse, sampled_step

__all__ = ["worst_case_step", "WorstCaseResponse"]


@dataclass(frozen=True, repr=False)
class WorstCaseResponse(_ReprMixin):
    """The worst value of a step-response functional over a parameter box.

    Attributes
    ----------
    value : float
        The largest value found (``inf``: the loop is unstable at ``parameters``).
    parameters : dict
        Frozen parameters where it is attained.
    response : SampledResponse or None
        The step response there (``None`` where the loop is unstable).
    corner_value : float
        The worst over the corners alone.
    corner_parameters : dict
        The corner where that is attained.
    evaluations : int
        Responses computed (corners and search).
    """

    value: float
    parameters: dict
    response: SampledResponse | None = field(default=None)
    corner_value: float = np.nan
    corner_parameters: dict = field(default_factory=dict)
    evaluations: int = 0

    def summary(self) -> str:
        """One line: the worst value, where, and the corners' worst.

        Returns
        -------
        str
        """
        where = ", ".join(f"{k} = {v:.6g}" for k, v in self.parameters.items())
        state = "unstable" if not np.isfinite(self.value) else f"{self.value:.6g}"
        return (f"worst case {state} at {where} (corners: {self.corner_value:.6g}; {self.evaluations} responses)")


def worst_case_step(plant, controller, box: dict, functional, *, starts: int = 3, seed: int = 0,
                    max_evaluations: int = 400, **step) -> WorstCaseResponse:
    """The largest value of ``functional`` of the step response over a box of frozen parameters.

    One route, verified independently: the value returned is attained by the response returned (and is at
    least every corner's); what the search does not certify is in the module docstring.

    Parameters
    ----------
    plant : callable
        ``plant(parameters) -> continuous StateSpace`` for a dict of parameter values (strictly proper,
        as :func:`lmirobust.sampled_data.sampled_step` needs).
    controller : system or None
        Discrete controller ``[r; y] → u`` or a 1-DOF ``K`` made 2-input by
        :func:`lmirobust.sampled_data.error_feedback`; ``None``: ``plant`` is itself the closed loop
        (give ``dt=`` in ``step``).
    box : dict
        ``name → (low, high)``.
    functional : callable or dict
        ``functional(response) -> float``, e.g. :func:`lmirobust.design.moi.functionals.overshoot`; or
        ``{name: functional}``, each maximised in turn over the same responses (a response is computed
        once, whichever search asks for it).
    starts : int
        Local searches from this many worst corners and from this many Sobol points inside the box.
    seed : int
        Seed of the Sobol sequence.
    max_evaluations : int
        Bound on the responses the local searches compute together (the corners come on top).
    **step
        Passed to :func:`lmirobust.sampled_data.sampled_step` (``initial``, ``final``, ``duration``,
        ``oversample``, ``dt``).

    Returns
    -------
    WorstCaseResponse, or ``{name: WorstCaseResponse}`` for a dict of functionals

    Raises
    ------
    DimensionError
        An empty box or an interval with ``low > high``.

    Notes
    -----
    See the module docstring for what the search guarantees.  Written by hand on scipy's optimiser
    (no dependency offers a worst case over frozen parameters of a sampled-data loop).
    """
    names, low, high = _box(box)
    responses = _Responses(plant, controller, names, low, high, step)
    if isinstance(functional, dict):
        return {name: _search(responses, f, starts, seed, max_evaluations) for name, f in functional.items()}
    return _search(responses, functional, starts, seed, max_evaluations)


def _search(responses, functional, starts, seed, max_evaluations) -> WorstCaseResponse:
    """Corners, then the local searches (module docstring), for one functional."""
    evaluate = _Evaluator(responses, functional)
    k = len(responses.names)
    corners = [evaluate(np.array(c)) for c in itertools.product((-1.0, 1.0), repeat=k)]
    corner = max(corners, key=lambda item: item[0])
    if np.isfinite(corner[0]):
        budget = evaluate.count + int(V.count(max_evaluations, "max_evaluations"))
        evaluate.searching = True
        for x0 in _starting_points(corners, k, int(starts), seed):
            if evaluate.count >= budget:
                break
            try:
                minimize(lambda x: -evaluate(np.clip(x, -1.0, 1.0))[0], x0, method="Powell", bounds=[(-1.0, 1.0)] * k,
                         options={"maxfev": max(1, budget - evaluate.count), "xtol": 1e-4, "ftol": 1e-10})
            except _Unstable:            # an unstable frozen loop inside the box: nothing is worse
                break
    value, x, response = evaluate.best
    return WorstCaseResponse(value, responses.parameters(x), response, corner[0], responses.parameters(corner[1]),
                             evaluate.count)


def _box(box):
    if not isinstance(box, dict) or not box:
        raise DimensionError("box must be a non-empty dict name → (low, high)")
    names = list(box)
    low = np.array([float(box[k][0]) for k in names])
    high = np.array([float(box[k][1]) for k in names])
    if np.any(low > high) or not np.all(np.isfinite(np.r_[low, high])):
        raise DimensionError(f"every interval of box must be finite with low ≤ high, got {box}")
    return names, low, high


def _starting_points(corners, k, starts, seed):
    """The ``starts`` worst corners, then ``starts`` scrambled Sobol points (normalised coordinates)."""
    worst = sorted(corners, key=lambda item: -item[0])[:starts]
    power = int(np.ceil(np.log2(max(starts, 1))))        # Sobol points come in powers of 2
    inner = qmc.Sobol(k, scramble=True, seed=seed).random_base2(power)[:starts] * 2.0 - 1.0
    return [0.9 * c[1] for c in worst] + list(inner)     # just inside a corner: Powell moves off the bound


class _Unstable(Exception):
    """Raised inside the search when a frozen loop is unstable (the search stops there)."""


class _Responses:
    """Step responses at normalised parameters ``x ∈ [−1, 1]^k``, each computed once (``None``: unstable)."""

    def __init__(self, plant, controller, names, low, high, step):
        self.plant, self.controller, self.names, self.step = plant, controller, names, step
        self.centre, self.half = (low + high) / 2.0, (high - low) / 2.0
        self.cache = {}

    def parameters(self, x) -> dict:
        return {k: float(v) for k, v in zip(self.names, self.centre + self.half * np.asarray(x))}

    def __call__(self, x):
        key = np.asarray(x, dtype=float).tobytes()
        if key not in self.cache:
            try:
                self.cache[key] = sampled_step(self.plant(self.parameters(x)), self.controller, **self.step)
            except AssumptionError:      # unstable at these frozen parameters: the worst there is
                self.cache[key] = None
        return self.cache[key]


class _Evaluator:
    """``f(x)`` of one functional on the shared :class:`_Responses`, remembering the best ``(value, x, response)``."""

    def __init__(self, responses, functional):
        self.responses, self.functional = responses, functional
        self.count, self.best = 0, (-np.inf, np.zeros(len(responses.names)), None)
        self.searching = False           # corners are all evaluated; the search stops at an unstable point

    def __call__(self, x):
        self.count += 1
        response = self.responses(x)
        value = np.inf if response is None else float(self.functional(response))
        if value > self.best[0]:
            self.best = (value, np.array(x, dtype=float), response)
        if self.searching and not np.isfinite(value):
            raise _Unstable
        return value, np.array(x, dtype=float)

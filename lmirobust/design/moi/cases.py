"""One trial of the method of inequalities: a design on each plant of a set, its functionals, the worst case.

A *design* maps the parameters to a :class:`Design` (a discrete 2-input controller ``[r; y] → u``
and any design-level numbers such as γ or γ_o).  Each plant gives a :class:`LoopCase` whose step
response and closed-loop poles are computed once, on demand, and shared by the functionals; the
value of an inequality is its worst case over the plants (thesis (4.41)).  The per-plant work goes
through ``executor.map`` when an executor is given; the order of the plants is kept, so a parallel
run returns exactly what a serial run does.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

import numpy as np

from ..._parallel import from_portable, portable
from ...exceptions import AssumptionError
from ...sampled_data import closed_loop_at_samples, sampled_step
from ...systems import spectral_radius

__all__ = ["Design", "LoopCase", "StepFunctional", "DesignValue", "stability_functional", "on_step"]

@dataclass(frozen=True)
class Design:
    """What a design parameterisation returns for one parameter vector.

    Attributes
    ----------
    controller : StateSpace
        Discrete controller ``[r; y] → u`` (reference first).
    values : dict
        Design-level quantities (``"gamma"``, ``"gamma_o"``, ...) read by :class:`DesignValue`.
    """

    controller: object
    values: dict = field(default_factory=dict)


class LoopCase:
    """One design closed around one continuous plant; responses computed once and cached.

    Parameters
    ----------
    design : Design
    plant : StateSpace
        Continuous plant (ZOH at the controller's sample time).
    duration : float
        Length of the step response.
    oversample : int
        Grid points per sample period.
    """

    def __init__(self, design: Design, plant, duration: float = 20.0, oversample: int = 10):
        self.design, self.plant = design, plant
        self.duration, self.oversample = duration, oversample

    @functools.cached_property
    def spectral_radius(self) -> float:
        """Largest closed-loop pole modulus at the sample instants (thesis (4.19))."""
        return spectral_radius(closed_loop_at_samples(self.plant, self.design.controller).A)

    @functools.cached_property
    def step(self):
        """The step response from −1 to +1 (``None`` when the loop is unstable)."""
        if self.spectral_radius >= 1:
            return None
        try:
            return sampled_step(self.plant, self.design.controller, duration=self.duration,
                                oversample=self.oversample)
        except AssumptionError:
            return None


@dataclass(frozen=True)
class StepFunctional:
    """A step-response functional as an inequality's functional: ``f(case.step, **options)``.

    ``inf`` when the loop is unstable.  Picklable, so it travels to executor workers.
    """

    function: object
    options: tuple = ()

    def __call__(self, case: LoopCase) -> float:
        resp = case.step
        return np.inf if resp is None else float(self.function(resp, **dict(self.options)))


def on_step(function, **options) -> StepFunctional:
    """Wrap a functional of :mod:`lmirobust.design.moi.functionals` for a :class:`LoopCase`.

    Parameters
    ----------
    function : callable
        ``function(response, **options) -> float``.
    **options
        Fixed keyword arguments (``level=0.8``, ``band=0.05``, ...).

    Returns
    -------
    StepFunctional
    """
    return StepFunctional(function, tuple(sorted(options.items())))


@dataclass(frozen=True)
class DesignValue:
    """A design-level quantity (``Design.values[key]``) as a functional; ``inf`` when missing."""

    key: str

    def __call__(self, case: LoopCase) -> float:
        return float(case.design.values.get(self.key, np.inf))


def stability_functional(case: LoopCase) -> float:
    """φ₀ of (4.19): ``max |λᵢ|`` of the closed-loop poles (stage 1 asks for < 1)."""
    return case.spectral_radius


def evaluate_case(design, plant, functionals, duration, oversample) -> list:
    """The functionals of one design on one plant (a module-level function, so executors can run it)."""
    design, plant = from_portable(design), from_portable(plant)
    case = LoopCase(design, plant, duration, oversample)
    return [float(f(case)) for f in functionals]


def worst_over_plants(design, plants, functionals, duration, oversample, executor=None) -> np.ndarray:
    """Worst case over ``plants`` of each functional (4.41), through ``executor.map`` if given."""
    count = len(plants)
    if executor is not None:
        design, plants = portable(design), [portable(P) for P in plants]
    args = ([design] * count, list(plants), [functionals] * count, [duration] * count, [oversample] * count)
    rows = list(executor.map(evaluate_case, *args)) if executor is not None else list(map(evaluate_case, *args))
    return np.max(np.array(rows, float), axis=0)

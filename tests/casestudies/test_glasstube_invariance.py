"""A glass-tube design does not depend on the state coordinates of the model it is designed on.

The 2-DOF IMC design (:func:`lmirobust.casestudies.glasstube.designs.design`) is built from the process
model G_d; the loop it gives, and so every functional of §8.2.3 on the true process, is a property of
G_d's transfer function.  Here G_d is replaced by the same model in coordinates ``T = Q·diag(2^k)`` of
condition 2¹² (see ``test_invariance``).  Measured: the optimal γ moves by 3.6·10⁻⁵ (measure 1, Type 1)
and 1.3·10⁻⁴ (measure 3, Type 2) — the Riccati γ-iteration stops at a level that depends on rounding near
the optimum — and the functionals by at most 7·10⁻⁴ of their values.  Before the balanced retry of
:func:`lmirobust.riccati._dare.solve_dare`, measure 3, Type 2 raised ``AssumptionError`` in these
coordinates (and already at condition 2⁸): scipy's ordered QZ failed on the shaped plant's control
Riccati equation.
"""

import numpy as np
import pytest

from lmirobust.casestudies.glasstube import designs, plant
from conftest import scaled_similarity, transformed


def _functionals(evaluation):
    values = dict(evaluation["values"])
    values["interaction_pct"] = evaluation["interaction_pct"]
    return values


@pytest.mark.parametrize("measure, tracking_type", [(1, 1), (3, 2)])
def test_design_is_invariant_under_state_coordinates_of_the_model(monkeypatch, measure, tracking_type):
    given = designs.design(measure, tracking_type)
    model = designs.design_model(measure)
    T, Ti = scaled_similarity(np.random.default_rng(5), model.nstates, 12)
    monkeypatch.setattr(designs, "design_model", lambda m: transformed(model, T, Ti))
    moved = designs.design(measure, tracking_type)
    assert moved.result.extras["gamma_opt"] == pytest.approx(given.result.extras["gamma_opt"], rel=3e-4)
    true = plant.process(measure)
    a, b = designs.evaluate_model(given, true), designs.evaluate_model(moved, true)
    assert a["stable"] and b["stable"] and a["specs_met"] == b["specs_met"]
    for name, value in _functionals(a).items():
        np.testing.assert_allclose(_functionals(b)[name], value, rtol=2e-3, err_msg=name)

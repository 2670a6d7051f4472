"""Reproductions of the differential-fuzzing findings of issue 12 (items 3, 5, 7, 8, 12).

Items 1 and 2 (H∞ norm and reduction error under bad scaling) are in ``test_invariance.py``.
"""


import control
import numpy as np
import pytest

import lmirobust as lr
from conftest import unstable_hinf_plant


def test_ncf_gamma_opt_lmi_on_a_badly_scaled_plant():
    # item 3: the LMI route returned 4.029 (unchecked) for γ_o = 2.2276 (closed form, Hankel form, SB10DD)
    G = control.ss([[.5, .2], [0, 1.2]], [[1e3], [1e3]], [[1e-3, .5e-3]], [[0]], 1)
    lmi, closed = lr.ncf_gamma_opt(G, method="lmi"), lr.ncf_gamma_opt(G, method="riccati")
    assert closed.value == pytest.approx(2.2275703, rel=1e-7)
    assert lmi.value == pytest.approx(closed.value, rel=1e-5)
    assert lmi.certificate["closed_form"] == closed.value


@pytest.mark.parametrize("margin", [1e-6, 1e-4])
def test_h2_norm_lmi_near_the_circle_is_a_certified_bracket(margin):
    # item 5: the LMI value was the solver's trace W, 2 % high with poles at |z| = 1 − 1e-6; it is now the bound
    # the solver's (refined) P proves, returned only within 1e-6 of a proved lower bound
    th = 0.7
    A = (1 - margin) * np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
    G = control.ss(A, [[1.0], [0.3]], [[0.2, 1.0]], [[0]], 1)
    exact = lr.h2_norm(G).value
    res = lr.h2_norm(G, method="lmi")
    cert = res.certificate
    # the Gramian reference is itself good to about eps/(1 − ρ²) ≈ 1e-10 here
    assert cert["upper"] == res.value
    assert cert["lower"] <= exact * (1 + 1e-9) and exact <= cert["upper"] * (1 + 1e-9)
    assert cert["upper"] <= cert["lower"] * (1 + 1e-6)
    assert lr.verify(res).passed


@pytest.mark.parametrize("method", ["riccati", "lmi"])
def test_ncfsyn_with_singular_dc_gain_returns_the_controller(method):
    # item 7: numpy's LinAlgError from inv(G_s(1)); the controller exists, the reference gain does not
    G = control.ss([[.5]], [[1, 1]], [[1], [1]], np.zeros((2, 2)), 1)
    with pytest.warns(lr.LmiRobustWarning, match="no static reference gain"):
        res = lr.ncfsyn(G, method=method)
    assert res.reference_gain is None and res.verification.passed
    assert res.gamma == pytest.approx(1.1 * lr.ncf_gamma_opt(G, method="riccati").value, rel=1e-9)


@pytest.mark.parametrize("shape", [(3, 1), (1, 2)])
@pytest.mark.parametrize("factor", [1.0, 1.1])
def test_ncfsyn_on_non_square_plants(shape, factor):
    # item 12: "needs a square plant" — the NCF robust stabilization problem does not
    p, m = shape
    rng = np.random.default_rng(p + 10 * m)
    A = np.diag([0.5, 1.2])
    G = control.ss(A, rng.standard_normal((2, m)), rng.standard_normal((p, 2)), np.zeros((p, m)), 1)
    res = lr.ncfsyn(G, factor=factor)
    gamma_o = lr.ncf_gamma_opt(G, method="riccati").value
    assert res.gamma_opt == pytest.approx(gamma_o, rel=1e-9) and res.reference_gain is None
    assert res.verification.passed
    assert res.achieved_margin >= (1 - 1e-6) / res.gamma


def _plant():
    return unstable_hinf_plant()


@pytest.mark.parametrize("call, error, match", [
    (lambda: lr.hinf_syn(_plant(), 1, 1, method="riccati", gamma=1e300), lr.InvalidOptionError, "gamma"),
    (lambda: lr.hinf_syn(_plant(), 1, 1, method="riccati", rtol=0), lr.InvalidOptionError, "rtol"),
    (lambda: lr.hinf_syn(_plant(), 1, 1, method="riccati", rtol=-1e-3), lr.InvalidOptionError, "rtol"),
    (lambda: lr.hinf_norm((0.5 * np.eye(2), np.zeros((2, 0)), np.ones((1, 2)), np.zeros((1, 0)), 1)),
     lr.DimensionError, "0 inputs"),
    (lambda: lr.hinf_norm((0.5 * np.eye(2), np.ones((2, 1)), np.ones((1, 2)), np.zeros((1, 1)), -1)),
     lr.TimebaseError, "dt=-1"),
    (lambda: lr.hinf_norm(control.ss([[.5]], [[1e200]], [[1e200]], [[0]], 1)), lr.AssumptionError, "1e\\+200"),
    (lambda: lr.h2_norm(control.ss([[.5]], [[1e200]], [[1]], [[0]], 1)), lr.AssumptionError, "overflow"),
    (lambda: lr.mu_lower_bound(np.eye(4), [[2, 2], [2, 2]], seed="x"), lr.InputTypeError, "seed"),
    (lambda: lr.mu_lower_bound(np.eye(4), [[2, 2], [2, 2]], n_random=-1), lr.InvalidOptionError, "n_random"),
    (lambda: lr.mu_lower_bound(np.eye(4), [[2, 2], [2, 2]], max_iter=0), lr.InvalidOptionError, "max_iter"),
    (lambda: lr.hinf_norm(control.tf([1], [1, -.5], 1), tol=2), lr.InvalidOptionError, "tol"),
    (lambda: lr.hinf_norm(control.tf([1], [1, -.5], 1), method="lmi", tol=2), lr.InvalidOptionError, "tol"),
])
def test_bad_inputs_get_typed_errors(call, error, match):
    # item 8: OverflowError, ControlDimension, ValueError, TypeError — or nothing — before
    with pytest.raises(error, match=match):
        call()

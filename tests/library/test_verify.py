"""verify() and crosscheck(): independent checks that can fail."""

import dataclasses

import control
import numpy as np
import pytest

import lmirobust as lr
from lmirobust.verify import enforce
from conftest import random_stable


def test_verify_norm_by_the_other_route(rng):
    G = random_stable(rng, 5, 2, 2)
    for result in (lr.hinf_norm(G), lr.hinf_norm(G, method="lmi"), lr.h2_norm(G), lr.h2_norm(G, method="lmi")):
        report = lr.verify(result)
        assert report.passed and report.stable and report.crosscheck.agree, report.summary()
        assert report.achieved == pytest.approx(report.claimed, rel=1e-6)


def test_verify_catches_a_wrong_norm(rng):
    G = random_stable(rng, 4, 1, 1)
    good = lr.hinf_norm(G)
    bad = dataclasses.replace(good, value=good.value * 0.9)
    report = lr.verify(bad)
    assert not report.passed and "relative gap" in report.messages[0]
    with pytest.raises(lr.VerificationError, match="independent verification failed"):
        enforce(bad, report)
    with pytest.warns(lr.VerificationWarning):
        enforce(bad, report, strict=False)


def test_verify_catches_a_forged_certificate(rng):
    G = random_stable(rng, 4, 1, 1)
    res = lr.hinf_norm(G, method="lmi")
    forged = dataclasses.replace(res, certificate={**res.certificate, "P": -res.certificate["P"]})
    report = lr.verify(forged)
    assert not report.passed and "certificate check failed" in " ".join(report.messages)


def test_verify_synthesis_result_checks_the_closed_loop():
    # G = 1/(z - 0.5) in the loop u = -k y; as a generalized plant with z = y, w at the input.
    P = control.ss([[0.5]], [[1.0, 1.0]], [[1.0], [1.0]], [[0.0, 0.0], [0.0, 0.0]], 1.0)
    K = control.ss([], [], [], [[-0.4]], 1.0)
    closed = lr.lft(P, K, 1, 1)                      # 1/(z - 0.1): H∞ norm 1/0.9
    ok = lr.SynthesisResult(K, closed, gamma=1 / 0.9 * (1 + 1e-9), method="riccati",
                            certificates={"X": np.eye(1)})
    assert lr.verify(ok).passed
    low = dataclasses.replace(ok, gamma=1.0)
    assert "exceeds γ" in lr.verify(low).messages[0]
    unstable = dataclasses.replace(ok, closed_loop=lr.lft(P, control.ss([], [], [], [[0.7]], 1.0), 1, 1))
    assert "not stable" in lr.verify(unstable).messages[0]
    not_psd = dataclasses.replace(ok, certificates={"X": -np.eye(1)})
    assert not lr.verify(not_psd).passed
    for key in ("R", "S", "X_cl"):                  # the LMI route's solvability and closed-loop certificates
        forged = dataclasses.replace(ok, method="lmi", certificates={key: -np.eye(2)})
        assert not lr.verify(forged).passed


def test_crosscheck_reports_both_routes():
    G = control.tf([0.5], [1, -0.5], 0.1)
    cc = lr.crosscheck(lr.hinf_norm, G)
    assert cc.agree and cc.lmi.method == "lmi" and cc.closed_form.method == "pencil"
    assert cc.rel_gap < 1e-6 and cc.riccati is cc.closed_form
    cc2 = lr.crosscheck(lr.h2_norm, G)
    assert cc2.closed_form.method == "gramian" and cc2.agree
    assert "agree" in cc.summary()


def test_result_reprs_are_one_line(rng):
    res = lr.hinf_norm(random_stable(rng, 3, 1, 1), method="lmi")
    assert "\n" not in repr(res) and "<array" in repr(res)
    assert "H-infinity norm" in res.summary()


# --- the route registry ---------------------------------------------------------------------------------

def test_every_public_function_with_a_method_is_in_the_route_registry():
    import inspect

    from lmirobust.verify import ROUTES

    with_method = {name for name in lr.__all__ if inspect.isfunction(getattr(lr, name))
                   and "method" in inspect.signature(getattr(lr, name)).parameters}
    # c2d and discretize_weight take a discretisation method, not a route
    assert with_method - {"c2d", "discretize_weight", "balred", "ncf_reduce"} <= {n for n, e in ROUTES.items()
                                                                                 if e.two_routes}


@pytest.mark.parametrize("name", ["balred", "ncf_reduce", "hankel_singular_values", "ncf_margin", "mu_lower_bound",
                                  "delay_factorization", "ncf", "robust_stability", "worst_case_gain",
                                  "worst_case_step"])
def test_crosscheck_of_a_one_route_function_says_how_it_is_verified(name):
    from lmirobust.verify import ROUTES

    with pytest.raises(lr.InvalidOptionError, match="has one route") as info:
        lr.crosscheck(getattr(lr, name), control.tf([1], [1, -0.5], 0.1))
    assert ROUTES[name].verified_by in str(info.value)
    assert "One route, verified independently" in getattr(lr, name).__doc__


def test_crosscheck_of_mu_bounds_runs_both_routes():
    M = control.ss(control.tf([[[0.5], [0.2]], [[0.1], [0.4]]], [[[1, -0.3], [1, -0.3]], [[1, -0.3], [1, -0.3]]], 0.1))
    sweep = lr.crosscheck(lr.mu_sweep, M, [[1, 1], [1, 1]], np.logspace(-1, 1.4, 8))
    assert sweep.agree and sweep.lmi.method == "lmi" and sweep.closed_form.method == "fast"
    one = lr.crosscheck(lr.mu_upper_bound, np.array([[1.0, 2.0], [0.5j, 1.0]]), [[1, 1], [1, 1]])
    assert one.agree and one.quantity == "μ upper bound"


def test_crosscheck_refuses_a_function_it_does_not_know():
    with pytest.raises(lr.InvalidOptionError, match="route registry"):
        lr.crosscheck(np.linalg.norm, np.eye(2))

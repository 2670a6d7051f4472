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

"""robustness_report: a python-control controller and a published controller agree with the library's own
functions; the ν-gap verdicts; the parameter box; the typed mismatches."""

import json

import control
import numpy as np
import pytest

import lmirobust as lr
from conftest import resonant_lag_plant


def python_control_lqg(G):
    """An observer-based LQG controller built with python-control's ``dlqr`` and ``dlqe`` (negative feedback:
    ``u = −K_lqg y``), as a user of python-control would write it."""
    A, B, C = np.asarray(G.A), np.asarray(G.B), np.asarray(G.C)
    n = A.shape[0]
    Kx, _, _ = control.dlqr(A, B, C.T @ C, 0.1 * np.eye(1))
    L, _, _ = control.dlqe(A, np.eye(n), C, 0.01 * np.eye(n), 0.01 * np.eye(1))
    # x̂⁺ = A x̂ + B u + A L (y − C x̂) with u = −Kx x̂ (predictor form of the current estimator)
    Ak = A - B @ Kx - A @ L @ C + B @ Kx @ L @ C
    Bk = A @ L - B @ Kx @ L
    return control.ss(Ak, Bk, Kx - Kx @ L @ C, Kx @ L, G.dt)       # u = −(C_k x̂ + D_k y)


def test_python_control_controller_agrees_with_the_library_functions():
    G = resonant_lag_plant()
    K = python_control_lqg(G)
    rep = lr.robustness_report(G, K, sign=-1)
    loop = lr.feedback_loop(G, K, sign=-1)
    assert rep.stable and rep.spectral_radius == pytest.approx(loop.spectral_radius, rel=1e-12)
    for name in ("S", "T", "KS"):
        cc = rep.norms[name]["hinf"]
        assert cc.agree and cc.gamma_closed_form == pytest.approx(lr.hinf_norm(getattr(loop, name)).value, rel=1e-9)
        assert cc.gamma_lmi == pytest.approx(cc.gamma_closed_form, rel=1e-5)
    for name in ("T", "KS"):
        cc = rep.norms[name]["h2"]
        assert cc.agree and cc.gamma_closed_form == pytest.approx(lr.h2_norm(getattr(loop, name)).value, rel=1e-9)
    dmi, dmo = lr.diskmargin(G, K)
    assert rep.input_margin.alpha == pytest.approx(dmi.alpha, rel=1e-12)
    assert rep.output_margin.alpha == pytest.approx(dmo.alpha, rel=1e-12)
    # the SISO input margin against python-control's disk_margins of the loop K·G on a dense grid
    omega = np.linspace(1e-5, np.pi / G.dt, 20001)
    dm_ref, _, _ = control.disk_margins(K * G, omega)
    assert rep.input_margin.alpha == pytest.approx(dm_ref, rel=1e-4) and rep.input_margin.alpha <= dm_ref * (1 + 1e-9)
    assert rep.ncf_margin == pytest.approx(lr.ncf_margin(G, K, sign=-1), rel=1e-12)
    data = json.loads(rep.to_json())
    assert data["stable"] and data["norms"]["S"]["hinf"]["agree"]
    assert len(rep.summary().splitlines()) == 3


def test_published_sb10dd_controller():
    """SLICOT SB10DD's documented controller (printed to 4 decimals) for its 6-state example: the loop of the
    control channel ``P22`` and ``u = K y`` (lower LFT: positive feedback) is stable; the report's norms are
    those of the library's own loop maps."""
    from test_synthesis import (SB10DD_A, SB10DD_AK, SB10DD_B, SB10DD_BK, SB10DD_C, SB10DD_CK, SB10DD_D,
                                SB10DD_DK)
    P = control.ss(SB10DD_A, SB10DD_B, SB10DD_C, SB10DD_D, 1.0)
    G = P[3:, 3:]
    K = control.ss(SB10DD_AK, SB10DD_BK, SB10DD_CK, SB10DD_DK, 1.0)
    rep = lr.robustness_report(G, K, sign=+1)
    loop = lr.feedback_loop(G, K, sign=+1)
    assert rep.stable
    assert rep.norms["S"]["hinf"].gamma_closed_form == pytest.approx(lr.hinf_norm(loop.S).value, rel=1e-9)
    assert all(entry["hinf"].agree for entry in rep.norms.values())
    assert rep.input_margin.loop_at_a_time and rep.ncf_margin == pytest.approx(lr.ncf_margin(G, K, +1), rel=1e-12)


def test_model_verdicts_follow_the_nugap_and_hold():
    G = control.ss(control.tf([0.1, 0.05], [1, -1.6, 0.7], 1.0))
    K = lr.ncfsyn(G, 2.0).controller
    near = control.ss(control.tf([0.11, 0.05], [1, -1.58, 0.69], 1.0))
    far = control.ss(control.tf([0.5, 0.0], [1, -1.9, 0.95], 1.0))
    rep = lr.robustness_report(G, K, sign=+1, models={"near": near, "far": far})
    by_name = {m.name: m for m in rep.models}
    assert by_name["near"].guaranteed and by_name["near"].stable
    assert not by_name["far"].guaranteed
    assert by_name["near"].nugap == pytest.approx(lr.gapmetric(G, near).nugap, rel=1e-9)


def test_box_margin_of_an_uncertain_plant():
    k = lr.ureal("k", 1.0, percent=30)
    Gu = lr.uss([[0.9]], [[1.0]], [[0.1 * k]], [[0.0]], 1.0)
    G = Gu.nominal
    rep = lr.robustness_report(G, 2.0, uncertainty=Gu)
    # the loop pole is 0.9 − 0.2k: stable for −0.5 < k < 9.5; k = 1 + 0.3δ leaves at δ = −5 (pole at z = 1)
    assert 1 < rep.box_margin.margin <= rep.box_margin.margin_upper
    assert rep.box_margin.margin_upper == pytest.approx(5.0, rel=1e-3)
    assert rep.box_margin.worst_parameters["k"] == pytest.approx(-0.5, abs=1e-3)


def test_unstable_loop_is_reported_not_hidden():
    G = control.tf([1.0], [1, -1.5], 1.0)
    rep = lr.robustness_report(G, 0.1)
    assert not rep.stable and rep.ncf_margin == 0.0 and "UNSTABLE" in rep.summary()


def test_mismatches_are_typed_errors():
    G = resonant_lag_plant()
    K = python_control_lqg(G)
    with pytest.raises(lr.TimebaseError, match="continuous"):
        lr.robustness_report(G, control.ss(K.A, K.B, K.C, K.D))
    with pytest.raises(lr.TimebaseError, match="sample time"):
        lr.robustness_report(G, control.ss(K.A, K.B, K.C, K.D, 0.2))
    with pytest.raises(lr.DimensionError):
        lr.robustness_report(G, np.ones((2, 1)))
    with pytest.raises(lr.InvalidOptionError):
        lr.robustness_report(G, K, sign=0)
    with pytest.raises(lr.DimensionError):
        lr.robustness_report(G, K, models=[control.ss([[0.5]], [[1.0, 1.0]], [[1.0]], [[0.0, 0.0]], 0.1)])


def test_python_control_hinfsyn_on_a_discrete_plant_is_refused():
    """python-control's hinfsyn (SLICOT SB10AD, continuous-time formulas) returns a controller with dt = 0 for a
    discrete plant: the report says what is wrong instead of analysing the wrong loop."""
    pytest.importorskip("slycot")
    P = control.ss([[0.5, 0.1], [0.0, 0.8]], [[1.0, 0.0, 1.0], [0.0, 1.0, 0.5]], [[1.0, 0.0], [0.0, 1.0], [1.0, 1.0]],
                   [[0, 0, 1.0], [0, 0, 0], [0, 0.1, 0]], 1.0)
    try:
        K, *_ = control.hinfsyn(P, 1, 1)
    except Exception as exc:                                   # a future python-control may refuse it itself
        pytest.skip(f"python-control refuses the discrete plant: {exc}")
    assert K.dt in (0, None)
    with pytest.raises(lr.TimebaseError, match="hinfsyn"):
        lr.robustness_report(P[2:, 2:], K)

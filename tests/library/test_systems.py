"""Systems: discretisation, generalized plants, LFTs and feedback loops, checked on frequency responses."""

import control
import numpy as np
import pytest

import lmirobust as lr
from lmirobust._frequency import frequency_response
from conftest import random_stable


def response(sys, theta):
    return frequency_response(*(np.asarray(M, float) for M in (sys.A, sys.B, sys.C, sys.D)), theta)


def test_c2d_bilinear_is_tustin():
    # W(s) = (s/M + wb)/(s + wb*A) at s = (2/T)(z-1)/(z+1): check at one z on the unit circle.
    M, wb, A, T = 2.0, 1.0, 1e-4, 0.1
    W = control.tf([1 / M, wb], [1, wb * A])
    Wd = lr.c2d(W, T, method="bilinear")
    z = np.exp(0.7j)
    s = 2 / T * (z - 1) / (z + 1)
    assert abs(response(Wd, 0.7)[0, 0] - (s / M + wb) / (s + wb * A)) < 1e-10
    assert Wd.dt == T


def test_c2d_prewarp_matches_at_the_prewarp_frequency():
    W = control.tf([1], [1, 0.5, 4])
    Wd = lr.c2d(W, 0.2, method="bilinear", prewarp_frequency=2.0)
    assert abs(response(Wd, 2.0 * 0.2)[0, 0] - 1 / ((2j) ** 2 + 0.5 * 2j + 4)) < 1e-10


def test_c2d_zoh_step_invariance():
    Gd = lr.c2d(control.tf([1], [1, 1]), 0.1, method="zoh")
    a = np.exp(-0.1)
    assert np.allclose(control.ss2tf(Gd).num[0][0][-1], 1 - a) and np.allclose(Gd.A, a)


def test_c2d_defaults_to_zoh_as_matlab_and_python_control():
    G = control.tf([1, 2], [1, 0.4, 3])
    Gd = lr.c2d(G, 0.05)
    reference = control.sample_system(control.ss(G), 0.05)       # python-control's default: ZOH
    for theta in (0.01, 0.5, 2.0):
        assert abs(response(Gd, theta)[0, 0] - response(reference, theta)[0, 0]) < 1e-12
    assert abs(response(Gd, 0.5)[0, 0] - response(lr.c2d(G, 0.05, method="zoh"), 0.5)[0, 0]) < 1e-15
    with pytest.raises(lr.InvalidOptionError, match="method='bilinear' only"):
        lr.c2d(G, 0.05, prewarp_frequency=1.0)                  # prewarping needs method="bilinear"
    W = lr.discretize_weight(G, 0.05)                            # weights keep the thesis's bilinear map
    assert abs(response(W, 0.5)[0, 0] - response(lr.c2d(G, 0.05, method="bilinear"), 0.5)[0, 0]) < 1e-15


def test_c2d_refuses_a_discrete_system_and_a_bad_prewarp():
    with pytest.raises(lr.TimebaseError, match="needs a continuous-time system"):
        lr.c2d(control.tf([1], [1, -0.5], 0.1), 0.1)
    with pytest.raises(lr.InvalidOptionError, match="Nyquist"):
        lr.c2d(control.tf([1], [1, 1]), 0.1, method="bilinear", prewarp_frequency=40.0)


def test_discretize_weight_accepts_continuous_discrete_and_constants():
    W = lr.discretize_weight(control.tf([1, 2], [1, 1e-6]), 0.1)
    assert W.dt == 0.1 and W.nstates == 1
    assert lr.discretize_weight(2.0, 0.1).D[0, 0] == 2.0
    with pytest.raises(lr.AssumptionError, match="not stable"):
        lr.discretize_weight(control.tf([1], [1, -1]), 0.1)


def test_generalized_plant_blocks(rng):
    P = random_stable(rng, 4, 3, 3)
    gp = lr.GeneralizedPlant(P, nmeas=1, ncon=2)
    assert (gp.nx, gp.nw, gp.nu, gp.nz, gp.ny) == (4, 1, 2, 2, 1)
    assert np.array_equal(np.hstack([gp.B1, gp.B2]), P.B)
    assert np.array_equal(np.block([[gp.D11, gp.D12], [gp.D21, gp.D22]]), P.D)
    again = lr.GeneralizedPlant.from_blocks(gp.A, gp.B1, gp.B2, gp.C1, gp.C2, gp.D11, gp.D12, gp.D21, gp.D22, 0.1)
    assert np.array_equal(again.system.C, P.C)


def test_lft_matches_the_frequency_domain_formula(rng):
    P = random_stable(rng, 4, 3, 3)
    K = random_stable(rng, 2, 1, 2)          # 2 controls, 1 measurement
    closed = lr.lft(P, K, nmeas=1, ncon=2)
    for theta in (0.0, 0.4, 2.0):
        Pz, Kz = response(P, theta), response(K, theta)
        P11, P12, P21, P22 = Pz[:2, :1], Pz[:2, 1:], Pz[2:, :1], Pz[2:, 1:]
        expected = P11 + P12 @ Kz @ np.linalg.solve(np.eye(1) - P22 @ Kz, P21)
        assert np.allclose(response(closed, theta), expected, atol=1e-12)


def test_lft_refuses_wrong_controller_and_ill_posed_loop(rng):
    P = control.ss([[0.5]], [[1, 1]], [[1], [1]], [[0, 0], [0, 1]], 0.1)
    with pytest.raises(lr.DimensionError, match="K must be 1x1"):
        lr.lft(P, control.ss([], [], [], np.ones((2, 1)), 0.1), 1, 1)
    with pytest.raises(lr.AssumptionError, match="not well posed"):
        lr.lft(P, control.ss([], [], [], [[1.0]], 0.1), 1, 1)


@pytest.mark.parametrize("sign", [-1, 1])
def test_feedback_loop_maps(rng, sign):
    G = random_stable(rng, 3, 2, 2)
    K = random_stable(rng, 2, 2, 2)
    loop = lr.feedback_loop(G, K, sign=sign)
    for theta in (0.1, 1.3):
        Gz, Kz, I = response(G, theta), response(K, theta), np.eye(2)
        S = np.linalg.inv(I - sign * Gz @ Kz)
        assert np.allclose(response(loop.S, theta), S)
        assert np.allclose(response(loop.T, theta), Gz @ Kz @ S)
        assert np.allclose(response(loop.KS, theta), Kz @ S)
        assert np.allclose(response(loop.GS, theta), S @ Gz)
        assert np.allclose(response(loop.Si, theta), np.linalg.inv(I - sign * Kz @ Gz))
    assert loop.system.nstates == 5
    assert loop.stable == (lr.spectral_radius(loop.system.A) < 1)


def test_feedback_loop_stability_of_a_known_loop():
    # G = 1/(z - 0.5); u = -k y puts the pole at 0.5 - k: stable for k = 1, unstable for k = 2.
    G = control.ss([[0.5]], [[1]], [[1]], [[0]], 1.0)
    assert lr.feedback_loop(G, control.ss([], [], [], [[1.0]], 1.0), sign=-1).stable
    loop = lr.feedback_loop(G, control.ss([], [], [], [[2.0]], 1.0), sign=-1)
    assert not loop.stable and np.isclose(loop.spectral_radius, 1.5)


def test_generalized_plant_carries_its_split():
    P = control.ss([[0.5]], [[1.0, 1.0, 0.3]], [[1.0], [1.0], [0.2]], [[0, 0, 1.0], [1.0, 0, 0], [0, 1.0, 0]], 1.0)
    gp = lr.GeneralizedPlant(P, 2, 1)
    assert (gp.nmeas, gp.ncon) == (2, 1) == (gp.ny, gp.nu)
    assert (lr.GeneralizedPlant(gp).nmeas, lr.GeneralizedPlant(gp, 1).nmeas) == (2, 1)
    with pytest.raises(lr.DimensionError, match="nmeas and ncon are needed"):
        lr.GeneralizedPlant(P)
    taken = lr.hinf_syn(gp, method="riccati")
    given = lr.hinf_syn(P, 2, 1, method="riccati")
    assert taken.gamma == pytest.approx(given.gamma, rel=1e-12)
    with pytest.warns(lr.LmiRobustWarning, match="re-split as nmeas=1, ncon=1"):
        resplit = lr.h2_syn(gp, 1, 1, method="riccati")
    assert resplit.controller.ninputs == 1

"""Synthesis answers are properties of transfer functions: invariance under coordinates and channel scalings.

The optimal level of an H∞ or H2 problem depends on the generalized plant only through its transfer
function, and it does not move when the control input or the measurement is replaced by an
invertible combination of itself (``u = S_u u'``, ``y' = S_y y``): the controller
``K' = S_u⁻¹ K S_y⁻¹`` closes the same loop.  The central H∞ controller and the H2-optimal controller
are characterised by the closed loop alone (minimum entropy, minimum H2 cost), so their closed loops
must coincide too.  Loop shaping and the 2-DOF IMC design are invariant under state coordinates of
the model (not under output scalings: the normalized coprime factors change).  The similarities are
``T = Q·diag(2^k)`` (condition to 2^13 ≈ 8·10³; see ``test_invariance`` for why powers of two) and the
channel scalings likewise (condition to 2^10).
"""

import control
import numpy as np
import pytest

import lmirobust as lr
from conftest import random_stable, scaled_similarity, transformed

ZS = np.exp(1j * np.array([0.0, 0.05, 0.4, 1.3, 2.9]))


def _plant(rng, n, nw=2, nu=2, nz=2, ny=2):
    A = rng.standard_normal((n, n))
    A *= rng.uniform(0.5, 1.2) / np.max(np.abs(np.linalg.eigvals(A)))
    D = rng.standard_normal((nz + ny, nw + nu))
    D[nz:, nw:] = 0
    return control.ss(A, rng.standard_normal((n, nw + nu)), rng.standard_normal((nz + ny, n)), D, 1.0)


def _rescaled(rng, P, nu, ny, log2_cond=10):
    """``P`` in new state coordinates, with ``u = S_u u'`` and ``y' = S_y y``; returns it and ``(S_u, S_y)``."""
    T, Ti = scaled_similarity(rng, P.nstates, 13)
    Su, Sy = (scaled_similarity(rng, k, log2_cond)[0] for k in (nu, ny))
    P = transformed(P, T, Ti)
    nw, nz = P.ninputs - nu, P.noutputs - ny
    right = np.block([[np.eye(nw), np.zeros((nw, nu))], [np.zeros((nu, nw)), Su]])
    left = np.block([[np.eye(nz), np.zeros((nz, ny))], [np.zeros((ny, nz)), Sy]])
    return control.ss(P.A, P.B @ right, left @ P.C, left @ P.D @ right, P.dt), (Su, Sy)


def _close(a, b, rtol):
    for z in ZS:
        ga, gb = np.atleast_2d(control.evalfr(a, z)), np.atleast_2d(control.evalfr(b, z))
        np.testing.assert_allclose(ga, gb, rtol=rtol, atol=rtol * np.abs(gb).max())


@pytest.mark.parametrize("seed", range(6))
def test_hinf_optimum_and_central_loop_are_invariant(seed):
    rng = np.random.default_rng(seed)
    P = _plant(rng, 3 + seed % 3)
    Q, _ = _rescaled(rng, P, 2, 2)
    a, b = (lr.hinf_syn(X, 2, 2, method="riccati", check=False, rtol=1e-8) for X in (P, Q))
    # the γ-iteration's last accepted level, not the optimum: measured within 1.5e-6 of each other
    assert b.gamma == pytest.approx(a.gamma, rel=1e-5)
    g = 1.3 * a.gamma
    fixed = [lr.hinf_syn(X, 2, 2, method="riccati", gamma=g, check=False) for X in (P, Q)]
    _close(fixed[1].closed_loop, fixed[0].closed_loop, 1e-6)
    assert lr.GeneralizedPlant(Q, 2, 2).gamma_scale() == pytest.approx(lr.GeneralizedPlant(P, 2, 2).gamma_scale(),
                                                                        rel=1e-8)
    for X in (P, Q):          # the LMI route, cross-checked with a floor that the scalings do not inflate
        try:
            lmi = lr.hinf_syn(X, 2, 2)
        except lr.VerificationError as exc:      # certified or not returned: only a named disagreement
            assert X is Q and "DISAGREE" in str(exc)
            continue
        assert lmi.verification.crosscheck.agree and abs(lmi.gamma_opt / a.gamma - 1) < 1e-4
        assert lmi.verification.crosscheck.atol < 1e-4


@pytest.mark.parametrize("seed", range(12))
def test_hinf_lmi_route_in_ill_conditioned_coordinates_and_channel_units(seed):
    """The LMI route's optimum (cross-checked, verified) in state coordinates of condition up to 2^26.5 ≈ 1e8
    and with the control and the measurement in other units (``u = k u'``, ``y' = y/k``, k = 1e-4 … 1e4):
    within 1e-4 of the Riccati optimum of the plant as drawn.  Before the preconditioning balanced ‖B‖
    against ‖C‖, clarabel failed on seed 4 (a uniform state scaling, ‖B‖ ≈ 1e-4 and ‖C‖ ≈ 1e4) and the
    stabilisability test refused seed 7 (a reachable mode, PBH defect below 1e-10 in those coordinates)."""
    rng = np.random.default_rng(100 + seed)
    P = _plant(rng, 3 + seed % 4, nu=1, ny=1)
    T, Ti = scaled_similarity(rng, P.nstates, 26.5)
    k = 10.0 ** rng.integers(-4, 5)
    Q = transformed(P, T, Ti)
    right = np.r_[np.ones(P.ninputs - 1), k]
    left = 1.0 / np.r_[np.ones(P.noutputs - 1), k]
    Q = control.ss(Q.A, Q.B * right[None, :], Q.C * left[:, None], Q.D * right[None, :] * left[:, None], 1.0)
    reference = lr.hinf_syn(P, 1, 1, method="riccati", check=False, rtol=1e-9).gamma_opt
    for X in (P, Q):
        res = lr.hinf_syn(X, 1, 1)
        assert res.verification.passed and res.verification.crosscheck.agree
        assert abs(res.gamma_opt / reference - 1) < 1e-4


@pytest.mark.parametrize("seed", range(3))
def test_h2_optimum_and_loop_are_invariant(seed):
    """The Riccati route exactly; the H2 LMI of :mod:`lmirobust.lmi.h2` certified or refused.  Measured on these
    6 plants, the LMI raised ``SolverError`` on 4 in the given coordinates; the retry in LQG-balanced ones
    solves 2 of them (gaps 4.2e-5 and 4.0e-7, within the cross-check's floor)."""
    rng = np.random.default_rng(10 + seed)
    P = _plant(rng, 3 + seed)
    P = control.ss(P.A, P.B, P.C, np.block([[np.zeros((2, 2)), P.D[:2, 2:]], [P.D[2:, :2], np.zeros((2, 2))]]),
                   P.dt)                                     # D11 = 0: a finite H2 cost
    Q, _ = _rescaled(rng, P, 2, 2)
    a, b = (lr.h2_syn(X, 2, 2, method="riccati", check=False) for X in (P, Q))
    assert b.gamma == pytest.approx(a.gamma, rel=1e-8)
    _close(b.closed_loop, a.closed_loop, 1e-7)
    for X in (P, Q):
        try:
            lmi = lr.h2_syn(X, 2, 2)
        except lr.SolverError:
            continue
        assert lmi.verification.crosscheck.agree and lmi.gamma == pytest.approx(a.gamma, rel=1e-4)


@pytest.mark.parametrize("seed", range(3))
def test_loop_shaping_is_invariant_under_state_coordinates(seed):
    rng = np.random.default_rng(20 + seed)
    G = random_stable(rng, 3 + seed, 2, 2, radius=(0.3, 0.97))
    W1 = control.append(*[lr.discretize_weight(control.tf([1.0, 1.0], [1.0, 1e-2]), G.dt)] * 2)
    T, Ti = scaled_similarity(rng, G.nstates, 13)
    H = transformed(G, T, Ti)
    a = lr.ncfsyn(G, W1, method="riccati")                 # LMI route as the check
    b = lr.ncfsyn(H, W1, method="riccati")
    assert a.verification.passed and b.verification.passed
    assert b.gamma_opt == pytest.approx(a.gamma_opt, rel=1e-7)
    _close(b.controller, a.controller, 1e-6)


def test_imc_2dof_is_invariant_under_state_coordinates_of_the_model():
    from lmirobust.design.imc.two_dof import imc_2dof

    rng = np.random.default_rng(30)
    dt = 0.1
    G = random_stable(rng, 4, 2, 2, radius=(0.3, 0.95), dt=dt)
    W1 = control.append(*[lr.discretize_weight(control.tf([1.0, 2.0], [1.0, 1e-2]), dt)] * 2)
    Mo = control.append(*[lr.discretize_weight(control.tf([1.0], [0.5, 1.0]), dt)] * 2)
    T, Ti = scaled_similarity(rng, G.nstates, 13)
    a = imc_2dof(G, W1, Mo, 1.0, method="riccati")         # LMI route as the check
    b = imc_2dof(transformed(G, T, Ti), W1, Mo, 1.0, method="riccati")
    assert a.verification.passed and b.verification.passed
    assert b.gamma_opt == pytest.approx(a.gamma_opt, rel=1e-7)
    _close(b.controller, a.controller, 1e-6)
    _close(b.prefilter, a.prefilter, 1e-6)


def test_mixsyn_optimum_is_invariant_under_state_coordinates():
    rng = np.random.default_rng(40)
    G = random_stable(rng, 4, 2, 2, radius=(0.3, 0.95))
    W1 = control.append(*[lr.performance_weight(2.0, 1.0, 1e-2, G.dt)] * 2)
    T, Ti = scaled_similarity(rng, G.nstates, 13)
    a, b = (lr.mixsyn(X, W1, 0.1 * np.eye(2), method="riccati") for X in (G, transformed(G, T, Ti)))
    assert a.verification.passed and b.verification.passed
    assert b.gamma == pytest.approx(a.gamma, rel=1e-6)

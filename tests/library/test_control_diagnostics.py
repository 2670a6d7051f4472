"""Chapter 9: the 4-DOF interconnection, its parameterization, diagnostic limits, H2 separation, H∞ design."""

import control
import numpy as np
import pytest

import lmirobust as lr
from lmirobust.design.control_diagnostics import (check_well_posed, control_diagnostic_h2_plant, diagnostic_limits,
                                                  failure_plant, failure_signal, four_dof_plant, nominal_maps,
                                                  youla_4dof)


def _random_plant(rng, n, p, m, stable=True, dt=0.1):
    A = rng.standard_normal((n, n))
    radius = np.max(np.abs(np.linalg.eigvals(A)))
    A *= (0.9 if stable else 1.3) / radius
    return control.ss(A, rng.standard_normal((n, m)), rng.standard_normal((p, n)), rng.standard_normal((p, m)), dt)


def _freq(sys, z):
    return np.atleast_2d(sys(z))


def _hand_maps(G, K, q, r, z):
    """(9.5) by matrix algebra at one point z: the independent route."""
    Gz = _freq(G, z)
    Kz = _freq(K, z)
    K11, K12, K21, K22 = Kz[:r, :q], Kz[:r, q:], Kz[r:, :q], Kz[r:, q:]
    p = Gz.shape[0]
    So = np.linalg.inv(np.eye(p) - Gz @ K22)
    Si = np.linalg.inv(np.eye(Gz.shape[1]) - K22 @ Gz)
    return {"T_yp_wc": So @ Gz @ K21, "T_yp_d": So, "T_yp_na": So @ Gz, "T_yp_ns": So - np.eye(p),
            "T_eta_wc": K11 + K12 @ So @ Gz @ K21, "T_eta_d": K12 @ So, "T_eta_na": K12 @ So @ Gz,
            "T_eta_ns": K12 @ So, "T_u_wc": Si @ K21, "T_u_na": Si, "T_u_ns": Si @ K22}


@pytest.mark.parametrize("seed", range(6))
def test_lft_of_the_4dof_plant_equals_the_maps_of_9_5(seed):
    rng = np.random.default_rng(seed)
    p, m, q, r = 2, 2, 2, 2 if seed % 2 else 1
    G = _random_plant(rng, 3, p, m, stable=seed % 3 != 0)
    # a stabilizing K22 from the Youla form (Q = small random stable), random K11, K12, K21 blocks around it
    J, _, _ = youla_4dof(G, q, r)
    Q = _random_plant(rng, 2, r + m, q + p, stable=True)
    K = lr.lft(J, Q, q + p, r + m)
    maps = nominal_maps(G, K, q)
    assert maps["stable"]
    for theta in (0.05, 0.7, 2.0, 3.1):
        z = np.exp(1j * theta)
        hand = _hand_maps(G, K, q, r, z)
        for name, value in hand.items():
            assert np.allclose(_freq(maps[name], z), value, atol=1e-10, rtol=1e-9), name


def test_remarks_9_3_1_and_9_3_2():
    rng = np.random.default_rng(7)
    G = _random_plant(rng, 3, 2, 2)
    J, _, _ = youla_4dof(G, 2, 2)
    K = lr.lft(J, _random_plant(rng, 2, 4, 4), 4, 4)
    maps = nominal_maps(G, K, 2)
    z = np.exp(0.4j)
    assert np.allclose(_freq(maps["T_eta_ns"], z), _freq(maps["T_eta_d"], z), atol=1e-10)
    assert np.allclose(_freq(maps["T_eta_na"], z), _freq(maps["T_eta_ns"], z) @ _freq(G, z), atol=1e-10)


@pytest.mark.parametrize("seed", range(4))
def test_youla_form_stabilizes_and_residual_maps_are_q12_times_the_left_factors(seed):
    rng = np.random.default_rng(10 + seed)
    G = _random_plant(rng, 4, 2, 3 - seed % 2, stable=False)
    p, m = G.noutputs, G.ninputs
    q, r = 1, m
    J, N, M = youla_4dof(G, q, r)
    Q = _random_plant(rng, 3, r + m, q + p)
    K = lr.lft(J, Q, q + p, r + m)
    maps = nominal_maps(G, K, q)
    assert maps["stable"] and max(np.abs(np.linalg.eigvals(np.asarray(G.A)))) > 1
    Q12 = control.ss(Q.A, Q.B[:, q:], Q.C[:r], Q.D[:r, q:], Q.dt)
    for theta in (0.1, 1.3, 2.9):
        z = np.exp(1j * theta)
        assert np.allclose(_freq(maps["T_eta_na"], z), _freq(Q12, z) @ _freq(N, z), atol=1e-9)
        assert np.allclose(_freq(maps["T_eta_ns"], z), _freq(Q12, z) @ _freq(M, z), atol=1e-9)
        assert np.allclose(np.linalg.solve(_freq(M, z), _freq(N, z)), _freq(G, z), atol=1e-9)


def test_four_dof_plant_shapes_and_errors():
    G = _random_plant(np.random.default_rng(1), 2, 2, 2)
    base = failure_plant(G)
    P = four_dof_plant(base, 2, 1)
    assert (P.nmeas, P.ncon) == (4, 3)
    with pytest.raises(lr.InvalidOptionError):
        four_dof_plant(base.system, 2, 1)
    K_bad = control.ss([], [], [], np.ones((3, 2)), 0.1)
    with pytest.raises(lr.DimensionError):
        nominal_maps(G, K_bad, 2)


def test_well_posedness_remark_9_4_1():
    G = control.ss([], [], [], [[0.5]], 0.1)
    K = control.ss([], [], [], [[0.0, 1.0], [0.0, 2.0]], 0.1)      # K22 = 2: 1 − K22 G = 0
    with pytest.raises(lr.AssumptionError, match="Remark 9.4.1"):
        check_well_posed(G, K, 1)


def test_diagnostic_limits_and_the_bound_they_give():
    z = control.tf("z")
    G = control.tf([1, -1.5], [1, -0.5], 0.1) * control.tf([1], [1, -1.2], 0.1)
    limits = diagnostic_limits(G)
    assert np.allclose(limits.nmp_zeros, [1.5]) and np.allclose(limits.unstable_poles, [1.2])
    assert limits.step_sensor_tracking and limits.step_actuator_tracking
    W = control.ss(control.tf([1], [1, -0.9], 0.1))
    assert limits.actuator_bound(W) == pytest.approx(1 / 0.6)
    assert limits.sensor_bound(W) == pytest.approx(1 / 0.3)
    # the bound holds for a designed loop: ‖W(1 − T_ηn_a)‖∞ ≥ |W(1.5)|
    J, _, _ = youla_4dof(G, 1, 1)
    rng = np.random.default_rng(3)
    for _ in range(5):
        K = lr.lft(J, _random_plant(rng, 2, 2, 2), 2, 2)
        T = nominal_maps(G, K, 1)["T_eta_na"]
        err = control.ss(W) * (control.ss([], [], [], [[1.0]], 0.1) - T)
        assert lr.hinf_norm(err).value >= limits.actuator_bound(W) * (1 - 1e-6)
    assert "1.5" in limits.summary()
    del z


def test_a_zero_at_z_equal_1_is_a_clear_error():
    G = control.ss(control.tf([1, -1], [1, -0.5], 0.1))
    assert not diagnostic_limits(G).step_actuator_tracking
    with pytest.raises(lr.AssumptionError, match="transmission zero at z = 1"):
        lr.control_diagnostic_syn(G, control.tf([1], [1], 0.1), control.tf([0.5], [1, -0.5], 0.1))


def test_failure_signals():
    t = np.arange(0, 2, 0.5)
    assert np.allclose(failure_signal(t, 1.0, 2.0), [0, 0, 2, 2])
    assert np.allclose(failure_signal(t, 0.5, [1.0, 0.0], kind="ramp", rate=2.0), [[0, 0, 1, 2], [0, 0, 0, 0]])
    with pytest.raises(lr.InvalidOptionError):
        failure_signal(t, 0.0, 1.0, kind="sine")


def _h2_problem(rng, stable=True):
    """A control plant with a failure input and a diagnostic plant W_d(η − n_a)."""
    n, p, m = 3, 2, 2
    G = _random_plant(rng, n, p, m, stable=stable)
    A, B, C, D = (np.asarray(X) for X in (G.A, G.B, G.C, G.D))
    # w = [process noise (n); sensor noise (p); failure n_a (m)]
    Bw = np.hstack([0.3 * np.eye(n), np.zeros((n, p)), B])
    Dw = np.hstack([np.zeros((p, n)), 0.5 * np.eye(p), D])
    C1 = np.vstack([C, np.zeros((m, n))])
    D11 = np.vstack([np.hstack([np.zeros((p, n + p)), D]), np.zeros((m, n + p + m))])
    D12 = np.vstack([D, 0.3 * np.eye(m)])
    Pc = lr.GeneralizedPlant.from_blocks(A, Bw, B, C1, C, D11, D12, Dw, D, 0.1)
    Wd = control.ss(control.tf([0.5, 0.1], [1, -0.6], 0.1))     # biproper: D12 of the diagnostic row ≠ 0
    Wd = control.append(Wd, Wd)
    nd = Wd.nstates
    Ad, Bd, Cd, Dd = (np.asarray(X) for X in (Wd.A, Wd.B, Wd.C, Wd.D))
    nw = n + p + m
    Bd_w = np.hstack([np.zeros((nd, n + p)), -Bd])
    Pd = control.ss(Ad, np.hstack([Bd_w, Bd]), Cd, np.hstack([np.zeros((m, n + p)), -Dd, Dd]), 0.1)
    assert Pd.ninputs == nw + m
    return Pc, Pd


@pytest.mark.parametrize("seed,stable", [(0, True), (1, False), (2, True)])
def test_h2_joint_design_equals_independent_modules(seed, stable):
    Pc, Pd = _h2_problem(np.random.default_rng(seed), stable)
    res = lr.h2_control_diagnostic(Pc, Pd, method="riccati")
    assert res.cost_gap < 1e-8
    assert res.block_gap < 1e-6
    assert res.x12_norm is not None and res.x12_norm < 1e-8
    assert abs(res.module_cost - res.joint_cost) <= 1e-8 * res.joint_cost
    assert "gap" in res.summary()


def test_h2_routes_agree():
    Pc, Pd = _h2_problem(np.random.default_rng(5))
    lmi = lr.h2_control_diagnostic(Pc, Pd, method="lmi", check=False)
    ric = lr.h2_control_diagnostic(Pc, Pd, method="riccati", check=False)
    assert abs(lmi.joint_cost - ric.joint_cost) <= 1e-6 * ric.joint_cost + 1e-7
    assert lmi.cost_gap < 1e-6


def test_h2_plant_structure():
    Pc, Pd = _h2_problem(np.random.default_rng(4))
    plant = control_diagnostic_h2_plant(Pc, Pd)
    assert plant.nu == Pc.nu + 2 and plant.ny == Pc.ny
    with pytest.raises(lr.InvalidOptionError):
        control_diagnostic_h2_plant(Pc.system, Pd)
    with pytest.raises(lr.DimensionError):
        control_diagnostic_h2_plant(Pc, control.ss([], [], [], np.ones((1, 2)), 0.1))


# --- single-step H∞ design (§9.6) --------------------------------------------------------------------------

def _small_design_problem(rng, stable):
    G = _random_plant(rng, 2, 2, 2, stable=stable)
    G = control.ss(G.A, G.B, G.C, np.zeros((2, 2)), G.dt)           # strictly proper, like a sampled plant
    z = control.tf("z")
    w = control.ss((z - 0.7) / (z - 1.0) * 0.3 * (1 + 0 * z))
    W = control.append(w, w)
    lag = control.ss(control.tf([0.4], [1, -0.6], 0.1))
    return G, W, control.append(lag, lag), control.append(lag, lag), 3.0 * np.eye(2)


@pytest.mark.parametrize("seed", range(10))
def test_hinf_4dof_routes_agree_on_random_plants(seed):
    rng = np.random.default_rng(100 + seed)
    G, W, Mo, Wd, Wc = _small_design_problem(rng, stable=seed % 2 == 0)
    try:
        res = lr.control_diagnostic_syn(G, W, Mo, Wd, Wc, rho=1.0, method="lmi", check=True)
    except lr.AssumptionError as exc:                 # a random plant may have a zero at 1 (never hit here)
        pytest.skip(str(exc))
    cross = res.verification.crosscheck
    assert cross is not None and cross.rel_gap < 1e-4
    # the closed loop recomputed independently: lft of the augmented plant with K∞, by the pencil
    closed = lr.lft(res.certificates["plant"], res.kinf)
    assert lr.hinf_norm(closed).value <= res.gamma * (1 + 1e-6)
    maps = res.maps
    assert maps["stable"]
    assert np.allclose(np.atleast_2d(maps["T_yp_wc"](1.0)).real, np.atleast_2d(Mo(1.0)).real, atol=1e-8)
    assert np.allclose(np.atleast_2d(maps["T_eta_na"](1.0)).real, np.eye(2), atol=1e-8)
    assert np.allclose(np.atleast_2d(maps["T_eta_wc"](1.0)).real, 0.0, atol=1e-8)
    # the implemented controller = W after the shaped controller's control rows, on the physical plant
    K = res.controller
    Ks = res.shaped_controller
    for theta in (0.2, 1.5):
        zz = np.exp(1j * theta)
        Kz, Ksz = np.atleast_2d(K(zz)), np.atleast_2d(Ks(zz))
        assert np.allclose(Kz[:2], Ksz[:2], atol=1e-9)
        assert np.allclose(Kz[2:], np.atleast_2d(W(zz)) @ Ksz[2:], atol=1e-9)


def test_hinf_4dof_bad_inputs():
    rng = np.random.default_rng(1)
    G, W, Mo, Wd, Wc = _small_design_problem(rng, True)
    with pytest.raises(lr.DimensionError, match="square plant"):
        lr.control_diagnostic_syn(control.ss(G.A, G.B[:, :1], G.C, G.D[:, :1], G.dt), 1.0, Mo)
    with pytest.raises(lr.DimensionError, match="Mo must be 2x2"):
        lr.control_diagnostic_syn(G, W, control.tf([0.5], [1, -0.5], 0.1))
    with pytest.raises(lr.DimensionError, match="Wc must be 2x2"):
        lr.control_diagnostic_syn(G, W, Mo, Wd, np.ones((2, 3)))
    with pytest.raises(lr.AssumptionError, match="not stable"):
        lr.control_diagnostic_syn(G, W, Mo, control.tf([1], [1, -1.5], 0.1) * np.eye(2), Wc)
    with pytest.raises(lr.AssumptionError):
        lr.control_diagnostic_syn(G, control.tf([1], [1, -1.5], 0.1) * np.eye(2), Mo)
    with pytest.raises(lr.TimebaseError):
        lr.control_diagnostic_syn(control.ss(-np.eye(2), np.eye(2), np.eye(2), np.zeros((2, 2))), W, Mo)


# --- invariance: state coordinates of plant, weight and controller change nothing ---------------------------

def _ill_conditioned(rng, n, cond):
    U, _ = np.linalg.qr(rng.standard_normal((n, n)))
    V, _ = np.linalg.qr(rng.standard_normal((n, n)))
    return U @ np.diag(np.logspace(0, np.log10(cond), n)) @ V.T


def _transformed(sys, T):
    Ti = np.linalg.inv(T)
    return control.ss(Ti @ np.asarray(sys.A) @ T, Ti @ np.asarray(sys.B), np.asarray(sys.C) @ T,
                      np.asarray(sys.D), sys.dt)


def test_4dof_design_is_invariant_under_state_coordinates():
    rng = np.random.default_rng(21)
    G, W, Mo, Wd, Wc = _small_design_problem(rng, stable=False)
    W = control.ss(W)
    G2 = _transformed(G, _ill_conditioned(rng, G.nstates, 1e3))
    W2 = _transformed(W, _ill_conditioned(rng, W.nstates, 1e3))
    optimum = lr.control_diagnostic_syn(G, W, Mo, Wd, Wc, method="riccati", check=False)
    assert lr.control_diagnostic_syn(G2, W2, Mo, Wd, Wc, method="riccati", check=False).gamma_opt == \
        pytest.approx(optimum.gamma_opt, rel=1e-4)                      # the γ-iteration's tolerance
    level = 1.2 * optimum.gamma                                         # central controllers at one level
    base = lr.control_diagnostic_syn(G, W, Mo, Wd, Wc, method="riccati", gamma=level, check=False)
    moved = lr.control_diagnostic_syn(G2, W2, Mo, Wd, Wc, method="riccati", gamma=level, check=False)
    for key in ("T_eta_na", "T_eta_wc", "T_yp_wc", "Ti"):
        for theta in (0.05, 0.8, 2.5):
            z = np.exp(1j * theta)
            a, b = _freq(base.maps[key], z), _freq(moved.maps[key], z)
            assert np.allclose(a, b, atol=1e-6 * max(1.0, np.abs(a).max())), key


def test_maps_and_h2_separation_are_invariant_under_state_coordinates():
    rng = np.random.default_rng(22)
    G = _random_plant(rng, 3, 2, 2, stable=False)
    J, _, _ = youla_4dof(G, 2, 2)
    K = lr.lft(J, _random_plant(rng, 2, 4, 4), 4, 4)
    a = nominal_maps(G, K, 2)
    b = nominal_maps(_transformed(G, _ill_conditioned(rng, 3, 1e3)),
                     _transformed(K, _ill_conditioned(rng, K.nstates, 1e4)), 2)
    z = np.exp(0.9j)
    for key in ("T_eta_na", "T_eta_wc", "T_yp_wc", "T_u_ns"):
        assert np.allclose(_freq(a[key], z), _freq(b[key], z), atol=1e-7), key
    Pc, Pd = _h2_problem(np.random.default_rng(3))
    # condition 1e2: at 1e3 the control DARE of the amalgamated plant (9.26) is refused as having pencil
    # eigenvalues on the unit circle (a typed InfeasibleError, not a wrong number; h2_syn of Pc alone passes)
    T = _ill_conditioned(rng, Pc.nx, 1e2)
    Ti = np.linalg.inv(T)
    Pc2 = lr.GeneralizedPlant.from_blocks(Ti @ Pc.A @ T, Ti @ Pc.B1, Ti @ Pc.B2, Pc.C1 @ T, Pc.C2 @ T, Pc.D11,
                                          Pc.D12, Pc.D21, Pc.D22, Pc.dt)
    r1 = lr.h2_control_diagnostic(Pc, Pd, method="riccati", check=False)
    r2 = lr.h2_control_diagnostic(Pc2, Pd, method="riccati", check=False)
    assert r2.joint_cost == pytest.approx(r1.joint_cost, rel=1e-8)
    assert r2.cost_gap < 1e-8

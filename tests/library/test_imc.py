"""Internal model control: K↔Q, loop maps, type, detuning, robust stability, synthesis, delays."""


import control
import numpy as np
import pytest

import lmirobust as lr
from conftest import random_stable
from lmirobust.delays import add_delays, delay_factorization, delay_samples
from lmirobust.design import imc
from lmirobust.design.imc.syn import imc_syn

ZS = np.exp(1j * np.linspace(0, np.pi, 60))


def _rel(a, b):
    return max(np.max(np.abs(np.atleast_2d(a(z)) - np.atleast_2d(b(z)))) / max(1e-300, np.max(np.abs(b(z))))
               for z in ZS)


@pytest.fixture
def plant_and_controller(rng):
    G = random_stable(rng, 3, 2, 2)
    W1 = lr.performance_weight(2.0, 1.0, 1e-2, G.dt)
    K = lr.mixsyn(G, control.append(W1, W1), 0.1 * np.eye(2), method="riccati").controller
    return G, K


@pytest.mark.parametrize("sign", [-1, 1])
def test_round_trips_and_nominal_maps(plant_and_controller, sign):
    G, K_neg = plant_and_controller
    K = K_neg if sign == -1 else -K_neg
    Q = imc.imc_from_feedback(K, G, sign)
    assert _rel(imc.feedback_from_imc(Q, G, sign), K) < 1e-10
    assert _rel(imc.imc_from_feedback(imc.feedback_from_imc(Q, G, sign), G, sign), Q) < 1e-10
    loop, fb = imc.imc_loop(Q, G, sign=sign), lr.feedback_loop(G, K, sign)
    assert loop.stable
    assert _rel(loop.disturbance_to_output, fb.S) < 1e-10
    assert _rel(loop.disturbance_to_input, control.ss(fb.KS.A, fb.KS.B, sign * fb.KS.C, sign * fb.KS.D, G.dt)) < 1e-10
    # 1-DOF tracking: y = T r with T = I − S = −sign·G Q
    for z in ZS[::7]:
        np.testing.assert_allclose(loop.reference_to_output(z), np.eye(2) - fb.S(z), atol=1e-9)
        np.testing.assert_allclose(fb.S(z), np.eye(2) + sign * G(z) @ Q(z), atol=1e-9)


def test_sign_minus_one_is_thesis_5_3_and_5_4(plant_and_controller):
    G, K = plant_and_controller
    Q = imc.imc_from_feedback(K, G, -1)
    for z in ZS[::9]:
        Kz, Gz = K(z), G(z)
        np.testing.assert_allclose(Q(z), Kz @ np.linalg.inv(np.eye(2) + Gz @ Kz), atol=1e-10)   # (5.4)
        Qz = Q(z)
        np.testing.assert_allclose(Kz, Qz @ np.linalg.inv(np.eye(2) - Gz @ Qz), atol=1e-8)      # (5.3)


def test_unstable_model_is_refused_with_a_pointer_to_ncfsyn():
    G = control.ss([[1.05]], [[1.0]], [[1.0]], [[0.0]], 0.1)
    with pytest.raises(lr.AssumptionError, match="ncfsyn"):
        imc.imc_from_feedback(control.ss([], [], [], [[0.1]], 0.1), G)
    with pytest.raises(lr.AssumptionError, match="ncfsyn"):
        imc_syn(G)


def test_type1_scaling_gives_zero_steady_state_error_with_model_error(rng):
    G = random_stable(rng, 3, 2, 2, radius=(0.3, 0.8))
    Q = imc_syn(G, None, None, "mixed", method="riccati").controller
    Q1 = Q * imc.type1_scaling(Q, G, sign=1)
    assert imc.system_type(Q1, G, sign=1) >= 1
    perturbed = control.ss(G.A * 0.97, G.B * 1.05, G.C, G.D * 0.95, G.dt)
    for plant in (G, perturbed):
        sim = imc.simulate_imc(Q1, G, 400, Gp=plant, sign=1, reference=[1.0, -0.5], disturbance=[0.2, 0.1])
        assert sim["loop"].stable
        assert sim["d_hat"].shape == (2, 400)
        if plant is G:                                   # no model error: d̂ is the disturbance itself
            np.testing.assert_allclose(sim["d_hat"], np.tile([[0.2], [0.1]], (1, 400)), atol=1e-9)
        np.testing.assert_allclose(sim["y"][:, -1], [1.0, -0.5], atol=1e-6)


def test_type2_controller_tracks_ramps_with_model_error():
    """Gm = b/(z − a); Q = F/Gm with F = 2z⁻¹ − z⁻² (F(1) = 1, F'(1) = 0): Type 2 (5.12), sign −1."""
    a, b, dt = 0.8, 0.5, 1.0
    Gm = control.ss(control.tf([b], [1, -a], dt))
    Q = control.ss(control.tf(np.polymul([2, -1], [1, -a]) / b, [1, 0, 0], dt))
    assert imc.system_type(Q, Gm, sign=-1) == 2
    Gp = control.ss(control.tf([b * 1.1], [1, -0.78], dt))
    steps = 300
    ramp = np.arange(steps)[None, :] * 0.01
    for plant in (Gm, Gp):
        sim = imc.simulate_imc(Q, Gm, steps, Gp=plant, sign=-1, reference=ramp)
        assert abs(sim["y"][0, -1] - ramp[0, -1]) < 1e-6
    # a Type-1-only design leaves a constant ramp error
    Q_type1 = control.ss(control.tf(np.array([1.0, -a]) / b, [1, 0], dt))
    assert imc.system_type(Q_type1, Gm, sign=-1) == 1


def test_type2_correction_of_a_synthesised_q_tracks_ramps_with_model_error(rng):
    """Q·(K₀ + K₁z⁻¹) meets (5.12) exactly; I − G_mQC has a double zero at 1, so ramps are tracked
    with zero steady-state error for the nominal and for perturbed plants (MIMO, H∞-designed Q)."""
    G = random_stable(rng, 3, 2, 2, radius=(0.3, 0.8))
    Q = imc_syn(G, None, None, "mixed", method="riccati").controller
    assert imc.system_type(Q, G, sign=1) == 0
    Q2 = imc.type2_correction(Q, G, sign=1)
    assert imc.system_type(Q2, G, sign=1) == 2
    assert lr.spectral_radius(Q2.A) < 1 and Q2.nstates == Q.nstates + 2
    steps = 600
    ramp = np.vstack([np.arange(steps) * 0.01, -np.arange(steps) * 0.004])
    perturbed = control.ss(G.A * 0.97, G.B * 1.05, G.C, G.D * 0.95, G.dt)
    for plant in (G, perturbed):
        sim = imc.simulate_imc(Q2, G, steps, Gp=plant, sign=1, reference=ramp)
        assert sim["loop"].stable
        np.testing.assert_allclose(sim["y"][:, -1], ramp[:, -1], atol=1e-6)
    type1 = Q * imc.type1_scaling(Q, G, sign=1)               # Type 1 only: a constant ramp error remains
    sim = imc.simulate_imc(type1, G, steps, sign=1, reference=ramp)
    assert np.max(np.abs(sim["y"][:, -1] - ramp[:, -1])) > 1e-3
    Q1 = imc.type2_correction(Q, G, Q1=Q)                      # a 2-DOF prefilter, corrected the same way
    assert imc.system_type(Q, G, Q1=Q1) == 2
    with pytest.raises(lr.AssumptionError, match="square and invertible"):
        imc.type2_correction(Q[:, :1], G, sign=1)


def test_detuning_filter():
    F = imc.detuning_filter(2.0, 0.5)
    alpha = np.exp(-0.25)
    assert imc.static_gain(F)[0, 0] == pytest.approx(1.0)
    assert np.abs(F.poles()[0]) == pytest.approx(alpha)


def test_additive_robust_stability(plant_and_controller):
    G, K = plant_and_controller
    Q = imc.imc_from_feedback(K, G, -1)
    small = control.ss(G.A, G.B, 0.2 * G.C, 0.0 * G.D, G.dt)
    rs = imc.imc_robust_stability(Q, G)
    assert rs["additive_margin"] == pytest.approx(1 / lr.hinf_norm(Q).value)
    Delta_norm = lr.hinf_norm(small).value
    Gp = G + small * (0.9 * rs["additive_margin"] / Delta_norm)
    out = imc.imc_robust_stability(Q, G, Gp)
    assert out["frequency_test"] < 1 and out["spectral_radius_test"] < 1 and out["stable"]


# -- synthesis ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("problem", ["sensitivity", "mixed", "four_block"])
def test_imc_problems_routes_agree(rng, problem):
    for A in (1e-2, 1e-4):
        G = random_stable(rng, 3, 2, 2, feedthrough=False, radius=(0.3, 0.8))
        Wo = lr.performance_weight(2.0, 1.0, A, G.dt)
        res = imc_syn(G, Wo, None, problem, method="riccati")
        assert res.verification.passed and res.verification.crosscheck.agree
        assert lr.spectral_radius(res.controller.A) < 1
        # the returned Q achieves γ in the original criterion, recomputed from the loop maps
        loop = imc.imc_loop(res.controller, G, sign=1)
        assert loop.stable
        Wo2 = control.append(Wo, Wo)
        value = lr.hinf_norm(Wo2 * loop.disturbance_to_output).value
        assert value <= res.gamma * (1 + 1e-6)


def test_imc_bad_inputs(rng):
    G = random_stable(rng, 3, 2, 3)
    with pytest.raises(lr.DimensionError, match="square"):
        imc_syn(G, problem="sensitivity")
    G2 = random_stable(rng, 3, 2, 2)
    unstable_weight = control.tf([1.0], [1.0, -0.5])
    with pytest.raises(lr.AssumptionError):
        imc_syn(G2, unstable_weight)
    nmp = control.ss(control.tf([1.0, -1.5], [1.0, 0.2], G2.dt))
    with pytest.raises(lr.AssumptionError, match="minimum phase"):
        imc_syn(G2, None, nmp, "mixed", method="riccati", check=False)
    with pytest.raises(lr.InvalidOptionError):
        imc_syn(G2, problem="three_block")
    with pytest.raises(lr.InvalidOptionError):
        imc.imc_from_feedback(control.ss([], [], [], np.zeros((2, 2)), G2.dt), G2, sign=0)


# -- delays ------------------------------------------------------------------------------------------
def _glass_tube(shift):
    """Measure 3 of Table 8.3 (delays 52, 50; 26, 24 s; T = 2 s): g = k(1−a)·z^-(θ/T − shift)/(z − a)."""
    T = 2.0
    theta = np.array([[52, 50], [26, 24]])
    k = np.array([[1.0, -0.6], [0.8, 0.9]])
    a = np.array([[0.9, 0.85], [0.8, 0.88]])
    num = [[[k[i, j] * (1 - a[i, j])] for j in range(2)] for i in range(2)]
    den = [[list(np.polymul([1, -a[i, j]], [1] + [0] * (int(theta[i, j] / T) - shift))) for j in range(2)]
           for i in range(2)]
    return control.ss(control.tf(num, den, T))


def test_delay_factorization_reproduces_thesis_example():
    """Thesis §8.2.2: r = [[25, 12], [24, 11]], τ = (25, 12) samples, with elements of relative degree θ/T − 1."""
    f = delay_factorization(_glass_tube(shift=2))
    assert f.prediction.tolist() == [[25, 12], [24, 11]]
    assert f.delays.tolist() == [25, 12]
    # with zero-order-hold lags (relative degree θ/T + 1) the same delays give 27 and 14
    assert delay_factorization(_glass_tube(shift=0)).delays.tolist() == [27, 14]


def test_delay_factorization_identity(rng):
    G0 = random_stable(rng, 2, 2, 2, feedthrough=False)
    G = add_delays(G0, [3, 1], [0, 2])
    f = delay_factorization(G)
    for z in ZS[1::11]:
        np.testing.assert_allclose(G(z) @ f.inverse(z), f.G_plus(z), atol=1e-8)
    for i in range(2):
        for j in range(2):
            num, den = np.trim_zeros(f.inverse.num[i][j], "f"), np.trim_zeros(f.inverse.den[i][j], "f")
            assert len(num) <= len(den)  # proper


def test_delays_must_be_integer_samples():
    assert delay_samples(52.0, 2.0) == 26
    with pytest.raises(lr.InvalidOptionError, match="integer multiple"):
        delay_samples(51.0, 2.0)
    with pytest.raises(lr.DimensionError):
        delay_factorization(control.ss(np.zeros((1, 1)), np.ones((1, 2)), np.ones((1, 1)), np.zeros((1, 2)), 1.0))


# -- convex FIR Youla-Q ------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def siso_model():
    dt = 0.1
    G = lr.c2d(control.ss(control.tf([1.0], [1.0, 1.0])), dt, "zoh") * lr.c2d(control.ss(control.tf([2.0], [1.0, 2.0])),
                                                                             dt, "zoh")
    return control.ss(G), lr.performance_weight(2.0, 1.0, 1e-2, dt)


def test_fir_gamma_decreases_to_the_rational_optimum(siso_model):
    from lmirobust.design.imc.fir import imc_fir_syn

    G, Wo = siso_model
    for problem, L_close in (("sensitivity", 10), ("mixed", 20)):
        rational = imc_syn(G, Wo, None, problem, method="riccati", check=False,
                           epsilon=1e-7 if problem == "sensitivity" else None)
        gammas = [imc_fir_syn(G, Wo, None, problem, L).gamma_opt for L in (5, 10, L_close)]
        assert all(b <= a * (1 + 1e-6) for a, b in zip(gammas, gammas[1:]))
        # no FIR controller beats the rational optimum (a check on imc_syn), and a modest L is within 1 %
        assert gammas[-1] >= rational.gamma_opt * (1 - 1e-4)
        assert gammas[-1] <= rational.gamma_opt * 1.01


@pytest.mark.parametrize("problem", ["sensitivity", "mixed", "four_block"])
def test_imc_routes_agree_with_a_near_integrator_weight(siso_model, problem):
    # W_o with a pole at z = 0.999: the LMI certificates span 1e-2 … 1e5 (the 4-block problem made clarabel
    # fail in the centred and the bounded re-solve before the fallbacks in lmi/hinf.py)
    G, Wo = siso_model
    res = imc_syn(G, Wo, None, problem, method="lmi", epsilon=1e-4 if problem == "sensitivity" else None)
    assert res.verification.passed and res.verification.crosscheck.agree, res.verification.crosscheck.summary()
    assert lr.spectral_radius(res.controller.A) < 1


def test_fir_step_constraints_hold_in_simulation(siso_model):
    from lmirobust.design.imc.fir import imc_fir_syn

    G, Wo = siso_model
    free = imc_fir_syn(G, Wo, None, "mixed", 10)
    bounded = imc_fir_syn(G, Wo, None, "mixed", 10, overshoot=0.02, u_max=3.0, horizon=200)
    assert bounded.gamma_opt >= free.gamma_opt * (1 - 1e-6)
    sim = imc.simulate_imc(bounded.controller, G, 200, sign=1, reference=[1.0])
    assert np.max(sim["y"]) <= 1.02 + 1e-6
    assert np.max(np.abs(sim["u"])) <= 3.0 + 1e-6
    assert sim["y"][0, -1] == pytest.approx(1.0, abs=1e-4)


# -- NCF-IMC -----------------------------------------------------------------------------------------
def test_ncf_imc_matches_closed_form_and_feedback_design(rng):
    from lmirobust.design.imc.ncf import imc_ncfsyn

    for n, m, p in ((3, 2, 2), (2, 1, 1), (4, 1, 2)):
        G = random_stable(rng, n, m, p, radius=(0.3, 0.9))
        res = imc_ncfsyn(G, method="riccati", factor=1.2)
        assert res.verification.crosscheck.agree                       # LMI optimum = γo (3.55)
        assert res.gamma_opt == pytest.approx(lr.ncf_gamma_opt(G, method="riccati").value, rel=1e-9)
        # the IMC controller's feedback form robustly stabilises with margin ≥ 1/γ
        assert res.extras["margin"] >= 1 / res.gamma * (1 - 1e-9)
        assert lr.ncf_margin(G, res.feedback, sign=+1) == pytest.approx(res.extras["margin"], rel=1e-9)
        assert lr.spectral_radius(res.controller.A) < 1


def test_ncf_imc_with_weights_gives_the_final_controller(rng):
    from lmirobust.design.imc.ncf import imc_ncfsyn

    G = random_stable(rng, 3, 2, 2, radius=(0.3, 0.9))
    W1 = lr.discretize_weight(control.tf([1.0, 0.5], [1.0, 1e-3]), G.dt)
    W1 = control.append(W1, W1)
    res = imc_ncfsyn(G, W1, None, method="lmi", factor=1.1, check=False)
    # Q_m = K (I − G K)⁻¹ for the returned K (positive feedback)
    Qm = imc.imc_from_feedback(res.feedback, G, 1)
    assert _rel(res.controller, Qm) < 1e-8
    with pytest.raises(lr.AssumptionError, match="near-integrators"):
        imc_ncfsyn(G, control.append(*[lr.discretize_weight(control.tf([1.0], [1.0, 0.0]), G.dt,
                                                            allow_integrators=True)] * 2))
    with pytest.raises(lr.InvalidOptionError):
        imc_ncfsyn(G, factor=0.9)


def test_optimal_ncf_imc_attains_gamma_o(rng):
    from lmirobust.design.imc.ncf import imc_ncfsyn

    for n, m, feedthrough in ((3, 2, False), (2, 1, False), (4, 1, False), (3, 2, True), (2, 1, True)):
        G = random_stable(rng, n, m, m, radius=(0.3, 0.9), feedthrough=feedthrough)
        res = imc_ncfsyn(G, method="riccati", factor=1)
        assert res.gamma == pytest.approx(res.gamma_opt)
        assert res.extras["margin"] == pytest.approx(1 / res.gamma_opt, rel=1e-8)
        assert res.verification.passed and res.verification.crosscheck.agree
        assert lr.spectral_radius(res.controller.A) < 1


def test_optimal_ncf_imc_is_the_thesis_realisation_5_73_to_5_76(rng):
    """Q's state-space matrices (not only its transfer function) are (5.73–5.76): states (ζ, x_G),
    with Ω = (Λ + γo²BBᵀQ)⁻¹, N = (I + PCᵀC)⁻¹, Λ = (γo² − 1)I − PQ = U₁Σ₁V₁ᵀ (rank n − r)."""
    from lmirobust.design.imc.ncf import imc_ncfsyn

    G = random_stable(rng, 4, 2, 2, radius=(0.3, 0.9), feedthrough=False)
    res = imc_ncfsyn(G, method="riccati", factor=1)
    Qs = res.extras["q_shaped"]
    A, B, C = (np.asarray(M) for M in (G.A, G.B, G.C))
    f = lr.ncf(G)
    g2 = res.gamma_opt ** 2
    Lam = (g2 - 1) * np.eye(4) - f.P @ f.Q
    Om = np.linalg.inv(Lam + g2 * B @ B.T @ f.Q)
    ANt = A @ np.linalg.inv(np.eye(4) + f.P @ C.T @ C)
    U, sv, Vt = np.linalg.svd(Lam)
    k = int(np.sum(sv > 1e-8 * sv[0]))
    U1, S1V1t = U[:, :k], np.diag(sv[:k]) @ Vt[:k]
    Dq = -g2 * B.T @ f.Q @ Om @ ANt @ f.P @ C.T                                     # (5.76)
    Cq = np.hstack([-g2 * B.T @ f.Q @ Om @ ANt @ U1, Dq @ C])                          # (5.75)
    Bq = np.vstack([S1V1t @ Om @ ANt @ f.P @ C.T, B @ Dq])                             # (5.74)
    Aq = np.block([[S1V1t @ Om @ ANt @ U1, S1V1t @ Om @ ANt @ f.P @ C.T @ C],        # (5.73)
                   [B @ Cq[:, :k], A + B @ Dq @ C]])
    for ours, thesis in zip((Qs.A, Qs.B, Qs.C, Qs.D), (Aq, Bq, Cq, Dq)):
        np.testing.assert_allclose(ours, thesis, atol=1e-9 * max(1.0, np.abs(thesis).max()))
    assert Qs.nstates == 2 * 4 - 1


def test_conjecture_5_4_1_holds(rng):
    """X∞ = diag(X∞11, 0) in the thesis's split, on 20 stable plants (SISO and MIMO, orders 1-6)."""
    from lmirobust.design.imc.ncf import conjecture_5_4_1

    worst = 0.0
    for k in range(20):
        m, p = (1, 1) if k % 3 == 0 else (2, 2) if k % 3 == 1 else (1, 2)
        G = random_stable(rng, int(rng.integers(1, 7)), m, p, radius=(0.2, 0.97))
        out = conjecture_5_4_1(G, factor=float(rng.uniform(1.01, 2.0)))
        assert out["observable_states"] == G.nstates
        worst = max(worst, out["x12"], out["x22"])
    assert worst < 1e-10


# -- 2-DOF IMC ---------------------------------------------------------------------------------------
def _two_dof_case(rng, n=2, size=1):
    dt = 0.1
    G = random_stable(rng, n, size, size, radius=(0.3, 0.9))
    w1 = lr.discretize_weight(control.tf([1.0, 2.0], [1.0, 1e-2]), dt)
    mo = lr.discretize_weight(control.tf([1.0], [0.5, 1.0]), dt)
    return G, control.append(*[w1] * size), control.append(*[mo] * size)


def test_imc_2dof_equals_lsdp_2dof_and_tracks_with_unit_gain(rng):
    from lmirobust.design.imc.two_dof import imc_2dof

    G, W1, Mo = _two_dof_case(rng, n=2, size=1)
    res = imc_2dof(G, W1, Mo, 1.0, method="riccati")           # LMI route as the check
    assert res.verification.passed and res.verification.crosscheck.agree
    assert res.gamma_opt == pytest.approx(lr.lsdp_2dof(G, W1, Mo, 1.0, method="riccati").gamma_opt, rel=1e-5)
    # nominal: exact unit steady-state gain (Type-1 prefilter); with model error the residual is set by
    # how close S(1) = I + G_m Q₂(1) is to 0, i.e. by W1's near-integrator (pole 1e-2 rad/s here)
    perturbed = control.ss(G.A * 0.98, G.B * 1.05, G.C, G.D, G.dt)
    for plant, tol in ((G, 1e-9), (perturbed, 1e-3)):
        sim = imc.simulate_imc(res.controller, G, 4000, Gp=plant, Q1=res.prefilter, sign=1, reference=[1.0])
        assert sim["loop"].stable
        assert sim["y"][0, -1] == pytest.approx(1.0, abs=tol)


def test_imc_2dof_output_weight_is_the_design_on_the_shaped_plant(rng):
    """W2 (Fig. 8.18): the design runs on W2 G W1; Q2,m = W1 Q2 W2, Q1,m = W1 Q1 S W2; unit r → y gain kept."""
    from lmirobust.design.imc.two_dof import imc_2dof

    G, W1, Mo = _two_dof_case(rng, n=3, size=2)
    W2 = np.diag([3.0, 0.2])
    res = imc_2dof(G, W1, Mo, 1.0, method="riccati", W2=W2)
    assert res.verification.passed
    shaped = imc_2dof(control.ss(G.A, G.B, W2 @ G.C, W2 @ G.D, G.dt), W1, Mo, 1.0, method="riccati")
    assert res.gamma_opt == pytest.approx(shaped.gamma_opt, rel=1e-6)
    z = np.exp(1j * np.array([0.01, 0.3, 2.0]) * G.dt)
    W1s, W2s = res.extras["weights"]
    for zk in z:
        q2 = control.evalfr(W1s * res.extras["q2_shaped"] * W2s, zk)
        np.testing.assert_allclose(control.evalfr(res.controller, zk), q2, rtol=1e-8, atol=1e-12)
    sim = imc.simulate_imc(res.controller, G, 3000, Q1=res.prefilter, sign=1, reference=[1.0, -0.5])
    np.testing.assert_allclose(sim["y"][:, -1], [1.0, -0.5], atol=1e-8)
    plain = imc_2dof(G, W1, Mo, 1.0, method="riccati", W2=np.eye(2))
    none = imc_2dof(G, W1, Mo, 1.0, method="riccati")
    assert plain.gamma_opt == pytest.approx(none.gamma_opt, rel=1e-9)


def test_imc_2dof_type2_rejects_ramp_disturbances_and_tracks_ramps(rng):
    """§8.4: W1 with a stable approximation of double integral action, then (5.12) imposed exactly."""
    from lmirobust.design.imc.two_dof import imc_2dof

    dt = 0.1
    G = random_stable(rng, 2, 1, 1, radius=(0.3, 0.9))
    W1 = lr.discretize_weight(control.tf([1.0, 1.0, 0.25], [1.0, 2e-2, 1e-4]), dt)     # (s + 0.5)²/(s + 0.01)²
    Mo = lr.discretize_weight(control.tf([1.0], [0.5, 1.0]), dt)
    type1 = imc_2dof(G, W1, Mo, 1.0, method="riccati")
    type2 = imc_2dof(G, W1, Mo, 1.0, method="riccati", tracking_type=2)
    assert imc.system_type(type2.controller, G, sign=1) == 2
    assert imc.system_type(type2.controller, G, Q1=type2.prefilter) == 2
    assert 0 < type2.extras["model_margin"] <= type1.extras["model_margin"]
    steps = 3000
    ramp = np.arange(steps)[None, :] * 0.01
    perturbed = control.ss(G.A * 0.98, G.B * 1.05, G.C, G.D, G.dt)
    for plant in (G, perturbed):
        args = dict(Gp=plant, Q1=type2.prefilter, sign=1)
        tracking = imc.simulate_imc(type2.controller, G, steps, reference=ramp, **args)
        rejection = imc.simulate_imc(type2.controller, G, steps, disturbance=ramp, **args)
        assert tracking["loop"].stable
        assert abs(tracking["y"][0, -1] - ramp[0, -1]) < 1e-6 and abs(rejection["y"][0, -1]) < 1e-6
    lag = imc.simulate_imc(type1.controller, G, steps, Q1=type1.prefilter, sign=1, reference=ramp)
    assert abs(lag["y"][0, -1] - ramp[0, -1]) > 1e-2                 # Type 1 only: a constant ramp error
    # Type-2 feedback with the Type-1 prefilter: ramp disturbances rejected, steps without the Type-2 overshoot
    mixed = imc_2dof(G, W1, Mo, 1.0, method="riccati", tracking_type=2, prefilter_type=1)
    assert imc.system_type(mixed.controller, G, sign=1) == 2
    args = dict(Gp=perturbed, Q1=mixed.prefilter, sign=1)
    assert abs(imc.simulate_imc(mixed.controller, G, steps, disturbance=ramp, **args)["y"][0, -1]) < 1e-6
    step = imc.simulate_imc(mixed.controller, G, steps, Q1=mixed.prefilter, sign=1, reference=[1.0])
    full = imc.simulate_imc(type2.controller, G, steps, Q1=type2.prefilter, sign=1, reference=[1.0])
    assert step["y"][0, -1] == pytest.approx(1.0, abs=1e-9)
    assert np.max(step["y"]) < np.max(full["y"])                    # a Type-2 reference path must overshoot more
    with pytest.raises(lr.InvalidOptionError, match="prefilter_type"):
        imc_2dof(G, W1, Mo, 1.0, method="riccati", tracking_type=1, prefilter_type=2)
    with pytest.raises(lr.InvalidOptionError):
        imc_2dof(G, W1, Mo, 1.0, method="riccati", tracking_type=3)


def test_imc_2dof_type2_correction_for_a_loop_model_with_output_delays(rng):
    """The loop holds G̃ = D_out G_m: a correction made on G_m leaves a ramp error of slope·τ in each
    delayed output (H'(1) = −diag(τ)); ``internal_model=G̃`` removes it, for a perturbed plant too."""
    from lmirobust.delays import add_delays
    from lmirobust.design.imc.two_dof import imc_2dof

    dt, delays, slope = 0.1, [4, 0], np.array([0.01, -0.004])
    G = random_stable(rng, 3, 2, 2, radius=(0.3, 0.9))
    Gt = add_delays(G, None, delays)
    W1 = lr.discretize_weight(control.tf([1.0, 1.0, 0.25], [1.0, 2e-2, 1e-4]) * np.eye(2), dt)
    Mo = lr.discretize_weight(control.tf([1.0], [0.5, 1.0]) * np.eye(2), dt)
    on_design = imc_2dof(G, W1, Mo, 1.0, method="riccati", tracking_type=2, prefilter_type=1)
    on_loop = imc_2dof(G, W1, Mo, 1.0, method="riccati", tracking_type=2, prefilter_type=1, internal_model=Gt)
    assert on_loop.gamma_opt == on_design.gamma_opt                   # the H∞ design is the same
    assert imc.system_type(on_design.controller, Gt, sign=1) == 1
    assert imc.system_type(on_loop.controller, Gt, sign=1) == 2
    steps = 4000
    ramp = slope[:, None] * np.arange(steps)[None, :]
    plants = (Gt, add_delays(control.ss(G.A * 0.98, G.B * 1.05, G.C, G.D, dt), None, delays))
    for plant in plants:
        fixed = imc.simulate_imc(on_loop.controller, Gt, steps, Gp=plant, Q1=on_loop.prefilter, disturbance=ramp)
        assert fixed["loop"].stable
        np.testing.assert_allclose(fixed["y"][:, -1], 0.0, atol=1e-6)
    stale = imc.simulate_imc(on_design.controller, Gt, steps, Q1=on_design.prefilter, disturbance=ramp)
    np.testing.assert_allclose(stale["y"][:, -1], slope * delays, rtol=1e-4, atol=1e-7)
    # the correction depends on G̃(1) and G̃'(1) only: the same in any state coordinates of G̃ (condition ~1e4)
    T = np.linalg.qr(rng.normal(size=(Gt.nstates,) * 2))[0] @ np.diag(np.logspace(-2, 2, Gt.nstates))
    Ti = np.linalg.inv(T)
    moved = control.ss(Ti @ Gt.A @ T, Ti @ Gt.B, Gt.C @ T, Gt.D, dt)
    again = imc_2dof(G, W1, Mo, 1.0, method="riccati", tracking_type=2, prefilter_type=1, internal_model=moved)
    points = np.exp(1j * np.array([1e-3, 0.1, 1.0, 3.0]))
    np.testing.assert_allclose(again.controller(points), on_loop.controller(points), rtol=1e-7, atol=1e-9)
    with pytest.raises(lr.AssumptionError, match="steady-state gain"):
        imc_2dof(G, W1, Mo, 1.0, method="riccati", tracking_type=2, internal_model=2.0 * Gt)
    with pytest.raises(lr.DimensionError, match="internal_model"):
        imc_2dof(G, W1, Mo, 1.0, method="riccati", tracking_type=2, internal_model=Gt[:, 0])


def test_conjecture_5_5_1_holds(rng):
    from lmirobust.design.imc.two_dof import conjecture_5_5_1

    worst = 0.0
    for k in range(6):
        G, W1, Mo = _two_dof_case(rng, n=int(rng.integers(1, 4)), size=1 + k % 2)
        out = conjecture_5_5_1(G, W1, Mo, rho=float(rng.uniform(0.5, 2.0)))
        assert out["hidden_states"] == out["shaped_order"]
        worst = max(worst, out["x12"], out["x22"])
    assert worst < 1e-10


# -- LQ implicit model following (baseline) ---------------------------------------------------------
def test_lq_imf_equals_dlqr_and_follows_the_implicit_model(rng):
    from lmirobust.design.imc.lqimf import lq_imf

    G = random_stable(rng, 4, 2, 2, feedthrough=False, radius=(0.3, 0.9))
    Ar, R = np.diag([0.8, 0.7]), 1e-8 * np.eye(2)
    res = lq_imf(G, Ar, R=R)
    assert res.verification.crosscheck.agree                       # DARE and LMI LQ gains
    A, B, C = (np.asarray(M) for M in (G.A, G.B, G.C))
    ex, eu = C @ A - Ar @ C, C @ B
    K, _, _ = control.dlqr(A, B, ex.T @ ex, eu.T @ eu + R, ex.T @ eu)   # (5.32)-(5.35) by python-control
    np.testing.assert_allclose(res.extras["F"], -K, atol=1e-8)
    poles = np.linalg.eigvals(A + B @ res.extras["F"])
    for target in (0.8, 0.7):                                    # cheap control: A_r's poles appear
        assert np.min(np.abs(poles - target)) < 1e-3
    sim = imc.simulate_imc(res.controller, G, 300, sign=-1, reference=[1.0, -1.0])
    np.testing.assert_allclose(sim["y"][:, -1], [1.0, -1.0], atol=1e-8)    # static decoupler (5.37)
    filtered = lq_imf(G, Ar, filter_time_constant=0.5)
    assert imc.system_type(filtered.controller, G, sign=-1) >= 1
    with pytest.raises(lr.AssumptionError, match="D_m = 0"):
        lq_imf(random_stable(rng, 2, 2, 2), Ar)

"""H∞ / H2 synthesis: both routes against each other, SLICOT SB10DD, python-control LQG, hard plants, bad input."""

import control
import numpy as np
import pytest

import lmirobust as lr
from conftest import random_stable, resonant_lag_plant


def random_plant(rng, n, nw=2, nu=1, nz=2, ny=1, d22=False):
    A = rng.standard_normal((n, n))
    A *= rng.uniform(0.5, 1.3) / np.max(np.abs(np.linalg.eigvals(A)))
    D = rng.standard_normal((nz + ny, nw + nu))
    if not d22:
        D[nz:, nw:] = 0
    return control.ss(A, rng.standard_normal((n, nw + nu)), rng.standard_normal((nz + ny, n)), D, 1.0)


PLANTS = [random_plant(np.random.default_rng(seed), 2 + seed % 6, d22=bool(seed % 2)) for seed in range(12)]


@pytest.mark.parametrize("index", range(len(PLANTS)))
def test_hinf_routes_agree(index):
    P = PLANTS[index]
    res = lr.hinf_syn(P, 1, 1)                       # LMI, cross-checked against the Riccati route
    cc = res.verification.crosscheck
    assert res.verification.passed and cc.rel_gap <= 1e-4, cc.summary()
    assert lr.hinf_norm(res.closed_loop).value <= res.gamma * (1 + 1e-8)


def test_riccati_gamma_equals_bisection_over_slycot_sb10dd():
    slycot = pytest.importorskip("slycot")
    for P in PLANTS[:6:2]:                           # D22 = 0 plants
        n, m, p = P.nstates, P.ninputs, P.noutputs

        def feasible(g):
            try:
                out = slycot.sb10dd(n, m, p, 1, 1, g, P.A, P.B, P.C, P.D)
            except Exception:
                return False
            K = control.ss(*out[1:5], 1.0)
            closed = lr.lft(P, K, 1, 1)              # accept only a stable closed loop with norm <= γ
            return lr.spectral_radius(closed.A) < 1 and lr.hinf_norm(closed).value <= g * (1 + 1e-8)
        lo, hi = 1e-3, 1e4
        while hi / lo - 1 > 1e-8:
            mid = np.sqrt(lo * hi)
            lo, hi = (lo, mid) if feasible(mid) else (mid, hi)
        ours = lr.hinf_syn(P, 1, 1, method="riccati", rtol=1e-8).gamma
        assert ours == pytest.approx(hi, rel=1e-6)


def test_central_controller_equals_sb10dd_at_fixed_gamma():
    slycot = pytest.importorskip("slycot")
    P = PLANTS[0]
    g = 1.2 * lr.hinf_syn(P, 1, 1, method="riccati").gamma
    out = slycot.sb10dd(P.nstates, P.ninputs, P.noutputs, 1, 1, g, P.A, P.B, P.C, P.D)
    theirs = lr.hinf_norm(lr.lft(P, control.ss(*out[1:5], 1.0), 1, 1)).value
    ours = lr.hinf_syn(P, 1, 1, method="riccati", gamma=g)
    assert lr.hinf_norm(ours.closed_loop).value == pytest.approx(theirs, rel=1e-7)


def test_gamma_below_optimum_is_infeasible_with_the_optimum_in_the_message():
    P = PLANTS[2]
    opt = lr.hinf_syn(P, 1, 1, method="riccati").gamma
    with pytest.raises(lr.InfeasibleError, match="below the optimum.*smallest achievable") as err:
        lr.hinf_syn(P, 1, 1, method="riccati", gamma=0.9 * opt)
    assert err.value.gamma == pytest.approx(0.9 * opt)


@pytest.mark.parametrize("index", [1, 3, 4])
def test_h2_routes_agree(index):
    res = lr.h2_syn(PLANTS[index], 1, 1)
    assert res.verification.crosscheck.rel_gap <= 1e-6
    assert lr.h2_norm(res.closed_loop).value <= res.gamma * (1 + 1e-6)


def test_lqg_equals_python_control_gains():
    rng = np.random.default_rng(3)
    G = control.ss(rng.standard_normal((3, 3)) * 0.5, rng.standard_normal((3, 1)), rng.standard_normal((1, 3)), 0, 0.1)
    Q, R, W, V = np.eye(3), 0.5 * np.eye(1), 0.1 * np.eye(3), 0.01 * np.eye(1)
    res = lr.lqg(G, Q, R, W, V)
    K, _, _ = control.dlqr(G.A, G.B, Q, R)
    L, _, _ = control.dlqe(G.A, np.eye(3), G.C, W, V)
    assert np.allclose(res.certificates["K_lqr"], K, rtol=1e-8)
    assert np.allclose(res.certificates["L_kalman"], L, rtol=1e-8)
    assert res.verification.crosscheck.rel_gap <= 1e-6


@pytest.mark.parametrize("index", [0, 5, 7])
def test_state_feedback_routes_agree(index):
    P = PLANTS[index]
    Psf = control.ss(P.A, P.B, P.C[:2], P.D[:2], 1.0)
    res = lr.hinf_state_feedback(Psf, 1)
    assert res.verification.passed and res.verification.crosscheck.rel_gap <= 1e-4
    assert res.controller.nstates == 0


@pytest.mark.parametrize("A", [1e-2, 1e-4, 1e-6])
def test_mixed_sensitivity_with_near_integrator_weight(A):
    # W1 = (s/2 + 1)/(s + A) puts a pole within A·T of z = 1 (Skogestad: A = 1e-4; the thesis: 1e-6).
    G = resonant_lag_plant(0.1)
    W1 = lr.performance_weight(2.0, 1.0, A, 0.1)
    res = lr.mixsyn(G, W1, 0.1)
    assert res.verification.passed and res.verification.crosscheck.rel_gap <= 1e-4
    loop = lr.feedback_loop(G, res.controller, sign=-1)
    assert loop.stable
    assert abs(control.dcgain(loop.S)) < 10 * A     # integral-like action demanded by the weight


def test_mixsyn_reproduces_the_published_mit_example_by_both_routes():
    """The MIT OpenCourseWare 16.323 example in RobustAndOptimalControl.jl's tests (examples/
    hinf_example_MIT_discrete.jl): G = 200/(0.025s³ + 1.0025s² + 10.1s + 1), W_S = (s/1.5 + 10)/(s + 1e-3),
    W_U = 0.1, all by the bilinear transform at T = 5 ms (which keeps the H∞ norm), published γ =
    0.923430124918 with tolerance 1e-3.  W_S's pole lands at z = 1 − 5e-6; the LMI route used to stop
    4.3e-4 above the Riccati optimum and fail its cross-check."""
    def bilinear(sys):
        return control.sample_system(control.ss(sys), 0.005, method="bilinear")
    G = bilinear(control.tf([200], [0.025, 1.0025, 10.1, 1]))
    WS = bilinear(control.tf([1 / 1.5, 10], [1, 1e-3]))
    for method in ("lmi", "riccati"):
        res = lr.mixsyn(G, WS, 0.1, method=method, check="full")
        assert res.verification.passed and res.verification.crosscheck.rel_gap <= 1e-4, res.verification.summary()
        assert res.gamma == pytest.approx(0.923430124918, abs=1e-3)
        assert lr.hinf_norm(res.closed_loop).value <= res.gamma * (1 + 1e-8)


def test_mixsyn_plant_layout():
    G = resonant_lag_plant(0.1)
    P = lr.mixsyn_plant(G, 2.0, 0.5, 3.0)
    K = control.ss([], [], [], [[0.3]], 0.1)
    closed = lr.lft(P, K)
    loop = lr.feedback_loop(G, K, sign=-1)
    for theta in (0.05, 0.7):
        z = np.exp(1j * theta)
        S = loop.S(z)
        expected = np.array([2.0 * S, 0.5 * 0.3 * S, 3.0 * (1 - S)])
        assert np.allclose(np.ravel(closed(z)), expected)


def test_one_block_problem_with_zero_optimum():
    # nz = nu = 1 and ny = nw = 1 with D12, D21 invertible: the optimal γ is 0. The routes must still agree
    # (absolute floor 1e-6·gamma_scale) and the Riccati controller must verify.
    P, ny, nu = _mimo_plant(2, 1, 1, 1, 0, 0.0, 0.5, False)
    P = control.ss(P.A, P.B, P.C[[0, 2]], P.D[[0, 2]], 1.0)
    res = lr.hinf_syn(P, 1, 1, method="riccati")
    assert res.verification.passed and res.gamma < 1e-6 * lr.GeneralizedPlant(P, 1, 1).gamma_scale()


def test_bad_inputs():
    P = PLANTS[0]
    with pytest.raises(lr.TimebaseError):
        lr.hinf_syn(control.ss(P.A, P.B, P.C, P.D), 1, 1)
    with pytest.raises(lr.DimensionError, match="nmeas=3"):
        lr.hinf_syn(P, 3, 1)
    D = P.D.copy()
    D[:2, 2] = 0
    with pytest.raises(lr.AssumptionError, match="D12 does not have full column rank"):
        lr.hinf_syn(control.ss(P.A, P.B, P.C, D, 1.0), 1, 1)
    with pytest.raises(lr.AssumptionError, match="D21 does not have full row rank"):
        D = P.D.copy(); D[2, :2] = 0
        lr.hinf_syn(control.ss(P.A, P.B, P.C, D, 1.0), 1, 1)
    unstab = control.ss(np.diag([1.5, 0.5]), [[0, 0, 0], [1, 1, 1]], [[1, 1], [1, 1], [0, 1]], np.eye(3), 1.0)
    with pytest.raises(lr.AssumptionError, match="not stabilisable"):
        lr.hinf_syn(unstab, 1, 1)
    undet = control.ss(np.diag([1.5, 0.5]), np.ones((2, 3)), [[1, 1], [1, 1], [0, 1]], np.eye(3), 1.0)
    with pytest.raises(lr.AssumptionError, match="not detectable"):
        lr.hinf_syn(undet, 1, 1)
    with pytest.raises(lr.InvalidOptionError):
        lr.hinf_syn(P, 1, 1, method="bogus")


# --- property test: the two routes on hypothesis-generated MIMO plants -------------------------------------

from hypothesis import HealthCheck, assume, given, note, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402


def _mimo_plant(seed, n, nw, nu, extra_z, ny_frac, radius, d22):
    """A random plant; at least a 2-block problem (a 1-block one with invertible D12, D21 has γ_opt = 0)."""
    rng = np.random.default_rng(seed)
    nz, ny = nu + extra_z, max(1, int(round(ny_frac * nw)))
    if nz == nu and ny == nw:
        nz += 1
    A = rng.standard_normal((n, n))
    A *= radius / np.max(np.abs(np.linalg.eigvals(A)))
    D = rng.standard_normal((nz + ny, nw + nu))
    if not d22:
        D[nz:, nw:] = 0
    return control.ss(A, rng.standard_normal((n, nw + nu)), rng.standard_normal((nz + ny, n)), D, 1.0), ny, nu


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 2**31), st.integers(1, 10), st.integers(1, 3), st.integers(1, 2), st.integers(0, 2),
       st.floats(0.0, 1.0), st.floats(0.3, 1.3), st.booleans())
def test_hinf_routes_agree_on_random_mimo_plants(seed, n, nw, nu, extra_z, ny_frac, radius, d22):
    P, ny, nu = _mimo_plant(seed, n, nw, nu, extra_z, ny_frac, radius, d22)
    note(f"plant: {P.nstates} states, ny={ny}, nu={nu}, {P.noutputs} outputs, {P.ninputs} inputs")
    try:
        res = lr.hinf_syn(P, ny, nu)
    except lr.AssumptionError:
        assume(False)
    cc = res.verification.crosscheck
    assert res.verification.passed and cc.rel_gap <= 1e-4, cc.summary()


# --- published example: SLICOT SB10DD documentation (examples/SB10DD.dat / .res) --------------------------

SB10DD_A = [[-0.7, 0.0, 0.3, 0.0, -0.5, -0.1], [-0.6, 0.2, -0.4, -0.3, 0.0, 0.0], [-0.5, 0.7, -0.1, 0.0, 0.0, -0.8],
            [-0.7, 0.0, 0.0, -0.5, -1.0, 0.0], [0.0, 0.3, 0.6, -0.9, 0.1, -0.4], [0.5, -0.8, 0.0, 0.0, 0.2, -0.9]]
SB10DD_B = [[-1.0, -2.0, -2.0, 1.0, 0.0], [1.0, 0.0, 1.0, -2.0, 1.0], [-3.0, -4.0, 0.0, 2.0, -2.0],
            [1.0, -2.0, 1.0, 0.0, -1.0], [0.0, 1.0, -2.0, 0.0, 3.0], [1.0, 0.0, 3.0, -1.0, -2.0]]
SB10DD_C = [[1.0, -1.0, 2.0, -2.0, 0.0, -3.0], [-3.0, 0.0, 1.0, -1.0, 1.0, 0.0], [0.0, 2.0, 0.0, -4.0, 0.0, -2.0],
            [1.0, -3.0, 0.0, 0.0, 3.0, 1.0], [0.0, 1.0, -2.0, 1.0, 0.0, -2.0]]
SB10DD_D = [[1.0, -1.0, -2.0, 0.0, 0.0], [0.0, 1.0, 0.0, 1.0, 0.0], [2.0, -1.0, -3.0, 0.0, 1.0],
            [0.0, 1.0, 0.0, 1.0, -1.0], [0.0, 0.0, 1.0, 2.0, 1.0]]
SB10DD_AK = [[-18.0030, 52.0376, 26.0831, -0.4271, -40.9022, 18.0857],
             [18.8203, -57.6244, -29.0938, 0.5870, 45.3309, -19.8644],
             [-26.5994, 77.9693, 39.0368, -1.4020, -60.1129, 26.6910],
             [-21.4163, 62.1719, 30.7507, -0.9201, -48.6221, 21.8351],
             [-0.8911, 4.2787, 2.3286, -0.2424, -3.0376, 1.2169],
             [-5.3286, 16.1955, 8.4824, -0.2489, -12.2348, 5.1590]]
SB10DD_BK = [[16.9788, 14.1648], [-18.9215, -15.6726], [25.2046, 21.2848], [20.1122, 16.8322], [1.4104, 1.2040],
             [5.3181, 4.5149]]
SB10DD_CK = [[-9.1941, 27.5165, 13.7364, -0.3639, -21.5983, 9.6025],
             [3.6490, -10.6194, -5.2772, 0.2432, 8.1108, -3.6293]]
SB10DD_DK = [[9.0317, 7.5348], [-3.4006, -2.8219]]


def test_central_controller_reproduces_the_published_sb10dd_example():
    P = control.ss(SB10DD_A, SB10DD_B, SB10DD_C, SB10DD_D, 1.0)
    ours = lr.hinf_syn(P, 2, 2, method="riccati", gamma=111.294)
    published = control.ss(SB10DD_AK, SB10DD_BK, SB10DD_CK, SB10DD_DK, 1.0)
    for theta in (0.0, 0.3, 1.0, 2.0, np.pi):
        z = np.exp(1j * theta)
        assert np.allclose(ours.controller(z), published(z), rtol=2e-3, atol=2e-3)   # printed to 4 decimals
    assert ours.verification.passed
    assert lr.hinf_norm(ours.closed_loop).value <= 111.294


@pytest.mark.parametrize("index", [0, 5, 9])
def test_h2_state_feedback_is_the_lqr_gain(index):
    P = PLANTS[index]
    Psf = control.ss(P.A, P.B, P.C[:2], P.D[:2], 1.0)
    res = lr.h2_state_feedback(Psf, 1)
    assert res.verification.passed and res.verification.crosscheck.rel_gap <= 1e-6
    C1, D12 = np.asarray(Psf.C), np.asarray(Psf.D)[:, 2:]
    K, _, _ = control.dlqr(Psf.A, Psf.B[:, 2:], C1.T @ C1, D12.T @ D12, C1.T @ D12)
    ric = res.verification.crosscheck.closed_form
    assert np.allclose(ric.controller.D, -K, rtol=1e-8, atol=1e-10)         # the LQR gain, exactly
    assert np.allclose(res.controller.D, -K, atol=1e-4)                     # the LMI's: the cost is flat there


def test_riccati_route_on_disturbance_feedforward_plants():
    """Plants whose measurement carries no plant state (IMC model matching, near-integrating weight):
    the two-Riccati iteration used to stop far above the optimum (measured up to 10³×); the
    disturbance-feedforward fallback gives the LMI optimum."""
    
    from lmirobust.design.imc.syn import imc_plant

    rng = np.random.default_rng(7)
    routes = []
    for _ in range(2):
        G = random_stable(rng, 3, 2, 2, feedthrough=False)
        Wo = lr.performance_weight(2.0, 1.0, 1e-4, 0.1)
        P, nmeas, ncon = imc_plant(G, Wo, None, "mixed")
        res = lr.hinf_syn(P, nmeas, ncon, method="riccati", check="full")
        assert res.verification.crosscheck.agree, res.verification.crosscheck.summary()
        routes.append(res.certificates.get("route"))
    assert "disturbance feedforward" in routes      # the fallback was needed (and it is exact)


@pytest.mark.parametrize("seed", range(5))
def test_parrott_completion_attains_the_least_norm_bound(seed):
    # the LMI route's controller step: ‖F0 + F1ΘF2‖ minimised in closed form; the bound α is the
    # least norm (checked against an SDP for min σ̄), and the central completion is below 1 when α < 1
    import cvxpy as cp
    from lmirobust.lmi.hinf import _controller_parrott

    rng = np.random.default_rng(seed)
    F0, F1, F2 = rng.standard_normal((7, 6)), rng.standard_normal((7, 3)), rng.standard_normal((2, 6))
    Theta = cp.Variable((3, 2))
    least = cp.Problem(cp.Minimize(cp.sigma_max(F0 + F1 @ Theta @ F2))).solve(solver="CLARABEL")
    _, alpha = _controller_parrott(F0, F1, F2)
    assert alpha == pytest.approx(least, rel=1e-6)
    scale = 1.0 / (alpha * 1.01)
    Theta_c, alpha_c = _controller_parrott(scale * F0, scale * F1, F2)
    assert alpha_c < 1
    assert alpha_c <= np.linalg.norm(scale * (F0 + F1 @ Theta_c @ F2), 2) < 1


@pytest.mark.parametrize("other_binds", [False, True])
def test_gamma_iteration_regula_falsi_on_the_coupling_margin(other_binds):
    # a synthetic level test: coupling margin m(γ) = 1 − (γ_c/γ)^3 crossing 0 at γ_c = 7.3; when another
    # condition binds first (γ_o = 7.5 > γ_c) the margin's root is not the optimum and bisection must resume
    from lmirobust.riccati.hinf import Rejection, gamma_iteration

    gamma_c, gamma_o = 7.3, 7.5 if other_binds else 7.3

    def margin(g):
        return 1.0 - (gamma_c / g) ** 3

    def accept(g):
        if g < gamma_c:
            return None, Rejection("coupling", margin(g))
        if g < gamma_o:
            return None, "another condition"
        return g, None

    plain = gamma_iteration(accept, 0.5, rtol=1e-8)
    fast = gamma_iteration(accept, 0.5, rtol=1e-8, indicator=margin)
    for it in (plain, fast):
        assert it.gamma == pytest.approx(gamma_o, rel=1e-8) and it.lower <= gamma_o <= it.gamma
    assert len(fast.history) <= len(plain.history) + 12
    if not other_binds:
        assert len(fast.history) < len(plain.history) - 10

"""Normalized coprime factors and the optimal NCF margin (thesis 3.28–3.35, 3.55), by both routes."""

import warnings

import control
import numpy as np
import pytest

import lmirobust as lr
from conftest import random_stable, resonant_lag_plant


def _plants():
    rng = np.random.default_rng(33)
    plants = [resonant_lag_plant(0.1), control.ss(control.tf([1], [1, -1.5], 0.1))]
    for k in range(20):
        n, m, p = int(rng.integers(1, 7)), int(rng.integers(1, 3)), int(rng.integers(1, 3))
        radius = (0.3, 0.95) if k % 3 == 0 else (1.02, 1.4)      # stable and unstable
        plants.append(random_stable(rng, n, m, p, radius=radius, feedthrough=bool(k % 2)))
    return plants


PLANTS = _plants()


@pytest.mark.parametrize("index", range(len(PLANTS)))
def test_gamma_opt_closed_form_equals_lmi(index):
    G = PLANTS[index]
    # 1e-5 asked; measured worst 9.8e-6 (plant 18; 2.2e-5 without the refining third minimisation
    # under a loose bound on R, S that ncf_gamma_opt asks for).
    cc = lr.crosscheck(lr.ncf_gamma_opt, G, rtol=1e-5)
    assert cc.agree, cc.summary()
    cert = cc.closed_form.certificate
    assert cert["gamma_from_hankel"] == pytest.approx(cc.gamma_closed_form, rel=1e-10)   # (3.55) two ways
    K = cc.lmi.certificate["controller"]
    assert lr.ncf_margin(G, K, sign=+1) == pytest.approx(1 / cc.gamma_closed_form, rel=1e-4)


@pytest.mark.parametrize("index", [0, 1, 3, 7, 12])
def test_factors_are_normalized_and_coprime(index):
    G = PLANTS[index]
    f = lr.ncf(G)
    assert f.normalization_error() < 1e-9
    assert lr.spectral_radius(f.N.A) < 1 and lr.spectral_radius(f.N_right.A) < 1
    for t in (0.1, 1.0, 2.5):
        z = np.exp(1j * t)
        Gz = np.atleast_2d(G(z))
        assert np.allclose(np.linalg.solve(np.atleast_2d(f.M(z)), np.atleast_2d(f.N(z))), Gz, atol=1e-8)
        assert np.allclose(np.atleast_2d(f.N_right(z)) @ np.linalg.inv(np.atleast_2d(f.M_right(z))), Gz, atol=1e-8)


def _margin_on_grid(G, K_plus, n=20001):
    """SISO ``b(G, K) = min_θ |1 − G K_+| / sqrt((1 + |G|²)(1 + |K_+|²))`` on a fine grid (Vinnicombe 2001)."""
    z = np.exp(1j * np.linspace(0, np.pi, n))
    g, k = G(z).ravel(), K_plus(z).ravel()
    return float(np.min(np.abs(1 - g * k) / np.sqrt((1 + abs(g) ** 2) * (1 + abs(k) ** 2))))


def test_margin_sign_convention_as_matlab():
    # MATLAB's ncfmargin(P, C, sign): sign = −1 (default) is negative feedback u = −K y
    G = control.ss(control.tf([1], [1, -0.5], 0.1))
    K = control.tf([0.3, 0.1], [1, -0.2], 0.1)
    negative = lr.ncf_margin(G, K)
    assert negative == pytest.approx(_margin_on_grid(G, -K), rel=1e-6)
    assert lr.ncf_margin(G, -K, sign=+1) == pytest.approx(negative, rel=1e-12)
    assert lr.ncf_margin(K, G) == pytest.approx(negative, rel=1e-8)       # b(G, K) = b(K, G)
    with pytest.raises(lr.InvalidOptionError, match="sign"):
        lr.ncf_margin(G, K, sign=0)


def test_margin_is_zero_for_a_destabilising_controller():
    G = control.ss(control.tf([1], [1, -0.5], 0.1))          # closed-loop pole 0.5 + k for u = k y
    static = lambda k: control.ss([], [], [], [[k]], 0.1)   # noqa: E731
    with pytest.warns(lr.LmiRobustWarning, match=r"with sign=\+1 .*the loop is stable"):
        assert lr.ncf_margin(G, static(-1.0)) == 0.0         # u = y: pole 1.5; with sign=+1 pole −0.5
    assert lr.ncf_margin(G, static(-1.0), sign=+1) == pytest.approx(_margin_on_grid(G, static(-1.0)), rel=1e-6)
    with warnings.catch_warnings():
        warnings.simplefilter("error")                       # unstable both ways: 0 and no warning
        assert lr.ncf_margin(G, static(3.0)) == 0.0 and lr.ncf_margin(G, static(3.0), sign=+1) == 0.0


def test_margin_messages_name_g_and_k():
    G = control.ss(control.tf([1], [1, -0.5], 0.1))
    with pytest.raises(lr.DimensionError, match="K is 1x2 but G is 1x1"):
        lr.ncf_margin(G, control.ss([[0.1]], [[1, 1]], [[1]], [[0, 0]], 0.1))
    with pytest.raises(lr.TimebaseError, match="G"):
        lr.ncf_margin(G, control.tf(1, 1, 0.2))


def test_bad_inputs():
    with pytest.raises(lr.TimebaseError):
        lr.ncf(control.tf([1], [1, 1]))
    undetectable = control.ss(np.diag([1.5, 0.5]), [[1.0], [1.0]], [[0.0, 1.0]], [[0.0]], 0.1)
    with pytest.raises(lr.AssumptionError, match="detectable"):
        lr.ncf(undetectable)
    with pytest.raises(lr.InvalidOptionError):
        lr.ncf_gamma_opt(PLANTS[0], method="pencil")


# --- loop-shaping design procedure ---------------------------------------------------------------------

s = control.tf("s")


@pytest.mark.parametrize("method", ["riccati", "lmi"])
def test_ncfsyn_on_the_ifac_plant(method):
    G = resonant_lag_plant(0.1)
    W1 = lr.discretize_weight(2 * (s + 1) / (s + 1e-3), 0.1)                 # thesis-style PI-like precompensator
    res = lr.ncfsyn(G, W1, method=method, factor=1.1)
    assert res.verification.passed
    assert res.gamma == pytest.approx(1.1 * res.gamma_opt) and res.margin == pytest.approx(1 / res.gamma)
    assert res.achieved_margin >= res.margin * (1 - 1e-8)        # b(Gs, K∞) ≥ 1/γ, recomputed independently
    loop = lr.feedback_loop(G, res.controller, sign=+1)
    assert loop.stable
    inner = lr.feedback_loop(control.ss(G * lr.discretize_weight(W1, 0.1)), res.kinf, sign=+1)
    assert np.allclose(inner.GS(1.0) * res.reference_gain[0, 0], 1.0, atol=1e-9)   # (3.84–3.85): unit DC gain


def test_ncfsyn_reports_the_margin_of_the_loop_that_runs():
    """``plant_margin`` is b(G, W1K∞W2), not the shaped plant's b(G_s, K∞): equal without weights (two
    different NCF plants computed), different with them, and printed beside it."""
    G = resonant_lag_plant(0.1)
    plain = lr.ncfsyn(G, method="riccati", factor=1.1)
    assert plain.plant_margin == pytest.approx(plain.achieved_margin, rel=1e-8)
    W1 = lr.discretize_weight(2 * (s + 1) / (s + 1e-3), 0.1)
    shaped = lr.ncfsyn(G, W1, method="riccati", factor=1.1)
    assert shaped.plant_margin == pytest.approx(lr.ncf_margin(G, shaped.controller, sign=+1), rel=1e-12)
    assert abs(shaped.plant_margin - shaped.achieved_margin) > 1e-3
    assert f"b(G, K) = {shaped.plant_margin:.6g}" in str(shaped) and "b(G_s, K∞)" in str(shaped)


def test_ncfsyn_with_integral_action_in_w1():
    # the thesis's PI form (4.46), W1 = 3.33 + a/s (a is garbled in the OCR; a = 1 here)
    G = resonant_lag_plant(0.1)
    res = lr.ncfsyn(G, W1=lr.c2d(3.33 + 1 / s, 0.1, method="bilinear"), method="riccati")
    loop = lr.feedback_loop(G, res.controller, sign=+1)
    assert res.verification.passed and loop.stable
    assert abs(loop.S(1.0)) < 1e-8                         # integral action: no steady-state error
    assert np.isfinite(res.reference_gain).all()


def test_ncfsyn_bad_inputs():
    G = resonant_lag_plant(0.1)
    with pytest.raises(lr.InvalidOptionError, match="below the optimum"):
        lr.ncfsyn(G, factor=0.9)
    wide = control.ss(np.eye(2) * 0.5, np.eye(2), np.ones((1, 2)), np.zeros((1, 2)), 0.1)
    with pytest.raises(lr.DimensionError, match="W1 is 3x3 but must be 2x2"):
        lr.ncfsyn(wide, W1=np.eye(3))
    scalar, matrix = lr.ncfsyn(wide, W1=2.0, method="riccati"), lr.ncfsyn(wide, W1=2.0 * np.eye(2), method="riccati")
    assert scalar.gamma == pytest.approx(matrix.gamma, rel=1e-9)           # a scalar weight means w·I
    with pytest.raises(lr.AssumptionError, match="minimum phase"):
        lr.ncfsyn(G, W1=lr.c2d((1 - s) / (s + 1), 0.1, method="bilinear"))
    with pytest.raises(lr.AssumptionError, match="not stable"):
        lr.ncfsyn(G, W1=control.tf([1], [1, -1.2], 0.1))


# --- 2-DOF loop shaping (thesis §3.4) -------------------------------------------------------------------

def test_lsdp_2dof_routes_agree_and_follow_the_model():
    G = resonant_lag_plant(0.1)
    W1 = lr.c2d(3.33 + 1 / s, 0.1, method="bilinear")
    Mo = 1 / (0.5 * s + 1) ** 2
    ric = lr.lsdp_2dof(G, W1, Mo, rho=1.0, method="riccati")
    lmi = lr.lsdp_2dof(G, W1, Mo, rho=1.0)
    assert lmi.verification.crosscheck.rel_gap <= 1e-4
    for res in (ric, lmi):
        assert res.verification.passed
        assert res.model_error <= res.gamma / 1.0**2 * (1 + 1e-8)       # the e-channel bound of (3.87)
        assert lr.feedback_loop(G, res.feedback, sign=+1).stable
        # the implementable controller [r; y] → u around G: plant [r; u] → [y; r; y]
        P = control.ss(G.A, np.hstack([np.zeros((G.nstates, 1)), G.B]), np.vstack([G.C, np.zeros((1, G.nstates)),
                       G.C]), np.array([[0.0, G.D[0, 0]], [1.0, 0.0], [0.0, G.D[0, 0]]]), G.dt)
        Try = lr.lft(P, res.controller, nmeas=2, ncon=1)
        assert lr.spectral_radius(Try.A) < 1
        assert np.allclose(np.real(Try(1.0)), 1.0, atol=1e-9)           # unit steady-state gain, Mo(1) = 1
    assert ric.gamma > ric.certificates["parrott_bound"]


def test_lsdp_2dof_rejects_gamma_below_condition_1i():
    G = resonant_lag_plant(0.1)
    res = lr.lsdp_2dof(G, lr.c2d(3.33 + 1 / s, 0.1, method="bilinear"), 1 / (0.5 * s + 1), method="riccati")
    with pytest.raises(lr.InfeasibleError, match="condition 1\\(i\\)"):
        lr.lsdp_2dof(G, lr.c2d(3.33 + 1 / s, 0.1, method="bilinear"), 1 / (0.5 * s + 1), method="riccati",
                     gamma=0.99 * res.certificates["parrott_bound"])


def test_optimal_controller_achieves_gamma_o_with_order_n_minus_r(rng):
    """Thesis 3.73–3.81: at γ = γo the central controller drops r modes (r = multiplicity of λmax(PQ))
    and the reduced-order controller attains b(G, K) = 1/γo; checked on stable, unstable, SISO, MIMO plants."""
    cases = []
    for k in range(10):
        n, m = int(rng.integers(2, 6)), 1 + k % 2
        A = rng.standard_normal((n, n))
        A *= rng.uniform(0.5, 1.4) / np.max(np.abs(np.linalg.eigvals(A)))
        cases.append((control.ss(A, rng.standard_normal((n, m)), rng.standard_normal((m, n)), np.zeros((m, m)), 0.1),
                      1))
    g = control.ss(control.tf([0.2, 0.1], [1.0, -1.3, 0.4], 0.1))
    cases.append((control.append(g, g), 2))               # two identical channels: λmax(PQ) is double
    cases.append((resonant_lag_plant(0.1), 1))
    # D ≠ 0 (beyond the thesis): the plant is rotated to a strictly proper one with the same margins
    for k in range(4):
        n, m = 3 + k % 2, 1 + k % 2
        A = rng.standard_normal((n, n))
        A *= rng.uniform(0.5, 1.4) / np.max(np.abs(np.linalg.eigvals(A)))
        cases.append((control.ss(A, rng.standard_normal((n, m)), rng.standard_normal((m, n)),
                                 rng.standard_normal((m, m)), 0.1), 1))
    G = resonant_lag_plant(0.1)
    cases.append((control.ss(G.A, G.B, G.C, np.array([[0.3]]), G.dt), 1))
    for G, r in cases:
        res = lr.ncfsyn(G, factor=1, method="riccati")
        assert res.kinf.nstates == G.nstates - r
        assert res.certificates["modes_removed"] == r
        assert lr.ncf_margin(G, res.kinf, sign=+1) == pytest.approx(1 / res.gamma_opt, rel=1e-8)
        assert res.verification.passed and res.verification.crosscheck.agree


def test_margin_is_invariant_under_state_coordinates(rng):
    G = random_stable(rng, 3, 1, 1)
    K = control.ss(control.tf([0.2, 0.05], [1, -0.3], G.dt))
    base = lr.ncf_margin(G, K)
    # measured: 2e-11 at condition 1e3, up to 1.3e-5 at 1e6 (the NCF filter DARE is solved in the given
    # coordinates; a diagonal state balancing does not undo a dense T) — the tolerance says what holds
    for cond, rel in ((1e3, 1e-9), (1e6, 1e-4)):
        U, _, Vh = np.linalg.svd(rng.standard_normal((3, 3)))
        T = U @ np.diag(np.logspace(0, np.log10(cond), 3)) @ Vh
        Ti = np.linalg.inv(T)
        G2 = control.ss(Ti @ G.A @ T, Ti @ G.B, G.C @ T, G.D, G.dt)
        assert lr.ncf_margin(G2, K) == pytest.approx(base, rel=rel)

"""The stability margin of the sampled-data (ZOH) loop over a parameter box, certified by cells (issue 33, item 3)."""

import itertools

import control
import numpy as np
import pytest
import scipy.linalg

import lmirobust as lr
from lmirobust.sampled_data import closed_loop_at_samples
from lmirobust.uncertain import block, sampled_margin as S

H = 0.1


def _first_order(percent=50.0):
    """ẋ = −x + a u, y = x, a = 1 ± percent %: the ZOH pole e^{−h} − k a (1 − e^{−h}) reaches −1 at a closed form."""
    a = lr.ureal("a", 1.0, percent=percent)
    return lr.uss(-1.0, a, 1.0, 0.0)


def _oscillator():
    """A lightly damped resonance with uncertain ω₀ and ζ (a continuous LFT: products and a square)."""
    w, z = lr.ureal("w0", 5.0, plusminus=1.0), lr.ureal("zeta", 0.3, plusminus=0.1)
    A = block([[0.0, 1.0], [-(w * w), -2 * z * w]])
    return lr.uss(A, block([[0.0], [w * w]]), [[1.0, 0.0]], 0.0), w, z


def _pi(kp, ki, h=H):
    """u = −(kp + ki·h/(z − 1)) y, as a positive-feedback controller."""
    return -control.ss([[1.0]], [[h * ki]], [[1.0]], [[kp]], h)


def _zoh_radius(plant, K, values):
    """The spectral radius of the frozen ZOH loop, built independently (python-control's sampling)."""
    G = control.sample_system(plant.sample(values) if plant.dt else _continuous(plant, values), K.dt, method="zoh")
    return lr.spectral_radius(control.feedback(G, K, sign=1).A)


def _continuous(plant, values):
    return lr.uncertain.close_delta(plant.M, lr.uncertain.system.delta_of(plant.channels, values=values))


def test_first_order_margin_brackets_the_closed_form():
    G = _first_order()
    for k in (10.0, 15.0):
        exact = ((1 + np.exp(-H)) / (1 - np.exp(-H)) / k - 1) / 0.5    # a at which the pole reaches −1
        m = lr.sampled_stability_margin(G, control.ss([], [], [], [[-k]], H))
        assert m.margin <= exact <= m.margin_upper * (1 + 1e-9)
        assert m.margin_upper == pytest.approx(exact, rel=1e-7) and m.margin_upper <= m.margin * 1.02 ** 2
        assert m.verified and m.pole == pytest.approx(-1.0, abs=1e-5)
        assert m.certificate["cover"] == "zoh-cells"


def test_oscillator_margin_against_a_dense_grid_of_the_box():
    """Certified level: stable on a 41 × 41 grid of margin·box; just beyond margin_upper: unstable (verified)."""
    G, w, z = _oscillator()
    K = _pi(0.8, 1.5)
    m = lr.sampled_stability_margin(G, K)
    assert 0.3 < m.margin <= m.margin_upper <= m.margin * 1.02 ** 2 and m.verified
    grid = np.linspace(-m.margin, m.margin, 41)
    radii = [_zoh_radius(G, K, {"w0": w.nominal + w.half_width * a, "zeta": z.nominal + z.half_width * b})
             for a, b in itertools.product(grid, grid)]
    assert max(radii) < 1
    beyond = {k: v * (1 + 1e-5) for k, v in m.worst_normalized.items()}
    values = {p.name: p.nominal + p.half_width * beyond[p.name] for p in (w, z)}
    assert _zoh_radius(G, K, values) > 1


def test_the_cover_bounds_the_sampled_plant_on_random_cells(rng):
    """Φ(δ) − Φ(δ_c) − Σ eᵢΦᵢ stays within the certified remainder at random points of random cells."""
    G, _, _ = _oscillator()
    loop = S._split_loop(G, _pi(0.8, 1.5), 1, 1)
    for _ in range(20):
        cell = S._Cell(rng.uniform(-0.7, 0.7, 2), rng.uniform(0.01, 0.3, 2))
        Phi_c, X, U, N, V = S._sampled_at(loop, cell.centre)
        cover = S._perturbation_cover(loop, cell, X, U, N, V)
        for _ in range(10):
            e = cell.half * rng.uniform(-1, 1, 2)
            first = sum((ei / wi) * P @ Q for ei, wi, P, Q in zip(e, cell.half, cover.P, cover.Q))
            rest = S._sampled_at(loop, cell.centre + e)[0] - Phi_c - first
            assert np.linalg.norm(rest, 2) <= cover.remainder


def test_certified_level_is_the_same_in_other_coordinates(rng):
    """The continuous plant in state coordinates of condition 1e6 and with u, y rescaled: the same bracket."""
    G, _, _ = _oscillator()
    K = _pi(0.8, 1.5)
    T = np.linalg.qr(rng.standard_normal((2, 2)))[0] @ np.diag([1e3, 1e-3])
    M = G.M
    n_w = G.n_channels
    su, sy = 1e2, 1e-2                                     # u = su·ũ, ỹ = sy·y
    left = scipy.linalg.block_diag(np.eye(n_w), sy * np.eye(1))
    right = scipy.linalg.block_diag(np.eye(n_w), su * np.eye(1))
    Mt = control.ss(np.linalg.solve(T, M.A @ T), np.linalg.solve(T, M.B @ right), left @ M.C @ T,
                    left @ M.D @ right, 0)
    Gt = lr.UncertainSystem(Mt, G.channels)
    Kt = control.ss(K.A, K.B / sy, K.C / su, K.D / (su * sy), H)
    m, mt = lr.sampled_stability_margin(G, K), lr.sampled_stability_margin(Gt, Kt)
    assert mt.margin_upper == pytest.approx(m.margin_upper, rel=1e-6)
    assert mt.margin >= m.margin_upper / 1.02 ** 2 and m.margin >= m.margin_upper / 1.02 ** 2


def test_level_mode_and_typed_errors():
    G = _first_order()
    K = control.ss([], [], [], [[-10.0]], H)
    assert lr.sampled_stability_margin(G, K, level=1.0).margin == 1.0
    assert lr.sampled_stability_margin(G, K, level=2.5).margin == 0.0           # beyond the exact 2.003
    with pytest.raises(lr.TimebaseError, match="continuous uncertain model"):
        lr.sampled_stability_margin(G.c2d(H), K)
    with pytest.raises(lr.TimebaseError, match="controller must be discrete"):
        lr.sampled_stability_margin(G, control.ss([], [], [], [[-10.0]]))
    with pytest.raises(lr.DimensionError, match="expected ncon×nmeas"):
        lr.sampled_stability_margin(G, control.ss([], [], [], [[1.0, 1.0]], H))
    with pytest.raises(lr.AssumptionError, match="nominal sampled loop is unstable"):
        lr.sampled_stability_margin(G, control.ss([], [], [], [[-30.0]], H))


def test_ifac_loop_closed_independently_matches_the_certificate_loop():
    """The loop the cells certify is the loop the benchmark simulates (closed_loop_at_samples)."""
    from lmirobust.casestudies.ifac1993.benchmark import method_controller
    from lmirobust.casestudies.ifac1993.plant import (EXTRA_LAG, STRESS_LEVELS, ifac1993_complete_continuous,
                                                      ifac1993_uncertain, vertex_parameters)

    K = control.ss(method_controller("pi", 1).controller)
    box = {k: v for k, v in STRESS_LEVELS[1].items() if v > 0}
    G = ifac1993_uncertain(box, dt=None, extra_lag=EXTRA_LAG)
    loop = S._split_loop(G, K[:, 1:], 1, 1)
    for values in vertex_parameters(1, "corners")[::3]:
        delta = [p.normalized(values[p.name]) for p in G.parameters]
        ours = S._radius(loop, delta)
        theirs = lr.spectral_radius(closed_loop_at_samples(ifac1993_complete_continuous(**values), K).A)
        assert ours == pytest.approx(theirs, rel=1e-9)


def test_block_scaling_commutes_with_the_cell_structure(rng):
    """D_in Δ̂ = Δ̂ D_out for every Δ̂ = diag(ê₁I, ê₂I, R̂): the scaled small-gain test is the same test."""
    sizes, shape = [2, 1], (3, 4)                     # Φ is 3 × 4: R̂ maps z (4) to w (3)
    M = rng.standard_normal((sum(sizes) + shape[1], sum(sizes) + shape[0]))
    d_in, d_out = S._block_scaling(M, sizes, shape)
    assert np.all(d_in > 0) and np.all(d_out > 0)
    e = rng.uniform(-1, 1, 2)
    R = rng.standard_normal((shape[0], shape[1]))
    Delta = scipy.linalg.block_diag(e[0] * np.eye(2), e[1] * np.eye(1), R)   # maps M's outputs to its inputs
    assert np.allclose(np.diag(d_in) @ Delta, Delta @ np.diag(d_out))

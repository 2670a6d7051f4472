"""Structured singular value: bounds, exact cases, SLICOT AB13MD, sweeps, robust performance, bad input."""

import concurrent.futures
import warnings

import control
import numpy as np
import pytest

import lmirobust as lr
from conftest import random_stable
from lmirobust.mu import as_structure

MIXED = [
    [[1, 1], [2, 2], [3, 3]],
    [[3, 0], [3, 3]],
    [[2, 3], [1, 1], [2, 0]],
    [[2, 0], [2, 0], [1, 1]],
    [[1, 1]] * 5,
    [[2, 1], [1, 2], [2, 2]],
]


def _random_m(rng, blocks):
    s = as_structure(blocks)
    return rng.standard_normal((s.m_rows, s.m_cols)) + 1j * rng.standard_normal((s.m_rows, s.m_cols))


def _scaled(M, D_left, D_right):
    return float(np.linalg.norm(D_left @ M @ np.linalg.inv(D_right), 2))


# -- published / analytic values ------------------------------------------------------------------
@pytest.mark.parametrize("a, b", [(1.0, 2.0), (3.0 - 1j, 0.5j), (-2.0, 2.0)])
def test_rank_one_matrix_has_mu_sum_of_moduli(a, b):
    """Skogestad & Postlethwaite (2005), Example 8.8: M = [[a, a], [b, b]], diagonal Δ: μ = |a| + |b|."""
    M = np.array([[a, a], [b, b]])
    upper = lr.mu_upper_bound(M, [[1, 1], [1, 1]])
    lower = lr.mu_lower_bound(M, [[1, 1], [1, 1]])
    assert upper.value == pytest.approx(abs(a) + abs(b), rel=1e-7)
    assert lower.value == pytest.approx(abs(a) + abs(b), rel=1e-10)


def test_off_diagonal_matrix():
    """M = [[0, a], [b, 0]] with diagonal Δ: μ = √|ab| (= ρ(M)), far below σ̄ = max(|a|, |b|)."""
    M = np.array([[0.0, 100.0], [0.01, 0.0]])
    assert lr.mu_upper_bound(M, [[1, 1], [1, 1]]).value == pytest.approx(1.0, rel=1e-7)
    assert lr.mu_lower_bound(M, [[1, 1], [1, 1]]).value == pytest.approx(1.0, rel=1e-10)


def test_exact_shortcuts(rng):
    M = _random_m(rng, [[4, 3]])
    full = lr.mu_upper_bound(M, [[4, 3]])
    assert full.method == "exact" and full.value == pytest.approx(np.linalg.norm(M, 2), rel=1e-14)
    M = _random_m(rng, [[4, 0]])
    scalar = lr.mu_upper_bound(M, [[4, 0]])
    assert scalar.value == pytest.approx(np.max(np.abs(np.linalg.eigvals(M))), rel=1e-14)
    # the general routes reach ρ(M) too when given the same structure as two scalar blocks' limit
    both = lr.mu_upper_bound(M, [[4, 0]], check=False)
    assert both.value == scalar.value
    assert lr.mu_lower_bound(M, [[4, 0]]).value == pytest.approx(scalar.value, rel=1e-10)


# -- properties ------------------------------------------------------------------------------------
@pytest.mark.parametrize("blocks", MIXED)
def test_bounds_are_ordered_and_routes_agree(rng, blocks):
    for _ in range(4):
        M = _random_m(rng, blocks)
        upper = lr.mu_upper_bound(M, blocks)
        lower = lr.mu_lower_bound(M, blocks)
        assert upper.crosscheck.agree, upper.crosscheck.summary()
        assert upper.crosscheck.rel_gap < 1e-5
        assert lower.value <= upper.value * (1 + 1e-12)
        assert upper.value <= np.linalg.norm(M, 2) * (1 + 1e-12)
        # the returned scaling certifies the value
        assert _scaled(M, upper.D, upper.D_right) == pytest.approx(upper.value, rel=1e-9)
        if as_structure(blocks).bound_is_exact:
            assert lower.value == pytest.approx(upper.value, rel=1e-6)


@pytest.mark.parametrize("blocks", MIXED)
def test_destabilising_perturbation(rng, blocks):
    M = _random_m(rng, blocks)
    lower = lr.mu_lower_bound(M, blocks)
    delta = lower.delta
    s = as_structure(blocks)
    assert np.linalg.norm(delta, 2) == pytest.approx(1 / lower.value, rel=1e-10)
    assert lower.residual < 1e-10
    assert abs(np.linalg.det(np.eye(s.m_rows) - M @ delta)) < 1e-9
    for b, rows, cols in zip(s.blocks, s.col_slices, s.row_slices):
        part = delta[rows, cols]
        off = delta[rows].copy()
        off[:, cols] = 0
        assert np.allclose(off, 0)
        if b.scalar:
            assert np.allclose(part, part[0, 0] * np.eye(b.rows))


def test_bound_invariant_under_commuting_scalings(rng):
    blocks = [[2, 0], [1, 1], [2, 3]]
    s = as_structure(blocks)
    M = _random_m(rng, blocks)
    params = rng.standard_normal(s.n_params)
    D_left, D_right = s.scalings(s.factors(params))
    scaled = D_left @ M @ np.linalg.inv(D_right)
    assert lr.mu_upper_bound(scaled, blocks).value == pytest.approx(lr.mu_upper_bound(M, blocks).value, rel=1e-6)
    assert lr.mu_lower_bound(scaled, blocks).value == pytest.approx(lr.mu_lower_bound(M, blocks).value, rel=1e-6)


def test_equal_to_slicot_ab13md(rng):
    slycot = pytest.importorskip("slycot")
    worst = 0.0
    structures = [[1, 2, 3], [2, 2, 2], [1, 1, 1, 1, 2], [3, 1], [1] * 6]
    for sizes in structures:
        for _ in range(6):
            M = _random_m(rng, [[k, k] for k in sizes])
            ref = slycot.ab13md(M, np.array(sizes), np.full(len(sizes), 2))[0]
            ours = lr.mu_upper_bound(M, [[k, k] for k in sizes])
            worst = max(worst, abs(ours.value - ref) / ref)
            assert ours.value <= ref * (1 + 1e-4)
    assert worst < 1e-4


# -- sweeps ---------------------------------------------------------------------------------------
def test_sweep_equals_ab13md_and_executor_matches_serial(rng):
    slycot = pytest.importorskip("slycot")
    G = random_stable(rng, 5, 4, 4)
    blocks = [[2, 2], [1, 1], [1, 1]]
    omega = np.linspace(0, np.pi / G.dt, 40)
    serial = lr.mu_sweep(G, blocks, omega)
    with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
        spread = lr.mu_sweep(G, blocks, omega, executor=pool)
    np.testing.assert_allclose(spread.upper, serial.upper, rtol=1e-8)
    z = np.exp(1j * omega * G.dt)
    for k in range(len(omega)):
        M = G(z[k])
        assert serial.upper[k] == pytest.approx(slycot.ab13md(M, np.array([2, 1, 1]), np.full(3, 2))[0], rel=1e-4)
    assert np.all(serial.lower <= serial.upper * (1 + 1e-12))
    assert serial.peak_check.crosscheck.agree
    assert serial.peak_upper == pytest.approx(np.max(serial.upper))


def test_sweep_by_lmi_matches_fast(rng):
    G = random_stable(rng, 4, 3, 3)
    blocks = [[1, 1], [2, 0]]
    omega = np.linspace(0, np.pi / G.dt, 6)
    fast = lr.mu_sweep(G, blocks, omega, lower=False, check=False)
    lmi = lr.mu_sweep(G, blocks, omega, method="lmi", lower=False, check=False)
    np.testing.assert_allclose(lmi.upper, fast.upper, rtol=1e-5)


def test_robust_performance_dominates_its_parts(rng):
    N = random_stable(rng, 5, 4, 4)
    analysis = lr.robust_performance(N, [[1, 1], [1, 1]], 2, 2, omega=np.linspace(0, np.pi / N.dt, 30))
    rp, rs = analysis.robust_performance, analysis.robust_stability
    assert np.all(rp.upper >= rs.lower * (1 - 1e-9))
    assert np.all(rp.upper >= analysis.nominal_performance * (1 - 1e-9))
    assert analysis.stability_margin == pytest.approx(1 / rs.peak_upper)
    assert "robust performance" in analysis.summary()


def test_mu_plot_draws_both_bounds(rng):
    matplotlib = pytest.importorskip("matplotlib")
    matplotlib.use("Agg")
    G = random_stable(rng, 3, 2, 2)
    sweep = lr.mu_sweep(G, [[1, 1], [1, 1]], np.linspace(0, np.pi / G.dt, 20))
    fig = sweep.plot()
    assert len(fig.axes[0].lines) == 3


# -- bad input ------------------------------------------------------------------------------------
def test_bad_inputs(rng):
    M = _random_m(rng, [[2, 2], [1, 1]])
    with pytest.raises(lr.DimensionError, match="needs 3x3"):
        lr.mu_upper_bound(M[:, :2], [[2, 2], [1, 1]])
    with pytest.raises(lr.DimensionError, match="repeated real scalar"):
        lr.mu_upper_bound(M, [[-1, 1], [2, 2]])
    bad = M.copy()
    bad[0, 0] = np.nan
    with pytest.raises(lr.AssumptionError, match="NaN"):
        lr.mu_lower_bound(bad, [[2, 2], [1, 1]])
    with pytest.raises(lr.DimensionError, match="non-empty"):
        lr.mu_upper_bound(M, [])
    with pytest.raises(lr.DimensionError, match="zero or negative"):
        lr.mu_upper_bound(M, [[0, 2], [3, 1]])
    with pytest.raises(lr.InputTypeError, match="integers"):
        lr.mu_upper_bound(M, [[1.5, 2], [1.5, 1]])
    with pytest.raises(lr.InvalidOptionError):
        lr.mu_upper_bound(M, [[2, 2], [1, 1]], method="gevp")


def test_bad_sweep_inputs(rng):
    G = random_stable(rng, 3, 2, 2)
    with pytest.raises(lr.InvalidOptionError, match="Nyquist"):
        lr.mu_sweep(G, [[1, 1], [1, 1]], [0.0, 2 * np.pi / G.dt])
    unstable = control.ss(np.array([[1.2]]), np.ones((1, 2)), np.ones((2, 1)), np.zeros((2, 2)), 0.1)
    with pytest.raises(lr.AssumptionError, match="stable"):
        lr.robust_stability(unstable, [[1, 1], [1, 1]])
    with pytest.raises(lr.TimebaseError):
        lr.mu_sweep(control.ss(-1.0 * np.eye(2), np.eye(2), np.eye(2), 0), [[1, 1], [1, 1]])
    with pytest.raises(lr.DimensionError):
        lr.mu_sweep(G, [[2, 2], [1, 1]])


def test_disagreeing_routes_warn_and_return_the_smaller(monkeypatch, rng):
    from lmirobust.mu import bounds

    M = _random_m(rng, [[1, 1], [2, 2]])
    real_route = bounds._route

    def worse_fast(M, structure, method, start, **kwargs):
        result = real_route(M, structure, method, start, **kwargs)
        if method == "fast":
            return bounds._with(result, value=result.value * 1.01)
        return result

    monkeypatch.setattr(bounds, "_route", worse_fast)
    with pytest.warns(lr.VerificationWarning, match="differ"):
        result = lr.mu_upper_bound(M, [[1, 1], [2, 2]])
    assert result.method == "lmi"
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        monkeypatch.undo()
        assert lr.mu_upper_bound(M, [[1, 1], [2, 2]]).crosscheck.agree


def test_sweep_of_a_system_with_poles_on_the_circle_and_of_frequency_data(rng):
    # issue 12 item 11: μ of the response is defined away from the poles; the sweep warns, robust_stability refuses
    G = random_stable(rng, 3, 2, 2)
    integrator = control.ss([[1.0]], [[1.0, 0.5]], [[1.0], [0.2]], np.zeros((2, 2)), G.dt)
    marginal = control.ss(control.parallel(G, integrator))
    blocks = [[1, 1], [1, 1]]
    with pytest.warns(lr.LmiRobustWarning, match="stable M"):
        sweep = lr.mu_sweep(marginal, blocks, lower=False, check=False)
    assert 0.0 not in sweep.omega and np.all(np.isfinite(sweep.upper))
    with pytest.raises(lr.AssumptionError, match="stable"):
        lr.robust_stability(marginal, blocks)
    with pytest.raises(lr.AssumptionError, match="pole on the unit circle"), pytest.warns(lr.LmiRobustWarning):
        lr.mu_sweep(marginal, blocks, [0.0, 1.0])
    # the same bounds from frequency-response data, as an array with its ω and as a control FRD
    omega = sweep.omega[:40]
    M = np.array([control.evalfr(marginal, np.exp(1j * w * G.dt)) for w in omega])
    from_array = lr.mu_sweep((M, omega), blocks, lower=False, check=False)
    from_frd = lr.mu_sweep(control.frd(np.moveaxis(M, 0, -1), omega), blocks, lower=False, check=False)
    assert np.allclose(from_array.upper, sweep.upper[:40], rtol=1e-8)
    assert np.allclose(from_frd.upper, sweep.upper[:40], rtol=1e-8)
    with pytest.raises(lr.AssumptionError, match="frequency-response data"):
        lr.robust_stability((M, omega), blocks)

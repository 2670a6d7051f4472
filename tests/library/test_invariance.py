"""Certified values under badly scaled coordinates (issue 12): reproductions and property tests.

Every quantity here is a property of the transfer function, so it must not move under a change of
state coordinates.  The similarities are ``T = Q·diag(2^k)`` with ``Q`` orthogonal and integer ``k``
(condition numbers to 1e8): such a ``T`` changes the matrices only by rounding of order eps·‖A‖, so
the transformed data still describe the same transfer function to working accuracy.  (A general
``T = UΣVᵀ`` of condition 1e8 does not: the rounding of ``T⁻¹AT`` itself moves the transfer function,
1 % measured on a 4-state example against an exact-arithmetic evaluation, and no algorithm can
recover what the data no longer hold.)
"""

import control
import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

import lmirobust as lr
from lmirobust._frequency import sigma_max

from conftest import random_stable, scaled_similarity, slycot_hinf, transformed


def grid_peak(G, points=4000):
    """Largest σ̄ on a uniform grid of the upper half circle plus the pole angles (a lower bound)."""
    thetas = np.concatenate([np.linspace(0, np.pi, points), np.abs(np.angle(np.linalg.eigvals(G.A)))])
    return max(sigma_max(G.A, G.B, G.C, G.D, t) for t in thetas)


def near_circle(rng, n, m, p, margin):
    """A random stable system with a complex pole pair at radius ``1 − margin``."""
    G = random_stable(rng, n, m, p)
    theta = rng.uniform(0.2, 2.9)
    r = 1.0 - margin
    A = G.A.copy()
    A[:2, :2] = r * np.array([[np.cos(theta), -np.sin(theta)], [np.sin(theta), np.cos(theta)]])
    A[:2, 2:] = 0.0
    return control.ss(A, G.B, G.C, G.D, G.dt)


def graded_system(rng, n):
    """Stable upper-triangular ``A`` with ``B``, ``C`` graded over 6 and 3 decades: tiny reduction errors."""
    A = np.diag(np.sort(rng.uniform(0.05, 0.99, n))) + np.triu(rng.standard_normal((n, n)) * 0.1, 1)
    B = rng.standard_normal((n, 1)) * np.logspace(0, -6, n)[:, None]
    C = rng.standard_normal((1, n)) * np.logspace(0, -3, n)[None, :]
    return control.ss(A, B, C, [[0]], 1)


# --- reproductions ------------------------------------------------------------------------------

def test_hinf_norm_with_b_and_c_twelve_decades_apart():
    # issue 12 item 1: returned 4.7341395 with upper 4.7341396; σ̄ at θ = 0.9964 is 4.7368421
    th = 1.0
    A = 0.9 * np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
    G = control.ss(A, [[1e6], [0]], [[0, 1e-6]], [[0]], 1)
    res = lr.hinf_norm(G)
    assert res.value == pytest.approx(4.7368421, rel=1e-7)
    assert sigma_max(G.A, G.B, G.C, G.D, res.frequency) == pytest.approx(res.value, rel=1e-12)
    assert res.certificate["lower"] <= res.value <= res.certificate["upper"] <= res.value * (1 + 3e-9)
    ref, _ = slycot_hinf(control.ss(A, [[1], [0]], [[0, 1]], [[0]], 1))
    assert res.value == pytest.approx(ref, rel=1e-9)


def test_h2_norm_of_a_scaled_lightly_damped_realization():
    # CI failure of stop 22: a pole at |λ| = 0.999 in coordinates Q·diag(2^k) of condition 2.6e5 returned
    # 48.364246 without error; a 50-digit Kronecker solve of the Stein equation (mpmath) gives
    # 48.36418929960 for both realizations (they agree to 2e-13)
    _, G, G2, _ = systems_of((5, 6, 1, 2, 1e-3, 18.0, 1.0), min_margin=1e-3)
    for H in (G, G2):
        assert lr.h2_norm(H).value == pytest.approx(48.364189299605, rel=1e-11)


# --- property tests -------------------------------------------------------------------------------

cases = st.tuples(st.integers(0, 2**32 - 1), st.integers(2, 8), st.integers(1, 2), st.integers(1, 2),
                  st.sampled_from([1e-1, 1e-3, 1e-6]), st.floats(0, 26.5), st.sampled_from([1.0, 1e-6, 1e3, 1e6]))


def systems_of(case, *, extra_states=0, min_margin=0.0):
    """``(rng, G, G₂, move)`` for a drawn ``case``: ``G₂ = move(G)`` in other coordinates, ``move`` reusable."""
    seed, n, m, p, margin, log2_cond, k = case
    rng = np.random.default_rng(seed)
    G = near_circle(rng, n + extra_states, m, p, max(margin, min_margin))
    T, Ti = scaled_similarity(rng, n + extra_states, log2_cond)

    def move(H):
        return transformed(H, T, Ti, k)

    return rng, G, move(G), move


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(cases)
def test_hinf_norm_is_invariant_and_certified(case):
    _, G, G2, _ = systems_of(case)
    ref, _ = slycot_hinf(G)
    res = lr.hinf_norm(G2)
    assert res.value == pytest.approx(ref, rel=1e-7)
    lower, upper = res.certificate["lower"], res.certificate["upper"]
    # the value is attained at the returned frequency, and the proved upper bound is above the grid
    assert sigma_max(G2.A, G2.B, G2.C, G2.D, res.frequency * G2.dt) >= lower * (1 - 1e-9)  # σ̄ near a pole: κ ~ eps/margin
    assert upper >= grid_peak(G2) * (1 - 1e-12)
    assert upper >= ref * (1 - 1e-9)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(cases)
@example((5, 6, 1, 2, 1e-3, 18.0, 1.0))
def test_h2_norm_and_hankel_values_are_invariant(case):
    rng, G, G2, move = systems_of(case, min_margin=1e-3)
    # the Gramian is solved on the balanced realization: 1.6e-12 worst over 300 draws (6.7 % before,
    # 1.2e-6 on the CI failure of stop 22, case (5, 6, 1, 2, 1e-3, 18.0, 1.0), kept below)
    assert lr.h2_norm(G2).value == pytest.approx(lr.h2_norm(G).value, rel=1e-10)
    hsv, hsv2 = lr.hankel_singular_values(G), lr.hankel_singular_values(G2)
    assert np.allclose(hsv2, hsv, rtol=1e-6, atol=1e-9 * hsv[0])
    # Hankel values graded over 10 decades: each to 1e-12·σ₁ (|Δσᵢ| ≤ ‖G − G₂‖∞ ≈ 1e-16)
    H = graded_system(rng, G.nstates)
    H2 = move(H)
    hsv, hsv2 = lr.hankel_singular_values(H), lr.hankel_singular_values(H2)
    assert np.allclose(hsv2, hsv, rtol=1e-4, atol=1e-12 * hsv[0])


def test_balred_error_of_a_graded_system():
    # issue 12 item 2: a 5-state SISO system reduced to 1 state reported 2.21e-6 (4× low): the pencil of
    # G − G_r, whose kept states nearly cancel, missed the peak; the error system is now re-balanced
    rng = np.random.default_rng(285)
    G = graded_system(rng, 5)
    res = lr.balred(G, 1)
    E = control.ss(G) - control.ss(res.reduced)
    assert res.error == pytest.approx(grid_peak(E, 20000), rel=1e-7)
    assert res.error == pytest.approx(8.8592153e-06, rel=1e-6)
    assert res.error <= res.error_bound
    for k in (1e-6, 1e6):
        # the rounding of T⁻¹AT (eps·κ(T) ≈ 1e-8) moves the reduced model itself by ~1e-8·‖G‖ = 1e-3 of the
        # error; the error of *that* model is checked against the grid, the invariance to that accuracy
        T, Ti = scaled_similarity(rng, 5, 26)
        G2 = transformed(G, T, Ti, k)
        res2 = lr.balred(G2, 1)
        assert res2.error == pytest.approx(res.error, rel=1e-3)
        assert res2.error == pytest.approx(grid_peak(control.ss(G2) - control.ss(res2.reduced), 20000), rel=1e-7)


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(cases, st.sampled_from(["spa", "truncate"]))
def test_reduction_error_is_invariant(case, method):
    _, G, G2, _ = systems_of(case, extra_states=2, min_margin=1e-3)
    order = (G.nstates - 2) // 2
    a, b = lr.balred(G, order, method), lr.balred(G2, order, method)
    assert b.error == pytest.approx(a.error, rel=1e-6, abs=1e-9 * a.hsv[0])
    assert b.error <= b.error_bound * (1 + 1e-8) + 1e-12 * a.hsv[0]


# --- μ bounds under commuting scalings (issue 12 item 4) ---------------------------------------------

def commuting_pair(rng, structure, log10_spread):
    """``(D_L, D_R)`` in the commutant: scalars on full blocks, full ill-conditioned matrices on scalar blocks."""
    import scipy.linalg as sla

    left, right = [], []
    for b in structure.blocks:
        if b.scalar:
            U, _ = np.linalg.qr(rng.standard_normal((b.rows, b.rows)) + 1j * rng.standard_normal((b.rows, b.rows)))
            V, _ = np.linalg.qr(rng.standard_normal((b.rows, b.rows)) + 1j * rng.standard_normal((b.rows, b.rows)))
            D = U @ np.diag(10.0 ** rng.uniform(-log10_spread, log10_spread, b.rows)) @ V
            left.append(D)
            right.append(D)
        else:
            d = 10.0 ** rng.uniform(-log10_spread, log10_spread)
            left.append(d * np.eye(b.cols))
            right.append(d * np.eye(b.rows))
    return sla.block_diag(*left), sla.block_diag(*right)


def test_mu_upper_bound_with_a_repeated_scalar_block_under_a_commuting_scaling():
    # issue 12 item 4: upper(M) = 31.02 with upper(M₀) = lower(M) = 5.34 for M = D M₀ D⁻¹
    from lmirobust.blocks import as_structure

    blocks = [[2, 2], [1, 2], [2, 2], [3, 0]]
    structure = as_structure(blocks)
    rng = np.random.default_rng(2)
    M0 = rng.standard_normal((9, 8)) + 1j * rng.standard_normal((9, 8))
    DL, DR = commuting_pair(rng, structure, 3)
    M = DL @ M0 @ np.linalg.inv(DR)
    ref = lr.mu_upper_bound(M0, blocks)
    res = lr.mu_upper_bound(M, blocks)        # both routes, cross-checked (a disagreement would warn)
    assert res.crosscheck.agree
    assert res.value == pytest.approx(ref.value, rel=1e-6)
    assert lr.mu_lower_bound(M, blocks).value <= res.value * (1 + 1e-9)


mu_structures = st.sampled_from([[[2, 2], [1, 2], [2, 2], [3, 0]], [[2, 0], [1, 1], [2, 2]], [[3, 0], [2, 0]],
                                 [[1, 1], [2, 0], [1, 2]]])


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 2**32 - 1), mu_structures, st.floats(0.5, 3.0))
def test_mu_bounds_are_invariant_under_commuting_scalings(seed, blocks, spread):
    from lmirobust.blocks import as_structure

    structure = as_structure(blocks)
    rng = np.random.default_rng(seed)
    shape = (structure.m_rows, structure.m_cols)
    M0 = rng.standard_normal(shape) + 1j * rng.standard_normal(shape)
    DL, DR = commuting_pair(rng, structure, spread)
    M = DL @ M0 @ np.linalg.inv(DR)
    a, b = lr.mu_upper_bound(M0, blocks), lr.mu_upper_bound(M, blocks)
    assert a.crosscheck.agree and b.crosscheck.agree
    assert b.value == pytest.approx(a.value, rel=1e-5)
    assert lr.mu_lower_bound(M, blocks).value <= b.value * (1 + 1e-9)


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 2**32 - 1), st.integers(1, 5), st.floats(0, 26.5), st.sampled_from([1.0, 1e-6, 1e3, 1e6]))
def test_ncf_gamma_opt_is_invariant(seed, n, log2_cond, k):
    # γ_o of (3.55) by the closed form and by the LMI route, in badly scaled coordinates (item 3)
    rng = np.random.default_rng(seed)
    G = random_stable(rng, n, 1, 2, radius=(0.3, 1.5))
    T, Ti = scaled_similarity(rng, n, log2_cond)
    G2 = transformed(G, T, Ti, k)
    ref = lr.ncf_gamma_opt(G, method="riccati").value
    assert lr.ncf_gamma_opt(G2, method="riccati").value == pytest.approx(ref, rel=1e-7)
    try:
        value = lr.ncf_gamma_opt(G2, method="lmi").value
    except lr.SolverError:
        return              # refused, not wrong
    assert value == pytest.approx(ref, rel=1e-4)


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(cases)
def test_lmi_norms_are_certified_or_refused(case):
    # the LMI routes return a value within their stated accuracy of the closed form, or raise SolverError
    _, G, G2, _ = systems_of(case)
    for route, ref, accuracy in ((lambda: lr.hinf_norm(G2, method="lmi"), slycot_hinf(G)[0], 2e-6),
                                 (lambda: lr.h2_norm(G2, method="lmi"), lr.h2_norm(G).value, 1e-6)):
        try:
            value = route().value
        except lr.SolverError:
            continue
        assert value == pytest.approx(ref, rel=accuracy + 1e-9)

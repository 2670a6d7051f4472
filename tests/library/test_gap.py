"""gapmetric: the ν-gap against the SISO chordal-distance formula, the exact winding count, the gap's bounds,
Vinnicombe's robust-stability test on random perturbations, invariance."""

import control
import numpy as np
import pytest

import lmirobust as lr
from conftest import random_stable, scaled_similarity


def random_siso(rng, n=3, radius=(0.3, 1.2)):
    """A random SISO plant, stable or not (spectral radius drawn from ``radius``), with feedthrough."""
    A = rng.standard_normal((n, n))
    A *= rng.uniform(*radius) / np.max(np.abs(np.linalg.eigvals(A)))
    return control.ss(A, rng.standard_normal((n, 1)), rng.standard_normal((1, n)), rng.standard_normal((1, 1)), 1.0)


def chordal_max(P1, P2, points=40001):
    z = np.exp(1j * np.linspace(0.0, np.pi, points))
    p1 = np.array([complex(np.squeeze(P1(zk))) for zk in z])
    p2 = np.array([complex(np.squeeze(P2(zk))) for zk in z])
    return float(np.max(np.abs(p1 - p2) / np.sqrt((1 + np.abs(p1) ** 2) * (1 + np.abs(p2) ** 2))))


def closed_loop_stable(P, K, sign):
    return lr.feedback_loop(P, K, sign=sign).stable


@pytest.mark.parametrize("seed", range(30))
def test_siso_nugap_is_the_chordal_distance_or_one(seed):
    rng = np.random.default_rng(seed)
    P1 = random_siso(rng)
    P2 = control.ss(P1.A + 0.2 * rng.standard_normal(P1.A.shape), P1.B, P1.C, P1.D, 1.0)
    res = lr.gapmetric(P1, P2, gap=False)
    assert 0.0 <= res.nugap <= 1.0
    assert res.nugap == pytest.approx(lr.gapmetric(P2, P1, gap=False).nugap, abs=1e-9)          # symmetric
    if res.winding_condition:
        grid = chordal_max(P1, P2)
        assert grid <= res.nugap * (1 + 1e-9) and res.nugap <= grid + 1e-6                       # dense grid below
        lo, hi = res.nugap_bracket
        assert lo <= hi and hi - lo <= 1e-8 * max(hi, 1e-12)
    else:
        assert res.nugap == 1.0


def test_winding_condition_fails_for_a_low_gain_stable_unstable_pair():
    """``0.01/(z − 0.9)`` and ``0.01/(z − 1.1)``: close on every frequency (κ ≤ 0.2) but one is unstable and a
    loop of gain that low cannot stabilise it; the winding number of ``det G₂~G₁`` is 1, so δν = 1.  With
    gain 10 the same pair has δν = κ(0) = 0.019998 (the winding number is 0)."""
    P1, P2 = control.tf([0.01], [1, -0.9], 1.0), control.tf([0.01], [1, -1.1], 1.0)
    res = lr.gapmetric(P1, P2)
    assert res.winding_number == 1 and res.nugap == 1.0 and res.gap == 1.0
    assert chordal_max(P1, P2) < 0.2
    high = lr.gapmetric(1000 * P1, 1000 * P2)
    assert high.winding_number == 0
    assert high.nugap == pytest.approx(chordal_max(1000 * P1, 1000 * P2), rel=1e-8)
    assert high.nugap == pytest.approx(200 / 10001, rel=1e-8)                   # κ at z = 1: gains 100 and −100


def test_a_plant_with_itself_and_with_a_similar_realization():
    rng = np.random.default_rng(3)
    P = random_siso(rng)
    T, Ti = scaled_similarity(rng, 3, np.log2(1e6))
    Q = control.ss(Ti @ P.A @ T, Ti @ P.B, P.C @ T, P.D, 1.0)
    res = lr.gapmetric(P, Q)
    assert res.nugap <= 1e-7 and res.gap <= 1e-6


@pytest.mark.parametrize("seed", range(8))
def test_gap_is_at_least_the_nugap_and_symmetric(seed):
    rng = np.random.default_rng(100 + seed)
    P1 = random_stable(rng, 3, 2, 2, radius=(0.3, 1.1), dt=1.0)
    P2 = control.ss(P1.A + 0.1 * rng.standard_normal((3, 3)), P1.B, P1.C, P1.D + 0.1 * rng.standard_normal((2, 2)), 1.0)
    a, b = lr.gapmetric(P1, P2), lr.gapmetric(P2, P1)
    assert a.gap == pytest.approx(b.gap, rel=1e-5, abs=1e-8)
    assert a.nugap == pytest.approx(b.nugap, rel=1e-8, abs=1e-10)
    assert a.nugap <= a.gap * (1 + 1e-6) <= 1 + 1e-6
    assert a.gap_bracket[0] <= a.gap_bracket[1]


def test_opposite_static_gains_are_a_unit_apart():
    """``P₁ = 1``, ``P₂ = −1``: the graphs ``[1; 1]/√2`` and ``[−1; 1]/√2`` are orthogonal (κ = 1 everywhere)."""
    res = lr.gapmetric(control.tf([1.0], [1.0], 1.0), control.tf([-1.0], [1.0], 1.0))
    assert res.nugap == pytest.approx(1.0, abs=1e-12) and res.gap == pytest.approx(1.0, abs=1e-9)


def test_vinnicombe_robust_stability_on_random_perturbations():
    """b(G, K) > δν(G, G₁) ⇒ K stabilises G₁ (Vinnicombe, Thm 3.8), on 100 random perturbations of a
    loop-shaping design; the perturbations are large enough that some of them are not covered."""
    rng = np.random.default_rng(7)
    G = control.ss(control.tf([0.1, 0.05], [1, -1.6, 0.7], 1.0))
    K = lr.ncfsyn(G, 2.0).controller                                  # positive feedback (thesis convention)
    b = lr.ncf_margin(G, K, sign=+1)
    covered = 0
    for _ in range(100):
        A = np.asarray(G.A) + 0.08 * rng.standard_normal((2, 2))
        G1 = control.ss(A, G.B * (1 + 0.3 * rng.standard_normal()), G.C, G.D, 1.0)
        nu = lr.gapmetric(G, G1, gap=False).nugap
        if b > nu:
            covered += 1
            assert closed_loop_stable(G1, K, +1)
    assert 20 <= covered < 100, covered


def test_loop_shaping_design_and_the_ifac_corners():
    """The thesis's loop-shaping controller of the IFAC plant (level-1 style weight) and the plants at the
    corners of the level-1 box: where b(G, K) > δν the corner loop is stable, as the theorem says."""
    from conftest import resonant_lag_corners
    G = lr.c2d(resonant_lag_corners()[0], 0.1)
    W1 = lr.c2d(control.tf([1.0, 0.5], [1.0, 1e-3]), 0.1, method="bilinear")
    res = lr.ncfsyn(G, W1)
    b = lr.ncf_margin(G, res.controller, sign=+1)
    for corner in resonant_lag_corners()[1:]:
        Gc = lr.c2d(corner, 0.1)
        nu = lr.gapmetric(G, Gc, gap=False).nugap
        assert 0 < nu < 1
        if b > nu:
            assert closed_loop_stable(Gc, res.controller, +1)


def test_bad_inputs():
    P = control.tf([1.0], [1, -0.5], 1.0)
    with pytest.raises(lr.DimensionError):
        lr.gapmetric(P, control.ss([[0.5]], [[1.0, 1.0]], [[1.0]], [[0.0, 0.0]], 1.0))
    with pytest.raises(lr.TimebaseError):
        lr.gapmetric(P, control.tf([1.0], [1, -0.5], 0.1))
    with pytest.raises(lr.TimebaseError):
        lr.gapmetric(P, control.tf([1.0], [1, 0.5]))

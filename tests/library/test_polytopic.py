"""polytopic_state_feedback (LMI only): single plant = Riccati optimum, vertices and hull verified, the extended
conditions never worse than the common Lyapunov matrix."""

import control
import numpy as np
import pytest

import lmirobust as lr


def vertex_set(seed, count=3, n=3, nw=2, nu=1, nz=2):
    """Plants around a random (often unstable) nominal one: the nominal A, B2 plus independent perturbations."""
    rng = np.random.default_rng(seed)
    A0 = rng.standard_normal((n, n))
    A0 *= rng.uniform(0.7, 1.2) / np.max(np.abs(np.linalg.eigvals(A0)))
    B = rng.standard_normal((n, nw + nu))
    C = rng.standard_normal((nz, n))
    D = np.hstack([0.1 * rng.standard_normal((nz, nw)), rng.standard_normal((nz, nu))])
    plants = []
    for _ in range(count):
        A = A0 + 0.15 * rng.standard_normal((n, n))
        Bi = B + np.hstack([np.zeros((n, nw)), 0.15 * rng.standard_normal((n, nu))])
        plants.append(control.ss(A, Bi, C, D, 1.0))
    return plants


@pytest.mark.parametrize("seed", range(5))
def test_one_plant_is_the_riccati_optimum(seed):
    P = vertex_set(seed, count=1)[0]
    hinf = lr.polytopic_state_feedback([P], 1, objective="hinf", lyapunov="common")
    assert hinf.bound == pytest.approx(lr.hinf_state_feedback(P, 1, method="riccati", check=False).gamma_opt, rel=1e-4)
    h2 = lr.polytopic_state_feedback([P], 1, objective="h2", lyapunov="extended")
    assert h2.bound == pytest.approx(lr.h2_state_feedback(P, 1, method="riccati", check=False).gamma_opt, rel=1e-4)


@pytest.mark.parametrize("objective", ["hinf", "h2"])
def test_extended_never_worse_than_common_and_strictly_better_on_some(objective):
    """Over 20 random vertex sets the extended conditions' certified level is never above the common Lyapunov
    one (a common solution is an extended one), and is strictly lower (by 1e-3 relative) on most.  Measured
    (H∞ and H2 alike): 15 sets solved by both forms, the extended one lower on 14 (H∞) and 15 (H2), up to 2×;
    2 sets solved by the extended form only; 3 by neither (the common form refuses whatever the extended one
    does)."""
    better = solved = 0
    for seed in range(20):
        plants = vertex_set(100 + seed)
        levels = {}
        for lyapunov in ("common", "extended"):
            try:
                levels[lyapunov] = lr.polytopic_state_feedback(plants, 1, objective=objective, lyapunov=lyapunov).bound
            except lr.InfeasibleError:
                levels[lyapunov] = np.inf
        assert levels["extended"] <= levels["common"] * (1 + 1e-5)
        solved += np.isfinite(levels["extended"])
        better += levels["extended"] < levels["common"] * (1 - 1e-3)
    assert solved >= 14 and better >= 10, (solved, better)


@pytest.mark.parametrize("lyapunov", ["common", "extended"])
def test_vertices_and_hull_recomputed_independently(lyapunov):
    plants = vertex_set(7, count=4)
    res = lr.polytopic_state_feedback(plants, 1, objective="hinf", lyapunov=lyapunov)
    K = res.gain
    rng = np.random.default_rng(99)
    points = [np.eye(4)[i] for i in range(4)] + list(rng.dirichlet(np.ones(4), 60))
    for alpha in points:
        A = sum(a * P.A for a, P in zip(alpha, plants))
        B = sum(a * P.B for a, P in zip(alpha, plants))
        closed = control.ss(A + B[:, 2:] @ K, B[:, :2], plants[0].C + plants[0].D[:, 2:] @ K, plants[0].D[:, :2], 1.0)
        assert lr.hinf_norm(closed).value <= res.bound * (1 + 1e-6)
    assert res.bracket[0] <= res.bracket[1] <= res.bound * (1 + 1e-6)
    assert res.certificate.passed


def test_bad_inputs():
    plants = vertex_set(1)
    with pytest.raises(lr.InvalidOptionError):
        lr.polytopic_state_feedback(plants, 1, objective="l1")
    with pytest.raises(lr.InvalidOptionError):
        lr.polytopic_state_feedback(plants, 1, lyapunov="affine")
    with pytest.raises(lr.InvalidOptionError):
        lr.polytopic_state_feedback([], 1)
    other = control.ss(np.eye(2) * 0.5, np.ones((2, 3)), np.ones((2, 2)), np.zeros((2, 3)), 1.0)
    with pytest.raises(lr.DimensionError, match="sizes"):
        lr.polytopic_state_feedback([plants[0], other], 1)
    resampled = control.ss(plants[1].A, plants[1].B, plants[1].C, plants[1].D, 0.5)
    with pytest.raises(lr.TimebaseError, match="sample time"):
        lr.polytopic_state_feedback([plants[0], resampled], 1)
    unstabilisable = control.ss([[1.5, 0.0], [0.0, 0.5]], [[1.0, 0.0], [0.0, 1.0]], np.eye(2), np.zeros((2, 2)), 1.0)
    flipped = control.ss([[1.5, 0.0], [0.0, 0.5]], [[1.0, 0.0], [0.0, -1.0]], np.eye(2), np.zeros((2, 2)), 1.0)
    with pytest.raises(lr.InfeasibleError):
        lr.polytopic_state_feedback([unstabilisable, flipped], 1)


@pytest.mark.parametrize("lyapunov", ["common", "extended"])
def test_level_is_invariant_under_state_coordinates_and_control_scaling(lyapunov):
    """One similarity x = T x̃ (condition 1e4) for every plant and u = k ũ leave the certified level alone (the
    gain becomes T⁻¹-transformed and scaled; the closed loops are the same)."""
    from conftest import scaled_similarity
    plants = vertex_set(3)
    base = lr.polytopic_state_feedback(plants, 1, lyapunov=lyapunov)
    T, Ti = scaled_similarity(np.random.default_rng(5), 3, np.log2(1e4))
    k = 1e2
    moved = []
    for P in plants:
        B = Ti @ np.asarray(P.B)
        D = np.asarray(P.D).copy()
        B[:, 2:] *= k
        D[:, 2:] *= k
        moved.append(control.ss(Ti @ P.A @ T, B, P.C @ T, D, 1.0))
    other = lr.polytopic_state_feedback(moved, 1, lyapunov=lyapunov)
    assert other.bound == pytest.approx(base.bound, rel=1e-4)

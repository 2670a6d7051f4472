"""Cholesky factors of discrete Gramians and Hankel singular values (Hammarling; thesis §6.3)."""

import control
import numpy as np
import pytest
import scipy.linalg as sla

import lmirobust as lr
from lmirobust.gramians import gramian_factors, hankel_singular_values, stein_cholesky
from conftest import random_stable


def test_factors_solve_the_stein_equations_as_scipy_does(rng):
    G = random_stable(rng, 7, 2, 3)
    A, B, C = (np.asarray(M) for M in (G.A, G.B, G.C))
    Rc, Ro = gramian_factors(G)
    np.testing.assert_allclose(Rc.T @ Rc, sla.solve_discrete_lyapunov(A, B @ B.T), rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(Ro.T @ Ro, sla.solve_discrete_lyapunov(A.T, C.T @ C), rtol=1e-9, atol=1e-12)
    assert np.allclose(np.tril(Rc, -1), 0) and np.allclose(np.tril(Ro, -1), 0)


def test_stein_cholesky_of_a_scalar_is_the_geometric_series():
    # W = Σ a^{2k} c² = c²/(1 − a²) for AᵀWA − W + CᵀC = 0 with A = a, C = c
    R = stein_cholesky(np.array([[0.6]]), np.array([[2.0]]))
    assert R[0, 0] ** 2 == pytest.approx(4.0 / (1 - 0.36), rel=1e-14)


def test_hankel_values_of_a_first_order_system():
    # b/(z − a) = (A, B, C) = (a, 1, b): W_c = 1/(1 − a²), W_o = b²/(1 − a²), σ = |b|/(1 − a²)
    a, b = -0.8, 0.35
    hsv = hankel_singular_values(control.tf([b], [1, -a], 0.1))
    assert hsv == pytest.approx([abs(b) / (1 - a * a)], rel=1e-13)


def test_hankel_values_are_invariant_under_ill_conditioned_coordinates(rng):
    G = random_stable(rng, 6, 2, 2)
    U, _ = np.linalg.qr(rng.standard_normal((6, 6)))
    V, _ = np.linalg.qr(rng.standard_normal((6, 6)))
    T = U @ np.diag(np.logspace(0, 4, 6)) @ V                     # condition number 1e4
    Ti = np.linalg.inv(T)
    moved = control.ss(Ti @ G.A @ T, Ti @ G.B, G.C @ T, G.D, G.dt)
    ref = hankel_singular_values(G)
    np.testing.assert_allclose(hankel_singular_values(moved), ref, rtol=1e-7, atol=1e-9 * ref[0])
    assert np.all(np.diff(ref) <= 0)


def test_hankel_values_refuse_an_unstable_system():
    with pytest.raises(lr.AssumptionError, match="not stable"):
        hankel_singular_values(control.tf([1], [1, -1.2], 0.1))
    assert hankel_singular_values(control.ss([], [], [], [[2.0]], 0.1)).size == 0

"""Pure delays of discrete systems and the diagonal delay factorization (thesis 8.2–8.4)."""

import control
import numpy as np
import pytest

import lmirobust as lr
from lmirobust.delays import add_delays, delay_factorization, delay_samples, delay_system


def _at(sys, z):
    return np.atleast_2d(sys(z))


def test_delay_samples_are_integers_or_refused():
    assert delay_samples(0.6, 0.2) == 3 and delay_samples(0.0, 0.1) == 0
    with pytest.raises(lr.InvalidOptionError, match="not an integer multiple"):
        delay_samples(0.25, 0.1)


@pytest.mark.parametrize("k, size", [(0, 1), (1, 2), (4, 3)])
def test_delay_system_is_z_to_the_minus_k(k, size):
    D = delay_system(k, 0.1, size)
    assert D.nstates == k * size
    for z in (np.exp(0.3j), 0.7 + 0.2j):
        np.testing.assert_allclose(_at(D, z), z ** -k * np.eye(size), rtol=1e-12)
    with pytest.raises(lr.InvalidOptionError, match="non-negative integer"):
        delay_system(-1, 0.1)


def test_add_delays_multiplies_rows_and_columns():
    G = control.ss(control.tf([[[1.0], [0.5, 0.1]], [[0.2], [1.0]]], [[[1, -0.5], [1, 0.3]], [[1, 0.1], [1, -0.2]]], 0.1))
    Gd = add_delays(G, input_delays=[2, 0], output_delays=[1, 3])
    z = np.exp(0.9j)
    want = np.diag([z ** -1, z ** -3]) @ _at(G, z) @ np.diag([z ** -2, 1])
    np.testing.assert_allclose(_at(Gd, z), want, rtol=1e-10)
    with pytest.raises(lr.DimensionError, match="input delays"):
        add_delays(G, input_delays=[1])


def test_factorization_of_a_diagonal_plant_keeps_each_delay():
    # G = diag(z^-3 g1, z^-5 g2) with relative degrees 1 and 1: G_plus = diag(z^-4, z^-6), G_minus^-1 = G^-1 G_plus
    g1, g2 = control.tf([0.4], [1, -0.6], 1.0), control.tf([0.2, 0.1], [1, -0.3, 0.02], 1.0)
    G = add_delays(control.ss(control.append(control.ss(g1), control.ss(g2))), input_delays=[3, 5])
    f = delay_factorization(G)
    assert f.delays.tolist() == [4, 6]
    z = np.exp(0.4j)
    np.testing.assert_allclose(_at(f.G_plus, z), np.diag([z ** -4, z ** -6]), rtol=1e-12)
    # G_minus^-1 · G_minus = I with G_minus = G_plus^-1 G (the factorization recomposed)
    G_minus = np.diag([z ** 4, z ** 6]) @ _at(G, z)
    np.testing.assert_allclose(_at(f.inverse, z) @ G_minus, np.eye(2), atol=1e-9)


def test_factorization_refuses_what_has_no_inverse():
    with pytest.raises(lr.DimensionError, match="square"):
        delay_factorization(control.ss(control.tf([[[1.0], [1.0]]], [[[1, 0.5], [1, 0.2]]], 1.0)))
    singular = control.tf([[[1.0], [1.0]], [[1.0], [1.0]]], [[[1, 0.5], [1, 0.5]], [[1, 0.5], [1, 0.5]]], 1.0)
    with pytest.raises(lr.AssumptionError, match="singular"):
        delay_factorization(control.ss(singular))


@pytest.mark.xfail(strict=True, reason="known limitation: the transfer-function entries come from python-control's "
                   "conversion, whose round-off grows with the realization's conditioning (cond 1e4: spurious "
                   "coefficients of 1e-11 in zero entries and 1.5e-10 relative at the top of a numerator), above the "
                   "fixed thresholds of delays._siso/_trim; the factorization gives delays [5, 6] for [4, 6]")
def test_factorization_is_the_same_in_ill_conditioned_state_coordinates(rng):
    # the round-off test of a structurally zero entry must not depend on the realization
    g1, g2 = control.tf([0.4], [1, -0.6], 1.0), control.tf([0.2, 0.1], [1, -0.3, 0.02], 1.0)
    G = add_delays(control.ss(control.append(control.ss(g1), control.ss(g2))), input_delays=[3, 5])
    n = G.nstates
    Q, _ = np.linalg.qr(rng.standard_normal((n, n)))
    T = Q @ np.diag(np.logspace(0, 4, n))                               # condition 1e4
    Ti = np.linalg.inv(T)
    moved = control.ss(Ti @ G.A @ T, Ti @ G.B, G.C @ T, G.D, G.dt)
    f, g = delay_factorization(G), delay_factorization(moved)
    assert f.delays.tolist() == g.delays.tolist() == [4, 6]
    z = np.exp(0.4j)
    np.testing.assert_allclose(_at(g.inverse, z), _at(f.inverse, z), rtol=1e-6)

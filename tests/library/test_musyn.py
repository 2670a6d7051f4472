"""D-K iteration and the stable, minimum-phase fits of the D-scalings."""

import control
import numpy as np
import pytest

import lmirobust as lr
from lmirobust.design.dfit import fit_magnitude, step_up

def test_step_up_gives_roots_inside_the_circle(rng):
    for _ in range(50):
        k = np.tanh(3 * rng.standard_normal(rng.integers(1, 7)))
        assert np.all(np.abs(np.roots(step_up(k))) < 1)


@pytest.mark.parametrize("order", [1, 2, 3])
def test_fit_recovers_a_known_scaling(order):
    """Data from a known stable minimum-phase d(z) of the same order are fitted to round-off."""
    true = {1: control.tf([2.0, -1.6], [1.0, -0.5], 1.0),
            2: control.tf([1.0, -0.5, 0.1], [1.0, -1.2, 0.5], 1.0),
            3: control.tf([1.0, -0.99], [1.0, -0.2], 1.0) * control.tf([1.0, 0.3, 0.2], [1.0, -1.0, 0.9], 1.0)}[order]
    theta = np.logspace(-3, 0, 150) * np.pi
    data = np.abs(true(np.exp(1j * theta)))
    fit = fit_magnitude(theta, data, order, 1.0)
    assert fit.fit_error < 1e-6
    assert np.all(np.abs(fit.poles()) < 1) and np.all(np.abs(fit.zeros()) < 1)


def test_fit_error_does_not_grow_with_order(rng):
    theta = np.logspace(-4, 0, 120) * np.pi
    data = np.exp(np.sin(3 * np.log(theta)) + 0.3 * rng.standard_normal(theta.size))
    errors = [np.sqrt(np.mean(np.log(np.abs(fit_magnitude(theta, data, n, 1.0)(np.exp(1j * theta))) / data) ** 2))
              for n in range(4)]
    assert all(b <= a * (1 + 1e-6) for a, b in zip(errors, errors[1:]))


def test_dk_by_lmi_on_a_small_problem():
    """SISO robust performance: plant 1/(s+1) with 10 %..100 % multiplicative uncertainty, T = 0.1."""
    dt = 0.1
    G = lr.c2d(control.ss(control.tf([1.0], [1.0, 1.0])), dt, method="zoh")
    wi = lr.discretize_weight(control.tf([1.0, 0.2], [0.5, 2.0]), dt)
    wp = lr.performance_weight(2.0, 0.3, 1e-2, dt)
    # inputs [w_Δ, w_P, u], outputs [z_Δ, z_P, y]: z_Δ = wi u, e = G(u + w_Δ) + w_P, z_P = wp e, y = −e
    static = lambda M: control.ss(np.zeros((0, 0)), np.zeros((0, M.shape[1])), np.zeros((M.shape[0], 0)), M, dt)  # noqa: E731
    H = static(np.array([[0, 0, 1.0], [0, 1.0, 0], [0, -1.0, 0]])) + static(np.array([[0], [1.0], [-1.0]])) * G * \
        static(np.array([[1.0, 0, 1.0]]))
    P = control.append(wi, wp, static(np.eye(1))) * H
    with pytest.warns(lr.LmiRobustWarning, match="max_iter=2 reached"):
        result = lr.musyn(P, 1, 1, [[1, 1], [1, 1]], order=1, method="lmi", max_iter=2)
    assert result.method == "lmi"
    assert result.history[-1]["mu_peak"] <= result.history[0]["mu_peak"] * (1 + 1e-3)
    assert result.mu_peak <= result.gamma * (1 + 1e-6)

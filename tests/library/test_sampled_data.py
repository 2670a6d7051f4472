"""The sampled-data loop: continuous plant, ZOH, discrete controller (thesis §4.5.1)."""

import control
import numpy as np
import pytest

import lmirobust as lr
from lmirobust.sampled_data import closed_loop_at_samples, error_feedback, sampled_step, zoh_substeps
from conftest import resonant_lag_continuous

S = control.tf("s")


def test_zoh_substeps_equal_the_matrix_exponential_of_the_augmented_system():
    A, B, h = np.array([[0.0, 1.0], [-4.0, -0.6]]), np.array([[0.0], [1.0]]), 0.05
    Phi, Gamma = zoh_substeps(A, B, h, 4)
    from scipy.linalg import expm

    for j in range(5):
        M = expm(np.block([[A, B], [np.zeros((1, 3))]]) * j * h)
        np.testing.assert_allclose(Phi[j], M[:2, :2], atol=1e-13)
        np.testing.assert_allclose(Gamma[j], M[:2, 2:], atol=1e-13)


def test_loop_at_the_samples_equals_python_control_feedback():
    G = resonant_lag_continuous()
    K = lr.c2d(1.5 + 0.4 / S, 0.1, method="bilinear")
    loop = closed_loop_at_samples(G, error_feedback(K))
    ref = control.feedback(control.sample_system(G, 0.1, "zoh") * K, 1)
    for z in (np.exp(0.2j), np.exp(2.0j), 1.3):
        np.testing.assert_allclose(np.atleast_2d(loop(z))[0, 0], np.squeeze(ref(z)), rtol=1e-9)


def test_step_of_a_first_order_loop_reaches_its_closed_form():
    # plant 1/(s + 1), K = k (static): at the samples y_{j+1} = a y_j + (1 − a) k (r − y_j), a = e^{−T}
    k, T = 0.5, 0.2
    resp = sampled_step(control.ss(1 / (S + 1)), error_feedback(control.ss([], [], [], [[k]], T)), duration=10,
                        oversample=4)
    a = np.exp(-T)
    y = resp.y[resp.samples, 0]
    pole, final = a - (1 - a) * k, k / (1 + k)
    start = -final                                               # steady state for r = −1
    np.testing.assert_allclose(y, final + (start - final) * pole ** np.arange(y.size), atol=1e-12)


def test_bad_loops_are_refused():
    K = error_feedback(control.ss([], [], [], [[1.0]], 0.1))
    with pytest.raises(lr.TimebaseError, match="continuous"):
        closed_loop_at_samples(control.ss(control.tf([1], [1, -0.5], 0.1)), K)
    with pytest.raises(lr.AssumptionError, match="strictly proper"):
        closed_loop_at_samples(control.ss(control.tf([1, 0], [1, 1])), K)
    with pytest.raises(lr.DimensionError, match="inputs"):
        closed_loop_at_samples(resonant_lag_continuous(), control.ss([], [], [], [[1.0]], 0.1))

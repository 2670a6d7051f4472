"""Generic figures: singular values and μ plots (matplotlib, Agg)."""

import control
import matplotlib
import numpy as np

import lmirobust as lr
from lmirobust.plotting import mu_plot, sigma_plot, singular_values

matplotlib.use("Agg")


def test_singular_values_are_those_of_the_frequency_response():
    G = control.ss(control.tf([[[1.0], [0.5]], [[0.2, 0.1], [1.0]]], [[[1, -0.5], [1, 0.3]], [[1, 0.1], [1, -0.2]]],
                              0.1))
    omega = np.array([0.1, 3.0, 20.0])
    got = singular_values(G, omega)
    for row, w in zip(got, omega):
        np.testing.assert_allclose(row, np.linalg.svd(np.atleast_2d(G(np.exp(1j * w * 0.1))), compute_uv=False),
                                   rtol=1e-12)


def test_sigma_plot_marks_the_hinf_peak():
    import matplotlib.pyplot as plt

    G = control.tf([0.1, 0.05], [1, -1.6, 0.8], 0.1)
    norm = lr.hinf_norm(G)
    fig = sigma_plot(G, norm, title="lightly damped")
    ax = fig.axes[0]
    assert ax.get_title() == "lightly damped"
    peaks = [max(np.max(line.get_ydata()) for line in ax.get_lines())]
    assert np.isclose(max(peaks), norm.value, rtol=1e-6) or np.isclose(max(peaks), 20 * np.log10(norm.value), rtol=1e-6)
    plt.close(fig)


def test_mu_plot_draws_both_bounds():
    import matplotlib.pyplot as plt

    M = control.ss(control.tf([[[0.5], [0.2]], [[0.1], [0.4]]], [[[1, -0.3], [1, -0.3]], [[1, -0.3], [1, -0.3]]], 0.1))
    sweep = lr.mu_sweep(M, [[1, 1], [1, 1]], np.logspace(-1, 1.4, 12))
    fig = mu_plot(sweep, title="μ")
    assert len(fig.axes[0].get_lines()) >= 2
    plt.close(fig)

"""Generic figures: singular values and μ plots (matplotlib, Agg)."""

import control
import matplotlib
import numpy as np

import lmirobust as lr
from lmirobust.plotting import mu_plot, sigma_plot, singular_values

matplotlib.use("Agg")


def test_singular_values_are_those_of_the_frequency_response():
    G = lr.tf2ss(control.tf([[[1.0], [0.5]], [[0.2, 0.1], [1.0]]], [[[1, -0.5], [1, 0.3]], [[1, 0.1], [1, -0.2]]],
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


def test_saved_figures_keep_their_axis_labels_and_sensible_limits(tmp_path):
    """A saved μ or σ plot keeps its x-label inside the figure (constrained layout), and a σ̲ that is
    numerically zero does not stretch the axis to 1e-16."""
    import matplotlib.pyplot as plt

    M = control.ss(np.diag([0.5, -0.3]), np.eye(2), np.eye(2), np.zeros((2, 2)), 0.1)
    sweep = lr.mu_sweep(M, [[1, 1], [1, 1]], omega=np.logspace(-2, 1.4, 30))
    rank_one = control.ss([[0.5]], [[1.0, 1.0]], [[1.0], [1.0]], np.zeros((2, 2)), 0.1)   # σ̲ ≡ 0
    for fig in (mu_plot(sweep), sigma_plot(rank_one)):
        fig.savefig(tmp_path / "f.png")
        box, label = fig.bbox, fig.axes[0].xaxis.label.get_window_extent()
        assert box.y0 <= label.y0 and label.y1 <= box.y1 and box.x0 <= label.x0 and label.x1 <= box.x1
        plt.close(fig)
    fig = sigma_plot(rank_one)
    assert fig.axes[0].get_ylim()[0] > 1e-9
    plt.close(fig)

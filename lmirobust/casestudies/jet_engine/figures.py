"""The figures of the jet-engine study (thesis Figs 9.12–9.18)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ...plotting import singular_values
from .study import failure_scenario

__all__ = ["write_figures", "design_figures"]


def write_figures(study, folder) -> list:
    """:func:`design_figures` of a :class:`~.study.JetEngineStudy` (its design and reduced controller)."""
    return design_figures(study.result, study.reduction.reduced, folder)


def design_figures(result, reduced, folder) -> list:
    """The figures of §9.6.2 for a 4-DOF design: Figs 9.12–9.13, 9.15–9.18 (maps and the failure scenario).

    Writes ``maps.png`` (σ of ``T_yp_wc``, ``T_i``, ``T_ηn_a``, ``T_ηw_c``) and ``scenario.png``
    (command, failures, plant outputs and diagnostic output, full and reduced controller) to ``folder``.

    Returns
    -------
    list of pathlib.Path
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    dt = result.controller.dt
    omega = np.logspace(-1, np.log10(0.95 * np.pi / dt), 300)
    fig, axes = plt.subplots(2, 2, figsize=(10, 7), layout="constrained")
    for ax, (key, title) in zip(axes.flat, [("T_yp_wc", "command → output (Fig. 9.14)"),
                                            ("Ti", "input complementary sensitivity (Fig. 9.13)"),
                                            ("T_eta_na", "failure → diagnostic (Fig. 9.17)"),
                                            ("T_eta_wc", "command → diagnostic (Fig. 9.18)")]):
        ax.semilogx(omega, 20 * np.log10(singular_values(result.maps[key], omega)))
        ax.set_title(title)
        ax.set_xlabel("ω (rad/s)")
        ax.set_ylabel("σ (dB)")
        ax.grid(True, which="both", alpha=0.3)
    paths = [folder / "maps.png"]
    fig.savefig(paths[0], dpi=110)
    plt.close(fig)
    full, small = failure_scenario(result), failure_scenario(result, reduced)
    fig, axes = plt.subplots(3, 1, figsize=(9, 8), sharex=True, layout="constrained")
    axes[0].plot(full["t"], full["w_c"].T, "--")
    axes[0].plot(full["t"], full["n_a"].T)
    axes[0].set_title("command (dashed) and actuator failures (Fig. 9.15)")
    axes[1].plot(full["t"], full["y_p"].T)
    axes[1].plot(small["t"], small["y_p"].T, "k:", lw=1)
    axes[1].set_title(f"plant outputs (dotted: reduced controller, {reduced.nstates} states)")
    axes[2].plot(full["t"], full["eta"].T)
    axes[2].plot(small["t"], small["eta"].T, "k:", lw=1)
    axes[2].set_title("diagnostic output η (Fig. 9.16)")
    axes[2].set_xlabel("t (s)")
    for ax in axes:
        ax.grid(True, alpha=0.3)
    paths.append(folder / "scenario.png")
    fig.savefig(paths[1], dpi=110)
    plt.close(fig)
    return paths

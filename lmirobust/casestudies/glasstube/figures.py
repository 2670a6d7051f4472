"""The figures of the glass-tube study (thesis Figs 8.15–8.28) for a :class:`~.study.GlassTubeStudy`."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ...plotting import clip_log_limits
from . import plant
from .comparison import baseline, baseline_loop, robustness_bounds, sigma_curves
from .designs import bank as bank_models
from .designs import step_responses

__all__ = ["step_figure", "sigma_figure", "trend_figure", "write_figures"]


def step_figure(study):
    """Fig. 8.19–8.24 style: the two step responses (outputs and inputs) on every bank model."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(10, 6), sharex=True, layout="constrained")
    models = bank_models(study.measure)
    for name in sorted(models, key=lambda n: n == "true"):        # the true process last, on top of the bank
        loop = study.design.loop(models[name])
        if not loop.stable:
            continue
        t, responses = step_responses(loop, study.measure)
        style = {"lw": 1.4, "zorder": 3} if name == "true" else {"lw": 0.8, "zorder": 2}
        for k, (y, u) in enumerate(responses):
            axes[0, k].plot(t / 60, y.T, color="C0" if name == "true" else "0.6", **style)
            axes[1, k].plot(t / 60, u.T, color="C1" if name == "true" else "0.7", **style)
    for k, title in enumerate(("WT step 0.2 mm", "OD step 1.0 mm")):
        axes[0, k].set_title(title)
        axes[1, k].set_xlabel("t (min)")
    axes[0, 0].set_ylabel("WT, OD (mm)")
    axes[1, 0].set_ylabel("MP, DS")
    fig.suptitle(f"Measure {study.measure}, Type {study.tracking_type}: steps on the bank (true process coloured)")
    return fig


def sigma_figure(study):
    """Figs 8.15–8.17: σ of S and T of both controllers and the robust-stability bounds (nominal model)."""
    import matplotlib.pyplot as plt

    omega = np.logspace(-4, np.log10(np.pi / plant.SAMPLE_TIME), 300)
    lq = baseline(study.measure)
    fig, axes = plt.subplots(1, 3, figsize=(13, 4), layout="constrained")
    for label, loop, style in (("2-DOF IMC", study.design.loop(), "-"),
                               ("LQ-IMF", baseline_loop(lq, study.measure), "--")):
        curves = sigma_curves(loop, omega)
        for ax, key in zip(axes[:2], ("S", "T")):
            ax.loglog(omega, curves[key][:, 0], style, label=f"{label} σ̄")
            ax.loglog(omega, curves[key][:, 1], style, lw=0.7, label=f"{label} σ̲")
    for ax, key in zip(axes[:2], ("S", "T")):
        clip_log_limits(ax, [line.get_ydata() for line in ax.get_lines()])
        ax.set_title(f"{key} (output)")
        ax.set_xlabel("ω (rad/s)")
        ax.legend(fontsize=7)
    bounds = robustness_bounds(study.design.result.controller, study.design.internal_model, omega)
    axes[2].loglog(omega, bounds["additive"], label="additive 1/σ̄(Q₂)")
    axes[2].loglog(omega, bounds["multiplicative"], label="multiplicative 1/σ̄(G̃Q₂)")
    clip_log_limits(axes[2], [bounds["additive"], bounds["multiplicative"]])
    axes[2].set_title("robust-stability bounds (Fig. 8.17)")
    axes[2].set_xlabel("ω (rad/s)")
    axes[2].legend(fontsize=7)
    return fig


def trend_figure(study):
    """Figs 8.26–8.28: the outputs under a slow ramp disturbance, open and closed loop."""
    import matplotlib.pyplot as plt

    tr = study.trend
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.5), layout="constrained")
    for k, name in enumerate(("WT", "OD")):
        axes[k].plot(tr["t"] / 60, tr["open"][k], "k--", lw=0.8, label="open loop")
        axes[k].plot(tr["t"] / 60, tr["closed"][k], label=f"Type {study.tracking_type}")
        axes[k].set_title(f"{name}: ramp disturbance")
        axes[k].set_xlabel("t (min)")
        axes[k].legend(fontsize=8)
    return fig


def write_figures(study, folder) -> list:
    """Write the step, sigma and trend figures as PNG files into ``folder``; returns the paths."""
    import matplotlib
    import matplotlib.pyplot as plt

    matplotlib.use("Agg")
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, make in (("steps", step_figure), ("sigma", sigma_figure), ("trend", trend_figure)):
        fig = make(study)
        path = folder / f"glasstube-m{study.measure}-type{study.tracking_type}-{name}.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        paths.append(path)
    return paths


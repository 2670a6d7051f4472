"""Matplotlib figures.  Import this module only when plotting: matplotlib is loaded lazily."""

from __future__ import annotations

import numpy as np

from . import _validation as V
from ._frequency import frequency_response

__all__ = ["singular_values", "sigma_plot", "mu_plot"]


def singular_values(sys, omega) -> np.ndarray:
    """Singular values of ``G(e^{jωT})`` at each ω (rad/s); shape ``(len(omega), min(p, m))``."""
    ss = V.discrete_system(sys)
    dt = V.sample_time(ss)
    A, B, C, D = (np.asarray(M, dtype=float) for M in (ss.A, ss.B, ss.C, ss.D))
    return np.array([np.linalg.svd(frequency_response(A, B, C, D, w * dt), compute_uv=False) for w in omega])


def sigma_plot(sys, norm=None, omega=None, ax=None, title: str | None = None):
    """Singular-value plot of a discrete system up to the Nyquist frequency, with the H∞ peak marked.

    Parameters
    ----------
    sys : system
        Discrete-time system.
    norm : NormResult, optional
        An H∞ result whose ``value`` and ``frequency`` are marked.
    omega : array, optional
        Frequencies in rad/s (default: 800 log-spaced points up to π/dt, plus the peak).
    ax : matplotlib Axes, optional
    title : str, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, ax = _figure(ax)
    ss = V.discrete_system(sys)
    T = V.sample_time(ss)
    nyquist = np.pi / T
    if omega is None:
        omega = np.logspace(np.log10(_lowest_frequency(ss, T, nyquist)), np.log10(nyquist), 800)
        if norm is not None and norm.frequency:
            omega = np.unique(np.append(omega, norm.frequency))
    omega = np.asarray(omega, dtype=float)
    sv = singular_values(ss, omega)
    ax.loglog(omega, sv, color="tab:blue", lw=1.2)
    if norm is not None and np.isfinite(norm.value):
        if norm.frequency:
            w, level, where = norm.frequency, norm.value, f"{norm.frequency:.4g} rad/s"
        else:   # a peak at DC is off a logarithmic axis: mark the curve's left end, which has reached it
            w, level, where = omega[0], float(np.max(sv[0])), "ω = 0 (DC; the curve's left end)"
        ax.plot([w], [level], "o", color="tab:red", label=f"H∞ peak {norm.value:.6g} at {where}")
        ax.axhline(norm.value, color="tab:red", lw=0.6, ls="--")
        ax.legend(loc="best", fontsize=8)
    ax.axvline(nyquist, color="0.5", lw=0.6, ls=":")
    unit = "rad/sample (dt=True: T = 1)" if ss.dt is True else "rad/s"
    ax.set_xlabel(f"frequency ω [{unit}] (Nyquist π/T dotted)")
    ax.set_ylabel(r"singular values $\sigma_i(G(e^{j\omega T}))$")
    ax.grid(True, which="both", alpha=0.3)
    if title:
        ax.set_title(title)
    clip_log_limits(ax, sv)
    return fig


def clip_log_limits(ax, values, decades: float = 8.0) -> None:
    """Limit a logarithmic y axis to the curves' meaningful range: at most ``decades`` below the largest value
    (a numerically zero σ̲ of 1e-16 would otherwise squeeze every curve into the top of the panel) and at most
    four decades above the 90th percentile (a bound that runs off to 1e13 near a zero)."""
    parts = values if isinstance(values, (list, tuple)) else [values]
    v = np.concatenate([np.ravel(np.asarray(x, dtype=float)) for x in parts]) if parts else np.zeros(0)
    v = v[np.isfinite(v) & (v > 0)]
    if v.size == 0:
        return
    top = min(float(v.max()), 1e4 * float(np.percentile(v, 90)))
    bottom = max(float(v.min()), top * 10.0 ** -decades)
    ax.set_ylim(bottom / 1.5, top * 1.5)


def _lowest_frequency(ss, T, nyquist) -> float:
    """Left end of the default grid: 1e-4·Nyquist, or lower so that the slowest mode has settled (DC reached)."""
    low = nyquist * 1e-4
    poles = np.linalg.eigvals(np.asarray(ss.A, dtype=float)) if ss.nstates else np.zeros(0)
    rates = np.abs(np.log(poles[np.abs(poles) > 0].astype(complex))) / T   # |ln λ|/T: the mode's |s| in rad/s
    rates = rates[rates > 0]
    return float(min(low, 1e-2 * rates.min())) if rates.size else low


def mu_plot(sweep, ax=None, title: str | None = None, label: str | None = None, color: str | None = None):
    """μ upper and lower bounds of a :class:`~lmirobust.results.MuSweep` against frequency, peak marked.

    ``label`` prefixes the legend entries and ``color`` sets the line colour, so several sweeps can
    share one axis.

    Parameters
    ----------
    sweep : MuSweep
        From :func:`lmirobust.mu_sweep`.
    ax : matplotlib.axes.Axes, optional
        Axis to draw on (a new figure otherwise).
    title : str, optional
        Axis title.
    label : str, optional
        Prefix of the legend entries.
    color : str, optional
        Colour of both curves.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, ax = _figure(ax)
    omega = np.asarray(sweep.omega)
    keep = omega > 0
    prefix = f"{label}: " if label else ""
    upper_line, = ax.semilogx(omega[keep], np.asarray(sweep.upper)[keep], color=color, lw=1.4,
                              label=f"{prefix}μ upper bound")
    colour = upper_line.get_color()
    if np.any(np.isfinite(sweep.lower)):
        ax.semilogx(omega[keep], np.asarray(sweep.lower)[keep], color=colour, lw=1.0, ls="--", alpha=0.7,
                    label=f"{prefix}μ lower bound")
    if sweep.peak_frequency > 0:
        ax.plot([sweep.peak_frequency], [sweep.peak_upper], "o", color=colour,
                label=f"{prefix}peak {sweep.peak_upper:.4g} at {sweep.peak_frequency:.3g} rad/s")
    ax.set_xlabel("frequency (rad/s)")
    ax.set_ylabel("μ")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="best")
    if title:
        ax.set_title(title)
    return fig


def _figure(ax):
    """``(figure, axes)``: a new 6.4×4 figure with constrained layout when ``ax`` is None (matplotlib imported
    lazily); a given ``ax`` keeps its figure's layout."""
    if ax is not None:
        return ax.figure, ax
    import matplotlib.pyplot as plt

    return plt.subplots(figsize=(6.4, 4.0), layout="constrained")      # labels kept whole by savefig

"""The figures of the IFAC 1993 study: the benchmark's output and input windows (§4.2.2)."""

from __future__ import annotations

__all__ = ["benchmark_plot"]


def benchmark_plot(result, title: str = ""):
    """The benchmark's windows (§4.2.2): every run's output, bands ±1.2 (dotted) and ±1.5 (dashed).

    Parameters
    ----------
    result : BenchmarkResult or sequence of BenchmarkResult
        One result: its output window and its plant input below.  Several (e.g. one per stress
        level, as the benchmark asks): one output window each, side by side.
    title : str

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    results = [result] if not isinstance(result, (list, tuple)) else list(result)
    if len(results) == 1:
        fig, (ax_y, ax_u) = plt.subplots(2, 1, figsize=(8, 6), sharex=True, height_ratios=(2, 1),
                                         layout="constrained")
        _output_window(ax_y, results[0])
        for u in results[0].u:
            ax_u.plot(results[0].t, u, lw=0.6)
        for sign in (1, -1):
            ax_u.axhline(5 * sign, color="grey", ls="--", lw=0.8)
        ax_u.set_ylabel("input u")
        ax_u.set_xlabel("time (s)")
        axes = [ax_y]
    else:
        fig, axes = plt.subplots(1, len(results), figsize=(4.5 * len(results), 3.8), sharey=True,
                                 layout="constrained")
        for ax, res in zip(axes, results):
            _output_window(ax, res)
            ax.set_xlabel("time (s)")
    if title:
        fig.suptitle(title)
    return fig


def _output_window(ax, result):
    for y in result.y:
        ax.plot(result.t, y, lw=0.7)
    ax.plot(result.t, result.r[0], "k", lw=0.8)
    for level, style in ((1.2, ":"), (1.5, "--")):
        for sign in (1, -1):
            ax.axhline(sign * level, color="grey", ls=style, lw=0.8)
    ax.set_xlim(0, result.t[-1])
    ax.set_ylim(-1.6, 1.6)
    ax.set_ylabel("output y")
    ax.set_title(f"stress level {result.stress}, {result.runs} runs", fontsize=10)

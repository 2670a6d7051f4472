"""Robust performance of an H∞ design by μ, then μ-synthesis by D-K iteration (thesis §2.4.5).

The LV distillation column of Skogestad & Postlethwaite §8.12 with input uncertainty and a sensitivity
weight, discretised with T = 0.1 min. Run:  python examples/mu_distillation.py [--plot mu.png]
"""

import argparse
import warnings

import numpy as np

import lmirobust as lr
from lmirobust.casestudies import distillation_robust_performance


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--plot", help="write the μ plot of both controllers to this PNG file")
    parser.add_argument("--iterations", type=int, default=4)
    args = parser.parse_args(argv)

    problem = distillation_robust_performance(dt=0.1)
    hinf = lr.hinf_syn(problem.plant, problem.nmeas, problem.ncon, method="riccati")
    N = lr.lft(problem.plant, hinf.controller, problem.nmeas, problem.ncon)
    omega = lr.mu.frequency_grid(problem.plant, n=150)
    analysis = lr.robust_performance(N, problem.uncertainty_blocks, problem.nperf_in, problem.nperf_out, omega)
    print(f"H-inf controller (γ = {hinf.gamma:.6f}):")
    print("  " + analysis.summary().replace("\n", "\n  "))

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", lr.LmiRobustWarning)
        dk = lr.musyn(problem.plant, problem.nmeas, problem.ncon, problem.blocks, omega, order=4,
                      method="riccati", max_iter=args.iterations)
    print("D-K iteration:")
    for h in dk.history:
        print(f"  {h['iteration']}: scaled γ {h['gamma']:.6f}, peak μ {h['mu_peak']:.6f}, K order "
              f"{h['controller_order']}")
    print(f"  {dk.stop_reason}")
    print(f"  final peak μ {dk.mu_peak:.6f} (LMI check at the peak: {dk.mu_sweep.peak_check.crosscheck.summary()})")
    flat = lambda s: float(np.min(s.upper) / np.max(s.upper))  # noqa: E731
    print(f"  flatness min/max of μ: H-inf {flat(analysis.robust_performance):.3f}, D-K {flat(dk.mu_sweep):.3f}")

    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        from lmirobust.plotting import mu_plot

        fig = mu_plot(analysis.robust_performance, title="μ (robust performance): H∞ and D-K controllers",
                      label="H∞")
        mu_plot(dk.mu_sweep, ax=fig.axes[0], label="D-K")
        fig.savefig(args.plot, dpi=120)
        print(f"wrote {args.plot}")


if __name__ == "__main__":
    main()

"""Disk margins and the gap metrics at n = 8 and 32 states, against the μ sweep and grids they replace (issue 35).

Run on demand:  python benchmarks/bench_margins.py [--sizes 8 32] [--repeat 3] [--grid 2000]

For random stable loops L = P·C of each order (P random, C a static gain that stabilises), in one process:

* SISO ``lr.diskmargin`` (one pencil H∞ norm of S − I/2) against python-control's ``disk_margins`` on a
  frequency grid of ``--grid`` points (the baseline: same loop, same process) — time ratio and the relative
  gap of α (the grid can only overestimate the margin);
* 2×2 ``lr.diskmargin`` (loop-at-a-time and the multiloop bracket) against the ``mu_sweep`` it calls (the μ sweep
  is the baseline the multiloop certificate adds one scaled H∞ norm to);
* ``lr.gapmetric`` (ν-gap by the pencil with the winding number from a generalized eigenvalue problem, gap by two
  H∞ model-matching syntheses) between the plant and a perturbed copy, against the chordal distance on the grid.
"""

from __future__ import annotations

import argparse

import control
import numpy as np

import lmirobust as lr
from bench_norms import best_time                  # run as a script: benchmarks/ is on the path


def random_plant(n: int, m: int, seed: int) -> control.StateSpace:
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((n, n))
    A *= 0.9 / np.max(np.abs(np.linalg.eigvals(A)))
    return control.ss(A, rng.standard_normal((n, m)), rng.standard_normal((m, n)) / np.sqrt(n), np.zeros((m, m)), 0.1)


def stabilising_gain(P, seed: int):
    """A static negative-feedback gain k·I that keeps the loop stable (shrunk until it does)."""
    k = 0.5
    while k > 1e-6:
        S = control.feedback(P, k * np.eye(P.ninputs))
        if np.max(np.abs(np.linalg.eigvals(S.A))) < 0.99:
            return k
        k /= 2
    return 0.0


def chordal_grid(P1, P2, grid: int) -> float:
    """max over a frequency grid of the SISO chordal distance (no winding check: a grid value, not the ν-gap)."""
    z = np.exp(1j * np.linspace(0, np.pi, grid))
    g1, g2 = (np.array([complex(np.squeeze(P(zi))) for zi in z]) for P in (P1, P2))
    return float(np.max(np.abs(g1 - g2) / np.sqrt((1 + np.abs(g1) ** 2) * (1 + np.abs(g2) ** 2))))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", nargs="+", type=int, default=[8, 32])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--grid", type=int, default=2000)
    args = parser.parse_args(argv)
    omega = np.linspace(1e-3, np.pi / 0.1, args.grid)
    for n in args.sizes:
        P = random_plant(n, 1, seed=n)
        k = stabilising_gain(P, n)
        L = k * P
        t_ours, ours = best_time(lambda: lr.diskmargin(L), args.repeat)
        t_pc, pc = best_time(lambda: control.disk_margins(L, omega), args.repeat)
        alpha_grid = float(np.min(pc[0])) if np.ndim(pc[0]) else float(pc[0])
        print(f"n={n} SISO: diskmargin {t_ours * 1e3:.1f} ms (α {ours.alpha:.6g}), python-control disk_margins on "
              f"{args.grid} points {t_pc * 1e3:.1f} ms (α {alpha_grid:.6g}); ratio {t_ours / t_pc:.2f}, "
              f"grid − pencil {alpha_grid - ours.alpha:+.1e}")

        P2 = random_plant(n, 2, seed=100 + n)
        L2 = stabilising_gain(P2, n) * P2
        t_mimo, mimo = best_time(lambda: lr.diskmargin(L2), args.repeat)
        m = L2.ninputs
        S = control.feedback(control.ss([], [], [], np.eye(m), L2.dt), L2)
        M = S + control.ss([], [], [], -0.5 * np.eye(m), L2.dt)
        t_sweep, _ = best_time(lambda: lr.mu_sweep(M, [[1, 1]] * m, lower=True, check=False, progress=False),
                               args.repeat)
        print(f"n={n} 2x2: diskmargin {t_mimo:.2f} s (multiloop α in [{mimo.alpha:.4g}, {mimo.upper:.4g}]), "
              f"its μ sweep alone {t_sweep:.2f} s; ratio {t_mimo / t_sweep:.2f}")

        rng = np.random.default_rng(n)
        Pp = control.ss(P.A * (1 + 0.01 * rng.standard_normal(P.A.shape)), P.B, P.C, P.D, P.dt)
        t_gap, gm = best_time(lambda: lr.gapmetric(P, Pp), args.repeat)
        t_nu, nu = best_time(lambda: lr.gapmetric(P, Pp, gap=False), args.repeat)
        t_grid, grid_value = best_time(lambda: chordal_grid(P, Pp, args.grid), args.repeat)
        print(f"n={n} gap metrics: ν-gap {nu.nugap:.6g} in {t_nu * 1e3:.0f} ms, gap {gm.gap:.6g} (both in "
              f"{t_gap:.2f} s); chordal distance on {args.grid} points {grid_value:.6g} in {t_grid * 1e3:.0f} ms "
              f"(ν-gap/grid time {t_nu / t_grid:.2f})")


if __name__ == "__main__":
    main()

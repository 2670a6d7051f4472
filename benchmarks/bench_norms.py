"""Speed of the discrete H∞ norm: pencil vs SLICOT AB13DD (slycot) vs the bounded-real LMI.

Run on demand:  python benchmarks/bench_norms.py [--repeat 7] [--sizes 4 8 16 32 48]

Prints, for random stable MIMO systems (3 inputs, 3 outputs, D ≠ 0) of each
order, the best-of-``repeat`` wall time of each route, the ratios measured in
the same run, and the relative gap of the values.  Target (issue 2): the
pencil within 2x of ab13dd at n = 32, values equal to 1e-8.
"""

from __future__ import annotations

import argparse
import time

import control
import numpy as np

import lmirobust as lr


def random_system(n: int, seed: int) -> control.StateSpace:
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((n, n))
    A *= 0.95 / np.max(np.abs(np.linalg.eigvals(A)))
    return control.ss(A, rng.standard_normal((n, 3)), rng.standard_normal((3, n)), rng.standard_normal((3, 3)), 0.1)


def best_time(fn, repeat: int):
    best, value = np.inf, None
    for _ in range(repeat):
        start = time.perf_counter()
        value = fn()
        best = min(best, time.perf_counter() - start)
    return best, value


def ab13dd_norm(G):
    from slycot import ab13dd
    n = G.nstates
    return ab13dd("D", "I", "N", "D", n, 3, 3, G.A, np.eye(n), G.B, G.C, G.D, 1e-10)[0]


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7)
    parser.add_argument("--sizes", type=int, nargs="+", default=[4, 8, 16, 32, 48])
    parser.add_argument("--lmi-max", type=int, default=48, help="skip the LMI above this order")
    args = parser.parse_args(argv)
    try:
        import slycot  # noqa: F401
        have_slycot = True
    except ImportError:
        have_slycot = False
        print("slycot not installed: no ab13dd baseline")
    print(f"{'n':>3s} {'pencil [ms]':>12s} {'ab13dd [ms]':>12s} {'pencil/ab13dd':>14s} {'LMI [ms]':>10s} "
          f"{'LMI/ab13dd':>11s} {'|pencil-ab13dd|/ab13dd':>23s} {'|LMI-pencil|/pencil':>20s}")
    for n in args.sizes:
        G = random_system(n, seed=n)
        tp, vp = best_time(lambda: lr.hinf_norm(G).value, args.repeat)
        ts, vs = best_time(lambda: ab13dd_norm(G), args.repeat) if have_slycot else (np.nan, np.nan)
        if n <= args.lmi_max:
            tl, vl = best_time(lambda: lr.hinf_norm(G, method="lmi").value, max(1, args.repeat // 3))
        else:
            tl, vl = np.nan, np.nan
        print(f"{n:3d} {1e3 * tp:12.2f} {1e3 * ts:12.2f} {tp / ts:14.2f} {1e3 * tl:10.1f} {tl / ts:11.1f} "
              f"{abs(vp - vs) / vs:23.1e} {abs(vl - vp) / vp:20.1e}")


if __name__ == "__main__":
    main()

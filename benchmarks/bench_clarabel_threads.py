"""Clarabel's threads on the LMI synthesis: ``max_threads`` auto (the solver's default) against one thread.

Run on demand:  python benchmarks/bench_clarabel_threads.py [--sizes 8 16 24] [--reps 2]

For the random generalized plants of ``bench_synthesis.py`` (2 disturbances, 1 control, 2 outputs, 1
measurement) of each order, ``hinf_syn(method="lmi", check=False)`` is timed with clarabel's thread count
left to the solver (0: one per core), with ``max_threads=1`` and with the library's choice by problem size
(:func:`lmirobust.lmi._core.clarabel_threads`), interleaved in one process, best of ``--reps``; the ratio is
the speed-up of one thread.  Prints the clarabel and cvxpy versions measured.
"""

from __future__ import annotations

import argparse
import time
import warnings

import lmirobust as lr
import lmirobust.lmi._core as core
from bench_synthesis import random_plant


def timed(P, threads, reps):
    saved = core.CLARABEL_THREADS
    core.CLARABEL_THREADS = threads
    try:
        best, gamma = float("inf"), None
        for _ in range(reps):
            start = time.perf_counter()
            gamma = lr.hinf_syn(P, 1, 1, method="lmi", check=False).gamma_opt
            best = min(best, time.perf_counter() - start)
        return best, gamma
    finally:
        core.CLARABEL_THREADS = saved


def main(argv=None):
    import clarabel
    import cvxpy

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[8, 16, 24])
    parser.add_argument("--reps", type=int, default=2)
    args = parser.parse_args(argv)
    warnings.simplefilter("ignore")
    print(f"clarabel {clarabel.__version__}, cvxpy {cvxpy.__version__}")
    print(f"{'n':>3s} {'auto [s]':>9s} {'1 thread [s]':>13s} {'ratio':>6s} {'library [s]':>12s} {'γ auto':>14s} "
          f"{'γ 1 thread':>14s}")
    for n in args.sizes:
        P = random_plant(n, seed=n)
        ta, ga = timed(P, 0, args.reps)
        t1, g1 = timed(P, 1, args.reps)
        tl, _ = timed(P, None, args.reps)
        print(f"{n:3d} {ta:9.2f} {t1:13.2f} {ta / t1:6.2f} {tl:12.2f} {ga:14.8g} {g1:14.8g}", flush=True)


if __name__ == "__main__":
    main()

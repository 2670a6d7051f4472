"""MOI cost: one trial over the vertex plants, and one whole design per method, serial vs a 2-process pool.

Run:  python benchmarks/bench_moi.py [--methods pi lqg ...] [--stress 1]

Figures are ratios measured in the same process (pool time / serial time); the pool evaluates the
six vertex plants of one trial in parallel (``moi(executor=...)``), the design step stays serial.
"""

import argparse
import multiprocessing
import os
import time
from concurrent.futures import ProcessPoolExecutor

from lmirobust.casestudies.ifac1993.designs import DURATION, METHODS, design, design_problem
from lmirobust.design.moi.cases import stability_functional, worst_over_plants


def one_trial(method, stress, executor=None, repeat=5):
    problem = design_problem(method, stress)
    built = problem.parameterisation(problem.p0)
    funcs = [q.functional for q in problem.inequalities] + [stability_functional]
    start = time.perf_counter()
    for _ in range(repeat):
        worst_over_plants(built, problem.plants, funcs, DURATION, 10, executor=executor)
    return (time.perf_counter() - start) / repeat


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--methods", nargs="+", default=[m for m in METHODS if m not in ("adaptive", "mu")])
    parser.add_argument("--stress", type=int, default=1)
    args = parser.parse_args()
    os.environ["OPENBLAS_NUM_THREADS"] = "1"          # for the spawned workers (see regenerate.py)
    with ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("spawn")) as pool:
        one_trial("pi", args.stress, pool, 1)                 # start the workers
        print(f"{'method':<15} {'trial serial':>12} {'pool/serial':>11} {'design serial':>13} {'pool/serial':>11} "
              f"{'same result':>11}")
        for method in args.methods:
            serial_trial, pool_trial = one_trial(method, args.stress), one_trial(method, args.stress, pool)
            t0 = time.perf_counter()
            a = design(method, args.stress, max_evaluations=150, tighten=0, restarts=0, progress=False)
            t1 = time.perf_counter()
            b = design(method, args.stress, max_evaluations=150, tighten=0, restarts=0, executor=pool, progress=False)
            t2 = time.perf_counter()
            print(f"{method:<15} {serial_trial:11.3f}s {pool_trial / serial_trial:11.2f} {t1 - t0:12.1f}s "
                  f"{(t2 - t1) / (t1 - t0):11.2f} {str(a.parameters == b.parameters):>11}", flush=True)


if __name__ == "__main__":
    main()

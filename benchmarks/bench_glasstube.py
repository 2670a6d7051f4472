"""Glass-tube study cost: one MOI trial and a whole MOI design per measure, serial vs a 2-process pool.

Run:  python benchmarks/bench_glasstube.py [--measures 1 2 3] [--type 1] [--evaluations 250]

A trial is one Riccati 2-DOF IMC design and the 14 step responses on the 7 bank models plus the
noise and baseline ratios; the pool evaluates the bank models of a trial in parallel
(``tune(executor=...)``), the design step stays serial.  Figures are ratios measured in the same
process (pool time / serial time) and the results are checked equal.  The default budget is that of
``regenerate.py`` (a full design; several minutes per measure and mode).

Measured on the 2-core machine (2026-12-17, Type 1, ``--evaluations 40``), same results in both modes:

=======  ============  ===========  =============  ===========
measure  trial serial  pool/serial  design serial  pool/serial
=======  ============  ===========  =============  ===========
1        2.95 s        0.89         107 s          0.97
2        3.16 s        0.78         113 s          0.89
3        4.32 s        0.77         145 s          0.84
=======  ============  ===========  =============  ===========

The pool shares only the bank evaluation; the Riccati design step of each trial stays serial, so the
gain is 3–23 %.
"""

import argparse
import multiprocessing
import os
import time
from concurrent.futures import ProcessPoolExecutor

from lmirobust.casestudies.glasstube.regenerate import tune, worst_over_bank
from lmirobust.casestudies.glasstube.regenerate import start_point


def one_trial(measure, tracking_type, executor=None, repeat=3):
    p = start_point(measure, tracking_type)
    start = time.perf_counter()
    for _ in range(repeat):
        worst_over_bank(measure, tracking_type, p, executor)
    return (time.perf_counter() - start) / repeat


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--measures", nargs="+", type=int, default=[1, 2, 3])
    parser.add_argument("--type", type=int, default=1)
    parser.add_argument("--evaluations", type=int, default=250)
    args = parser.parse_args()
    os.environ["OPENBLAS_NUM_THREADS"] = "1"          # for the spawned workers (see regenerate.py)
    with ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("spawn")) as pool:
        one_trial(1, args.type, pool, 1)                       # start the workers
        print(f"{'measure':<8} {'trial serial':>12} {'pool/serial':>11} {'design serial':>13} {'pool/serial':>11} "
              f"{'same result':>11}")
        for m in args.measures:
            serial_trial, pool_trial = one_trial(m, args.type), one_trial(m, args.type, pool)
            p0 = start_point(m, args.type)
            t0 = time.perf_counter()
            a = tune(m, args.type, start=p0, max_evaluations=args.evaluations, progress=False)
            t1 = time.perf_counter()
            b = tune(m, args.type, start=p0, max_evaluations=args.evaluations, progress=False, executor=pool)
            t2 = time.perf_counter()
            print(f"{m:<8} {serial_trial:11.2f}s {pool_trial / serial_trial:11.2f} {t1 - t0:12.1f}s "
                  f"{(t2 - t1) / (t1 - t0):11.2f} {str(a.parameters == b.parameters):>11}", flush=True)


if __name__ == "__main__":
    main()

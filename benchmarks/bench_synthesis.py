"""Speed of H∞ synthesis: Riccati γ-iteration vs a bisection over SLICOT SB10DD, and the LMI route.

Run on demand:  python benchmarks/bench_synthesis.py [--sizes 4 8 16 24 30] [--lmi-max 16]

For random generalized plants (2 disturbances, 1 control, 2 performance outputs, 1 measurement)
of each order: the wall time of ``hinf_syn(method="riccati", check=False)``, of a bisection over
SB10DD to the same relative tolerance that accepts a level only when its closed loop is stable
with norm <= γ (as issue 7 requires), and of ``hinf_syn(method="lmi", check=False)``; ratios from
the same run, and the relative gaps of the γ.  Targets (issue 7): Riccati <= 2x the SB10DD
bisection; LMI <= 5 s at 30 states.
"""

from __future__ import annotations

import argparse
import warnings

import control
import numpy as np

import lmirobust as lr
from bench_norms import best_time  # best of repeat: the sub-second routes are timed 3 times


def random_plant(n: int, seed: int) -> control.StateSpace:
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((n, n))
    A *= 1.05 / np.max(np.abs(np.linalg.eigvals(A)))
    D = rng.standard_normal((3, 3))
    D[2, 2] = 0.0
    return control.ss(A, rng.standard_normal((n, 3)), rng.standard_normal((3, n)), D, 1.0)


def sb10dd_bisection(P, rtol: float) -> float:
    from slycot import sb10dd

    def ok(g):
        try:
            out = sb10dd(P.nstates, 3, 3, 1, 1, g, P.A, P.B, P.C, P.D)
        except Exception:
            return False
        closed = lr.lft(P, control.ss(*out[1:5], P.dt), 1, 1)
        return lr.spectral_radius(closed.A) < 1 and lr.hinf_norm(closed).value <= g * (1 + 1e-8)
    lo, hi = 1e-3, 1e6
    while not ok(hi):
        hi *= 10
    while hi / lo - 1 > rtol:
        mid = np.sqrt(lo * hi)
        lo, hi = (lo, mid) if ok(mid) else (mid, hi)
    return hi


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[4, 8, 16, 24, 30])
    parser.add_argument("--lmi-max", type=int, default=16, help="skip the LMI route above this order")
    parser.add_argument("--rtol", type=float, default=1e-6)
    args = parser.parse_args(argv)
    warnings.simplefilter("ignore")
    print(f"{'n':>3s} {'riccati [s]':>12s} {'sb10dd bis. [s]':>16s} {'ratio':>7s} {'LMI [s]':>9s} "
          f"{'γ riccati':>14s} {'γ sb10dd':>14s} {'γ LMI':>14s}")
    for n in args.sizes:
        P = random_plant(n, seed=n)
        tr, ric = best_time(lambda: lr.hinf_syn(P, 1, 1, method="riccati", check=False, rtol=args.rtol).gamma, 3)
        try:
            ts, sly = best_time(lambda: sb10dd_bisection(P, args.rtol), 3)
        except ImportError:
            ts, sly = np.nan, np.nan
        if n <= args.lmi_max:
            tl, lmi = best_time(lambda: lr.hinf_syn(P, 1, 1, method="lmi", check=False).gamma_opt, 1)
        else:
            tl, lmi = np.nan, np.nan
        print(f"{n:3d} {tr:12.3f} {ts:16.3f} {tr / ts:7.2f} {tl:9.2f} {ric:14.8g} {sly:14.8g} {lmi:14.8g}")


if __name__ == "__main__":
    main()

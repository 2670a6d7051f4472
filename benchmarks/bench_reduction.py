"""Speed of balanced reduction: lmirobust.balred vs SLICOT AB09AD (slycot), same run.

Run on demand:  python benchmarks/bench_reduction.py [--sizes 20 50 100] [--order-frac 0.25]

For random stable MIMO systems (3 inputs, 3 outputs) of each order, reduced by balanced truncation
to a quarter of the order: best-of-5 wall times, their ratio, and the relative difference of the
Hankel singular values.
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


def best(fn, repeat=5):
    times, value = [], None
    for _ in range(repeat):
        start = time.perf_counter()
        value = fn()
        times.append(time.perf_counter() - start)
    return min(times), value


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[20, 50, 100])
    parser.add_argument("--order-frac", type=float, default=0.25)
    args = parser.parse_args(argv)
    from slycot import ab09ad
    print(f"{'n':>4s} {'balred [ms]':>12s} {'ab09ad [ms]':>12s} {'ratio':>7s} {'max |Δσ|/σ₁':>18s}")
    for n in args.sizes:
        G = random_system(n, n)
        r = max(1, int(args.order_frac * n))
        tl, res = best(lambda: lr.balred(G, r, method="truncate"))
        ts, out = best(lambda: ab09ad("D", "B", "N", n, 3, 3, G.A.copy(), G.B.copy(), G.C.copy(), nr=r))
        hsv = out[-1]
        k = min(len(hsv), len(res.hsv))
        diff = np.max(np.abs(res.hsv[:k] - hsv[:k])) / hsv[0]     # relative to σ₁
        print(f"{n:4d} {1e3 * tl:12.2f} {1e3 * ts:12.2f} {tl / ts:7.2f} {diff:18.1e}")
    print("(balred's time includes the achieved-error computation by the pencil routine)")


if __name__ == "__main__":
    main()

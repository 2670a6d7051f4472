"""Robust-stability margin of the IFAC 1993 loop over a box of its five real parameters (issue 17).

Run on demand:  python benchmarks/bench_real_mu.py [--frequencies 200] [--percent 10]

The plant (4.1) as an LFT in K, T1, T2, ω0, ζ (``casestudies.ifac1993_uncertain``), each ± ``percent``
% of its nominal value — an assumed box: the thesis's interval table is damaged in the OCR — closed
with a mixed-sensitivity controller designed on the nominal plant.  Prints, in one process:

* the margin bracket of :func:`lmirobust.robust_stability` (destabilising search + arc certification)
  and its time;
* a μ sweep of the Δ channels on ``--frequencies`` points by the fast route and by the LMI route
  (each value a D-G certificate), the worst relative gap between them and the time ratio;
* a brute-force margin from a dense grid of the box surface (closed-loop spectral radius along each
  ray, bisected to the same relative accuracy) and its time ratio to the μ margin.
"""

from __future__ import annotations

import argparse
import itertools
import time

import numpy as np

import lmirobust as lr
from lmirobust.casestudies import NOMINAL_PARAMETERS, ifac1993_uncertain
from lmirobust.uncertain.robust import parametric_stability_margin


def loop(percent: float):
    box = {name: abs(value) * percent / 100 for name, value in NOMINAL_PARAMETERS.items()}
    G = ifac1993_uncertain(box, dt=0.1)
    W1 = lr.performance_weight(2.0, 1.0, 1e-4, 0.1)
    K = lr.mixsyn(G.nominal, W1, W2=0.1, method="riccati").controller
    return G.lft(-K, 1, 1)            # mixsyn's K is for negative feedback


def brute_force(cl, n_grid: int, upper: float, rtol: float = 1e-3) -> float:
    names = [p.name for p in cl.parameters]
    k = len(names)
    pts = np.linspace(-1, 1, n_grid)
    best = np.inf
    for face, sign in itertools.product(range(k), (-1.0, 1.0)):
        for rest in itertools.product(pts, repeat=k - 1):
            d = np.insert(np.array(rest), face, sign)

            def unstable(alpha):
                A = np.asarray(cl.sample(normalized=dict(zip(names, alpha * d))).A, dtype=float)
                return np.max(np.abs(np.linalg.eigvals(A))) >= 1

            scan = np.linspace(0, 3 * upper, 60)[1:]
            hits = [a for a in scan if unstable(a)]
            if not hits:
                continue
            hi = hits[0]
            lo = hi - scan[0]
            while hi - lo > rtol * hi:
                mid = 0.5 * (lo + hi)
                lo, hi = (lo, mid) if unstable(mid) else (mid, hi)
            best = min(best, hi)
    return best


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frequencies", type=int, default=200)
    parser.add_argument("--percent", type=float, default=10.0)
    parser.add_argument("--grid", type=int, default=4, help="grid points per coordinate of each box face")
    args = parser.parse_args(argv)
    cl = loop(args.percent)
    print(f"{cl}; box ±{args.percent:g} % on every parameter (assumed)")

    start = time.perf_counter()
    margin = parametric_stability_margin(cl)
    t_margin = time.perf_counter() - start
    print(f"margin: {margin.summary()}  [{t_margin:.1f} s]")

    omega = np.linspace(0, np.pi / 0.1, args.frequencies)
    import control

    n = cl.n_channels
    Mdd = control.ss(cl.M.A, cl.M.B[:, :n], cl.M.C[:n], cl.M.D[:n, :n], cl.dt)
    start = time.perf_counter()
    fast = lr.mu_sweep(Mdd, cl.blocks, omega, method="fast", lower=False, check=False, progress=False)
    t_fast = time.perf_counter() - start
    from lmirobust._frequency import frequency_response

    start = time.perf_counter()
    lmi, failed = [], 0
    for w in omega:
        Mw = frequency_response(*(np.asarray(X, dtype=float) for X in (Mdd.A, Mdd.B, Mdd.C, Mdd.D)), w * 0.1)
        try:
            lmi.append(lr.mu_upper_bound(Mw, cl.blocks, method="lmi", check=False).value)
        except lr.SolverError:
            lmi.append(np.nan)
            failed += 1
    t_lmi = time.perf_counter() - start
    lmi = np.array(lmi)
    ok = np.isfinite(lmi)
    gap = np.max(np.abs(fast.upper[ok] - lmi[ok]) / np.maximum(np.maximum(fast.upper[ok], lmi[ok]), 1e-300))
    print(f"μ sweep, {args.frequencies} frequencies: fast {t_fast:.1f} s, LMI {t_lmi:.1f} s (ratio "
          f"{t_lmi / t_fast:.1f}; {failed} SolverError); worst relative gap {gap:.1e}; grid peaks: fast "
          f"{fast.peak_upper:.6g}, LMI {np.nanmax(lmi):.6g} (1/peak {1 / max(fast.peak_upper, 1e-300):.6g}: "
          "on the grid only, not certified)")

    start = time.perf_counter()
    grid = brute_force(cl, args.grid, margin.margin_upper)
    t_grid = time.perf_counter() - start
    print(f"brute force ({args.grid} points per face coordinate): margin {grid:.6g} [{t_grid:.1f} s, "
          f"{t_grid / t_margin:.1f}× the μ margin]; μ bracket [{margin.margin:.6g}, {margin.margin_upper:.6g}]")


if __name__ == "__main__":
    main()

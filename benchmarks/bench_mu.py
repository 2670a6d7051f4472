"""Speed of μ sweeps: fast upper bound, lower bound and the LMI route vs SLICOT AB13MD (slycot).

Run on demand:  python benchmarks/bench_mu.py [--repeat 3] [--frequencies 500]

A 500-frequency sweep of a random stable 6×6 system (8 states) with three full
2×2 blocks. Prints the wall time of the fast upper bound alone, with the lower
bound, of AB13MD on the same frequency responses (same process), their ratio,
and the worst relative difference of the values; then the LMI route on a
subset of the grid (it is the verifier, not the sweep engine). Target (issue 4):
≤ 2 s for the upper bound.
"""

from __future__ import annotations

import argparse
import concurrent.futures

import numpy as np

import lmirobust as lr
from bench_norms import best_time  # same best-of-repeat timer
from lmirobust._frequency import frequency_response


def system(seed: int = 0):
    import control

    rng = np.random.default_rng(seed)
    A = rng.standard_normal((8, 8))
    A *= 0.9 / np.max(np.abs(np.linalg.eigvals(A)))
    return control.ss(A, rng.standard_normal((8, 6)), rng.standard_normal((6, 8)), rng.standard_normal((6, 6)), 0.1)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--frequencies", type=int, default=500)
    parser.add_argument("--lmi-frequencies", type=int, default=25)
    args = parser.parse_args(argv)
    G = system()
    blocks = [[2, 2], [2, 2], [2, 2]]
    omega = np.linspace(0, np.pi / G.dt, args.frequencies)
    t_up, up = best_time(lambda: lr.mu_sweep(G, blocks, omega, lower=False, check=False), args.repeat)
    t_both, both = best_time(lambda: lr.mu_sweep(G, blocks, omega, lower=True, check=True), args.repeat)
    with concurrent.futures.ProcessPoolExecutor(max_workers=2) as pool:
        t_pool, _ = best_time(lambda: lr.mu_sweep(G, blocks, omega, lower=False, check=False, executor=pool),
                              args.repeat)
    print(f"{args.frequencies} frequencies, 6x6, blocks {blocks}")
    print(f"  fast upper bound           {t_up:8.3f} s   (target <= 2 s)")
    print(f"  upper + lower + peak LMI   {t_both:8.3f} s   (lower <= upper everywhere: "
          f"{bool(np.all(both.lower <= both.upper * (1 + 1e-12)))})")
    print(f"  upper, 2-process executor  {t_pool:8.3f} s")
    try:
        from slycot import ab13md
    except ImportError:
        print("slycot not installed: no ab13md baseline")
        return
    responses = [frequency_response(G.A, G.B, G.C, G.D, w * G.dt) for w in omega]
    sizes, types = np.array([2, 2, 2]), np.array([2, 2, 2])
    t_ref, ref = best_time(lambda: np.array([ab13md(M, sizes, types)[0] for M in responses]), args.repeat)
    print(f"  SLICOT ab13md              {t_ref:8.3f} s   fast/ab13md = {t_up / t_ref:.2f}x, "
          f"max |fast - ab13md|/ab13md = {np.max(np.abs(up.upper - ref) / ref):.1e}")
    subset = omega[:: max(1, args.frequencies // args.lmi_frequencies)]
    t_lmi, lmi = best_time(lambda: lr.mu_sweep(G, blocks, subset, method="lmi", lower=False, check=False), 1)
    fast = lr.mu_sweep(G, blocks, subset, lower=False, check=False)
    print(f"  LMI route, {len(subset)} frequencies   {t_lmi:8.3f} s   ({1e3 * t_lmi / len(subset):.0f} ms each), "
          f"max |LMI - fast|/fast = {np.max(np.abs(lmi.upper - fast.upper) / fast.upper):.1e}")


if __name__ == "__main__":
    main()

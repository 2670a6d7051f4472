"""How fast can a method's controller rise at a stress level and still keep the benchmark's hard limits?

Run:  OPENBLAS_NUM_THREADS=1 python benchmarks/ifac_frontier.py --method mu --stress 2 [--evaluations 150]
      [--scale NAME=FACTOR ...] [--allow-saturation]

Not an MOI design: a direct search (scipy's Nelder–Mead on the method's MOI parameters, log scale,
clipped to the parameterisation's box) that minimises the *simulated* table rise time (§4.5,
−0.8 → +0.8) over the 15 seed-0 runs of Tables 4.1–4.3, with penalties on the hard limits over
those runs **and** the 30 validation runs (``designs.VALIDATION``): ``∣y∣ ≤ 1.5`` and the
controller's demand ``∣u∣ ≤ 5`` (``--allow-saturation``: no limit on the demand, the plant input
saturating at ±5, §4.2.1 item 5); a loop unstable at a corner of the parameter box is rejected.  The
vertex inequalities of the stored designs (peaks ≤ 1.3, ``∣u∣ ≤ 4.8`` on the linear vertex responses)
are *not* imposed, so the rise time found is an optimistic estimate of what the parameterisation can
do on this plant reading — a local search's best, not a bound.  It prints the best point that keeps
the limits on all 45 runs and, separately, on the 15 table runs only (the issue's literal criterion,
which a design can meet by the luck of one seed).

Measured (stress level 2, 150 evaluations each, 4–7 min): μ from the stored design 2.86 s, from it
with ω_b × 1.2 and r_∞ × 3 2.80 s (the demand at 4.90–4.99 in both); LSDP 2.84 s; μ with the input
allowed to saturate 2.68 s (demand 5.37, ∣y∣ 1.498 on the 45 runs).  Table 4.2's μ row is 2.7 s.
"""

import argparse
import time

import numpy as np
from scipy.optimize import minimize

from lmirobust.casestudies.ifac1993 import designs as D
from lmirobust.casestudies.ifac1993.benchmark import corner_stability
from lmirobust.casestudies.ifac1993.plant import ifac1993_nominal
from lmirobust.casestudies.ifac1993.simulation import HARD_LIMIT, SATURATION, simulate_benchmark
from lmirobust._parallel import REJECTED
from lmirobust.design.moi.parameterisations import PARAMETERISATIONS

PENALTY = 20.0


def evaluate(par, stress, p):
    """Table rise, worst ∣y∣ and ∣u∣ over the 15 table runs and over all 45 runs; None if a step fails."""
    try:
        K = par(p).controller
    except REJECTED:                                        # a failed design step: rejected, as in MOI
        return None
    if not corner_stability(K, stress)[0]:
        return None
    table = simulate_benchmark(K, stress, runs=15, seed=0)
    valid = simulate_benchmark(K, stress, **D.VALIDATION)
    return {"rise": table.max_rise_time, "y15": table.max_abs_y, "u15": table.max_abs_u,
            "y45": max(table.max_abs_y, valid.max_abs_y), "u45": max(table.max_abs_u, valid.max_abs_u)}


def search(method, stress, p0, evaluations, input_limit=SATURATION):
    par = PARAMETERISATIONS[method](ifac1993_nominal())
    names = [q.name for q in par.parameters]
    lo = np.log([q.lower for q in par.parameters])
    hi = np.log([q.upper for q in par.parameters])
    best = {"all 45 runs": (np.inf, None, None), "15 table runs": (np.inf, None, None)}

    def objective(x):
        p = dict(zip(names, np.exp(np.clip(x, lo, hi))))
        v = evaluate(par, stress, p)
        if v is None:
            return 1e3
        for key, y, u in (("all 45 runs", v["y45"], v["u45"]), ("15 table runs", v["y15"], v["u15"])):
            if y <= HARD_LIMIT and u <= input_limit and v["rise"] < best[key][0]:
                best[key] = (v["rise"], p, v)
        return v["rise"] + PENALTY * (max(0.0, v["y45"] - HARD_LIMIT) + max(0.0, v["u45"] - input_limit))

    x0 = np.log([p0[n] for n in names])
    minimize(objective, x0, method="Nelder-Mead",
             options={"maxfev": evaluations, "initial_simplex": x0 + np.vstack([np.zeros(len(x0)),
                                                                               0.15 * np.eye(len(x0))])})
    return best


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--method", default="mu")
    parser.add_argument("--stress", type=int, default=2)
    parser.add_argument("--evaluations", type=int, default=150)
    parser.add_argument("--allow-saturation", action="store_true",
                        help="no limit on the controller's demand: the plant input saturates at ±5 (§4.2.1, 5)")
    parser.add_argument("--scale", nargs="*", default=[], metavar="NAME=FACTOR",
                        help="start from the stored design with these parameters multiplied")
    args = parser.parse_args()
    start = time.perf_counter()
    p0 = dict(D.stored_designs()[args.method][str(args.stress)]["parameters"])
    for item in args.scale:
        name, _, factor = item.partition("=")
        if name not in p0 or not factor:
            parser.error(f"--scale takes NAME=FACTOR with NAME one of {', '.join(p0)}; got {item!r}")
        p0[name] *= float(factor)
    limit = np.inf if args.allow_saturation else SATURATION
    best = search(args.method, args.stress, p0, args.evaluations, limit)
    print(f"{args.method} at stress {args.stress}: {args.evaluations} evaluations, "
          f"{time.perf_counter() - start:.0f} s (start: the stored design{' scaled ' + ' '.join(args.scale) if args.scale else ''}; "
          f"demand {'unlimited' if args.allow_saturation else 'within ±5'})")
    for key, (rise, p, v) in best.items():
        if p is None:
            print(f"  limits kept on {key}: no point found")
            continue
        shown = {k: round(float(x), 4) for k, x in p.items()}
        print(f"  fastest keeping the limits on {key}: rise {rise:.2f} s, max|y| {v['y15']:.3f} (15 runs), "
              f"{v['y45']:.3f} (45 runs), max|u| {v['u45']:.2f}; parameters {shown}")


if __name__ == "__main__":
    main()

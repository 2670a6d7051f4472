"""Speed and gaps of the LMI-only syntheses: ``h2hinfsyn`` and ``polytopic_state_feedback``.

Run on demand:  python benchmarks/bench_multiobjective.py [--sizes 4 8 16 30] [--vertices 3] [--json FILE]

For random generalized plants of each order (3 disturbances, 1 control, H∞ channel of 2 outputs, H2
channel of 1, 1 measurement; spectral radius 1.05): the wall time of ``h2hinfsyn`` (weights 1, 1), its
solver iterations (all solves: the optimum in two coordinate systems and the centring), the bracket gap
and the H2 bound's conservatism (certified / achieved), beside the time of ``hinf_syn(method="lmi")`` on
the H∞ channel alone in the same run (the single-objective LMI baseline; its ratio is printed).  Then
``polytopic_state_feedback`` over ``--vertices`` perturbed plants, common against extended Lyapunov
conditions: time and certified level.
"""

from __future__ import annotations

import argparse
import json
import time
import warnings

import control
import numpy as np

import lmirobust as lr


def random_plant(n: int, seed: int) -> control.StateSpace:
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((n, n))
    A *= 1.05 / np.max(np.abs(np.linalg.eigvals(A)))
    D = rng.standard_normal((4, 4))
    D[3, 3] = 0.0
    return control.ss(A, rng.standard_normal((n, 4)), rng.standard_normal((4, n)), D, 1.0)


def channel(P, rows):
    gp = lr.GeneralizedPlant(P, 1, 1)
    return lr.GeneralizedPlant.from_blocks(gp.A, gp.B1, gp.B2, gp.C1[rows], gp.C2, gp.D11[rows], gp.D12[rows],
                                           gp.D21, gp.D22, gp.dt)


def mixed_row(n: int, seed: int) -> dict:
    P = random_plant(n, seed)
    start = time.perf_counter()
    res = lr.h2hinfsyn(P, 1, 1, 1)
    seconds = time.perf_counter() - start
    start = time.perf_counter()
    lr.hinf_syn(channel(P, [0, 1]), method="lmi", check=False)
    baseline = time.perf_counter() - start
    return {"n": n, "seconds": seconds, "hinf_syn_lmi_seconds": baseline, "ratio": seconds / baseline,
            "iterations": res.solver.iterations, "gap": res.gap,
            "h2_conservatism": res.h2.bound / res.h2.achieved, "hinf_conservatism": res.hinf.bound / res.hinf.achieved}


def polytopic_row(n: int, vertices: int, seed: int) -> dict:
    rng = np.random.default_rng(seed)
    nominal = random_plant(n, seed)
    plants = []
    for _ in range(vertices):
        A = np.asarray(nominal.A) + 0.1 / np.sqrt(n) * rng.standard_normal((n, n))
        plants.append(control.ss(A, nominal.B[:, :], nominal.C[:3, :], nominal.D[:3, :], 1.0))
    out = {"n": n, "vertices": vertices}
    for lyapunov in ("common", "extended"):
        start = time.perf_counter()
        try:
            level = lr.polytopic_state_feedback(plants, 1, lyapunov=lyapunov).bound
        except lr.InfeasibleError:
            level = float("inf")
        out[lyapunov] = {"seconds": time.perf_counter() - start, "bound": level}
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[4, 8, 16, 30])
    parser.add_argument("--vertices", type=int, default=3)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json", default=None)
    args = parser.parse_args(argv)
    warnings.simplefilter("ignore")
    rows = []
    print(f"{'n':>3} {'h2hinfsyn s':>12} {'hinf_syn LMI s':>15} {'ratio':>6} {'its':>5} {'gap':>7} {'H2 bound/ach':>13}")
    for n in args.sizes:
        row = mixed_row(n, args.seed)
        rows.append(row)
        print(f"{n:>3} {row['seconds']:>12.2f} {row['hinf_syn_lmi_seconds']:>15.2f} {row['ratio']:>6.2f} "
              f"{row['iterations']:>5} {row['gap']:>7.1%} {row['h2_conservatism']:>13.3f}", flush=True)
    print(f"\npolytopic state feedback, {args.vertices} plants (H∞):")
    print(f"{'n':>3} {'common s':>9} {'common γ':>10} {'extended s':>11} {'extended γ':>11}")
    poly = []
    for n in args.sizes:
        row = polytopic_row(n, args.vertices, args.seed)
        poly.append(row)
        c, e = row["common"], row["extended"]
        print(f"{n:>3} {c['seconds']:>9.2f} {c['bound']:>10.4g} {e['seconds']:>11.2f} {e['bound']:>11.4g}", flush=True)
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"h2hinfsyn": rows, "polytopic": poly}, fh, indent=1)


if __name__ == "__main__":
    main()

"""Speed of H∞ synthesis: Riccati γ-iteration vs a bisection over SLICOT SB10DD, and the LMI route.

Run on demand:  python benchmarks/bench_synthesis.py [--sizes 4 8 16 24 30] [--lmi-max 16]
                [--baseline 7850010] [--plants readme-mixsyn ifac-mixsyn]

For random generalized plants (2 disturbances, 1 control, 2 performance outputs, 1 measurement)
of each order: the wall time of ``hinf_syn(method="riccati", check=False)``, of a bisection over
SB10DD to the same relative tolerance that accepts a level only when its closed loop is stable
with norm <= γ (as issue 7 requires), and of ``hinf_syn(method="lmi", check=False)``; ratios from
the same run, and the relative gaps of the γ.  Targets (issue 7): Riccati <= 2x the SB10DD
bisection; LMI <= 5 s at 30 states.

``--baseline REV`` also times the LMI route of the library at git revision ``REV`` on the same
plants, in a subprocess of the same run (``git archive`` of REV into a temporary folder put first on
``PYTHONPATH``), alternating with this tree, and prints the speed-up and each route's distance from
the Riccati optimum (issue 31: ≥ 2.5× against 7850010 at 16 and 30 states, γ within 1e-4).
``--plants`` adds the named mixed-sensitivity plants (:func:`named_plant`).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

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


def named_plant(name: str):
    """``(P, nmeas, ncon)``: the README's mixed-sensitivity example or the IFAC level-1 mixsyn design plant."""
    from lmirobust.casestudies.ifac1993.plant import ifac1993_nominal
    if name == "readme-mixsyn":
        W1 = lr.performance_weight(M=2.0, wb=1.0, A=1e-4, dt=0.1)
        plant = lr.mixsyn_plant(ifac1993_nominal(0.1), W1, 0.1)
    elif name == "ifac-mixsyn":
        from lmirobust.casestudies.ifac1993.designs import stored_designs
        from lmirobust.design.moi.parameterisations import MixedSensitivity
        par = MixedSensitivity(ifac1993_nominal(0.1))
        plant = lr.mixsyn_plant(par.G, *par._weights(stored_designs()["mixsyn"]["1"]["parameters"]))
    else:
        raise SystemExit(f"unknown plant {name!r}: readme-mixsyn or ifac-mixsyn")
    return plant.system, plant.ny, plant.nu


_TIMER = """
import json, sys, time, warnings
warnings.simplefilter("ignore")
import control, numpy as np, lmirobust as lr
A, B, C, D, dt, ny, nu = json.loads(sys.stdin.read())
P = control.ss(np.array(A), np.array(B), np.array(C), np.array(D), dt)
t0 = time.perf_counter()
res = lr.hinf_syn(P, ny, nu, method="lmi", check=False)
print(json.dumps([time.perf_counter() - t0, float(res.gamma)]))
"""


def baseline_tree(rev: str) -> str:
    """A temporary folder holding ``git archive`` of ``rev`` (the repository of this file)."""
    folder = tempfile.mkdtemp(prefix=f"lmirobust-{rev}-")
    root = Path(__file__).resolve().parents[1]
    archive = subprocess.run(["git", "-C", str(root), "archive", rev], check=True, capture_output=True).stdout
    subprocess.run(["tar", "-x", "-C", folder], input=archive, check=True)
    return folder


def timed_lmi(P, ny, nu, tree: str | None = None):
    """``(seconds, verified γ)`` of ``hinf_syn(method="lmi")`` by this tree or by the one in ``tree``."""
    if tree is None:
        t0 = time.perf_counter()
        gamma = lr.hinf_syn(P, ny, nu, method="lmi", check=False).gamma
        return time.perf_counter() - t0, gamma
    data = json.dumps([P.A.tolist(), P.B.tolist(), P.C.tolist(), P.D.tolist(), P.dt, ny, nu])
    env = dict(os.environ, PYTHONPATH=tree)
    out = subprocess.run([sys.executable, "-c", _TIMER], input=data, capture_output=True, text=True, env=env,
                         check=True, cwd=tree)
    seconds, gamma = json.loads(out.stdout.strip().splitlines()[-1])
    return seconds, gamma


def compare_with(rev: str, cases, repeat: int):
    """Print this tree's LMI route against revision ``rev`` on ``cases`` (``(label, P, ny, nu)``)."""
    tree = baseline_tree(rev)
    print(f"\nLMI route against revision {rev} (best of {repeat}, alternating; γ relative to the Riccati optimum)")
    print(f"{'plant':>14s} {rev + ' [s]':>14s} {'this [s]':>10s} {'speed-up':>9s} {'γ ' + rev:>12s} {'γ this':>10s}")
    for label, P, ny, nu in cases:
        reference = lr.hinf_syn(P, ny, nu, method="riccati", check=False, rtol=1e-9).gamma
        old, new = [], []
        for _ in range(repeat):
            old.append(timed_lmi(P, ny, nu, tree))
            new.append(timed_lmi(P, ny, nu))
        (to, go), (tn, gn) = min(old), min(new)
        print(f"{label:>14s} {to:14.2f} {tn:10.2f} {to / tn:9.2f} {go / reference - 1:12.1e} {gn / reference - 1:10.1e}",
              flush=True)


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
    parser.add_argument("--baseline", metavar="REV", help="also time the LMI route of git revision REV")
    parser.add_argument("--plants", nargs="*", default=[], help="named plants for --baseline: readme-mixsyn, "
                        "ifac-mixsyn")
    parser.add_argument("--repeat", type=int, default=1, help="timings per route and plant for --baseline")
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
    if args.baseline:
        cases = [(f"random n={n}", random_plant(n, seed=n), 1, 1) for n in args.sizes]
        cases += [(name, *named_plant(name)) for name in args.plants]
        compare_with(args.baseline, cases, args.repeat)


if __name__ == "__main__":
    main()

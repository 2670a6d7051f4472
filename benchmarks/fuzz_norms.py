"""Differential fuzzing of the norm routes: families of hard discrete systems, both routes.

Run on demand:  python benchmarks/fuzz_norms.py [--seeds 300] [--families ...]

For each family and seed: the pencil H∞ norm against SLICOT AB13DD (slycot) and against σ̄ on a dense
grid (the returned value must be attained at its frequency and its certified upper bound must lie above
the grid), the LMI H∞ and H2 norms against the closed forms, the H2 Gramian against python-control.
Prints, per family, the number of silent wrong answers (relative error above 1e-6 for the pencil, above
the LMI routes' stated 2e-6 for the LMIs, without an error raised), SLICOT results below σ̄ on the grid,
typed errors by type, untyped errors, and the slowest call.
"""

from __future__ import annotations

import argparse
import collections
import time
import warnings

import control
import numpy as np

import lmirobust as lr
from lmirobust._frequency import sigma_max


def _stable(rng, n, m, p, radius=(0.1, 0.95), d=True):
    A = rng.standard_normal((n, n))
    A *= rng.uniform(*radius) / max(np.max(np.abs(np.linalg.eigvals(A))), 1e-12)
    D = rng.standard_normal((p, m)) if d else np.zeros((p, m))
    return A, rng.standard_normal((n, m)), rng.standard_normal((p, n)), D


def _near_circle(rng, n, m, p, margin):
    A, B, C, D = _stable(rng, n, m, p)
    th = rng.uniform(0.05, 3.1)
    A[:2, :2] = (1 - margin) * np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
    A[:2, 2:] = 0
    return A, B, C, D


def _similar(rng, sys, log2_cond=26.5, k=None):
    A, B, C, D = sys
    n = A.shape[0]
    Q, _ = np.linalg.qr(rng.standard_normal((n, n)))
    e = np.round(rng.uniform(0, log2_cond, n))
    T, Ti = Q * np.exp2(e)[None, :], np.exp2(-e)[:, None] * Q.T
    if k is None:
        k = 10.0 ** rng.integers(1, 7)
        rng.choice([1, -1])                      # kept so that the seeds reproduce the recorded table
        k = k if rng.integers(2) else 1 / k
    return Ti @ A @ T, k * (Ti @ B), (C @ T) / k, D


FAMILIES = {
    "stable MIMO": lambda rng: _stable(rng, rng.integers(1, 9), rng.integers(1, 4), rng.integers(1, 4)),
    "poles within 1e-6": lambda rng: _near_circle(rng, rng.integers(2, 7), rng.integers(1, 3), rng.integers(1, 3), 1e-6),
    "poles within 1e-4": lambda rng: _near_circle(rng, rng.integers(2, 7), rng.integers(1, 3), rng.integers(1, 3), 1e-4),
    "poles at 0": lambda rng: (np.diag(np.ones(3), -1)[:4, :4] * 1.0, rng.standard_normal((4, 2)),
                               rng.standard_normal((2, 4)), rng.standard_normal((2, 2))),
    "non-minimal": lambda rng: _nonminimal(rng),
    "entries over 8 decades": lambda rng: _graded(rng),
    "coordinates B→kB, C→C/k, cond 1e8": lambda rng: _transformed(rng),
    "lightly damped (AB13DD doc modes), ZOH": lambda rng: _lightly_damped(rng),
}


def _lightly_damped(rng):
    """Three resonances: the two modes of the example in SLICOT's AB13DD documentation (ω² = 0.5 and 1, damping
    coefficients 2e-4 and 2e-5, ζ = 1.4e-4 and 1e-5) and one at ω² = 2, ζ = 1e-4; random B, C, D; ZOH at a random
    period in [0.05, 0.5] s (poles at radius 1 − 5e-7 … 1 − 7e-5)."""
    A = np.zeros((6, 6))
    for k, (w2, c) in enumerate(((0.5, 2e-4), (1.0, 2e-5), (2.0, 2e-4 * np.sqrt(2.0)))):
        A[2 * k:2 * k + 2, 2 * k:2 * k + 2] = [[0.0, 1.0], [-w2, -c]]
    m, p = rng.integers(1, 3), rng.integers(1, 3)
    G = control.sample_system(control.ss(A, rng.standard_normal((6, m)), rng.standard_normal((p, 6)),
                                         rng.standard_normal((p, m))), rng.uniform(0.05, 0.5), method="zoh")
    return tuple(np.asarray(M, dtype=float) for M in (G.A, G.B, G.C, G.D))


def _transformed(rng):
    """``(transformed, original)``: the references are computed on the original coordinates."""
    original = _near_circle(rng, rng.integers(2, 7), 2, 2, 10.0 ** -rng.integers(1, 7))
    return _similar(rng, original), original


def _nonminimal(rng):
    """Upper-triangular ``A`` with the last two rows of ``B`` zero: two uncontrollable states."""
    A, B, C, D = _stable(rng, 5, 2, 2)
    B[3:] = 0
    return np.triu(A), B, C, D


def _graded(rng):
    n = int(rng.integers(2, 7))
    A = np.diag(rng.uniform(-0.99, 0.99, n)) + np.triu(rng.standard_normal((n, n)) * 0.1, 1)
    return (A, rng.standard_normal((n, 1)) * np.logspace(4, -4, n)[:, None],
            rng.standard_normal((1, n)) * np.logspace(-4, 4, n)[None, :], np.zeros((1, 1)))


def _grid_peak(A, B, C, D, n=3000):
    thetas = np.concatenate([np.linspace(0, np.pi, n), np.abs(np.angle(np.linalg.eigvals(A)))])
    return max(sigma_max(A, B, C, D, t) for t in thetas)


def run(family, seeds, stats):
    from slycot import ab13dd

    for seed in range(seeds):
        rng = np.random.default_rng(seed)
        made = FAMILIES[family](rng)
        given, original = made if len(made) == 2 else (made, made)
        A, B, C, D = (np.atleast_2d(np.asarray(M, dtype=float)) for M in given)
        G = control.ss(A, B, C, D, 1)
        A0, B0, C0, D0 = (np.atleast_2d(np.asarray(M, dtype=float)) for M in original)
        n, m, p = A.shape[0], B.shape[1], C.shape[0]
        if np.max(np.abs(np.linalg.eigvals(A0))) >= 1 - 1e-10:
            for name, call in (("hinf pencil", lambda: lr.hinf_norm(G)), ("hinf lmi", lambda: lr.hinf_norm(G, method="lmi")),
                               ("h2 lmi", lambda: lr.h2_norm(G, method="lmi"))):
                stats[(family, name)]["unstable: inf" if call().value == np.inf else "unstable: wrong"] += 1
            continue
        ref = float(ab13dd("D", "I", "N", "D", n, m, p, A0, np.eye(n), B0, C0, D0, 1e-12)[0])
        grid = _grid_peak(A0, B0, C0, D0)
        if ref < grid * (1 - 1e-9):        # SLICOT under-reports: σ̄ on the grid is higher (measured)
            stats[(family, "SLICOT ab13dd")]["below grid"] += 1
        ref = max(ref, grid)
        # a pencil value is attained (σ̄ at its frequency), so it is a lower bound as good as the grid
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            try:
                pencil = lr.hinf_norm(G)
                if sigma_max(A0, B0, C0, D0, pencil.frequency) >= pencil.value * (1 - 1e-9):
                    ref = max(ref, pencil.value)
            except Exception:  # noqa: BLE001 - counted below
                pass
        h2ref = lr.h2_norm(control.ss(A0, B0, C0, D0, 1)).value
        for name, call, check in (
            ("hinf pencil", lambda: lr.hinf_norm(G), lambda r: _pencil_ok(r, G, ref, grid)),
            ("hinf lmi", lambda: lr.hinf_norm(G, method="lmi"), lambda r: r.value >= grid * (1 - 1e-9)
             and abs(r.value - ref) <= LMI_ACCURACY * ref),
            ("h2 lmi", lambda: lr.h2_norm(G, method="lmi"), lambda r: abs(r.value - h2ref) <= LMI_ACCURACY * h2ref),
        ):
            start = time.perf_counter()
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    res = call()
                ok = check(res)
                stats[(family, name)]["wrong" if not ok else "ok"] += 1
            except lr.LmiRobustError as err:
                stats[(family, name)][type(err).__name__] += 1
            except Exception as err:  # noqa: BLE001 - counted, that is the point
                stats[(family, name)]["UNTYPED " + type(err).__name__] += 1
            stats[(family, name)]["max_s"] = max(stats[(family, name)]["max_s"], time.perf_counter() - start)


#: The LMI routes' stated accuracy: certified values within 2e-6 (H∞) and 1e-6 (H2) of a proved lower bound.
LMI_ACCURACY = 2e-6


def _pencil_ok(res, G, ref, grid):
    attained = sigma_max(G.A, G.B, G.C, G.D, res.frequency) >= res.certificate["lower"] * (1 - 1e-9)
    return attained and res.certificate["upper"] >= grid * (1 - 1e-12) and res.value >= ref * (1 - 1e-6)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=300)
    parser.add_argument("--families", nargs="+", default=list(FAMILIES))
    args = parser.parse_args(argv)
    stats = collections.defaultdict(collections.Counter)
    for family in args.families:
        run(family, args.seeds, stats)
        for (fam, name), counter in stats.items():
            if fam == family:
                print(f"{fam:38s} {name:12s} " + ", ".join(f"{k}={v:.3g}" if k == "max_s" else f"{k}={v}"
                                                            for k, v in sorted(counter.items())), flush=True)


if __name__ == "__main__":
    main()

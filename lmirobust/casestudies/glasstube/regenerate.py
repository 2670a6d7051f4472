"""Regenerate the stored MOI designs of the glass-tube study (``data/designs.json``).

Run:  python -m lmirobust.casestudies.glasstube.regenerate [--cases 1-1 3-2 ...] [--jobs 2] [--evaluations 250]
      [--start-scale w_wt=2 tau=1.25] [--crosscheck]

Each case ``measure-type`` is tuned by :func:`tune` from
its start point: the stored design when there is one (a continuation), else :data:`HAND_START`
(Type 2 from the stored Type-1 design of the measure plus the zeros).  The file is updated, not
replaced, so cases can be regenerated one at a time; ``--jobs`` runs cases in parallel processes.
``--start-scale`` starts from the stored point with some parameters multiplied: the moving
boundaries never let a violated bound grow, so a search stalled at one compromise between two
violated bounds cannot cross to another; the record keeps its ``start``.
``--crosscheck`` only (re)computes the stored designs' LMI cross-checks (the record's ``crosscheck``,
:func:`~lmirobust.casestudies.glasstube.designs.synthesis_crosscheck`; 2–5 min a case); a redesigned
case loses its cross-check until this is run.
Measured: 1.5–3 s a trial (a Riccati design and 14 step responses on the 7 bank models), so a
250-trial case takes 6–12 min.
"""

from __future__ import annotations

import argparse
import functools
import json
import multiprocessing
import os
import time
from concurrent.futures import ProcessPoolExecutor, as_completed

import numpy as np

from ...design.moi import Inequality, moi
from ...exceptions import LmiRobustError
from . import plant, specs
from .comparison import baseline, baseline_loop
from .designs import (BOUNDS, DESIGNS, INTERACTION_BOUND, INTERACTION_NAMES, NOISE_BOUND, NOISE_NAMES, PARAMETERS,
                      design, evaluate, step_responses, stored_parameters, synthesis_crosscheck)
from .performance import noise_ratios

#: Start points found by hand on the surrogate (the thesis's final weights, :data:`~lmirobust.casestudies.glasstube.designs.START`, are
#: for its own models and data scaling: on the surrogate they give OD rises of 50 %, measured).  W₁'s
#: gains and poles, W₂ and ρ by one-at-a-time sensitivity, τ from the rise-time bound of each measure.
HAND_START = {
    1: {"w1_mp": 0.025, "w1_ds": 0.025, "w2_mp": 0.5, "w2_ds": 0.5, "w_wt": 1.0, "w_od": 10.0, "tau": 12.0,
        "rho": 10.0},
    2: {"w1_mp": 0.025, "w1_ds": 0.025, "w2_mp": 0.5, "w2_ds": 0.5, "w_wt": 1.0, "w_od": 10.0, "tau": 17.0,
        "rho": 10.0},
    3: {"w1_mp": 0.5, "w1_ds": 0.025, "w2_mp": 0.5, "w2_ds": 0.5, "w_wt": 3.0, "w_od": 10.0, "tau": 30.0,
        "rho": 10.0},
}
TYPE2_ZEROS = {"z_mp": 0.01, "z_ds": 0.01}
CASES = tuple(f"{m}-{t}" for t in (1, 2) for m in (1, 2, 3))


def tune(measure: int, tracking_type: int = 1, start: dict | None = None, max_evaluations: int = 150, seed=None,
         progress=None, scheme: str = "simplex", step: float = 0.1, executor=None):
    """The MOI of §8.4 over the weight parameters: every φ of (8.12)–(8.21), worst over the bank.

    ``executor`` (any ``concurrent.futures.Executor``) evaluates the bank models of a trial in
    parallel; the search and its result are those of the serial run.

    Returns
    -------
    MoiResult
    """
    names = PARAMETERS[tracking_type]
    start = {k: float(v) for k, v in (start or stored_parameters(measure, tracking_type)).items() if k in names}
    box = {k: BOUNDS[k] for k in names}
    start = {k: min(max(v, box[k][0]), box[k][1]) for k, v in start.items()}
    cache: dict = {}

    def worst(p):
        key = tuple(round(p[k], 12) for k in names)
        if key not in cache:
            cache[key] = worst_over_bank(measure, tracking_type, p, executor)
        return cache[key]

    bounds = {**{k: b + specs.TOLERANCE for k, b in specs.bounds(measure).items()},
              **dict.fromkeys(NOISE_NAMES, NOISE_BOUND), **dict.fromkeys(INTERACTION_NAMES, INTERACTION_BOUND)}
    inequalities = [Inequality(name, (lambda p, n=name: worst(p)[n]), bound) for name, bound in bounds.items()]
    return moi(inequalities, start, box, stability=lambda p: worst(p)["unstable"], log_scale=True,
               max_evaluations=max_evaluations, seed=seed, progress=progress, scheme=scheme, step=step)


def worst_over_bank(measure: int, tracking_type: int, p: dict, executor=None) -> dict:
    """Worst value of each functional over the bank, the noise and interaction ratios, the unstable bank loops."""
    names = specs.NAMES + NOISE_NAMES + INTERACTION_NAMES
    try:
        d = design(measure, tracking_type, p)
        rows = evaluate(d, executor=executor)
    except LmiRobustError:
        return {**{k: np.inf for k in names}, "unstable": np.inf}
    unstable = sum(not r["stable"] for r in rows.values())
    if unstable:
        return {**{k: np.inf for k in names}, "unstable": float(unstable)}
    worst = {k: max(r["values"][k] for r in rows.values()) for k in specs.NAMES}
    baseline = _baseline_interaction(measure)
    ratios = [max(rows[n]["interaction_pct"][k] / baseline[n][k] for n in baseline) for k in range(2)]
    return {**worst, **dict(zip(NOISE_NAMES, noise_ratios(d))), **dict(zip(INTERACTION_NAMES, ratios)),
            "unstable": 0.0}


@functools.lru_cache(maxsize=None)
def _baseline_interaction(measure: int) -> dict:
    """Per-cent interaction (WT step, OD step) of the LQ-IMF baseline on each perturbed model."""
    lq = baseline(measure)
    out = {}
    for name, Gp in plant.model_bank(measure).items():
        loop = baseline_loop(lq, measure, Gp)
        if loop.stable:
            t, responses = step_responses(loop, measure)
            out[name] = specs.interaction_pct(specs.functionals(t, responses, measure))
    return out


def _stored() -> dict:
    return json.loads(DESIGNS.read_text()) if DESIGNS.exists() else {}


def start_point(measure: int, tracking_type: int) -> dict:
    """The start of a case: the stored design, else the hand start (Type 2: from the stored Type 1)."""
    stored = _stored()
    key = f"{measure}-{tracking_type}"
    if key in stored:
        return dict(stored[key]["parameters"])
    base = stored.get(f"{measure}-1", {}).get("parameters", HAND_START[measure])
    p = dict(base)
    if tracking_type == 2:
        p.update(TYPE2_ZEROS)
    return {k: p[k] for k in PARAMETERS[tracking_type]}


def design_case(case: str, evaluations: int, scale: dict | None = None) -> dict:
    """Tune one case and return its record (``start``: where the search began).

    ``scale`` multiplies parameters of the start point — the designer's "try again with different
    initial values" (§8.4 step 5) when the search has stalled at a compromise.
    """
    measure, tracking_type = (int(x) for x in case.split("-"))
    start = start_point(measure, tracking_type)
    start.update({k: start[k] * f for k, f in (scale or {}).items()})
    t0 = time.perf_counter()
    result = tune(measure, tracking_type, start=start, max_evaluations=evaluations, progress=False)
    record = {"parameters": result.parameters, "start": start, "values": result.values, "bounds": result.bounds,
              "admissible": result.admissible, "evaluations": result.evaluations, "scheme": result.scheme,
              "stop_reason": result.stop_reason, "relaxation": [str(r) for r in result.relaxation],
              "seconds": round(time.perf_counter() - t0, 1)}
    print(f"{case}: {result!r} in {record['seconds']:.0f} s", flush=True)
    return record


def crosscheck_case(case: str) -> dict:
    """The stored record of ``case`` with its cross-check recomputed."""
    measure, tracking_type = (int(x) for x in case.split("-"))
    record = _stored()[case]
    record["crosscheck"] = synthesis_crosscheck(measure, tracking_type, record["parameters"])
    check = record["crosscheck"]
    print(f"{case}: LMI {check['lmi_gamma']:.8g}, Riccati {check['riccati_gamma']:.8g}, gap {check['rel_gap']:.1e} "
          f"({check['seconds']:.0f} s)", flush=True)
    return record


def _save(case: str, record: dict) -> None:
    stored = _stored()
    stored[case] = record
    partial = DESIGNS.with_suffix(".json.partial")
    partial.write_text(json.dumps(stored, indent=1, sort_keys=True) + "\n")
    os.replace(partial, DESIGNS)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", nargs="+", default=list(CASES), help="measure-type pairs (default all six)")
    parser.add_argument("--jobs", type=int, default=1)
    parser.add_argument("--evaluations", type=int, default=250)
    parser.add_argument("--start-scale", nargs="+", default=[], metavar="NAME=FACTOR",
                        help="start from the stored point with these parameters multiplied, e.g. w_wt=2 tau=1.25")
    parser.add_argument("--crosscheck", action="store_true",
                        help="only recompute the stored designs' cross-checks by the LMI route")
    args = parser.parse_args(argv)
    scale = _scales(args.start_scale)
    if args.crosscheck:
        for case in args.cases:
            _save(case, crosscheck_case(case))
        return
    os.environ["OPENBLAS_NUM_THREADS"] = os.environ["OMP_NUM_THREADS"] = "1"
    # Type 2 starts from the stored Type 1 of its measure: run the Type-1 cases first
    ordered = sorted(args.cases, key=lambda c: c.split("-")[1])
    for tracking_type in ("1", "2"):
        batch = [c for c in ordered if c.endswith(tracking_type)]
        with ProcessPoolExecutor(args.jobs, mp_context=multiprocessing.get_context("spawn")) as pool:
            futures = {pool.submit(design_case, c, args.evaluations, scale): c for c in batch}
            for future in as_completed(futures):
                _save(futures[future], future.result())


def _scales(items) -> dict:
    out = {}
    for item in items:
        name, _, factor = item.partition("=")
        if name not in BOUNDS or not factor:
            raise SystemExit(f"--start-scale takes NAME=FACTOR with NAME one of {', '.join(BOUNDS)}; got {item!r}")
        out[name] = float(factor)
    return out


if __name__ == "__main__":
    main()

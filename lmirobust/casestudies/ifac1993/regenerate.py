"""Regenerate the stored MOI designs of the IFAC 1993 benchmark (``data/designs.json``).

Run:  python -m lmirobust.casestudies.ifac1993.regenerate [--methods pi lqg ...] [--levels 2] [--jobs 2]

Each method is designed at stress level 1 from its parameterisation's start point, then at levels 2
and 3 from the design of the level below (:func:`lmirobust.casestudies.ifac1993.designs.design`);
with ``--levels`` only those levels are redesigned, a level above 1 starting from the stored design
of the level below.  Each record keeps the result of the validation runs
(:func:`~lmirobust.casestudies.ifac1993.designs.validate`); the margins of a redesigned level must be
recomputed — of the sampled loop that runs (``--margins``: each record's ``zoh_margin``, certified by
:func:`lmirobust.sampled_stability_margin`) and of its bilinear neighbour (``--bilinear-margins``:
``real_mu_margin``) — and so must the cross-check of its synthesis step by the LMI route
(``--crosscheck``: each record's ``crosscheck``, which ``lmirobust ifac93`` shows in its ``--json`` rows), and
its worst frozen-parameter step over the box (``--worst-case``: each record's ``worst_case``), and its
held-out validation (``--holdout``: 1000 time-varying runs with a seed no design step used);
``--validation`` recomputes the 30 validation runs of records stored before the design step validated.
Methods run in parallel processes with ``--jobs``; the file is updated, not replaced, so methods
can be regenerated one at a time.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import os
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

from .designs import METHODS, design, stored_designs, synthesis_crosscheck, validate

DATA = Path(__file__).with_name("data") / "designs.json"
#: Budgets (evaluations per MOI run, tightenings); μ trials cost a D-K iteration each (≈ 3 s).
BUDGET = {"mu": (100, 4)}
DEFAULT_BUDGET = (250, 8)
#: Stress levels designed per method (the thesis found no sensible μ controller at level 3).
LEVELS = {"mu": (1, 2)}
#: Level-1 start points other than the parameterisation's p0.  μ: the level-1 design of the search
#: before ``rinf`` was a parameter (r_∞ = 2 fixed; 377 evaluations from p0, rise (4.38) 3.39 s); from
#: p0 the five-parameter search ended at 3.93 s after 686 evaluations (measured).
START = {"mu": {"M": 3.687472284063948, "wb": 0.09240767635267534, "r0": 0.6, "tau": 1.1500142515099425,
                "rinf": 2.0}}


def _record(method, stress, result, seconds):
    return {"parameters": result.parameters, "values": result.values, "bounds": result.bounds,
            "admissible": result.admissible, "evaluations": result.evaluations, "scheme": result.scheme,
            "stop_reason": result.stop_reason, "relaxation": [str(r) for r in result.relaxation],
            "validation": validate(method, stress, result.design.controller), "seconds": round(seconds, 1)}


def design_method(method: str, seed: int = 0, levels=None) -> dict:
    """The records of one method at its stress levels (all, or ``levels``)."""
    evaluations, tighten = BUDGET.get(method, DEFAULT_BUDGET)
    levels = _stored_levels(method, levels)
    out = {}
    for stress in levels:
        below = out.get(str(stress - 1)) or stored_designs().get(method, {}).get(str(stress - 1))
        start = below["parameters"] if stress > 1 and below else START.get(method) if stress == 1 else None
        t0 = time.perf_counter()
        result = design(method, stress, p0=start, max_evaluations=evaluations, tighten=tighten, seed=seed,
                        progress=False)
        out[str(stress)] = _record(method, stress, result, time.perf_counter() - t0)
        print(f"{method} stress {stress}: {result!r} in {time.perf_counter() - t0:.0f} s, validation "
              f"{out[str(stress)]['validation']}", flush=True)
    return out


def _stored_levels(method: str, levels=None) -> list:
    """The stress levels of a method's stored designs, restricted to ``levels`` when given."""
    return [s for s in LEVELS.get(method, (1, 2, 3)) if levels is None or s in levels]


def margins(method: str, levels=None) -> dict:
    """``{stress: zoh_margin}``: the certified margins of a method's stored sampled (ZOH) loops over their boxes.

    ``zoh_margin`` = ``{"certified", "destabilising", "worst_parameters", "levels", "seconds"}``
    (:func:`~.benchmark.parametric_margin` with its stored budget; ``levels`` the levels tried, each
    ``[level, status, cells]``).
    """
    from .benchmark import method_controller, parametric_margin
    out = {}
    for stress in _stored_levels(method, levels):
        K, _, _ = method_controller(method, stress)
        t0 = time.perf_counter()
        m = parametric_margin(K, stress)
        out[str(stress)] = {"certified": m.margin, "destabilising": m.margin_upper,
                            "worst_parameters": m.worst_parameters,
                            "levels": [list(t) for t in m.certificate["levels"]],
                            "seconds": round(time.perf_counter() - t0, 1)}
        print(f"{method} stress {stress}: {m.summary()} ({out[str(stress)]['seconds']} s)", flush=True)
    return out


def bilinear_margins(method: str, levels=None) -> dict:
    """``{stress: [lower, upper]}``: the real-μ margins of the bilinear neighbours of a method's stored loops."""
    from .benchmark import bilinear_family_margin, method_controller
    out = {}
    for stress in _stored_levels(method, levels):
        m = bilinear_family_margin(method_controller(method, stress).controller, stress)
        out[str(stress)] = [m.margin, m.margin_upper]
        print(f"{method} stress {stress}: {m.summary()}", flush=True)
    return out


def worst_cases(method: str, levels=None) -> dict:
    """``{stress: worst_case}``: the worst frozen-parameter step of a method's stored designs over their boxes."""
    from .benchmark import method_controller, worst_case_row
    out = {}
    for stress in _stored_levels(method, levels):
        K, adaptive, _ = method_controller(method, stress)
        if not adaptive:
            out[str(stress)] = worst_case_row(K, stress)
            print(f"{method} stress {stress}: {out[str(stress)]}", flush=True)
    return out


def holdouts(method: str, levels=None) -> dict:
    """``{stress: validation}``: :data:`~.designs.HOLDOUT` runs of a method's stored designs (unseen seeds)."""
    from .benchmark import method_controller
    from .designs import HOLDOUT
    out = {}
    for stress in _stored_levels(method, levels):
        out[str(stress)] = validate(method, stress, method_controller(method, stress).controller, **HOLDOUT)
        print(f"{method} stress {stress}: {out[str(stress)]}", flush=True)
    return out


def validations(method: str, levels=None) -> dict:
    """``{stress: validation}``: the :data:`~.designs.VALIDATION` runs of a method's stored designs.

    A record designed with validation keeps the result of its accepted point; this recomputes it for
    records stored before the design step validated (the same runs, seed 1993).
    """
    from .benchmark import method_controller
    out = {}
    for stress in _stored_levels(method, levels):
        out[str(stress)] = validate(method, stress, method_controller(method, stress).controller)
        print(f"{method} stress {stress}: {out[str(stress)]}", flush=True)
    return out


def crosschecks(method: str, levels=None) -> dict:
    """``{stress: crosscheck}``: the synthesis steps of a method's stored designs by both routes."""
    out = {}
    for stress in _stored_levels(method, levels):
        out[str(stress)] = synthesis_crosscheck(method, stress)
        print(f"{method} stress {stress}: {out[str(stress)]}", flush=True)
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--methods", nargs="+", default=[m for m in METHODS if m != "adaptive"])
    parser.add_argument("--levels", nargs="+", type=int, choices=(1, 2, 3), help="redesign only these stress "
                        "levels (a level above 1 starts from the stored design of the level below)")
    parser.add_argument("--jobs", type=int, default=1)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--margins", action="store_true", help="only (re)compute the stability margins of the "
                        "stored designs' sampled (ZOH) loops over their parameter boxes (certified by cells)")
    parser.add_argument("--bilinear-margins", action="store_true", help="only (re)compute the real-μ margins of "
                        "the bilinear neighbours of the stored loops")
    parser.add_argument("--crosscheck", action="store_true", help="only (re)compute the cross-check of the stored "
                        "designs' synthesis steps by the LMI route")
    parser.add_argument("--worst-case", action="store_true", help="only (re)compute the worst frozen-parameter step "
                        "of the stored designs over their parameter boxes")
    parser.add_argument("--holdout", action="store_true", help="only (re)compute the held-out validation of the "
                        "stored designs (1000 time-varying runs, a seed no design step used)")
    parser.add_argument("--validation", action="store_true", help="only (re)compute the validation runs of the "
                        "stored designs (the 30 runs of seed 1993 the design step accepts on)")
    args = parser.parse_args(argv)
    only = ("zoh_margin" if args.margins else "real_mu_margin" if args.bilinear_margins
            else "crosscheck" if args.crosscheck
            else "worst_case" if args.worst_case else "holdout" if args.holdout
            else "validation" if args.validation else None)
    # one BLAS thread per worker: OpenBLAS threads of several processes on few cores spin against each other
    # (measured: a 15-run benchmark simulation 0.9 s alone, 37 s beside two busy workers)
    os.environ["OPENBLAS_NUM_THREADS"] = os.environ["OMP_NUM_THREADS"] = "1"
    with ProcessPoolExecutor(args.jobs, mp_context=multiprocessing.get_context("spawn")) as pool:
        work = {"zoh_margin": margins, "real_mu_margin": bilinear_margins, "crosscheck": crosschecks,
                "worst_case": worst_cases, "holdout": holdouts, "validation": validations,
                None: design_method}[only]
        futures = {pool.submit(work, m, *((args.levels,) if only else (args.seed, args.levels))): m
                   for m in args.methods}
        for future in as_completed(futures):          # each method is saved as soon as it is done
            _save(futures[future], future.result(), only)


def _save(method, result, only=None):
    """Update ``data/designs.json``: a method's new records, or only the field ``only`` of its records."""
    stored = json.loads(DATA.read_text()) if DATA.exists() else {"designs": {}}
    if only:
        for stress, value in result.items():
            stored["designs"][method][stress][only] = value
    else:
        stored["designs"].setdefault(method, {}).update(result)
    stored["note"] = ("MOI designs of lmirobust.casestudies.ifac1993.designs; regenerate with "
                      "python -m lmirobust.casestudies.ifac1993.regenerate")
    partial = DATA.with_suffix(".json.partial")              # workers read DATA: replace it atomically
    partial.write_text(json.dumps(stored, indent=1, sort_keys=True) + "\n")
    os.replace(partial, DATA)


if __name__ == "__main__":
    main()

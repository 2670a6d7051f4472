r"""Regenerate the stored weights (:data:`~lmirobust.casestudies.jet_engine.designs.WEIGHTS`) by the MOI.

``python -m lmirobust.casestudies.jet_engine.regenerate [EVALUATIONS]`` reruns the search (≈ 5 min) and
prints the values to store.
"""

from __future__ import annotations

import numpy as np

from ..._parallel import REJECTED
from .designs import TUNING_START, WEIGHTS, design
from .study import reduce_controller, specifications

__all__ = ["TUNED_SPECS", "TUNING_BOUNDS", "TUNED_REDUCTION", "tune_weights"]

#: The inequalities of the weight search (φ ≤ ε): the §9.6.2 specifications that the design does not meet
#: by construction (the steady-state error is zero by the scalings), with margins.  ``tracking_bandwidth``
#: enters negated.
TUNED_SPECS = {"interaction": 0.08, "tracking_bandwidth": -5.5, "Ti_rolloff_start_dB": 2.0, "Ti_at_30_dB": -21.0,
               "diagnostic_tracking_dB": 2.75, "command_rejection": 0.08, "command_transient": 0.15}
# (tighter than the specifications, so that the LMI route's controller, suboptimal at its own γ, meets them
# too: its T_i at 30 rad/s is −20.4 dB against the Riccati route's −21.0, measured; with −21.5 dB and
# 2.5 dB here the reduction inequality was not met)


#: Search box of :func:`tune_weights` (``extra_poles`` stays at its value in :data:`WEIGHTS`).
TUNING_BOUNDS = {"align_frequency": (3.0, 12.0), "zero": (0.3, 6.0), "pole": (5.0, 60.0), "tau": (0.03, 0.2),
                 "rho": (0.8, 8.0), "diagnostic_weight": (1.0, 30.0), "diagnostic_bandwidth": (10.0, 80.0)}


#: The reduction inequality of the weight search: the thesis reduced its 32-state controller to 13 states
#: "with indistinguishable responses"; here the controller must reduce to ``order`` states by
#: :func:`reduce_controller` within ``max_response_diff`` of the failure scenario (the 1 % target, with a
#: margin).  Without it the search's weights gave 2.5 % at 15 states and needed 24 for < 1 % (measured).
TUNED_REDUCTION = {"order": 15, "max_response_diff": 0.008}


def _spec_values(cache, params):
    key = tuple(sorted(params.items()))
    if key not in cache:
        try:
            result = design(method="riccati", check=False, **params)
            specs = specifications(result)
            cache[key] = {name: specs[name]["value"] * (-1 if name == "tracking_bandwidth" else 1)
                          for name in TUNED_SPECS}
            cache[key]["reduction"] = reduce_controller(result, TUNED_REDUCTION["order"])[1]
        except REJECTED:                              # a failed design (or reduction) is a rejected trial
            cache[key] = {name: np.inf for name in (*TUNED_SPECS, "reduction")}
    return cache[key]


def tune_weights(start=None, max_evaluations: int = 400, seed: int = 0, progress=None):
    """Tune the weight parameters by the method of inequalities (chapter 4) against the §9.6.2 specifications.

    The inequalities are :data:`TUNED_SPECS` and the reduction of :data:`TUNED_REDUCTION`.  Each trial
    is a Riccati-route design, its :func:`specifications` and :func:`reduce_controller` (≈ 1.5 s in
    all); the result's parameters are what :data:`WEIGHTS` stores
    (``python -m lmirobust.casestudies.jet_engine.regenerate [EVALUATIONS]``, ≈ 5 min).

    Returns
    -------
    MoiResult
    """
    from ...design.moi import Inequality, moi

    cache: dict = {}
    start = {k: float(v) for k, v in ({**WEIGHTS, **(start or {})}).items() if k in TUNING_BOUNDS}
    start = {k: min(max(v, TUNING_BOUNDS[k][0]), TUNING_BOUNDS[k][1]) for k, v in start.items()}
    bounds = {**TUNED_SPECS, "reduction": TUNED_REDUCTION["max_response_diff"]}
    inequalities = [Inequality(name, (lambda p, n=name: _spec_values(cache, p)[n]), bound)
                    for name, bound in bounds.items()]
    return moi(inequalities, start, TUNING_BOUNDS, stability=lambda p: 0.0 if np.isfinite(
        _spec_values(cache, p)["interaction"]) else np.inf, log_scale=True, max_evaluations=max_evaluations,
        seed=seed, progress=progress)


def main(argv=None) -> int:
    """``python -m lmirobust.casestudies.jet_engine.regenerate [EVALUATIONS | --crosscheck]``.

    With a number (default 500): rerun the weight search and print the weights to store in
    :data:`~lmirobust.casestudies.jet_engine.designs.WEIGHTS`.  With ``--crosscheck``: solve the stored
    design's H∞ problem by both routes and write ``data/crosscheck.json`` (2–5 min).
    """
    import json
    import sys

    argv = sys.argv[1:] if argv is None else argv
    if argv and argv[0] == "--crosscheck":
        from .study import CROSSCHECK, synthesis_crosscheck

        CROSSCHECK.parent.mkdir(exist_ok=True)
        CROSSCHECK.write_text(json.dumps(synthesis_crosscheck(), indent=1, sort_keys=True) + "\n")
        print(f"wrote {CROSSCHECK}: {CROSSCHECK.read_text().strip()}")
        return 0
    result = tune_weights(TUNING_START, max_evaluations=int(argv[0]) if argv else 500, progress=True)
    print(result.report())
    print(json.dumps({**WEIGHTS, **result.parameters}, indent=1))
    return 0


if __name__ == "__main__":                                           # pragma: no cover - a maintenance command
    raise SystemExit(main())

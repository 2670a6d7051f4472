"""How far the four element gains of the glass-tube process can move before a design's loop goes unstable.

The model bank varies the gains by ±5 % and the dynamics by ±10 %.  Only the gains enter the
ZOH model as an exact LFT (:func:`~lmirobust.casestudies.glasstube.plant.uncertain_process`), so
this margin covers the gain part of the bank exactly, and answers a question the bank's six
models cannot: over the *whole* box of the four gains, and how much larger a box, is the loop
stable?  Independent element-gain errors are the classical danger for an ill-conditioned 2×2
process (they turn the direction of the small singular value, which the controller inverts); measured
here, the least robust designs are 3-2 and 2-1 (±29 % and ±32 % certified), and 3-1, with the same
largest condition number as 3-2, is among the most robust (±47 %).

The loop has 87–153 states (process, internal model, IMC controller and their delays), so the
frequency arcs are certified by the perturbation cover
(:mod:`lmirobust.uncertain.perturbation_cover`), minutes per design; the margins of the stored
designs are kept in ``data/gain_margins.json``, written by

    python -m lmirobust.casestudies.glasstube.parametric
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import control

from . import plant

__all__ = ["gain_margin", "margin_json", "stored_margin", "MARGINS", "TOL"]

MARGINS = Path(__file__).with_name("data") / "gain_margins.json"
#: Level step of the certification per stored design ("measure-type"): 5 %, and 10 % for the two Type-2
#: loops (1-2, 3-2) whose certification at 5 % used 2000 μ tests without covering [0, π].
TOL = {"1-1": 0.05, "1-2": 0.10, "2-1": 0.05, "2-2": 0.05, "3-1": 0.05, "3-2": 0.10}


def gain_margin(design, percent: float = 100 * plant.BANK_GAIN_SPREAD, *, controller=None, tol: float | None = None,
                max_tests: int = 4000):
    """The robust-stability margin of a glass-tube design over the box of its process's element gains.

    Parameters
    ----------
    design : GlassTubeDesign
    percent : float
        Half-width of each gain's interval (percent); the default is the bank's ±5 %.
    controller : StateSpace, optional
        ``[r; y] → u`` to judge instead of the design's full-order controller (e.g. the reduced one
        of Table 8.4).
    tol : float, optional
        Relative step of the certified level below the destabilising scaling
        (:func:`lmirobust.uncertain.robust.parametric_stability_margin`); default the stored design's
        :data:`TOL`, else 5 %.
    max_tests : int
        Bound on the μ tests (``IterationLimitError`` beyond).

    Returns
    -------
    RobustStabilityMargin
        ``margin``: every gain within ±``margin``·``percent`` % keeps the loop stable (certified on
        every frequency); ``margin_upper``: the gains ``worst_parameters`` at that scaling put a pole on
        the unit circle (verified).
    """
    from ...uncertain.robust import parametric_stability_margin

    K = control.ss(design.feedback_controller() if controller is None else controller)
    G = plant.uncertain_process(design.measure, percent)
    tol = TOL.get(f"{design.measure}-{design.tracking_type}", 0.05) if tol is None else tol
    return parametric_stability_margin(G.lft(K[:, 2:], 2, 2), tol=tol, max_tests=max_tests)


def margin_json(margin, percent: float = 100 * plant.BANK_GAIN_SPREAD) -> dict:
    """The ``gain_margin`` entry of the ``glasstube --json`` layout (percentages of each gain)."""
    return {"box_percent": percent, "certified_percent": percent * margin.margin,
            "destabilising_percent": percent * margin.margin_upper, "frequency_rad_s": margin.frequency,
            "worst_gains": margin.worst_parameters, "verified": margin.verified}


def stored_margin(measure: int, tracking_type: int) -> dict | None:
    """The stored :func:`margin_json` of a stored design (None if the file lacks it)."""
    if not MARGINS.exists():
        return None
    return json.loads(MARGINS.read_text()).get(f"{measure}-{tracking_type}")


def main(cases=None, path=MARGINS) -> dict:
    """Certify every stored design's margin and write ``path`` (one line per case as it goes).

    ``python -m lmirobust.casestudies.glasstube.parametric [CASE ...]`` (cases as ``3-1``; default all
    six) merges what it certifies into :data:`MARGINS`.
    """
    from .designs import design

    out = json.loads(Path(path).read_text()) if Path(path).exists() else {}
    for measure, tracking_type in cases or [(m, t) for m in plant.MEASURES for t in (1, 2)]:
        start = time.perf_counter()
        margin = gain_margin(design(measure, tracking_type))
        out[f"{measure}-{tracking_type}"] = {**margin_json(margin), "seconds": round(time.perf_counter() - start, 1),
                                             "levels": [[float(a), bool(b), int(c)] for a, b, c
                                                        in margin.certificate["levels"]]}
        print(f"{measure}-{tracking_type}: {margin.summary()} ({out[f'{measure}-{tracking_type}']['seconds']} s)",
              flush=True)
        Path(path).write_text(json.dumps(dict(sorted(out.items())), indent=1) + "\n")
    return out


if __name__ == "__main__":
    import sys

    main([tuple(int(x) for x in case.split("-")) for case in sys.argv[1:]] or None)

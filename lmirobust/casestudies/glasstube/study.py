"""The whole glass-tube study of one measure and type: the rows of Tables 7.4, 8.4, 8.5 and §8.3.

:func:`run_study` rebuilds the stored design (:func:`~lmirobust.casestudies.glasstube.designs.design`, Riccati route, verified by the
independent closed-loop recomputation; its H∞ problem's optimum by the LMI route is the stored cross-check,
or recomputed with ``crosscheck=True``), evaluates it on the bank (stability, the §8.2.3 bounds,
interaction), runs the LQ-IMF baseline of §8.3 on the same bank, reduces the IMC controller (the
internal model kept: :mod:`~lmirobust.casestudies.glasstube.performance`) to the smallest order ≤ 20
whose step responses differ by less than 1 % of the step (Table 8.4), computes the noise suppression (Table 8.5) and the slow-trend response (Figs 8.26–8.28),
and with ``identify=True`` runs the identification pipeline of chapter 7 (Table 7.4).
:meth:`GlassTubeStudy.to_json` writes the layout of the CLI's ``--json``.
"""

from __future__ import annotations

import dataclasses
import textwrap

import numpy as np

from ...exceptions import LmiRobustError
from .._store import system_json
from . import parametric, plant
from .comparison import interaction_table
from .designs import design, evaluate, stored_crosscheck, synthesis_crosscheck
from .performance import full_reference, noise_suppression, reduce, trend_response

#: Width of the report's lines.
WIDTH = 100

__all__ = ["GlassTubeStudy", "run_study", "THESIS_TABLE_8_4", "THESIS_TABLE_8_5", "THESIS_TABLE_7_4",
           "REDUCTION_ORDERS", "REDUCTION_TOLERANCE"]

#: Table 8.4 of the thesis: (type 1 full, type 1 reduced, type 2 full, type 2 reduced) per measure.
THESIS_TABLE_8_4 = {1: (58, 15, 66, 20), 2: (64, 15, 72, 20), 3: (108, 18, 116, 20)}
#: Table 8.5: closed-loop WT, OD standard deviations (mm) and improvements (%), measures 1 and 3.
THESIS_TABLE_8_5 = {1: (0.0041, 0.0177, 29, 65), 3: (0.0056, 0.0309, 3, 39)}
#: Table 7.4 (the thesis's measure): normalised prediction-error σ, (estimation, validation) for WT and OD.
THESIS_TABLE_7_4 = {"WT": (0.1820, 0.1795), "OD": (0.1896, 0.2069)}
#: Orders tried for the reduced controller, smallest first (Table 8.4's low orders are 15–20).
REDUCTION_ORDERS = (15, 18, 20)
#: Largest step-response difference (fraction of the step) of an "indistinguishable" reduced controller.
REDUCTION_TOLERANCE = 0.01


def _violation(name: str, value: float, bound: float) -> str:
    """``name value > bound`` with enough digits to tell them apart; a rise bound (the thesis's φ = −min y ≤
    −0.18, specs.py) in its natural form, ``min y 0.1757 < 0.18``."""
    digits = next((d for d in range(4, 11) if f"{value:.{d}g}" != f"{bound:.{d}g}"), 10)
    if name.endswith("_rise"):
        return f"{name}: min y {-value:.{digits}g} < {-bound:.{digits}g}"
    return f"{name} {value:.{digits}g} > {bound:.{digits}g}"


@dataclasses.dataclass(frozen=True)
class GlassTubeStudy:
    """The study of one measure and type (see :func:`run_study`).

    Attributes
    ----------
    measure, tracking_type : int
    condition_number : float
        Of the scaled static gain (Table 8.2).
    delays_s : ndarray
        2×2 delays in seconds (Table 8.3; rows WT, OD; columns MP, DS).
    design : GlassTubeDesign
    bank : dict
        :func:`~lmirobust.casestudies.glasstube.designs.evaluate` of the design: model name → stability, functionals, violated bounds.
    interaction : dict
        :func:`~lmirobust.casestudies.glasstube.comparison.interaction_table`: model name → per-cent interaction of both controllers.
    reduction : dict
        :func:`~lmirobust.casestudies.glasstube.performance.reduce` at the chosen order.
    noise : dict
        :func:`~lmirobust.casestudies.glasstube.performance.noise_suppression`.
    trend : dict
        :func:`~lmirobust.casestudies.glasstube.performance.trend_response`.
    identification : IdentificationResult or None
    gain_margin : dict or None
        :func:`~lmirobust.casestudies.glasstube.parametric.margin_json` of the full-order controller's
        margin over the element gains ±5 %: certified now (``run_study(..., margin=True)``) or the
        stored one (``"stored": True``).
    crosscheck : dict or None
        ``{"lmi_gamma", "riccati_gamma", "rel_gap", "seconds"}``: the optimal γ of the design's H∞ problem
        by both routes (:func:`~lmirobust.casestudies.glasstube.designs.synthesis_crosscheck`), the stored
        one or recomputed (``crosscheck_recomputed``); ``None`` for a design that is not the stored one.
    crosscheck_recomputed : bool
    """

    measure: int
    tracking_type: int
    condition_number: float
    delays_s: np.ndarray
    design: object
    bank: dict
    interaction: dict
    reduction: dict
    noise: dict
    trend: dict
    identification: object = None
    gain_margin: object = None
    crosscheck: dict | None = None
    crosscheck_recomputed: bool = False

    def __repr__(self) -> str:
        stable = sum(r["stable"] for r in self.bank.values())
        met = sum(r["specs_met"] for r in self.bank.values())
        return (f"GlassTubeStudy(measure={self.measure}, type={self.tracking_type}, stable {stable}/{len(self.bank)}, "
                f"specs met {met}/{len(self.bank)}, order {self.reduction['full_order']}→"
                f"{self.reduction['reduced_order']}, noise WT {self.noise['improvement_pct'][0]:.0f} % "
                f"OD {self.noise['improvement_pct'][1]:.0f} %)")

    def to_json(self) -> dict:
        """The ``--json`` layout of ``lmirobust glasstube`` (read by tests outside this repo)."""
        K, red = self.reduction["reduced"], self.reduction["reduction"]
        weighted = None if red is None else red.weighted_error          # no a-priori bound when weighted
        bank = [{"model": name, "stable": row["stable"], "specs_met": row["specs_met"],
                 "interaction_pct": row["interaction_pct"],
                 "violated": {k: {"value": v[0], "bound": v[1]} for k, v in (row["violated"] or {}).items()}}
                for name, row in self.bank.items()]
        lq = [list(self.interaction[name]["lq_imf"]) if self.interaction[name]["lq_imf"] is not None else None
              for name in self.bank]
        noise = {k: self.noise[k] for k in ("wt_open", "wt_closed", "od_open", "od_closed")}
        return {"measure": self.measure, "type": self.tracking_type, "condition_number": self.condition_number,
                "delays_s": np.asarray(self.delays_s, dtype=float).tolist(),
                "controller_order": int(self.reduction["full_order"]),
                "reduced_order": int(self.reduction["reduced_order"]),
                "reduction_max_step_diff": float(self.reduction["max_step_diff"]),
                "reduction_hinf_error": None if red is None else float(red.error),
                "reduction_weighted_error": None if weighted is None else float(weighted),
                "reduction_error_bound": None if red is None or weighted is not None else float(red.error_bound),
                "bank": bank, "lq_imf_interaction_pct": lq, "noise": noise,
                "parameters": dict(self.design.parameters), "scheme": self.design.scheme,
                "gamma": float(self.design.result.gamma),
                "internal_model_order": int(self.reduction["internal_model_order"]),
                "reduced_controller": system_json(K), "reduced_imc_controller": system_json(self.reduction["reduced_imc"]),
                "gain_margin": self.gain_margin, "crosscheck": self.crosscheck}

    def report(self) -> list:
        """The printed rows: Tables 8.2–8.5 and §8.3 beside the thesis's values (Table 7.4 with identification)."""
        m, ty = self.measure, self.tracking_type
        lines = [f"Glass tube, measure {m}, Type {ty} ({self.design.scheme} scheme), surrogate process: "
                 f"condition number {self.condition_number:.3f} (Table 8.2: {plant.TABLE_8_2_CONDITION[m]}), "
                 f"delays (s) WT {self.delays_s[0].tolist()} OD {self.delays_s[1].tolist()} (Table 8.3)"]
        if self.identification is not None:
            lines += _identification_rows(self.identification)
        lines.append("Interaction (%, WT→OD and OD→WT) of this design and of the LQ-IMF baseline on each model:")
        lines.append(f"{'':<19} {'this design':>13} {'LQ-IMF':>14}")
        lines.append(f"{'model':<6} {'stable':>6} {'specs':>5} {'WT→OD':>6} {'OD→WT':>6} {'WT→OD':>7} {'OD→WT':>6}  "
                     "bounds violated; interaction above LQ-IMF")
        for name, row in self.bank.items():
            lq = self.interaction[name]["lq_imf"]
            imc = row["interaction_pct"] or (np.nan, np.nan)
            lq_text = f"{lq[0]:>7.1f} {lq[1]:>6.1f}" if lq is not None else f"{'unstable':>7} {'':>6}"
            violated = [_violation(k, v, b) for k, (v, b) in (row["violated"] or {}).items()]
            if lq is not None:      # the thesis's claim is "below the LQ-IMF baseline": say where it is not
                violated += [f"{step} above LQ-IMF" for step, ours, base in zip(("WT→OD", "OD→WT"), imc, lq)
                             if ours > base]
            violated = ", ".join(violated)
            row_text = (f"{name:<6} {str(row['stable']):>6} {str(row['specs_met']):>5} {imc[0]:>6.1f} "
                        f"{imc[1]:>6.1f} {lq_text}  {violated or '-'}")
            lines += textwrap.wrap(row_text, WIDTH, subsequent_indent=" " * 44)
        t84 = THESIS_TABLE_8_4[m][2 * (ty - 1):2 * ty]
        r = self.reduction
        if r["reduction"] is None:
            lines.append(f"Table 8.4: IMC controller order {r['full_order']} (thesis {t84[0]} → {t84[1]}); not "
                         f"reduced: {r['failure']}")
        else:
            lines.append(f"Table 8.4: IMC controller order {r['full_order']} → {r['reduced_order']} (thesis {t84[0]} → "
                         f"{t84[1]}; internal model, {r['internal_model_order']} states, kept); largest step-response "
                         f"difference {100 * r['max_step_diff']:.3f} % of the step"
                         f"{'' if r['max_step_diff'] < REDUCTION_TOLERANCE else ' (above the 1 % target)'}, "
                         f"{_reduction_errors(r['reduction'])}")
        n = self.noise
        thesis = THESIS_TABLE_8_5.get(m)
        ref = (f" (thesis {thesis[0]} / {thesis[1]} mm, {thesis[2]} / {thesis[3]} %)" if thesis else "")
        lines.append(f"Table 8.5: noise σ WT {n['wt_open']:.4f} → {n['wt_closed']:.4f} mm, OD {n['od_open']:.4f} → "
                     f"{n['od_closed']:.4f} mm; improvement {n['improvement_pct'][0]:.0f} % / "
                     f"{n['improvement_pct'][1]:.0f} %{ref}")
        if self.gain_margin is not None:
            g = self.gain_margin
            worst = ", ".join(f"{k} {v:.4g}" for k, v in g["worst_gains"].items())
            lines.append(f"Element-gain margin (real μ, every frequency): each gain may move ±"
                         f"{g['certified_percent']:.1f} % (certified); ±{g['destabilising_percent']:.1f} % "
                         f"destabilises at {g['frequency_rad_s']:.4g} rad/s ({worst}; "
                         f"{'verified' if g['verified'] else 'NOT verified'}{'; stored' if g.get('stored') else ''})")
        if self.crosscheck is not None:
            c = self.crosscheck
            where = "recomputed" if self.crosscheck_recomputed else "stored; --crosscheck recomputes it"
            lines.append(f"Cross-check of the H∞ optimum: LMI {c['lmi_gamma']:.8g}, Riccati {c['riccati_gamma']:.8g}, "
                         f"gap {c['rel_gap']:.1e} (LMI route {c['seconds']:.0f} s; {where})")
        tr = self.trend
        lines.append(f"Slow trend (ramp output disturbance, Figs 8.26–8.28): error after {tr['minutes']:.0f} min "
                     f"WT {tr['final_error'][0]:.2e}, OD {tr['final_error'][1]:.2e} mm "
                     f"(Type {ty}: {'offset ∝ slope' if ty == 1 else 'tends to zero'})")
        return [wrapped for line in lines
                for wrapped in (textwrap.wrap(line, WIDTH, subsequent_indent="  ") if len(line) > WIDTH else [line])]


def _identification_rows(ident) -> list:
    v = ident.validation["table_7_4"]
    K = plant.static_gain(plant.process(ident.measure, delays=False))
    gain_err = 100 * np.max(np.abs(ident.staircase["gains"] / K - 1))
    return [f"Table 7.4 (identified model, order {ident.order}): normalised prediction-error σ WT "
            f"{v['estimation'][0]:.4f} / {v['validation'][0]:.4f}, OD {v['estimation'][1]:.4f} / "
            f"{v['validation'][1]:.4f} (estimation / validation; thesis 0.1820 / 0.1795, 0.1896 / 0.2069 at its "
            f"own signal-to-noise ratio); staircase gains within {gain_err:.1f} %; delays "
            f"{ident.delays_s.tolist()} s"]


def _reduction_errors(red) -> str:
    if red.weighted_error is None:
        return f"H∞ error {red.error:.3g} ≤ bound {red.error_bound:.3g}"
    return f"H∞ error through G̃ {red.weighted_error:.3g} (unweighted {red.error:.3g})"


def _reduce(d) -> dict:
    """The smallest order of :data:`REDUCTION_ORDERS` that keeps the responses within the tolerance.

    Otherwise the best order tried (the caller reports its difference).  When no reduction can be
    computed at all (a typed error from :func:`lmirobust.balred`), the full controller is kept and
    ``failure`` says why.
    """
    best, failure = None, None
    reference = full_reference(d)
    for order in REDUCTION_ORDERS:
        try:
            r = reduce(d, order, reference=reference)
        except LmiRobustError as exc:
            failure = str(exc)
            continue
        if r["stable"] and r["max_step_diff"] < REDUCTION_TOLERANCE:
            return r
        if best is None or r["max_step_diff"] < best["max_step_diff"]:
            best = r
    if best is not None:
        return best
    imc = d.imc_controller()
    return {"full_order": imc.nstates, "reduced_order": imc.nstates, "internal_model_order": d.internal_model.nstates,
            "reduction": None, "reduced_imc": imc, "reduced": d.feedback_controller(), "stable": True,
            "max_step_diff": 0.0, "max_input_diff": 0.0, "failure": failure}


def _gain_margin(d, compute: bool, stored_design: bool) -> dict | None:
    """The margin certified now, or the stored one when the design is the stored one (else None)."""
    if compute:
        return {**parametric.margin_json(parametric.gain_margin(d)), "stored": False}
    stored = parametric.stored_margin(d.measure, d.tracking_type) if stored_design else None
    return None if stored is None else {**stored, "stored": True}


def run_study(measure: int, tracking_type: int = 1, *, parameters: dict | None = None, identify: bool = False,
              seed: int = 0, margin: bool = False, crosscheck: bool = False) -> GlassTubeStudy:
    """Run the study of one measure and type on the stored design.

    Parameters
    ----------
    measure : {1, 2, 3}
    tracking_type : {1, 2}
    parameters : dict, optional
        Weight parameters; default the stored MOI design (:func:`~lmirobust.casestudies.glasstube.designs.stored_parameters`).
    identify : bool
        Also run the identification pipeline of chapter 7 (about 3–10 s).
    seed : int
        Seeds the free-run record and the identification experiments.
    margin : bool
        Certify the element-gain margin now (:func:`~lmirobust.casestudies.glasstube.parametric.gain_margin`;
        minutes) instead of reading the stored one.
    crosscheck : bool
        Solve the design's H∞ problem by the LMI route now (2–5 min) instead of reading the stored
        cross-check.

    Returns
    -------
    GlassTubeStudy
    """
    d = design(measure, tracking_type, parameters, method="riccati")
    bank = evaluate(d)
    ident = None
    if identify:
        from .identification import identify as run_identification
        ident = run_identification(measure, seed=seed)
    K = plant.static_gain(plant.process(measure, delays=False))
    return GlassTubeStudy(measure=measure, tracking_type=tracking_type,
                          condition_number=float(plant.condition_number(K)),
                          delays_s=plant.delay_samples_matrix(measure) * plant.SAMPLE_TIME, design=d, bank=bank,
                          interaction=interaction_table(d), reduction=_reduce(d),
                          noise=noise_suppression(d, seed=seed), trend=trend_response(d), identification=ident,
                          gain_margin=_gain_margin(d, margin, parameters is None),
                          crosscheck=_crosscheck(d, parameters, crosscheck),
                          crosscheck_recomputed=crosscheck)


def _crosscheck(d, parameters, compute: bool) -> dict | None:
    """The cross-check of design ``d`` computed now (its Riccati optimum reused), or the stored one when the
    design is the stored one (else None)."""
    if compute:
        return synthesis_crosscheck(d.measure, d.tracking_type, d.parameters, riccati=d.result.extras["optimum"])
    return stored_crosscheck(d.measure, d.tracking_type) if parameters is None else None

"""The step-response specifications of §8.2.3 and the functionals φ₁…φ₁₀ of (8.12)–(8.21).

The OCR of the §8.2.3 table reads, per measure, for the WT step r = [0.2; 0] (t in minutes)
``< 0.2 ∀t ≥ 0 | > 0.18 ∀t > 1.10 | < 0.08 | < 20`` and for the OD step r = [0; 1.0]
``< 0.? | < 1.0 ∀t | > 0.90 ∀t > 1.10 | < 2`` (measure 1; 1.80 min / 30 / 3 for measure 2; 2.50
and 2.60 min / 70 / 13 for measure 3).  Read here as

=====  ==============================================  ==============================================
φ      WT step [0.2; 0]                                OD step [0; 1.0]
=====  ==============================================  ==============================================
over   φ₁ = max y₁ ≤ 0.2 (no overshoot)                φ₆ = max y₂ ≤ 1.0
rise   φ₂ = −min_{t ≥ t_r} y₁ ≤ −0.18                  φ₇ = −min_{t ≥ t_r} y₂ ≤ −0.90
inter  φ₃ = max ∣y₂∣ ≤ 0.08                            φ₈ = max ∣y₁∣ ≤ 0.1
input  φ₄, φ₅ = max ∣u₁∣, max ∣u₂∣ ≤ 20 / 30 / 70      φ₉, φ₁₀ ≤ 2 / 3 / 13
=====  ==============================================  ==============================================

Why: the columns follow the functionals (8.12)–(8.21) (overshoot, rise, interaction, the two
inputs); the overshoot bound is printed equal to the step in all six rows, so it is read as
printed (no overshoot; the thesis reports several designs that "almost met" it).  The OD-step
interaction bound is unreadable ("<OjT", "<04Ü", "<OjÜ"; "j" and "T" are this OCR's "." and "1"
elsewhere): read as 0.1 (10 % of the OD step; the thesis calls that interaction "small").  A bound
counts as met within :data:`TOLERANCE` (0.1 µm, far below the sensors' resolution): the overshoot
bound equals the final value, which a converging response reaches to rounding.  Rise times are in minutes (t_r = 1.10, 1.80, 2.50 for WT and
1.10, 1.80, 2.60 for OD), consistent with the reference models of §8.5 (τ = 16, 20, 40 s plus the
delays: 90 % after 47, 64 and 144 s).  Interaction in per cent (§8.3) is max ∣y_other∣ over the
step size of the stepped output.
"""

from __future__ import annotations

import numpy as np

__all__ = ["TOLERANCE", "met", "STEPS", "RISE_TIME_MIN", "INPUT_BOUND", "bounds", "functionals", "interaction_pct", "NAMES"]

TOLERANCE = 1e-4
STEPS = (np.array([0.2, 0.0]), np.array([0.0, 1.0]))
#: t_r in minutes: (WT, OD).
RISE_TIME_MIN = {1: (1.10, 1.10), 2: (1.80, 1.80), 3: (2.50, 2.60)}
#: max ∣u∣ for the (WT step, OD step).
INPUT_BOUND = {1: (20.0, 2.0), 2: (30.0, 3.0), 3: (70.0, 13.0)}
NAMES = ("wt_overshoot", "wt_rise", "wt_to_od", "wt_u_mp", "wt_u_ds",
         "od_overshoot", "od_rise", "od_to_wt", "od_u_mp", "od_u_ds")


def bounds(measure: int) -> dict:
    """ε₁…ε₁₀ of one measure, by name."""
    uw, uo = INPUT_BOUND[measure]
    return dict(zip(NAMES, (0.2, -0.18, 0.08, uw, uw, 1.0, -0.90, 0.1, uo, uo)))


def functionals(t, responses, measure: int) -> dict:
    """φ₁…φ₁₀ from the two step responses.

    Parameters
    ----------
    t : array
        Time, seconds.
    responses : sequence of two (y, u)
        For the WT step and the OD step: y (2, N) and u (2, N).
    measure : {1, 2, 3}

    Returns
    -------
    dict
        name → value (compare with :func:`bounds`).
    """
    (yw, uw), (yo, uo) = responses
    tw, to = (np.asarray(t) >= 60.0 * r for r in RISE_TIME_MIN[measure])
    return dict(zip(NAMES, (
        float(np.max(yw[0])), float(-np.min(yw[0][tw])), float(np.max(np.abs(yw[1]))),
        float(np.max(np.abs(uw[0]))), float(np.max(np.abs(uw[1]))),
        float(np.max(yo[1])), float(-np.min(yo[1][to])), float(np.max(np.abs(yo[0]))),
        float(np.max(np.abs(uo[0]))), float(np.max(np.abs(uo[1]))))))


def met(values: dict, measure: int) -> dict:
    """The violated bounds: name → (value, bound), within :data:`TOLERANCE`."""
    return {k: (v, b) for (k, v), b in zip(values.items(), bounds(measure).values()) if v > b + TOLERANCE}


def interaction_pct(values: dict) -> tuple:
    """(WT step → OD, OD step → WT) interaction in per cent of the stepped output's step."""
    return 100.0 * values["wt_to_od"] / 0.2, 100.0 * values["od_to_wt"] / 1.0

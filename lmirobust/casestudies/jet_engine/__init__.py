r"""The jet-engine example of thesis §9.6.2: single-step 4-DOF control and diagnostics (surrogate).

The thesis takes its 3-input, 3-output engine model from its reference [64] and prints only that it is
stable, minimum phase, with poles at ``−4.8 ± ?j``, ``−10.5`` and ``−78.7`` (the imaginary part is lost in
the OCR), sampled at ``Ts = 0.02 s``.  The model here is a **documented surrogate** with exactly those
properties; what is assumed:

* four states in real modal form, the complex pair at ``−4.8 ± 2.0j`` (the ``2.0`` is a choice);
* input and output matrices chosen for a coupled engine (every input moves every output; DC gain
  condition number 2.85) with one transmission zero, at ``s = −73.8`` (minimum phase); the fast mode
  (−78.7, an actuator-like lag) has a small residue, so the gain rolls off above 10 rad/s (with a
  ten times larger residue the plant is almost flat between 10 and 78 rad/s and no weight in the
  search below reached the −20 dB roll-off of ``T_i`` at 30 rad/s: measured, best −12.5 dB);
* the plant is discretised by ZOH at 0.02 s (weights by the bilinear map, as the thesis).

The weights have the thesis's structure (step 1–4 of §9.6.2): ``W = w(s)·K_a`` with ``w(s) = (s + z)/s ·
(p/(s + p))^k`` (integral action and extra poles) and ``K_a`` the real approximate inverse of
``G w`` at the alignment frequency (step 2: :func:`align_gain`); ``M_o = diag(1/(τs + 1))``; the failure
reference ``W_d = diag(1/(s/ω_d + 1))`` and a constant diagnostic weight ``W_c``.  The thesis's own
numbers (``γ = 4.355``, 32 states reduced to 13) are for its model; the values in :data:`WEIGHTS` were
found for the surrogate by the method of inequalities (:func:`tune_weights`, chapter 4) against the
§9.6.2 specifications with margins (:data:`TUNED_SPECS`) and one more inequality: the controller must
reduce to 15 states within 0.8 % of the failure scenario (:data:`TUNED_REDUCTION`).  The thesis reports
its reduction as a result; on the surrogate it is not one: weights meeting every specification gave a
28-state controller whose Hankel values of the coprime factors stay above 0.008 up to the 23rd (2.5 %
at 15 states, measured), so reducibility is designed for.  ``python -m lmirobust.casestudies.jet_engine.regenerate``
reruns the search (≈ 5 min) and prints the values to store; :func:`specifications` prints what the design
achieves, pass or fail.

The package has the shape of every study: :mod:`~lmirobust.casestudies.jet_engine.plant` (the surrogate),
:mod:`~lmirobust.casestudies.jet_engine.designs` (weights and the stored design),
:mod:`~lmirobust.casestudies.jet_engine.study` (:func:`run_study`: specifications, failure scenario,
reduction; ``report()``, ``to_json()``), :mod:`~lmirobust.casestudies.jet_engine.figures` and
:mod:`~lmirobust.casestudies.jet_engine.regenerate` (the weight search).  The stored weights are
constants in :mod:`.designs`, so the study has no ``data/`` folder.
"""

from .designs import TUNING_START, WEIGHTS, align_gain, design, design_weights
from .plant import SAMPLE_TIME, jet_engine, jet_engine_continuous
from .study import SCENARIO, JetEngineStudy, failure_scenario, reduce_controller, run_study, specifications

__all__ = ["SAMPLE_TIME", "WEIGHTS", "jet_engine_continuous", "jet_engine", "align_gain", "design_weights",
           "design", "specifications", "failure_scenario", "reduce_controller", "SCENARIO", "tune_weights",
           "TUNED_SPECS", "TUNED_REDUCTION", "TUNING_BOUNDS", "TUNING_START", "JetEngineStudy", "run_study"]

_REGENERATE = ("TUNED_REDUCTION", "TUNED_SPECS", "TUNING_BOUNDS", "tune_weights")


def __getattr__(name):
    # the weight search lives in .regenerate, which ``python -m`` runs as a script: imported on first use only
    if name in _REGENERATE:
        from . import regenerate

        return getattr(regenerate, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")

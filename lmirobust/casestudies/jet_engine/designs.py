r"""The weights of the 4-DOF design and the stored design (thesis §9.6.2, steps 1–4)."""

from __future__ import annotations

import control
import numpy as np

from ...design.control_diagnostics import control_diagnostic_syn
from ...exceptions import InvalidOptionError
from .plant import jet_engine, jet_engine_continuous

__all__ = ["WEIGHTS", "TUNING_START", "align_gain", "design_weights", "design"]

#: Weight parameters of the stored design: the result of ``python -m lmirobust.casestudies.jet_engine.regenerate``
#: (:func:`tune_weights` from :data:`TUNING_START`, seed 0: admissible after 187 evaluations).
WEIGHTS = {"align_frequency": 7.051048447627652, "zero": 0.5626708075473983, "pole": 6.521162473459353,
           "extra_poles": 2, "tau": 0.09578548041350851, "rho": 0.9320150272578432,
           "diagnostic_weight": 29.73742585669503, "diagnostic_bandwidth": 24.25959165622316}


#: Start of the stored search: the point earlier searches reached.  A random search of 550 designs and MOI
#: runs without the ``command_transient`` and ``reduction`` inequalities gave weights meeting every
#: specification whose controller needed 24 states for < 1 % (2.5 % at 15); an MOI run of 800
#: evaluations with the reduction inequality and tighter margins (−21.5 dB, 2.5 dB) stopped at 0.94 %,
#: and a Rosenbrock search from there moved it to this point (0.94 %, margins binding).
TUNING_START = {"align_frequency": 6.8783613732352995, "zero": 0.5437332856864738, "pole": 6.6752443400267145,
                "extra_poles": 2, "tau": 0.09963429776650584, "rho": 0.8625944707066117,
                "diagnostic_weight": 29.407976122112448, "diagnostic_bandwidth": 27.646242993164762}


def align_gain(M, iterations: int = 200) -> np.ndarray:
    """A real ``K`` with ``M K ≈ diag(e^{jθ})``: the real approximate inverse of a complex matrix (step 2).

    Kouvaritakis' ALIGN, written by hand (python-control and scipy have none): alternate the least-squares
    real ``K`` for fixed phases, ``K = Re(MᴴM)⁻¹ Re(MᴴΦ)``, and the phases ``Φ`` of ``diag(MK)``.
    """
    M = np.asarray(M, dtype=complex)
    Phi = np.eye(M.shape[0], dtype=complex)
    for _ in range(iterations):
        K = np.linalg.solve(np.real(M.conj().T @ M), np.real(M.conj().T @ Phi))
        d = np.diag(M @ K)
        Phi = np.diag(d / np.abs(d))
    return K


def _diagonal(tf, size=3):
    return control.ss(control.append(*(control.ss(tf),) * size))


def design_weights(G_continuous=None, **weights) -> dict:
    """``W``, ``Mo``, ``Wd``, ``Wc`` (continuous) for the parameters ``weights`` (defaults: :data:`WEIGHTS`)."""
    values = {**WEIGHTS, **weights}
    unknown = set(weights) - set(WEIGHTS)
    if unknown:
        raise InvalidOptionError(f"unknown weight parameters {sorted(unknown)}; known: {sorted(WEIGHTS)}")
    G = jet_engine_continuous() if G_continuous is None else G_continuous
    s = control.tf("s")
    w = (s + values["zero"]) / s * (values["pole"] / (s + values["pole"])) ** int(values["extra_poles"])
    wI = _diagonal(w)
    jw = 1j * values["align_frequency"]
    Ka = align_gain(np.asarray(G(jw)) @ np.asarray(wI(jw)))
    return {"W": control.ss(wI * Ka), "Mo": _diagonal(1 / (values["tau"] * s + 1)),
            "Wd": _diagonal(1 / (s / values["diagnostic_bandwidth"] + 1)),
            "Wc": values["diagnostic_weight"] * np.eye(3), "rho": values["rho"], "align_gain": Ka}


def design(method: str = "riccati", check=True, **weights):
    """The 4-DOF design of §9.6.2 on the surrogate (:func:`~lmirobust.control_diagnostic_syn`)."""
    w = design_weights(**weights)
    return control_diagnostic_syn(jet_engine(), w["W"], w["Mo"], w["Wd"], w["Wc"], rho=w["rho"], method=method,
                                  check=check)

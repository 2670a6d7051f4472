"""Stored systems of the case studies: a discrete system as JSON and back.

Every study writes controllers into its ``--json`` output and some store designs in ``data/``;
this is the one layout they use: ``{"A", "B", "C", "D", "dt"}`` with lists of lists.
"""

from __future__ import annotations

import control
import numpy as np

__all__ = ["system_json", "system_from_json"]


def system_json(sys) -> dict:
    """``{"A", "B", "C", "D", "dt"}`` of a discrete system (lists of lists; ``dt`` a float)."""
    S = control.ss(sys)
    return {"A": np.asarray(S.A).tolist(), "B": np.asarray(S.B).tolist(), "C": np.asarray(S.C).tolist(),
            "D": np.asarray(S.D).tolist(), "dt": float(S.dt)}


def system_from_json(data: dict) -> control.StateSpace:
    """The inverse of :func:`system_json`."""
    return control.StateSpace(*(np.asarray(data[k], dtype=float) for k in "ABCD"), data["dt"])

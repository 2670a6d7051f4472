"""Stored systems of the case studies: a discrete system as JSON.

Every study writes controllers into its ``--json`` output and some store designs in ``data/``;
this is the one layout they use: ``{"A", "B", "C", "D", "dt"}`` with lists of lists
(``control.ss(d["A"], d["B"], d["C"], d["D"], d["dt"])`` reads it back).
"""

from __future__ import annotations

import control
import numpy as np

__all__ = ["system_json"]


def system_json(sys) -> dict:
    """``{"A", "B", "C", "D", "dt"}`` of a discrete system (lists of lists; ``dt`` a float)."""
    S = control.ss(sys)
    return {"A": np.asarray(S.A).tolist(), "B": np.asarray(S.B).tolist(), "C": np.asarray(S.C).tolist(),
            "D": np.asarray(S.D).tolist(), "dt": float(S.dt)}

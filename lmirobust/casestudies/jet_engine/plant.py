r"""The surrogate engine model of thesis §9.6.2 (the study's docstring, :mod:`lmirobust.casestudies.jet_engine`)."""

from __future__ import annotations

import control
import numpy as np

from ...systems import c2d

__all__ = ["SAMPLE_TIME", "jet_engine_continuous", "jet_engine"]

SAMPLE_TIME = 0.02


def jet_engine_continuous() -> control.StateSpace:
    """The continuous surrogate engine model, ``3 × 3``, four states (module docstring)."""
    A = np.array([[-4.8, 2.0, 0.0, 0.0], [-2.0, -4.8, 0.0, 0.0], [0.0, 0.0, -10.5, 0.0], [0.0, 0.0, 0.0, -78.7]])
    B = np.array([[1.0, 0.4, -0.3], [0.2, 1.2, 0.5], [0.6, -0.2, 1.0], [4.0, 3.0, -2.0]])
    C = 4.0 * np.array([[1.0, 0.3, 0.5, 0.05], [0.2, 1.0, -0.4, 0.1], [-0.3, 0.4, 1.0, 0.08]])
    return control.StateSpace(A, B, C, np.zeros((3, 3)))


def jet_engine(dt: float = SAMPLE_TIME) -> control.StateSpace:
    """The surrogate sampled by ZOH (the thesis: ``Ts = 0.02 s``)."""
    return c2d(jet_engine_continuous(), dt)

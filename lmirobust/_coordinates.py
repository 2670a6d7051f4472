"""Coordinate and scaling changes of a generalized plant before a solve, as apply/invert pairs.

A transformation maps a synthesis problem to an equivalent one that a solver conditions better and maps
the controller it finds back (the model is cvxpy's ``Reduction.apply``/``invert`` and ``Chain``).  Each
one here is exact:

* :class:`StateSimilarity` ``x = T x̃``: ``(T⁻¹AT, T⁻¹B, CT, D)``; the transfer function, and so every
  closed-loop map, is unchanged, and a controller of the new plant is one of the old (``invert`` returns it
  as it is);
* :class:`Preconditioning`: a diagonal state similarity and ``u = S_u ũ``, ``ỹ = S_y y`` on the control and
  measurement channels (``z`` and ``w`` are left alone: only a common factor of both would keep γ); a
  controller ``K̃`` of the new plant is ``K = S_u K̃ S_y`` of the old;
* :class:`Chain`: several in turn (``apply`` first to last, ``invert`` last to first).

Whatever coordinates a solve ran in, the caller re-checks the controller on the plant as given
(:func:`lmirobust.verify`), so a transformation can only make a solve succeed, never make a wrong answer
pass.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np
import scipy.linalg as sla

__all__ = ["StateSimilarity", "Preconditioning", "Chain", "preconditioning"]


@dataclass(frozen=True)
class StateSimilarity:
    """``x = T x̃`` with ``Ti = T⁻¹``."""

    T: np.ndarray
    Ti: np.ndarray

    def apply(self, gp):
        """The plant in the new state coordinates."""
        T, Ti = self.T, self.Ti
        return type(gp).from_blocks(Ti @ gp.A @ T, Ti @ gp.B1, Ti @ gp.B2, gp.C1 @ T, gp.C2 @ T, gp.D11, gp.D12,
                                    gp.D21, gp.D22, gp.dt)

    def invert(self, K):
        """A controller of the new plant is one of the old: returned as it is."""
        return K

    def apply_abc(self, A, B, C):
        """``(T⁻¹AT, T⁻¹B, CT)`` of a plain realization."""
        return self.Ti @ A @ self.T, self.Ti @ B, C @ self.T


@dataclass(frozen=True)
class Preconditioning:
    """A diagonal state similarity ``x = diag(t) x̃`` and the channel scalings ``u = S_u ũ``, ``ỹ = S_y y``."""

    t: np.ndarray
    Su: np.ndarray
    Sy: np.ndarray

    def apply(self, gp):
        """The scaled plant."""
        Ti, T, Su, Sy = np.diag(1.0 / self.t), np.diag(self.t), self.Su, self.Sy
        return type(gp).from_blocks(Ti @ gp.A @ T, Ti @ gp.B1, Ti @ gp.B2 @ Su, gp.C1 @ T, Sy @ gp.C2 @ T, gp.D11,
                                    gp.D12 @ Su, Sy @ gp.D21, Sy @ gp.D22 @ Su, gp.dt)

    def invert(self, K):
        """``K = S_u K̃ S_y``: the controller of the plant as given."""
        return control.StateSpace(K.A, K.B @ self.Sy, self.Su @ K.C, self.Su @ K.D @ self.Sy, K.dt)


@dataclass(frozen=True)
class Chain:
    """Transformations applied in turn; controllers mapped back in the reverse order."""

    steps: tuple

    def apply(self, gp):
        for step in self.steps:
            gp = step.apply(gp)
        return gp

    def invert(self, K):
        for step in reversed(self.steps):
            K = step.invert(K)
        return K


def preconditioning(gp) -> Preconditioning:
    """Balanced states (``scipy.linalg.matrix_balance``, powers of 2) and unit-norm control and measurement channels.

    ``S_u`` normalises the columns of ``[B2; D12]`` and ``S_y`` the rows of ``[C2 D21]`` of the plant as
    given; the state scaling equalises the row and column norms of ``A``.
    """
    if gp.nx:
        _, (t, _) = sla.matrix_balance(gp.A, permute=False, separate=True)
    else:
        t = np.ones(0)
    col = np.linalg.norm(np.vstack([gp.B2, gp.D12]), axis=0)
    row = np.linalg.norm(np.hstack([gp.C2, gp.D21]), axis=1)
    return Preconditioning(np.asarray(t, dtype=float), np.diag(1.0 / np.where(col > 0, col, 1.0)),
                           np.diag(1.0 / np.where(row > 0, row, 1.0)))

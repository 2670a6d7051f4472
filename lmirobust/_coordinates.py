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

from ._balance import balancing_transform, lqg_balancing_transform

__all__ = ["StateSimilarity", "Preconditioning", "Chain", "preconditioning", "retry_coordinates", "UNIT_IMBALANCE"]

#: :func:`preconditioning` equalises ``‖B‖`` and ``‖C‖`` when they differ by more than this many decades.
UNIT_IMBALANCE = 6.0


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


def preconditioning(gp, channels: str = "given") -> Preconditioning:
    """Balanced states (powers of 2) and unit-norm control and measurement channels.

    The state scaling equalises the row and column norms of ``A`` (``scipy.linalg.matrix_balance``).
    Where ``‖[B1 B2]‖`` and ``‖[C1; C2]‖`` then differ by more than ``10^UNIT_IMBALANCE``
    (:data:`UNIT_IMBALANCE`), one common factor ``c`` (a power of 2) makes them equal: a uniform change
    of state units (``x = c x̃``) leaves ``A`` alone but moves the SDP's certificates by ``c^{±2}``
    (``R → R/c²``, ``S → c²S``) and swamps the channel normalisation below (measured: a 3-state
    plant with ``‖B‖/‖C‖ = 1.8e-10`` made clarabel fail; with ``c`` it solves to the Riccati optimum).
    It is not applied to milder ratios, because the plant's own units can be the better ones: the MIT
    mixed-sensitivity example (ratio 6.9e-5) and an IMC plant (0.12) stood 1e-4–1.6e-4 above the
    Riccati optimum when equalised, within 4e-5 as given.  ``S_u`` then normalises the columns of
    ``[B2; D12]`` and ``S_y`` the rows of ``[C2 D21]``: with ``channels="given"`` in the plant's own
    state units (but for ``c``), with ``"balanced"`` in the balanced states.  Neither is better on every
    plant: in coordinates of condition 3e7 the given units made ``S_y`` ≈ 1e-8 and the SDP fail, while
    on the IFAC level-3 prefilter loop-shaping plant the balanced ones left the NCF SDP 1.7e-3 above
    γ_o; the synthesis tries ``"given"`` first (:func:`lmirobust.synthesis._hinf_syn_lmi`).
    """
    if channels not in ("given", "balanced"):
        raise ValueError(f"channels={channels!r}: 'given' or 'balanced'")
    c = 1.0
    if gp.nx:
        _, (t, _) = sla.matrix_balance(gp.A, permute=False, separate=True)
        t = np.asarray(t, dtype=float)
        nb = np.linalg.norm(np.hstack([gp.B1, gp.B2]) / t[:, None])
        nc = np.linalg.norm(np.vstack([gp.C1, gp.C2]) * t[None, :])
        if nb > 0 and nc > 0 and abs(np.log10(nb / nc)) > UNIT_IMBALANCE:
            c = float(np.exp2(np.round(0.5 * np.log2(nb / nc))))
        t = t * c
    else:
        t = np.ones(0)
    units = t if channels == "balanced" else np.full_like(t, c)
    col = np.linalg.norm(np.vstack([gp.B2 / units[:, None], gp.D12]), axis=0)
    row = np.linalg.norm(np.hstack([gp.C2 * units[None, :], gp.D21]), axis=1)
    return Preconditioning(t, np.diag(1.0 / np.where(col > 0, col, 1.0)), np.diag(1.0 / np.where(row > 0, row, 1.0)))


def retry_coordinates(gp):
    """``(certificate name, (T, T⁻¹))`` of the retries of the LMI syntheses (:func:`lmirobust.synthesis._in_lmi_coordinates`, :func:`lmirobust.h2hinfsyn`), computed when reached.

    LQG balancing (:func:`lmirobust._balance.lqg_balancing_transform`; any plant with stabilizing
    Riccati solutions), then, for a stable plant of full Hankel rank, the balanced realization of
    ``(A, [B1 B2], [C1; C2])`` (:func:`lmirobust._balance.balancing_transform`): measured on the
    44-state Type-2 glass-tube plant of measure 2, where the SDP failed in the given coordinates and no
    LQG balancing exists (a filter Riccati equation without a stabilizing solution).
    """
    found = lqg_balancing_transform(gp.A, gp.B1, gp.B2, gp.C1, gp.C2)
    if found is not None:
        yield "lqg_balancing", found
    if gp.nx and np.max(np.abs(np.linalg.eigvals(gp.A))) < 1:
        B, C = np.hstack([gp.B1, gp.B2]), np.vstack([gp.C1, gp.C2])
        try:
            T, Ti, _ = balancing_transform(gp.A, B, C, rtol=0.0)
        except (np.linalg.LinAlgError, ValueError):
            return
        if T.shape == (gp.nx, gp.nx) and np.all(np.isfinite(T)) and np.linalg.cond(T) < 1e13:
            yield "gramian_balancing", (T, np.linalg.inv(T))

r"""The D-G upper bound of mixed μ as an LMI (Fan, Tits & Doyle 1991), solved as a generalized eigenvalue problem.

For X = DᴴD in the commutant and Hermitian G on the real blocks (:mod:`lmirobust.blocks`),

.. math::
    M^H X_L M + j(G_c M − M^H G_c^H) \preceq β^2 X_R

is linear in (X, G) for fixed β², and the feasible set grows with β²: minimising β² is a
generalized eigenvalue problem, solved as for complex μ (:mod:`lmirobust.lmi.mu`) by
Dinkelbach's iteration with the previous denominator as normalisation,

    F_k(t) = min { s : t X_R + s B_k − j(G_cM − MᴴG_cᴴ) − MᴴX_LM ⪰ 0, tr X_R = Σr },

written in Schur-complement form [[t X_R + s B_k − j(G_cM − MᴴG_cᴴ), MᴴX_L], [X_LM, X_L]] ⪰ 0,
with M, t and B_k as cvxpy Parameters (G_cM is a variable times a parameter: DPP), so one
compiled problem serves every iteration and every frequency.  Each iterate's bound is
recomputed from its (X, G) by :func:`lmirobust.blocks.dg_bound`.
"""

from __future__ import annotations

import cvxpy as cp
import numpy as np

from ..blocks import BlockStructure, dg_bound
from .mu import DinkelbachSdp, _regularised

__all__ = ["MixedMuLmi", "G_BOUND"]

#: Bound on the real-block scalings G of the LMI (data normalized to unit norm, tr X_R = Σr).
G_BOUND = 1e3


class MixedMuLmi(DinkelbachSdp):
    """The compiled Dinkelbach SDP of the D-G bound for one mixed structure; :meth:`solve` takes any M."""

    def __init__(self, structure: BlockStructure, *, solver: str | None = None):
        super().__init__(structure, solver=solver, what="mixed-μ D-G scaling LMI", skew=self._skew,
                         extra=self._bounds)

    def _skew(self, M):
        """``j(G_cM − MᴴG_cᴴ)`` with the G variables of the real blocks (made after the commutant's X)."""
        self.g_vars, Gc = _g_variables(self.structure)
        return 1j * (Gc @ M - (Gc @ M).H)

    def _bounds(self, s, t):
        # s ≥ −t: where the D-G bound is 0 (a real structure that no real Δ destabilises) F(t) is unbounded
        # below as G grows; the floor keeps a finite certificate, and is inactive near a positive optimum
        constraints = [s >= -t]
        # |G| ≤ G_BOUND on the unit-norm data keeps the SDP bounded where the bound is approached only as G
        # grows (clarabel failed outright on such frequencies of the IFAC five-parameter loop, measured)
        for var in self.g_vars:
            if var.ndim == 0:
                constraints += [var <= G_BOUND, var >= -G_BOUND]
            else:
                eye = np.eye(var.shape[0])
                constraints += [var << G_BOUND * eye, var >> -G_BOUND * eye]
        return constraints

    def _certificate(self):
        X = _regularised(self.x_blocks())
        structure = self.structure
        XL = np.zeros((structure.m_rows, structure.m_rows), dtype=complex)
        XR = np.zeros((structure.m_cols, structure.m_cols), dtype=complex)
        Gc = np.zeros((structure.m_cols, structure.m_rows), dtype=complex)
        g = iter(self.g_vars)
        for b, x, rs, cs in zip(structure.blocks, X, structure.row_slices, structure.col_slices):
            XL[rs, rs] = x if b.scalar else x[0, 0] * np.eye(b.cols)
            XR[cs, cs] = x if b.scalar else x[0, 0] * np.eye(b.rows)
            if b.real:
                G = np.atleast_2d(np.asarray(next(g).value)).astype(complex)
                Gc[cs, rs] = (G + G.conj().T) / 2
        return XL, XR, Gc

    def solve(self, M: np.ndarray, t0: float, *, max_iter: int = 30):
        """Dinkelbach's iteration from an upper level ``t0`` ≥ β*².

        Returns
        -------
        beta : float
            The bound recomputed from the best certificate.
        certificate : tuple
            ``(X_left, X_right, G_c)``.
        info : dict
            ``iterations``, ``gap``, ``inaccurate_solves``, the last ``SolverInfo``.
        """
        def certify():
            XL, XR, Gc = self._certificate()
            return dg_bound(M, self.structure, XL, XR, Gc), (XL, XR, Gc), XR

        return self.iterate(M, t0, certify, max_iter)


def _g_variables(structure: BlockStructure):
    """Hermitian cvxpy variables Gᵢ of the real blocks and the embedded G_c (Σr × Σc)."""
    nr, nc = structure.m_rows, structure.m_cols
    Gc, variables = 0, []
    for b, rs, cs in zip(structure.blocks, structure.row_slices, structure.col_slices):
        if not b.real:
            continue
        left = np.zeros((nc, b.rows))
        left[cs, :] = np.eye(b.rows)
        right = np.zeros((b.rows, nr))
        right[:, rs] = np.eye(b.rows)
        if b.rows == 1:   # a real scalar G (cvxpy's 1×1 Hermitian variable warns inside its canonicaliser)
            var = cp.Variable()
            Gc = Gc + var * (left @ right)
        else:
            var = cp.Variable((b.rows, b.rows), hermitian=True)
            Gc = Gc + left @ var @ right
        variables.append(var)
    return variables, Gc

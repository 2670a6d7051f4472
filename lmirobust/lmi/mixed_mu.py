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
import scipy.linalg

from ..exceptions import IterationLimitError
from ..blocks import BlockStructure, dg_bound
from ._core import ParametricProblem
from .mu import RTOL, _commutant, _regularised

__all__ = ["MixedMuLmi", "G_BOUND"]

#: Bound on the real-block scalings G of the LMI (data normalized to unit norm, tr X_R = Σr).
G_BOUND = 1e3


class MixedMuLmi:
    """The compiled Dinkelbach SDP of the D-G bound for one mixed structure; :meth:`solve` takes any M."""

    def __init__(self, structure: BlockStructure, *, solver: str | None = None):
        self.structure = structure
        nr, nc = structure.m_rows, structure.m_cols
        self.M = cp.Parameter((nr, nc), complex=True, name="M")
        self.t = cp.Parameter(nonneg=True, name="t")
        self.B = cp.Parameter((nc, nc), hermitian=True, name="B")
        s = cp.Variable(name="s")
        X_left, X_right, self.block_vars = _commutant(structure)
        self.g_vars, Gc = _g_variables(structure)
        skew = 1j * (Gc @ self.M - (Gc @ self.M).H)
        lmi = cp.bmat([[self.t * X_right + s * self.B - skew, self.M.H @ X_left],
                       [X_left @ self.M, X_left]])
        # s ≥ −t: where the D-G bound is 0 (a real structure that no real Δ destabilises) F(t) is unbounded
        # below as G grows; the floor keeps a finite certificate, and is inactive near a positive optimum
        constraints = [(lmi + lmi.H) / 2 >> 0, cp.real(cp.trace(X_right)) == nc, s >= -self.t]
        # |G| ≤ G_BOUND on the unit-norm data keeps the SDP bounded where the bound is approached only as G
        # grows (clarabel failed outright on such frequencies of the IFAC five-parameter loop, measured)
        for var in self.g_vars:
            if var.ndim == 0:
                constraints += [var <= G_BOUND, var >= -G_BOUND]
            else:
                eye = np.eye(var.shape[0])
                constraints += [var << G_BOUND * eye, var >> -G_BOUND * eye]
        self._s = s
        self.problem = ParametricProblem(cp.Problem(cp.Minimize(s), constraints),
                                         {"M": self.M, "t": self.t, "B": self.B}, solver=solver,
                                         what="mixed-μ D-G scaling LMI")

    def _certificate(self):
        X = _regularised([np.atleast_2d(np.asarray(v.value)).astype(complex) for v in self.block_vars])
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
            ``iterations``, ``gap``, the last ``SolverInfo``.
        """
        t, B = float(t0), np.eye(self.structure.m_cols, dtype=complex)
        best, gap = None, np.inf
        for k in range(1, max_iter + 1):
            info = self.problem.solve(M=M, t=t, B=B)
            XL, XR, Gc = self._certificate()
            beta = dg_bound(M, self.structure, XL, XR, Gc)
            if best is None or beta < best[0]:
                best = (beta, (XL, XR, Gc))
            gain = scipy.linalg.eigvalsh(B, XR)[0]
            gap = max(-float(self._s.value), 0.0) * gain / max(t, 1e-300)
            if gap <= RTOL or beta ** 2 >= t * (1 - RTOL) or beta == 0:
                return best[0], best[1], {"iterations": k, "gap": gap, "solver": info}
            t, B = beta ** 2, XR / np.trace(XR).real * self.structure.m_cols
        raise IterationLimitError(
            f"the mixed-μ D-G LMI did not settle in {max_iter} Dinkelbach steps (last relative gap {gap:.2e}); "
            "the bound so far is valid but not optimal; raise max_iter or rescale M")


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

"""The D-scaling upper bound of μ as an LMI (thesis 2.97), solved as a generalized eigenvalue problem.

σ̄(D_L M D_R⁻¹) ≤ β  ⟺  Mᴴ X_L M ⪯ β² X_R, with X = DᴴD in the commutant of the
structure (see :mod:`lmirobust.blocks`). Minimising β² is a *generalized*
eigenvalue problem (quasi-convex: β²·X is bilinear), which cvxpy cannot pose as a
single SDP. It is solved by Dinkelbach's iteration for matrix ratios:

    F_k(t) = min { s :  Mᴴ X_L M − t X_R ⪯ s B_k,  tr X_R = Σr,  X in the commutant },
    t_{k+1} = λ_max(Mᴴ X_L M, X_R) at the minimiser X_k,  B_{k+1} = X_R(X_k),

with B_0 = I: the variant of Crouzeix, Ferland & Schaible (1985) whose
normalisation by the previous denominator makes the convergence superlinear
(with B = I it is only linear; measured: 14 SDPs against 3–5). F_k(t) < 0 exactly
when t > β*² (the LMI is strictly feasible), and Mᴴ X_L M ⪯ t_k X_R + s_k B_k with
s_k ≤ 0 gives t_{k+1} ≤ t_k: the iterates decrease, each a valid bound. The
iteration stops when −F_k(t_k)·λ_min(B_k, X_R) ≤ tol·t_k, i.e. when the SDP
certifies that no scaling improves β² by more than that relative amount. The
constraint is written in Schur-complement form

    [[t X_R + s B_k, Mᴴ X_L], [X_L M, X_L]] ⪰ 0,

so that M, t and B_k enter as cvxpy Parameters (DPP): one compiled problem serves
every iteration and every frequency of a sweep. Clarabel has no warm start, so
"reuse" means no re-canonicalisation, not a warm-started interior point.
"""

from __future__ import annotations

import cvxpy as cp
import numpy as np
import scipy.linalg

from ..exceptions import IterationLimitError
from ..blocks import BlockStructure
from ._core import ParametricProblem

__all__ = ["DinkelbachSdp", "MuLmi", "scaled_norm_from_x"]

#: Stop when the SDP certifies that β² cannot improve by more than RTOL relative.
RTOL = 1e-8


class DinkelbachSdp:
    """The compiled SDP ``F(t) = min s`` of Dinkelbach's iteration (module docstring), for one block structure.

    ``[[t X_R + s B − S, Mᴴ X_L], [X_L M, X_L]] ⪰ 0``, ``tr X_R = Σc`` with ``M``, ``t``, ``B`` as
    Parameters.  ``skew(M)`` gives the term ``S`` (None: 0, the complex bound; the D-G bound of mixed μ
    passes its ``j(G_cM − MᴴG_cᴴ)``); ``extra(s, t)`` gives constraints added after those two.
    """

    def __init__(self, structure: BlockStructure, *, solver: str | None, what: str, skew=None, extra=None):
        self.structure = structure
        nr, nc = structure.m_rows, structure.m_cols
        self.M = cp.Parameter((nr, nc), complex=True, name="M")
        self.t = cp.Parameter(nonneg=True, name="t")
        self.B = cp.Parameter((nc, nc), hermitian=True, name="B")
        s = cp.Variable(name="s")
        X_left, X_right, self.block_vars = _commutant(structure)
        corner = self.t * X_right + s * self.B
        if skew is not None:
            corner = corner - skew(self.M)
        lmi = cp.bmat([[corner, self.M.H @ X_left], [X_left @ self.M, X_left]])
        constraints = [(lmi + lmi.H) / 2 >> 0, cp.real(cp.trace(X_right)) == nc]
        constraints += list(extra(s, self.t)) if extra is not None else []
        self._s = s
        self.what = what
        self.problem = ParametricProblem(cp.Problem(cp.Minimize(s), constraints),
                                         {"M": self.M, "t": self.t, "B": self.B}, solver=solver, what=what)

    def x_blocks(self) -> list[np.ndarray]:
        """The current per-block X matrices (1×1 for full blocks)."""
        return [np.atleast_2d(np.asarray(v.value)).astype(complex) for v in self.block_vars]

    def iterate(self, M: np.ndarray, t0: float, certify, max_iter: int) -> tuple:
        """Dinkelbach's iteration from ``t0`` ≥ β*²; ``certify()`` reads the solution as ``(β, certificate, X_R)``.

        Returns ``(β, certificate, info)`` of the best iterate, β recomputed by ``certify``; stops when the SDP
        certifies no relative improvement of β² above :data:`RTOL` (or β = 0).
        """
        t, B = float(t0), np.eye(self.structure.m_cols, dtype=complex)
        best, inaccurate, gap = None, 0, np.inf
        for k in range(1, max_iter + 1):
            info = self.problem.solve(M=M, t=t, B=B)
            inaccurate += info.status != "optimal"
            beta, certificate, X_right = certify()
            if best is None or beta < best[0]:
                best = (beta, certificate)
            gain = scipy.linalg.eigvalsh(B, X_right)[0]
            gap = max(-float(self._s.value), 0.0) * gain / max(t, 1e-300)
            if gap <= RTOL or beta ** 2 >= t * (1 - RTOL) or beta == 0:
                return best[0], best[1], {"iterations": k, "gap": gap, "solver": info,
                                          "inaccurate_solves": inaccurate}
            t, B = beta ** 2, X_right / np.trace(X_right).real * self.structure.m_cols
        raise IterationLimitError(
            f"the {self.what} did not settle in {max_iter} Dinkelbach steps (last relative gap {gap:.2e}); "
            "the bound so far is valid but not optimal; raise max_iter or rescale M")


class MuLmi(DinkelbachSdp):
    """The compiled Dinkelbach SDP for one block structure; :meth:`solve` takes any M of that shape."""

    def __init__(self, structure: BlockStructure, *, solver: str | None = None):
        super().__init__(structure, solver=solver, what="μ D-scaling LMI")

    def solve(self, M: np.ndarray, t0: float, *, max_iter: int = 30) -> tuple[float, list[np.ndarray], dict]:
        """Run Dinkelbach's iteration from the upper level t0 ≥ β*².

        Returns
        -------
        beta : float
            σ̄(D_L M D_R⁻¹) recomputed from the final X (a valid bound).
        X : list of ndarray
            Per-block scalings Xᵢ = DᵢᴴDᵢ.
        info : dict
            ``iterations``, ``gap`` (the last −F(t)/t), ``inaccurate_solves``, the last ``SolverInfo``.
        """
        def certify():
            X = _regularised(self.x_blocks())
            X_right = self.structure.scalings(factors_from_x(X))[1]
            return scaled_norm_from_x(M, self.structure, X), X, X_right.conj().T @ X_right

        return self.iterate(M, t0, certify, max_iter)


def scaled_norm_from_x(M: np.ndarray, structure: BlockStructure, X: list[np.ndarray]) -> float:
    """σ̄(D_L M D_R⁻¹) with Dᵢ = chol(Xᵢ)ᴴ: the bound a set of X matrices certifies."""
    D_left, D_right = structure.scalings(factors_from_x(X))
    return float(np.linalg.norm(D_left @ np.linalg.solve(D_right.T, M.T).T, 2))


def factors_from_x(X: list[np.ndarray]) -> list[np.ndarray]:
    """Cholesky factors Lᵢ with Xᵢ = LᵢLᵢᴴ."""
    return [np.linalg.cholesky((x + x.conj().T) / 2) for x in X]


def _regularised(X: list[np.ndarray]) -> list[np.ndarray]:
    """Push every Xᵢ to be safely positive definite (a block the SDP scaled to ~0 is decoupled)."""
    top = max(np.linalg.eigvalsh((x + x.conj().T) / 2).max() for x in X)
    floor = 1e-12 * max(top, 1e-300)
    out = []
    for x in X:
        h = (x + x.conj().T) / 2
        w, V = np.linalg.eigh(h)
        out.append((V * np.maximum(w, floor)) @ V.conj().T)
    return out


def _commutant(structure: BlockStructure):
    """cvxpy expressions X_L (Σc×Σc) and X_R (Σr×Σr) in the commutant, and the block variables."""
    nr, nc = structure.m_rows, structure.m_cols
    X_left, X_right, variables = 0, 0, []
    for b, rs, cs in zip(structure.blocks, structure.row_slices, structure.col_slices):
        if b.scalar:
            var = cp.Variable((b.rows, b.rows), hermitian=True)
            X_left = X_left + _placed(var, rs, nr)
            X_right = X_right + _placed(var, cs, nc)
        else:
            var = cp.Variable(nonneg=True)
            X_left = X_left + var * _selector(rs, nr)
            X_right = X_right + var * _selector(cs, nc)
        variables.append(var)
    return X_left, X_right, variables


def _selector(sl: slice, n: int) -> np.ndarray:
    E = np.zeros((n, n))
    E[sl, sl] = np.eye(sl.stop - sl.start)
    return E


def _placed(var, sl: slice, n: int):
    S = np.zeros((n, sl.stop - sl.start))
    S[sl, :] = np.eye(sl.stop - sl.start)
    return S @ var @ S.T

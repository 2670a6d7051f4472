r"""The public LMI layer: matrix variables, LMI blocks, an objective, a solve and a certificate.

A thin layer over cvxpy (the modelling) and clarabel (the solver) for users who write their own LMI
problems, and for the library's LMI-only problems (:func:`lmirobust.h2hinfsyn`).  What it adds to
cvxpy is what an LMI needs before anyone may rely on its answer:

* an LMI is an object (:class:`Lmi`) that keeps its matrix expression, its sense and its
  strictness margin, so that it can be re-checked after the solve;
* :func:`block` writes block matrices the way they are printed in papers, with ``None`` for a zero
  block and ``"*"`` for the transpose of the block across the diagonal;
* :meth:`LmiProblem.certify` re-evaluates every LMI at the returned point *on the original data*
  (the expression the user wrote, not the solver's scaled cone form) and reports its smallest
  eigenvalue against its margin; ``exact=True`` decides the definiteness of each evaluated matrix in
  rational arithmetic (an LDLᵀ over :class:`fractions.Fraction`), so the verdict does not depend on
  an eigensolver's rounding;
* an infeasible problem's :class:`~lmirobust.InfeasibleError` carries the solver's dual point checked
  as a Farkas certificate on the same data (:mod:`lmirobust.lmi.infeasibility`).

Written by hand: MATLAB's LMI Lab and YALMIP's ``check`` do the same in their languages; cvxpy has
no residual report per constraint for matrix inequalities (``constraint.violation()`` gives the
distance to the cone without the margin or a sign convention).

Examples
--------
A Lyapunov inequality ``AᵀPA − P ≺ 0``, ``P ≻ 0`` (discrete-time stability):

>>> import numpy as np
>>> from lmirobust import lmi
>>> A = np.array([[0.5, 1.0], [0.0, 0.8]])
>>> prob = lmi.LmiProblem("Lyapunov")
>>> P = prob.symmetric(2, "P")
>>> _ = prob.lmi(P, ">", np.eye(2), name="P ≻ I")
>>> _ = prob.lmi(A.T @ P @ A - P, "<", 0, name="decrease")
>>> prob.minimize(lmi.trace(P))
>>> cert = prob.solve().certify()
>>> cert.passed
True
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

import cvxpy as cp
import numpy as np

from ..exceptions import DimensionError, InfeasibleError, InvalidOptionError, VerificationError
from ..results import SolverInfo, _ReprMixin
from ._core import DEFAULT_MARGIN, solve, sym
from .infeasibility import InfeasibilityCertificate, infeasibility_certificate

__all__ = ["LmiProblem", "Lmi", "LmiCertificate", "LmiCheck", "InfeasibilityCertificate", "block", "trace",
           "exactly_positive_definite"]

trace = cp.trace

_SENSES = {">": (1, True), ">=": (1, False), "<": (-1, True), "<=": (-1, False)}


def block(rows) -> cp.Expression:
    """A symmetric block matrix from its upper triangle, written as in the papers.

    Parameters
    ----------
    rows : list of lists
        Square grid of blocks; ``None`` or ``0`` is a zero block, ``"*"`` the transpose of the
        block at the mirrored position (zero if that one is).  Block sizes are taken from the
        given blocks of each block-row and block-column.

    Returns
    -------
    cvxpy.Expression

    Raises
    ------
    DimensionError
        The grid is not square, a row or column has no block to size it, or ``"*"`` mirrors ``"*"``.
    """
    k = len(rows)
    if any(len(r) != k for r in rows):
        raise DimensionError(f"block(): a {k}-row grid needs {k} blocks in every row")
    star = [[isinstance(b, str) and b == "*" for b in r] for r in rows]
    given = [[None if star[i][j] or _is_zero(b) else b for j, b in enumerate(r)] for i, r in enumerate(rows)]
    heights, widths = [None] * k, [None] * k
    for i in range(k):
        for j in range(k):
            b = given[j][i] if star[i][j] else given[i][j]
            if b is None:
                continue
            shape = _shape(b)
            if star[i][j]:
                shape = shape[::-1]
            heights[i], widths[j] = shape[0], shape[1]
    for i in range(k):
        heights[i] = heights[i] if heights[i] is not None else widths[i]
        widths[i] = widths[i] if widths[i] is not None else heights[i]
        if heights[i] is None:
            raise DimensionError(f"block(): block-row {i} has no block that gives its size")
    grid = []
    for i in range(k):
        line = []
        for j in range(k):
            if star[i][j]:
                if star[j][i]:
                    raise DimensionError(f"block(): '*' at ({i}, {j}) mirrors another '*'")
                line.append(np.zeros((heights[i], widths[j])) if given[j][i] is None else _as_expr(given[j][i]).T)
            elif given[i][j] is None:
                line.append(np.zeros((heights[i], widths[j])))
            else:
                line.append(given[i][j])
        grid.append(line)
    return cp.bmat(grid)


def _is_zero(b) -> bool:
    return b is None or (not isinstance(b, (str, cp.Expression)) and np.ndim(b) == 0 and float(b) == 0.0)


def _shape(b) -> tuple:
    shape = b.shape if isinstance(b, cp.Expression) else np.shape(b)
    return tuple(shape) if len(shape) == 2 else (shape[0], 1) if len(shape) == 1 else (1, 1)


def _as_expr(b):
    return b if isinstance(b, cp.Expression) else np.atleast_2d(b)


@dataclass(frozen=True, repr=False)
class Lmi(_ReprMixin):
    """One linear matrix inequality ``lhs ≻ rhs`` (or ``⪰``, ``≺``, ``⪯``).

    ``matrix`` is ``sign·(lhs − rhs)``, which the LMI asks to be positive (semi)definite; a strict LMI is
    posed as ``matrix ⪰ margin·I``.
    """

    name: str
    matrix: cp.Expression
    strict: bool
    margin: float

    def constraint(self):
        """The cvxpy constraint that poses it."""
        n = self.matrix.shape[0]
        return sym(self.matrix) >> (self.margin if self.strict else 0.0) * np.eye(n)

    def value(self) -> np.ndarray:
        """The matrix at the variables' current values (symmetrised)."""
        M = np.atleast_2d(np.asarray(self.matrix.value, dtype=float))
        return (M + M.T) / 2


@dataclass(frozen=True, repr=False)
class LmiCheck(_ReprMixin):
    """The re-check of one LMI: its smallest eigenvalue, its sign, and the margin it was posed with.

    ``holds``: the matrix ``sign·(lhs − rhs)`` is positive definite (strict LMI: its smallest eigenvalue
    exceeds ``required`` = 8·n·ε·‖M‖₂, the error bound of a backward-stable symmetric eigensolver, so the
    sign is certain) or has no eigenvalue below ``−tol`` (non-strict).  ``posed_margin`` is the margin the
    solver was asked for; a solver meets it only to its own tolerance, so it is reported, not required.
    ``exact`` is the rational-arithmetic verdict (``None`` when not asked for).
    """

    name: str
    size: int
    min_eig: float
    required: float
    holds: bool
    exact: bool | None = None
    posed_margin: float = 0.0

    @property
    def slack(self) -> float:
        return self.min_eig - self.required


@dataclass(frozen=True, repr=False)
class LmiCertificate(_ReprMixin):
    """Every LMI of a problem re-checked at the returned point (:meth:`LmiProblem.certify`)."""

    problem: str
    checks: tuple
    exact: bool = False

    @property
    def passed(self) -> bool:
        return all(c.holds and c.exact is not False for c in self.checks)

    @property
    def worst(self) -> LmiCheck:
        """The check with the least relative slack."""
        return min(self.checks, key=lambda c: c.slack / max(1.0, abs(c.required)))

    def summary(self) -> str:
        head = (f"{self.problem}: {'all' if self.passed else 'NOT all'} {len(self.checks)} LMIs hold at the returned "
                f"point ({'exact rational check' if self.exact else 'eigenvalues'})")
        rows = [f"  {c.name:<28} size {c.size:>3}  min eig {c.min_eig: .3e}  (posed with margin {c.posed_margin:.0e})"
                f"  {'holds' if c.holds and c.exact is not False else 'VIOLATED'}" for c in self.checks]
        return "\n".join([head, *rows])


class LmiProblem:
    """An LMI problem: variables, LMIs, a linear objective; solve, then certify.

    Parameters
    ----------
    name : str
        Used in messages and certificates.
    margin : float
        Default strictness margin: a strict LMI ``M ≻ 0`` is posed as ``M ⪰ margin·I``.

    Examples
    --------
    The bounded-real LMI of ``G(z) = 1/(z − 0.5)`` (its H∞ norm is 2, reached at ω = 0):

    >>> import numpy as np
    >>> from lmirobust import lmi
    >>> A, B, C, D = (np.array([[v]]) for v in (0.5, 1.0, 1.0, 0.0))
    >>> prob = lmi.LmiProblem("bounded real")
    >>> P, g = prob.symmetric(1, "P"), prob.scalar("gamma²")
    >>> _ = prob.lmi(lmi.block([[P, P @ A, P @ B, None],
    ...                          ["*", P, None, C.T],
    ...                          ["*", "*", np.eye(1), D.T],
    ...                          [None, "*", "*", g * np.eye(1)]]), ">", 0, name="BRL")
    >>> prob.minimize(g)
    >>> round(float(np.sqrt(prob.solve().value(g))), 5)
    2.0
    """

    def __init__(self, name: str = "LMI problem", *, margin: float = DEFAULT_MARGIN):
        self.name, self.margin = name, float(margin)
        self.lmis: list[Lmi] = []
        self.constraints: list = []
        self.objective = None
        self.info: SolverInfo | None = None
        self.infeasibility: InfeasibilityCertificate | None = None
        self._problem = None

    def symmetric(self, n: int, name: str | None = None) -> cp.Variable:
        """A symmetric ``n × n`` matrix variable."""
        return cp.Variable((int(n), int(n)), symmetric=True, name=name)

    def variable(self, shape, name: str | None = None) -> cp.Variable:
        """A full matrix variable of ``shape``."""
        return cp.Variable(tuple(np.atleast_1d(shape)), name=name)

    def scalar(self, name: str | None = None, *, nonneg: bool = True) -> cp.Variable:
        """A scalar variable (non-negative by default, as a γ or a γ²)."""
        return cp.Variable(nonneg=nonneg, name=name)

    def lmi(self, lhs, sense: str = ">", rhs=0, *, name: str | None = None, margin: float | None = None) -> Lmi:
        """Add ``lhs sense rhs`` with ``sense`` one of ``">"``, ``">="``, ``"<"``, ``"<="``.

        ``lhs`` and ``rhs`` are square matrices (expressions or arrays); a scalar ``rhs`` is that multiple
        of the identity.  ``margin`` overrides the problem's strictness margin for a strict LMI.
        """
        if sense not in _SENSES:
            raise InvalidOptionError(f"sense={sense!r}: one of {', '.join(_SENSES)}")
        sign, strict = _SENSES[sense]
        lhs = _as_expr(lhs)
        if len(lhs.shape) != 2 or lhs.shape[0] != lhs.shape[1]:
            raise DimensionError(f"an LMI needs a square matrix; got shape {lhs.shape}")
        n = lhs.shape[0]
        rhs = rhs * np.eye(n) if np.ndim(rhs) == 0 and not isinstance(rhs, cp.Expression) else rhs
        entry = Lmi(name or f"LMI {len(self.lmis) + 1}", sign * (lhs - rhs), strict,
                    self.margin if margin is None else float(margin))
        self.lmis.append(entry)
        return entry

    def add(self, constraint) -> None:
        """Add a plain cvxpy constraint (bounds on scalars, equalities); it is not an LMI to certify."""
        self.constraints.append(constraint)

    def minimize(self, objective) -> None:
        """Minimise a linear (affine) objective."""
        self.objective = cp.Minimize(objective)

    def problem(self) -> cp.Problem:
        """The cvxpy problem (built on first use)."""
        if self._problem is None:
            objective = self.objective if self.objective is not None else cp.Minimize(0)
            self._problem = cp.Problem(objective, [m.constraint() for m in self.lmis] + self.constraints)
        return self._problem

    def solve(self, *, solver: str | None = None, options: dict | None = None, **kwargs) -> "LmiProblem":
        """Solve (clarabel by default; raises :class:`InfeasibleError` or :class:`SolverError`) and return
        the problem, so that ``prob.solve().certify()`` reads as it says.

        On infeasibility the solver's dual point is checked as a Farkas certificate on the original data
        (:mod:`lmirobust.lmi.infeasibility`); the :class:`InfeasibleError` carries it as ``certificate``
        (also ``self.infeasibility``) and its message says what it proves."""
        try:
            self.info = solve(self.problem(), solver=solver, margin=self.margin, options=options, what=self.name,
                              **kwargs)
        except InfeasibleError as exc:
            posed = self.problem().constraints[:len(self.lmis)]
            self.infeasibility = infeasibility_certificate(self.name, list(zip(self.lmis, posed)))
            if self.infeasibility is None:
                raise
            raise InfeasibleError(f"{exc}; {self.infeasibility.summary()}", gamma=exc.gamma, status=exc.status,
                                  certificate=self.infeasibility) from exc
        return self

    def centre(self, slack: float = 1e-6, *, solver: str | None = None, options: dict | None = None,
               max_margin: float = 1.0, widenings: int = 8) -> "LmiProblem":
        """Re-solve for a point deep inside the strict LMIs whose objective is within ``slack`` of the optimum.

        An interior-point solver ends *on* the boundary of the feasible set (at the optimum some LMI is
        singular) and meets the strictness margin only to its own tolerance, so its point often fails a
        re-check by 1e-8.  The second problem maximises ``t`` subject to every strict LMI ``⪰ t·I``
        (``t ≤ max_margin``) and ``objective ≤ f* + slack·max(|f*|, 1)``: the point it returns is strictly
        feasible by ``t`` (orders above the solver's tolerance) at a cost at most ``slack`` (relative) above
        the optimum.  When the point still fails :meth:`certify` (the first solve's ``f*`` was itself slightly
        infeasible, or the margin costs more than ``slack`` near the optimum), the slack is widened by √10,
        at most ``widenings`` times.  Call after
        :meth:`solve`; ``self.slack`` is the slack used.
        """
        if self.info is None or self.objective is None:
            raise InvalidOptionError(f"{self.name}: centre() needs a solved problem with an objective")
        best = float(self.info.objective)
        t = cp.Variable(name="centring margin")
        level = cp.Parameter()
        cons = [sym(m.matrix) >> (t * np.eye(m.matrix.shape[0]) if m.strict else 0) for m in self.lmis]
        cons += self.constraints + [self.objective.args[0] <= level, t <= max_margin]
        problem = cp.Problem(cp.Maximize(t), cons)
        spent, iterations = self.info.solve_time, self.info.iterations or 0
        for k in range(int(widenings) + 1):
            self.slack = slack * 10.0 ** (k / 2)
            level.value = best + self.slack * max(abs(best), 1.0)
            info = solve(problem, solver=solver, margin=self.margin, options=options, what=f"{self.name} (centring)")
            spent, iterations = spent + info.solve_time, iterations + (info.iterations or 0)
            if t.value > 0 and self.certify().passed:
                break
        self.info = SolverInfo(info.solver, info.status, float(self.objective.args[0].value), float(t.value), spent,
                               iterations)
        return self

    @staticmethod
    def value(expr) -> np.ndarray | float:
        """The value of a variable or an expression at the solution."""
        value = expr.value
        return float(value) if np.ndim(value) == 0 else np.asarray(value)

    def certify(self, *, exact: bool = False, tol: float = 0.0, require: bool = False) -> LmiCertificate:
        """Re-check every LMI at the current point on the original data.

        Parameters
        ----------
        exact : bool
            Also decide each evaluated matrix's definiteness exactly, by an LDLᵀ in rational arithmetic
            (:func:`exactly_positive_definite`).  The evaluated matrix is the double-precision value of
            the expression the user wrote: the verdict is exact for that matrix; the evaluation's own
            rounding (a few units in the last place of its entries) is what the strictness margin the
            LMI was posed with leaves room for.
        tol : float
            Tolerance below zero allowed for a non-strict LMI.
        require : bool
            Raise :class:`VerificationError` when an LMI does not hold.

        Returns
        -------
        LmiCertificate
        """
        if any(v.value is None for m in self.lmis for v in m.matrix.variables()):
            raise VerificationError(f"{self.name}: no point to certify (solve first, or set every variable's value)")
        checks = tuple(_check(m, exact, tol) for m in self.lmis)
        certificate = LmiCertificate(self.name, checks, exact)
        if require and not certificate.passed:
            raise VerificationError(certificate.summary())
        return certificate


def _check(m: Lmi, exact: bool, tol: float) -> LmiCheck:
    M = m.value()
    n = M.shape[0]
    eigs = np.linalg.eigvalsh(M)
    min_eig = float(eigs[0])
    required = 8 * n * np.finfo(float).eps * float(np.max(np.abs(eigs))) if m.strict else -tol
    holds = min_eig > required if m.strict else min_eig >= required
    verdict = None
    if exact:
        verdict = exactly_positive_definite(M) if m.strict else \
            exactly_positive_definite(M + tol * np.eye(n), semidefinite=True)
    return LmiCheck(m.name, n, min_eig, required, bool(holds), verdict, m.margin if m.strict else 0.0)


def exactly_positive_definite(M, *, semidefinite: bool = False) -> bool:
    """Decide exactly whether the symmetric float matrix ``M`` is positive (semi)definite.

    Every double is a rational number, so an LDLᵀ (Gaussian elimination with symmetric pivoting) over
    :class:`fractions.Fraction` decides the question with no rounding: ``M ≻ 0`` iff every pivot is
    positive; for ``M ⪰ 0`` a zero pivot is allowed when its whole remaining column is zero.  The cost
    grows as n³ with growing denominators: meant for certificates up to a few dozen rows.

    Parameters
    ----------
    M : (n, n) array_like
        Symmetric (the upper triangle is used).
    semidefinite : bool
        Decide ``M ⪰ 0`` instead of ``M ≻ 0``.
    """
    A = np.asarray(M, dtype=float)
    n = A.shape[0]
    F = [[Fraction(float(A[min(i, j), max(i, j)])) for j in range(n)] for i in range(n)]
    for k in range(n):
        pivot = F[k][k]
        if pivot < 0 or (pivot == 0 and not semidefinite):
            return False
        if pivot == 0:
            if any(F[i][k] != 0 for i in range(k + 1, n)):
                return False
            continue
        for i in range(k + 1, n):
            if F[i][k] == 0:
                continue
            factor = F[i][k] / pivot
            row_i, row_k = F[i], F[k]
            for j in range(k + 1, n):
                row_i[j] -= factor * row_k[j]
    return True

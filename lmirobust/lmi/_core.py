"""Shared machinery of the LMI route: solving, strictness margins, status mapping.

Every LMI problem in ``lmirobust.lmi`` is a ``cvxpy.Problem`` solved through
:func:`solve`, which

* uses clarabel by default (any installed cvxpy solver can be named instead),
* maps cvxpy's status to :class:`InfeasibleError` or :class:`SolverError`, so a
  failed solve is never silent,
* returns a :class:`SolverInfo` with the solver's status (``optimal`` or
  ``optimal_inaccurate``) and the strictness margin that the strict LMIs were
  written with (``M ≺ −margin·I`` stands for ``M ≺ 0``).

An ``optimal_inaccurate`` solve does not warn here: no LMI result is returned
from a raw solver value.  Every caller either recomputes the quantity from the
certificate (norms, μ bounds) or verifies the closed loop independently
(synthesis), and the status stays in the result's ``solver`` field.  A warning
is kept for what is returned uncertain (:class:`VerificationWarning` with
``strict=False``).

:class:`ParametricProblem` builds a problem once around ``cvxpy.Parameter``
objects and re-solves it for new parameter values (frequency sweeps, γ
bisections) without rebuilding the expression tree.
"""

from __future__ import annotations

import time
import warnings

import cvxpy as cp
import numpy as np

from ..exceptions import InfeasibleError, SolverError
from ..results import SolverInfo

__all__ = ["DEFAULT_SOLVER", "DEFAULT_MARGIN", "solver_options", "solve", "negdef", "posdef", "sym",
           "ParametricProblem"]

#: Solver used when none is named.
DEFAULT_SOLVER = "CLARABEL"
#: Strictness margin for strict LMIs on a problem scaled to unit size.
DEFAULT_MARGIN = 1e-9

_CLARABEL_ACCURATE = {"tol_gap_abs": 1e-10, "tol_gap_rel": 1e-10, "tol_feas": 1e-10, "tol_ktratio": 1e-8,
                      "max_iter": 400}


#: Clarabel's ``max_threads``: ``None`` chooses by problem size (:func:`clarabel_threads`), a number is used
#: as it is (0: the solver's default, one thread per core).
CLARABEL_THREADS: int | None = None
#: Up to this many scalar variables one thread is faster than the solver's default: the solver's own thread
#: synchronisation on a KKT system too small to share (measurements on the "How verification works" page,
#: section "Solver threads"; larger problems were not measured and keep the default).
SINGLE_THREAD_VARIABLES = 2000


def clarabel_threads(problem: cp.Problem | None = None) -> int:
    """Clarabel's ``max_threads`` for ``problem`` (module data :data:`CLARABEL_THREADS`)."""
    if CLARABEL_THREADS is not None:
        return int(CLARABEL_THREADS)
    if problem is None:
        return 0
    return 1 if problem.size_metrics.num_scalar_variables <= SINGLE_THREAD_VARIABLES else 0


def solver_options(solver: str, options: dict | None = None, problem: cp.Problem | None = None) -> dict:
    """Options passed to cvxpy for ``solver``: tight tolerances and the thread count for clarabel, then
    ``options``."""
    merged = dict(_CLARABEL_ACCURATE, max_threads=clarabel_threads(problem)) if solver.upper() == "CLARABEL" else {}
    merged.update(options or {})
    return merged


def sym(expr):
    """Symmetric part ``(M + Mᵀ)/2`` of a cvxpy expression (cvxpy needs exact symmetry for ``>>``)."""
    return (expr + expr.T) / 2


def negdef(expr, margin: float = DEFAULT_MARGIN):
    """The constraint ``expr ≺ 0``, written ``sym(expr) ⪯ −margin·I``."""
    return sym(expr) << -margin * np.eye(expr.shape[0])


def posdef(expr, margin: float = DEFAULT_MARGIN):
    """The constraint ``expr ≻ 0``, written ``sym(expr) ⪰ margin·I``."""
    return sym(expr) >> margin * np.eye(expr.shape[0])


_INFEASIBLE = {cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE}
_UNBOUNDED = {cp.UNBOUNDED, cp.UNBOUNDED_INACCURATE}


def solve(problem: cp.Problem, *, solver: str | None = None, margin: float = DEFAULT_MARGIN,
          options: dict | None = None, what: str = "LMI problem", gamma: float | None = None,
          warm_start: bool = False, accept_limit: bool = False) -> SolverInfo:
    """Solve ``problem`` and map the outcome to a result or a typed error.

    Parameters
    ----------
    problem : cvxpy.Problem
    solver : str, optional
        cvxpy solver name; default :data:`DEFAULT_SOLVER` (clarabel).
    margin : float
        The strictness margin the strict LMIs were written with (recorded only).
    options : dict, optional
        Extra solver options (override the accurate defaults).
    what : str
        What the problem is, for messages ("bounded-real LMI", ...).
    gamma : float, optional
        The performance level tried, attached to an ``InfeasibleError``.
    warm_start : bool
        Passed to cvxpy.
    accept_limit : bool
        Return the last iterate when the solver stops at its iteration limit (``options``'
        ``max_iter``; status ``user_limit``), for callers that judge the point themselves.

    Returns
    -------
    SolverInfo

    Raises
    ------
    InfeasibleError
        The solver certified (or nearly certified) infeasibility.
    SolverError
        The solver crashed, reported unboundedness, or returned no status.

    Notes
    -----
    ``optimal_inaccurate`` is accepted and recorded in ``SolverInfo.status``
    without a warning (see the module notes).
    """
    name = (solver or DEFAULT_SOLVER).upper()
    start = time.perf_counter()
    try:
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message="Solution may be inaccurate")
            problem.solve(solver=name, warm_start=warm_start, **solver_options(name, options, problem))
    except cp.error.SolverError as exc:
        raise SolverError(f"{name} failed on the {what}: {exc}. Try another solver (solver='SCS') or "
                          "check the problem's scaling") from exc
    elapsed = time.perf_counter() - start
    status = problem.status
    if status in _INFEASIBLE:
        raise InfeasibleError(f"the {what} is infeasible ({name} status: {status})", gamma=gamma, status=status)
    if status in _UNBOUNDED:
        raise SolverError(f"the {what} is unbounded ({name} status: {status}): the problem is ill-posed")
    accepted = (cp.OPTIMAL, cp.OPTIMAL_INACCURATE) + ((cp.USER_LIMIT,) if accept_limit else ())
    if status not in accepted or problem.value is None:
        raise SolverError(f"{name} returned status {status!r} on the {what}")
    stats = problem.solver_stats
    return SolverInfo(solver=name, status=status, objective=float(problem.value), margin=float(margin),
                      solve_time=elapsed, iterations=getattr(stats, "num_iters", None))


class ParametricProblem:
    """A cvxpy problem built once and re-solved for new parameter values.

    Parameters
    ----------
    problem : cvxpy.Problem
        Problem written in terms of ``parameters`` (it should follow cvxpy's
        DPP rules so that re-solves skip re-canonicalisation).
    parameters : dict of str to cvxpy.Parameter
    solver, margin, options, what
        As in :func:`solve`.

    Examples
    --------
    >>> import cvxpy as cp
    >>> a = cp.Parameter(nonneg=True); x = cp.Variable()
    >>> pp = ParametricProblem(cp.Problem(cp.Minimize(x), [x >= a]), {"a": a})
    >>> round(pp.solve(a=2.0).objective, 6)
    2.0
    """

    def __init__(self, problem: cp.Problem, parameters: dict, *, solver: str | None = None,
                 margin: float = DEFAULT_MARGIN, options: dict | None = None, what: str = "LMI problem"):
        self.problem = problem
        self.parameters = dict(parameters)
        self.solver, self.margin, self.options, self.what = solver, margin, options, what
        self.solves = 0

    def solve(self, *, warm_start: bool = True, gamma: float | None = None, **values) -> SolverInfo:
        """Set the named parameters to ``values`` and solve (raises as :func:`solve`)."""
        unknown = set(values) - set(self.parameters)
        if unknown:
            raise KeyError(f"unknown parameters {sorted(unknown)}; known: {sorted(self.parameters)}")
        for key, value in values.items():
            self.parameters[key].value = value
        self.solves += 1
        return solve(self.problem, solver=self.solver, margin=self.margin, options=self.options,
                     what=self.what, gamma=gamma, warm_start=warm_start and self.solves > 1)

"""The LMI core: status mapping, margins, re-solvable parametric problems."""

import cvxpy as cp
import numpy as np
import pytest

import lmirobust as lr
from lmirobust.lmi import _core
from lmirobust.lmi.norms import lyapunov_stability_lmi


def test_optimal_problem_fills_solver_info():
    x = cp.Variable()
    info = _core.solve(cp.Problem(cp.Minimize(x), [x >= 2]), margin=1e-7)
    assert info.solver == "CLARABEL" and info.status == "optimal"
    assert info.objective == pytest.approx(2.0, abs=1e-7) and info.margin == 1e-7 and info.solve_time > 0


def test_infeasible_problem_raises_with_status_and_gamma():
    x = cp.Variable()
    with pytest.raises(lr.InfeasibleError, match="test LMI is infeasible") as err:
        _core.solve(cp.Problem(cp.Minimize(x), [x >= 2, x <= 1]), what="test LMI", gamma=0.5)
    assert err.value.gamma == 0.5 and "infeasible" in err.value.status


def test_unbounded_problem_is_a_solver_error():
    x = cp.Variable()
    with pytest.raises(lr.SolverError, match="unbounded"):
        _core.solve(cp.Problem(cp.Minimize(x), [x <= 1]))


def test_unknown_solver_is_a_solver_error():
    x = cp.Variable()
    with pytest.raises(lr.SolverError, match="NO_SUCH_SOLVER"):
        _core.solve(cp.Problem(cp.Minimize(x), [x >= 1]), solver="NO_SUCH_SOLVER")


def test_margin_constraints_are_strict_by_margin():
    X = cp.Variable((2, 2), symmetric=True)
    problem = cp.Problem(cp.Minimize(cp.trace(X)), [_core.posdef(X, 0.5)])
    _core.solve(problem)
    assert np.min(np.linalg.eigvalsh(X.value)) == pytest.approx(0.5, abs=1e-6)


def test_parametric_problem_resolves_without_rebuilding():
    a = cp.Parameter(nonneg=True)
    x = cp.Variable()
    pp = _core.ParametricProblem(cp.Problem(cp.Minimize(x), [x >= a]), {"a": a})
    values = [pp.solve(a=v).objective for v in (1.0, 2.5, 4.0)]
    assert np.allclose(values, [1.0, 2.5, 4.0], atol=1e-7) and pp.solves == 3
    with pytest.raises(KeyError, match="unknown parameters"):
        pp.solve(b=1.0)


def test_lyapunov_lmi_certifies_stable_and_refuses_unstable():
    A = np.array([[0.5, 1.0], [0.0, -0.7]])
    P = lyapunov_stability_lmi(A)
    assert np.max(np.linalg.eigvalsh(A.T @ P @ A - P)) < 0 and np.min(np.linalg.eigvalsh(P)) >= 1 - 1e-8
    with pytest.raises(lr.InfeasibleError):
        lyapunov_stability_lmi(np.array([[1.1, 0.0], [0.0, 0.2]]))

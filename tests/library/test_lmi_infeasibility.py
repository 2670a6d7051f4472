"""Infeasible LMI problems: the solver's dual point checked as a Farkas certificate on the user's data (issue 34)."""

import numpy as np
import pytest

import lmirobust as lr
from lmirobust import lmi


def _lyapunov(A, *, extra=None):
    prob = lmi.LmiProblem("Lyapunov")
    P = prob.symmetric(A.shape[0], "P")
    prob.lmi(P, ">", np.eye(A.shape[0]), name="P ≻ I")
    prob.lmi(A.T @ P @ A - P, "<", 0, name="decrease")
    if extra is not None:
        prob.add(extra(P))
    return prob


@pytest.mark.parametrize("seed", range(10))
def test_unstable_matrix_lyapunov_lmi_is_certified_infeasible(seed):
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((4, 4))
    A *= rng.uniform(1.05, 2.0) / np.max(np.abs(np.linalg.eigvals(A)))
    with pytest.raises(lr.InfeasibleError, match="certified infeasible") as info:
        _lyapunov(A).solve()
    cert = info.value.certificate
    assert cert.holds and cert.strict and cert.radius > 1e4 and cert.psi < 0
    assert cert.min_dual_eig > -1e-12


def test_bounded_real_lmi_below_the_norm_is_certified_infeasible():
    """G(z) = 1/(z − 0.5) has ‖G‖∞ = 2: the bounded-real LMI at γ = 1.9 has no solution; at 2.1 it has one."""
    A, B, C, D = (np.array([[v]]) for v in (0.5, 1.0, 1.0, 0.0))

    def problem(gamma):
        prob = lmi.LmiProblem("bounded real")
        P = prob.symmetric(1, "P")
        prob.lmi(lmi.block([[P, P @ A, P @ B, None], ["*", P, None, C.T], ["*", "*", np.eye(1), D.T],
                            [None, "*", "*", gamma ** 2 * np.eye(1)]]), ">", 0, name="BRL")
        return prob

    assert problem(2.1).solve().certify().passed
    with pytest.raises(lr.InfeasibleError) as info:
        problem(1.9).solve()
    assert info.value.certificate.holds


def test_infeasibility_caused_by_a_plain_constraint_is_not_claimed_for_the_lmis():
    """The LMIs alone are feasible (A is stable); trace P ≤ 1 makes the problem infeasible.  The certificate covers
    the LMIs only, so it may only exclude a ball around 0 — and a feasible point of the LMIs lies outside it."""
    A = np.array([[0.5, 1.0], [0.0, 0.8]])
    prob = _lyapunov(A, extra=lambda P: lmi.trace(P) <= 1.0)
    with pytest.raises(lr.InfeasibleError) as info:
        prob.solve()
    cert = info.value.certificate
    assert cert is None or cert.radius < 10
    alone = _lyapunov(A).solve()
    assert alone.certify().passed
    P = next(v for m in alone.lmis for v in m.matrix.variables())
    assert cert is None or np.linalg.norm(P.value) >= cert.radius


def test_certificate_holds_in_ill_conditioned_coordinates(rng):
    """The same unstable A in state coordinates of condition 1e3: still certified infeasible (strictly)."""
    A = np.array([[1.1, 0.4, 0.0], [0.0, 0.6, 0.2], [0.1, 0.0, 0.3]])
    T = np.linalg.qr(rng.standard_normal((3, 3)))[0] @ np.diag([1e1, 1.0, 1e-2])
    for M in (A, np.linalg.solve(T, A @ T)):
        with pytest.raises(lr.InfeasibleError) as info:
            _lyapunov(M).solve()
        assert info.value.certificate.holds and info.value.certificate.strict

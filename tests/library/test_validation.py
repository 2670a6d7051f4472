"""Bad-input catalogue: every case asserts the exception type and what the message says."""

import control
import numpy as np
import pytest

import lmirobust as lr

GOOD = (np.array([[0.5]]), np.array([[1.0]]), np.array([[1.0]]), np.array([[0.0]]), 0.1)


@pytest.mark.parametrize("fn", [lr.hinf_norm, lr.h2_norm, lr.as_discrete])
def test_continuous_time_system_is_refused_with_the_fix(fn):
    G = control.tf([1], [1, 1])
    with pytest.raises(lr.TimebaseError, match=r"continuous-time.*lmirobust\.c2d\(sys, dt"):
        fn(G)


def test_unspecified_timebase_is_refused():
    G = control.ss([[0.5]], [[1]], [[1]], [[0]], None)
    with pytest.raises(lr.TimebaseError, match="dt=None"):
        lr.hinf_norm(G)


@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_non_finite_entries(bad):
    G = control.ss([[0.5]], [[bad]], [[1]], [[0]], 0.1)
    with pytest.raises(lr.AssumptionError, match="NaN or Inf"):
        lr.hinf_norm(G)


def test_nan_in_a_tuple():
    with pytest.raises(lr.AssumptionError, match=r"sys\.A has NaN"):
        lr.as_discrete((np.array([[np.nan]]),) + GOOD[1:])


def test_shape_mismatch_names_the_matrix():
    with pytest.raises(lr.DimensionError, match=r"sys\.B has shape \(2, 1\).*rows must be 1"):
        lr.as_discrete((GOOD[0], np.ones((2, 1)), GOOD[2], GOOD[3], 0.1))


def test_non_square_A():
    with pytest.raises(lr.DimensionError, match="sys.A must be square"):
        lr.as_discrete((np.ones((2, 3)), np.ones((2, 1)), np.ones((1, 2)), np.zeros((1, 1)), 0.1))


def test_empty_system():
    G = control.ss(np.zeros((0, 0)), np.zeros((0, 0)), np.zeros((0, 0)), np.zeros((0, 0)), 0.1)
    with pytest.raises(lr.DimensionError, match="empty"):
        lr.hinf_norm(G)


def test_complex_entries():
    with pytest.raises(lr.InputTypeError, match="complex"):
        lr.as_discrete((np.array([[0.5j]]),) + GOOD[1:])


def test_not_a_system():
    with pytest.raises(lr.InputTypeError, match="must be a control.StateSpace"):
        lr.hinf_norm("G")


def test_tuple_without_timebase():
    with pytest.raises(lr.TimebaseError, match="dt=None"):
        lr.as_discrete(GOOD[:4])


@pytest.mark.parametrize("nmeas, ncon, pattern", [
    (0, 1, "nmeas=0 is out of range"),
    (3, 1, "nmeas=3 is out of range"),
    (1, 3, "ncon=3 is out of range"),
    (1, -1, "ncon=-1 is out of range"),
])
def test_wrong_partition(nmeas, ncon, pattern):
    P = control.ss(np.eye(2) * 0.5, np.ones((2, 3)), np.ones((3, 2)), np.zeros((3, 3)), 0.1)
    with pytest.raises(lr.DimensionError, match=pattern):
        lr.GeneralizedPlant(P, nmeas, ncon)


def test_partition_must_be_integer():
    P = control.ss(np.eye(2) * 0.5, np.ones((2, 3)), np.ones((3, 2)), np.zeros((3, 3)), 0.1)
    with pytest.raises(lr.InputTypeError, match="nmeas must be an integer"):
        lr.GeneralizedPlant(P, 1.5, 1)


def test_unknown_method():
    with pytest.raises(lr.InvalidOptionError, match="method='riccati' is not one of 'pencil', 'lmi'"):
        lr.hinf_norm(lr.as_discrete(GOOD), method="riccati")


def test_bad_tolerance():
    with pytest.raises(lr.InvalidOptionError, match="tol must be a finite positive number"):
        lr.hinf_norm(lr.as_discrete(GOOD), tol=-1)


def test_errors_are_also_builtin_exceptions():
    with pytest.raises(ValueError):
        lr.hinf_norm(control.tf([1], [1, 1]))
    assert issubclass(lr.InfeasibleError, RuntimeError) and issubclass(lr.InfeasibleError, lr.LmiRobustError)


def test_mismatched_sample_times_in_lft():
    P = control.ss(np.eye(2) * 0.5, np.ones((2, 2)), np.ones((2, 2)), np.zeros((2, 2)), 0.1)
    K = control.ss([[0.1]], [[1]], [[1]], [[0]], 0.2)
    with pytest.raises(lr.TimebaseError, match="dt=0.2 but P has dt=0.1"):
        lr.lft(P, K, 1, 1)


@pytest.mark.parametrize("dt", [0, 0.1])
def test_an_improper_weight_is_named(dt):
    G = control.tf([0.5], [1, -0.5], 0.1)
    W3 = control.tf([1, 1], [1], dt)
    with pytest.raises(lr.AssumptionError, match="W3 is improper"):
        lr.mixsyn(G, 1.0, 0.1, W3)
    with pytest.raises(lr.AssumptionError, match="sys is improper"):
        lr.hinf_norm(control.tf([1, 1, 1], [1, 0.5], 0.1))

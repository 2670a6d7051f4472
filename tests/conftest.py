"""Shared fixtures and generators of test systems."""

import os

# One BLAS thread per test process: pytest-xdist starts its workers (one per core) after this conftest has
# run in the controlling process, so they inherit the setting before numpy loads, and so do the notebook
# kernels and example scripts they start.  With two-thread OpenBLAS in every process, notebook 08 took
# 418 s under two workers, against 160 s with one thread and 109 s serially (measured).
for _variable in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")

import control  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402


def random_stable(rng, n, m, p, radius=(0.1, 0.95), dt=0.1, feedthrough=True):
    """A random stable discrete system with spectral radius drawn from ``radius``."""
    A = rng.standard_normal((n, n))
    A *= rng.uniform(*radius) / max(np.max(np.abs(np.linalg.eigvals(A))), 1e-12)
    D = rng.standard_normal((p, m)) if feedthrough else np.zeros((p, m))
    return control.ss(A, rng.standard_normal((n, m)), rng.standard_normal((p, n)), D, dt)


def resonant_lag_plant(dt=0.1, T1=5.0, T2=0.4, w0=5.0, zeta=0.3, K=1.0):
    """``K(1 − T2 s)ω0²/((s² + 2ζω0 s + ω0²)(T1 s + 1))`` by ZOH at ``dt``: a stable non-minimum-phase resonant
    plant (the form of the thesis's eq. 4.1, built here so that library tests need no case study)."""
    num = [-K * T2 * w0**2, K * w0**2]
    den = np.polymul([1, 2 * zeta * w0, w0**2], [T1, 1])
    return control.sample_system(control.ss(control.tf(num, den)), dt, method="zoh")


def resonant_lag_continuous(T1=5.0, T2=0.4, w0=5.0, zeta=0.3, K=1.0, lag=0.0):
    """The continuous form of :func:`resonant_lag_plant`, with an extra first-order lag ``1/(lag·s + 1)``."""
    num = [-K * T2 * w0**2, K * w0**2]
    den = np.polymul(np.polymul([1, 2 * zeta * w0, w0**2], [T1, 1]), [lag, 1])
    return control.ss(control.tf(num, den))


def resonant_lag_corners(spread=1.0):
    """Three continuous plants of :func:`resonant_lag_continuous` (lag 0.05 s): the nominal one and two opposite
    corners of a box of half-widths ``spread·(0.2, 0.05, 1.5, 0.1)`` in ``(T1, T2, w0, ζ)``."""
    half = spread * np.array([0.2, 0.05, 1.5, 0.1])
    nominal = np.array([5.0, 0.4, 5.0, 0.3])
    return [resonant_lag_continuous(*(nominal + sign * half), lag=0.05) for sign in (0.0, -1.0, 1.0)]


def matlab_mimo_example():
    """The 3-state 2x2 example of python-control's ``sysnorm_test.py``, ZOH at 0.1 s; MATLAB gives its discrete
    H∞ norm 4.276759162964228 and H2 norm 0.707434962289554."""
    A = np.array([[-1.017041847539126, -0.224182952826418, 0.042538079149249],
                  [-0.310374015319095, -0.516461581407780, -0.119195790221750],
                  [-1.452723568727942, 1.7995860837102088, -1.491935830615152]])
    B = np.array([[0.312858596637428, -0.164879019209038],
                  [-0.864879917324456, 0.627707287528727],
                  [-0.030051296196269, 1.093265669039484]])
    C = np.array([[1.109273297614398, 0.077359091130425, -1.113500741486764],
                  [-0.863652821988714, -1.214117043615409, -0.006849328103348]])
    return control.sample_system(control.ss(A, B, C, np.zeros((2, 2))), 0.1, method="zoh")


def unstable_hinf_plant():
    """A random unstable 4-state generalized plant with one measurement and one control (seed 3)."""
    rng = np.random.default_rng(3)
    A = rng.standard_normal((4, 4))
    A *= 1.1 / np.max(np.abs(np.linalg.eigvals(A)))
    P = control.ss(A, rng.standard_normal((4, 3)), rng.standard_normal((3, 4)), rng.standard_normal((3, 3)), 0.1)
    P.D[2, 2] = 0.0
    return P


def scaled_similarity(rng, n, log2_cond):
    """``(T, T⁻¹)`` with ``T = Q·diag(2^k)``, ``k`` spread over ``[0, log2_cond]``."""
    Q, _ = np.linalg.qr(rng.standard_normal((n, n)))
    k = np.round(rng.uniform(0, log2_cond, n))
    return Q * np.exp2(k)[None, :], np.exp2(-k)[:, None] * Q.T


def transformed(G, T, Ti, k=1.0):
    """``(T⁻¹AT, k·T⁻¹B, CT/k, D)``: the same transfer function in other coordinates."""
    return control.ss(Ti @ G.A @ T, k * (Ti @ G.B), (G.C @ T) / k, G.D, G.dt)


@pytest.fixture
def rng():
    return np.random.default_rng(20261213)


def slycot_hinf(G):
    """H∞ norm by SLICOT AB13DD (discrete), or skip when slycot is absent."""
    slycot = pytest.importorskip("slycot")
    n, m, p = G.nstates, G.ninputs, G.noutputs
    gpeak, fpeak = slycot.ab13dd("D", "I", "N", "D", n, m, p, G.A, np.eye(n), G.B, G.C, G.D, 1e-12)
    return float(gpeak), float(fpeak)


from hypothesis import settings  # noqa: E402

# Reproducible property tests: the same examples on every machine and every run.
settings.register_profile("lmirobust", derandomize=True, deadline=None)
settings.load_profile("lmirobust")


#: Tests of a minute or more under two workers (measured): run first, so that the workers finish together
#: instead of one of them running a notebook alone at the end.
LONG_RUNNING = ("test_notebooks.py::test_notebook_executes", "test_mixed_mu.py::test_lower_never_above_upper",
                "test_docs.py::", "test_uncertain.py::test_stability_margin_against_a_dense_grid",
                "test_invariance.py::test_mu_bounds_are_invariant", "test_invariance.py::test_hinf_norm_is_invariant",
                "test_examples.py::")


def pytest_collection_modifyitems(config, items):
    items.sort(key=lambda item: not any(key in item.nodeid for key in LONG_RUNNING))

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

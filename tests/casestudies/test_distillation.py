"""D-K iteration on the textbook distillation problem (Skogestad & Postlethwaite; lmirobust.casestudies.distillation)."""

import warnings

import numpy as np
import pytest

import lmirobust as lr
from lmirobust.casestudies import distillation_robust_performance

# the D-K distillation design is a module fixture: one worker computes it once (pytest-xdist, --dist loadgroup)
pytestmark = pytest.mark.xdist_group("musyn")


@pytest.fixture(scope="module")
def dk_distillation():
    problem = distillation_robust_performance(dt=0.2)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", lr.LmiRobustWarning)  # max_iter=3 is reached on purpose (speed)
        return problem, lr.musyn(problem.plant, 2, 2, problem.blocks, order=4, method="riccati", max_iter=3)


def test_dk_decreases_peak_mu_on_textbook_problem(dk_distillation):
    problem, result = dk_distillation
    peaks = [h["mu_peak"] for h in result.history]
    assert len(peaks) >= 2
    assert all(b < a for a, b in zip(peaks, peaks[1:])) or "decreased by less" in result.stop_reason
    assert peaks[-1] < 0.9 * peaks[0]
    # μ of the final loop is below the verified scaled norm and the peak check agrees across routes
    assert result.mu_peak <= result.gamma * (1 + 1e-6)
    assert result.mu_sweep.peak_check.crosscheck.agree
    assert result.verification.passed
    assert lr.spectral_radius(result.closed_loop.A) < 1


def test_dk_final_loop_is_the_returned_controller(dk_distillation):
    problem, result = dk_distillation
    N = lr.lft(problem.plant, result.controller, 2, 2)
    z = np.exp(1j * 0.37)
    np.testing.assert_allclose(N(z), result.closed_loop(z), atol=1e-9)
    assert all(np.all(np.abs(s.poles()) < 1) and np.all(np.abs(s.zeros()) < 1)
               for s in result.scalings if s.nstates)


def test_musyn_bad_inputs():
    problem = distillation_robust_performance(dt=0.5)
    with pytest.raises(lr.DimensionError, match="block"):
        lr.musyn(problem.plant, 2, 2, [[1, 1], [2, 2]])
    with pytest.raises(lr.UnsupportedError, match="repeated scalar"):
        lr.musyn(problem.plant, 2, 2, [[2, 0], [2, 2]])
    with pytest.raises(lr.InvalidOptionError):
        lr.musyn(problem.plant, 2, 2, problem.blocks, order=-1)
    with pytest.raises(lr.InvalidOptionError):
        lr.musyn(problem.plant, 2, 2, problem.blocks, max_iter=0)


def test_musyn_warns_at_the_iteration_bound():
    problem = distillation_robust_performance(dt=0.5)
    with pytest.warns(lr.LmiRobustWarning, match="max_iter=1"):
        result = lr.musyn(problem.plant, 2, 2, problem.blocks, order=2, method="riccati", max_iter=1)
    assert "iteration bound" in result.stop_reason

"""The element-gain margin of the glass-tube designs (issue 17 on the study of issue 15)."""

import numpy as np
import pytest

from lmirobust.casestudies.glasstube import designs, parametric, plant
from lmirobust.casestudies.glasstube.performance import closed_loop

CASES = [(m, t) for m in (1, 2, 3) for t in (1, 2)]


def _closed_loop_poles(d, gains) -> np.ndarray:
    """Poles of the design's loop on the process with these element gains (built directly, no LFT)."""
    return np.linalg.eigvals(np.asarray(closed_loop(d.feedback_controller(), plant.process(d.measure, gains=gains)).A))


def _closed_loop_radius(d, gains) -> float:
    return float(np.max(np.abs(_closed_loop_poles(d, gains))))


@pytest.mark.parametrize("measure,tracking_type", CASES)
def test_stored_margin_holds_on_the_box_and_fails_at_the_worst_gains(measure, tracking_type, rng):
    stored = parametric.stored_margin(measure, tracking_type)
    assert stored is not None, "run python -m lmirobust.casestudies.glasstube.parametric"
    assert 0 < stored["certified_percent"] <= stored["destabilising_percent"]
    assert stored["verified"]         # 1-2: two poles meet at z = 1 and the crossing test verifies it
    d = designs.design(measure, tracking_type)
    base = np.array(plant.element_parameters(measure)["gain"])
    share = stored["certified_percent"] / 100
    corners = [np.array(c).reshape(2, 2) for c in np.ndindex(2, 2, 2, 2)]
    for delta in [2.0 * c - 1 for c in corners] + list(rng.uniform(-1, 1, (8, 2, 2))):
        assert _closed_loop_radius(d, base * (1 + share * delta)) < 1           # the certified box is stable
    worst = np.array([[stored["worst_gains"][f"k_{o}_{i}"] for i in ("mp", "ds")] for o in ("wt", "od")])
    assert np.max(np.abs(worst / base - 1)) == pytest.approx(stored["destabilising_percent"] / 100, rel=1e-9)
    # along the worst direction the loop is stable just inside and unstable just beyond (the design is
    # reproducible to ~1e-5 across BLAS thread counts, so the crossing itself is not tested to 1e-6)
    assert _closed_loop_radius(d, base + 0.99 * (worst - base)) < 1
    assert _closed_loop_radius(d, base + 1.01 * (worst - base)) > 1


def test_stored_margins_are_current():
    """The stored numbers are what the certification gives now (measure 1, Type 1; minutes)."""
    stored = parametric.stored_margin(1, 1)
    margin = parametric.gain_margin(designs.design(1, 1))
    assert margin.certificate["cover"] == "perturbation" and margin.verified
    assert 5 * margin.margin == pytest.approx(stored["certified_percent"], rel=1e-3)        # see above: 1e-5
    assert 5 * margin.margin_upper == pytest.approx(stored["destabilising_percent"], rel=1e-3)


test_stored_margins_are_current = pytest.mark.slow(test_stored_margins_are_current)

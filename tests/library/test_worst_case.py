"""Worst-case step-response functionals over a box of frozen parameters (uncertain/worst_case.py)."""

import control
import numpy as np
import pytest

import lmirobust as lr
from lmirobust.design.moi import functionals as F
from lmirobust.sampled_data import sampled_step


def _second_order(p):
    z, w = p["zeta"], p["wn"]
    return control.ss(control.tf([w * w], [1, 2 * z * w, w * w]))


def test_a_monotone_functional_is_worst_at_a_corner_in_closed_form():
    """max |y| of the −1 → +1 step of ωn²/(s² + 2ζωn s + ωn²) is 1 + 2·exp(−πζ/√(1 − ζ²)), worst at the
    smallest ζ whatever ωn."""
    res = lr.worst_case_step(_second_order, None, {"zeta": (0.2, 0.6), "wn": (1.0, 2.0)}, F.max_abs_output,
                             dt=0.1, duration=20.0)
    exact = 1 + 2 * np.exp(-np.pi * 0.2 / np.sqrt(1 - 0.2**2))
    assert res.value == pytest.approx(exact, rel=1e-5) and res.parameters["zeta"] == pytest.approx(0.2)
    assert res.corner_value == pytest.approx(exact, rel=1e-5)
    assert F.max_abs_output(res.response) == res.value                       # attained by the response returned


def test_the_search_finds_a_worst_case_inside_the_box_that_no_corner_sees():
    """y(2 s) of a lightly damped loop oscillates with ωn: its maximum is inside the box.  Brute force on a
    dense grid (independent) agrees; the corners are far below."""
    def at_two_seconds(resp):
        return float(np.interp(2.0, resp.t, resp.y[:, 0]))

    box = {"zeta": (0.1, 0.12), "wn": (0.5, 3.0)}
    res = lr.worst_case_step(_second_order, None, box, at_two_seconds, dt=0.1, duration=5.0, seed=3)
    grid = max(at_two_seconds(sampled_step(_second_order({"zeta": z, "wn": w}), None, dt=0.1, duration=5.0))
               for z in np.linspace(*box["zeta"], 5) for w in np.linspace(*box["wn"], 400))
    assert res.value >= grid - 1e-6 and res.corner_value < 0.5 * grid
    assert box["wn"][0] < res.parameters["wn"] < box["wn"][1]
    assert res.evaluations <= 4 + 400 + 10
    assert "worst case" in str(res)


def test_an_unstable_frozen_loop_inside_the_box_is_found():
    """ζ = p² − 0.05 is negative only near p = 0: the corners are stable, the search finds the instability."""
    def loop(p):
        return _second_order({"zeta": p["p"] ** 2 - 0.05, "wn": 1.0})

    res = lr.worst_case_step(loop, None, {"p": (-1.0, 1.0)}, F.max_abs_output, dt=0.1, duration=10.0)
    assert np.isfinite(res.corner_value) and res.value == np.inf and res.response is None
    assert res.parameters["p"] ** 2 < 0.05


def test_a_sampled_data_loop_with_a_discrete_controller():
    """The same search through a ZOH loop: a PI controller on K/(τs + 1) with K and τ in a box; the worst
    overshoot found is at least every corner's and the one a 9×9 grid sees."""
    dt = 0.1
    Kc = control.ss(control.tf([0.8, -0.7], [1, -1], dt))
    plant = lambda p: control.ss(control.tf([p["K"]], [p["tau"], 1]))          # noqa: E731
    box = {"K": (0.8, 1.6), "tau": (0.5, 2.0)}
    res = lr.worst_case_step(plant, lr.sampled_data.error_feedback(Kc), box, F.overshoot, duration=15.0)
    grid = max(F.overshoot(sampled_step(plant({"K": k, "tau": t}), lr.sampled_data.error_feedback(Kc),
                                        duration=15.0))
               for k in np.linspace(*box["K"], 9) for t in np.linspace(*box["tau"], 9))
    assert res.value >= grid - 1e-9 and res.value >= res.corner_value


def test_bad_boxes():
    with pytest.raises(lr.DimensionError, match="non-empty"):
        lr.worst_case_step(_second_order, None, {}, F.overshoot, dt=0.1)
    with pytest.raises(lr.DimensionError, match="low ≤ high"):
        lr.worst_case_step(_second_order, None, {"zeta": (0.5, 0.2), "wn": (1, 2)}, F.overshoot, dt=0.1)


def test_several_functionals_share_their_responses():
    """A dict of functionals: each maximised in turn, every response computed once (the corners are shared),
    the same values as separate searches."""
    from lmirobust.uncertain import worst_case as W

    box = {"zeta": (0.2, 0.6), "wn": (1.0, 2.0)}
    calls = []

    def counted(p):
        calls.append(p)
        return _second_order(p)

    both = lr.worst_case_step(counted, None, box, {"y": F.max_abs_output, "over": F.overshoot}, dt=0.1,
                              duration=20.0, max_evaluations=60)
    assert len(calls) <= 4 + 2 * 60 and set(both) == {"y", "over"}
    alone = lr.worst_case_step(_second_order, None, box, F.overshoot, dt=0.1, duration=20.0, max_evaluations=60)
    assert both["over"].value == pytest.approx(alone.value, rel=1e-12)
    assert isinstance(both["y"], W.WorstCaseResponse)

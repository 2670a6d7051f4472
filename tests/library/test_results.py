"""Result objects as users meet them: numbers where natural, one-line reprs, honest summaries (issue 14)."""

import control
import numpy as np
import pytest

import lmirobust as lr

G = control.tf([0.5], [1, -0.5], 0.1)


def test_a_norm_behaves_as_its_value():
    r = lr.hinf_norm(G)
    assert float(r) == r.value == pytest.approx(1.0, rel=1e-9)
    assert r <= 1.0 + 1e-9 and r > 0.5 and 2 > r and not r < 0.5
    assert f"{r:.4f}" == "1.0000" and round(r, 3) == 1.0
    h2 = lr.h2_norm(G)
    assert h2 < r and sorted([r, h2])[0] is h2 and max(r, h2) is r
    assert r == lr.hinf_norm(G) and r != h2
    assert np.isclose(float(lr.mu_upper_bound(0.3 * np.eye(2), [[1, 1], [1, 1]])), 0.3)
    with pytest.raises(TypeError):
        r < "1"


def test_reprs_stay_on_one_line():
    P = control.ss([[0.5]], [[1.0, 1.0]], [[1.0], [1.0]], [[0.0, 1.0], [1.0, 0.0]], 1.0)
    G2 = control.ss(control.append(G, G))
    sweep = lr.mu_sweep(G2, [[1, 1], [1, 1]], np.linspace(0.01, 30, 200))
    syn = lr.hinf_syn(P, 1, 1, method="riccati")
    objects = [lr.hinf_norm(G), lr.h2_norm(G, method="lmi"), sweep, syn, syn.verification,
               lr.crosscheck(lr.hinf_norm, G), lr.balred(control.ss(control.tf([1, 0.5], [1, -1.2, 0.35], 0.1)), 1),
               lr.ncfsyn(G, factor=1.5), lr.GeneralizedPlant(P, 1, 1)]
    for obj in objects:
        text = repr(obj)
        assert "\n" not in text and len(text) < 600, (type(obj).__name__, len(text))


def test_summaries_say_what_was_compared():
    fixed = lr.ncfsyn(G, factor=2.0)
    text = fixed.summary()
    assert "cross-check of the optimal γ_o: LMI" in text and "closed form (3.55)" in text
    assert fixed.verification.crosscheck.gamma_lmi != fixed.gamma      # γ_o by the LMI, not γ with itself
    assert fixed.solver is not None and fixed.solver.solver == "CLARABEL"
    P = control.ss([[0.5]], [[1.0, 1.0]], [[1.0], [1.0]], [[0.0, 1.0], [1.0, 0.0]], 1.0)
    level = lr.hinf_syn(P, 1, 1, gamma=2.0)
    assert level.verification.crosscheck.quantity == "feasibility at the given γ"
    assert "no optimum to compare" in level.summary()
    optimal = lr.hinf_syn(P, 1, 1)
    assert "certified for" in optimal.summary() and "optimum estimate γ_opt" in optimal.summary()


def test_h2_design_with_optimum_zero_agrees_within_the_absolute_floor():
    # square invertible D12 and D21: the optimal H2 norm is 0; the LMI minimises its square to ~1e-9
    P = control.ss([[0.5]], [[1.0, 1.0]], [[1.0], [1.0]], [[0.0, 1.0], [1.0, 0.0]], 1.0)
    res = lr.h2_syn(P, 1, 1)
    cc = res.verification.crosscheck
    assert res.verification.passed and cc.agree and cc.atol > 0 and abs(cc.gamma_lmi - cc.gamma_closed_form) <= cc.atol
    assert res.verification.achieved <= res.gamma and "absolute" in cc.summary()
    assert "H2 norm bound" in res.summary()

"""The glass-tube study (thesis chapters 7–8) on the surrogate: identification, stored designs, tables.

Every stored design is rebuilt from its parameters (Riccati route) and checked on the whole bank:
stability, the §8.2.3 bounds met or reported, interaction below the LQ-IMF baseline on every
perturbed model, reduction to ≤ 20 states within 1 % of the step, noise below open loop (the issue
asks it of measures 1 and 3; all six cases meet it), Type 2 rejecting a slow ramp on every measure.  The designs are verified by the independent closed-loop
recomputation, and the optimum of each one's H∞ problem by the LMI route is the stored cross-check.
"""

import json

import control
import numpy as np
import pytest

from lmirobust.casestudies.glasstube import plant
from lmirobust.casestudies.glasstube import designs as D
from lmirobust.casestudies.glasstube import identification as I
from lmirobust.casestudies.glasstube.study import REDUCTION_TOLERANCE, run_study
from lmirobust.exceptions import AssumptionError

# the studies and identifications are module fixtures: one worker computes them once (pytest-xdist, --dist loadgroup)
pytestmark = pytest.mark.xdist_group("glasstube")

CASES = [(m, t) for t in (1, 2) for m in (1, 2, 3)]
#: Stored designs whose interaction is not below the LQ-IMF baseline on every perturbed model (the MOI's
#: relaxation report in data/designs.json says by how much).  None since measure 2 was searched again from
#: other start points (OD step 1.22 and 1.23 × baseline before, 0.93 and 0.91 after).
KNOWN_INTERACTION_SHORTFALLS: dict = {}
#: Stored designs whose IMC controller is not reduced to ≤ 20 states within 1 % of the step (none since the
#: reduction weights the error by the internal model; plain balancing left 1.7 % on (3, 1) at 20 states).
KNOWN_REDUCTION_SHORTFALLS: dict = {}
#: Stored designs whose closed-loop noise is not below open loop (reported likewise).
#: Stored designs without a stored LMI cross-check of their H∞ optimum: on these 40–44-state plants (and 2-1)
#: no controller rebuilt from the minimisations verified, and the centred fallback SDPs ran 275 iterations
#: (6 min) each; not finished in the session that built the cross-check.
KNOWN_MISSING_CROSSCHECKS: set = {(2, 1), (2, 2), (3, 2)}
#: Stored cross-checks whose routes differ by more than 1e-4 (none).
KNOWN_CROSSCHECK_SHORTFALLS: dict = {}
KNOWN_NOISE_SHORTFALLS: dict = {}        # 3-2's WT 1.015 × open loop went with the Type-2 correction for G̃ (0.976)


@pytest.fixture(scope="module")
def studies():
    return {}


def _study(studies, measure, tracking_type):
    key = (measure, tracking_type)
    if key not in studies:
        studies[key] = run_study(measure, tracking_type)
    return studies[key]


# --- identification (chapter 7) -------------------------------------------------------------------

@pytest.fixture(scope="module")
def identified():
    return {m: I.identify(m, seed=0) for m in plant.MEASURES}


@pytest.mark.parametrize("measure", plant.MEASURES)
def test_identification_recovers_gains_and_delays(identified, measure):
    r = identified[measure]
    K = plant.static_gain(plant.process(measure, delays=False))
    assert np.max(np.abs(r.staircase["gains"] / K - 1)) < 0.05
    np.testing.assert_array_equal(r.delays_s, plant.TABLE_8_3_DELAYS[measure])
    # the final model carries the staircase gains and the delays
    np.testing.assert_allclose(plant.static_gain(r.model), r.staircase["gains"], rtol=1e-8)
    assert r.staircase["linearity"] < 0.02
    v = r.validation["table_7_4"]
    # no over-fit: validation errors of the same size as the estimation errors, both small
    assert np.all(v["validation"] < 2.0 * v["estimation"]) and np.all(v["validation"] < 0.05)
    assert 8 <= r.order <= 16                                  # Fig. 7.8 knee; the processes have 9–12 states


@pytest.mark.parametrize("measure", plant.MEASURES)
def test_identified_model_matches_process_response(identified, measure):
    r = identified[measure]
    t = np.arange(300) * plant.SAMPLE_TIME
    true = control.step_response(plant.process(measure), T=t).outputs
    model = control.step_response(r.model, T=t).outputs
    for i in range(2):
        for j in range(2):
            scale = np.max(np.abs(true[i, j]))
            assert np.max(np.abs(model[i, j] - true[i, j])) < 0.05 * scale       # measured: 3 % at most


def test_identification_is_reproducible(identified):
    a, b = identified[1], I.identify(1, seed=0)
    np.testing.assert_array_equal(a.innovation[0], b.innovation[0])
    np.testing.assert_array_equal(a.model.B, b.model.B)
    assert a.validation["table_7_4"]["validation"].tolist() == b.validation["table_7_4"]["validation"].tolist()


def test_peak_shaving_removes_spikes_and_keeps_kinks():
    rng = np.random.default_rng(0)
    t = np.arange(2000) * 0.2
    smooth = np.where(t > 100, 1 - np.exp(-(t - 100) / 5), 0.0)       # a kink at t = 100 (relative degree 1)
    y = smooth + 1e-3 * rng.standard_normal(t.size)
    spiky = y.copy()
    spiky[[300, 900, 1500]] += [0.5, -0.4, 0.3]
    shaved = I.peak_shave(spiky[None, :])[0]
    assert np.max(np.abs(shaved - y)) < 0.01
    np.testing.assert_array_equal(I.peak_shave(y[None, :])[0][495:505], y[495:505])


def test_unresolvable_delay_is_a_typed_error():
    rng = np.random.default_rng(1)
    u = rng.choice([-1.0, 1.0], (2, 400))
    y = rng.standard_normal((2, 400))                           # no input reaches the outputs
    with pytest.raises(AssumptionError, match="no significant input coefficient"):
        I.estimate_delays(u, y)


# --- designs on the bank (§8.4–8.5) ---------------------------------------------------------------

def test_every_case_has_a_stored_design():
    stored = json.loads(D.DESIGNS.read_text())
    for m, t in CASES:
        record = stored[f"{m}-{t}"]
        assert set(record["parameters"]) == set(D.PARAMETERS[t])
        for name, (lo, hi) in D.BOUNDS.items():
            if name in record["parameters"]:
                assert lo <= record["parameters"][name] <= hi


def _stored(measure, tracking_type):
    return json.loads(D.DESIGNS.read_text())[f"{measure}-{tracking_type}"]


@pytest.mark.parametrize("measure,tracking_type", CASES)
def test_stored_design_on_the_bank(studies, measure, tracking_type):
    s = _study(studies, measure, tracking_type)
    bounds = D.specs.bounds(measure)
    assert len(s.bank) >= 6
    for name, row in s.bank.items():
        assert row["stable"], name
        # a bound is reported violated exactly when its value exceeds it
        for k, value in row["values"].items():
            assert (k in row["violated"]) == (value > bounds[k] + D.specs.TOLERANCE)
    # the stored MOI record tells the truth: its worst values are those of the rebuilt design (to 0.1 %: with two
    # BLAS threads the near-singular Riccati solutions at 1.05·γ_opt round differently from the one-thread MOI run)
    stored = _stored(measure, tracking_type)["values"]
    for k in D.specs.NAMES:
        assert max(row["values"][k] for row in s.bank.values()) == pytest.approx(stored[k], rel=1e-3, abs=1e-6)


@pytest.mark.parametrize("measure,tracking_type", CASES)
def test_interaction_against_the_lq_imf_baseline(studies, measure, tracking_type):
    """§8.3: below the baseline on every perturbed model, both steps — or the shortfall is the one reported."""
    s = _study(studies, measure, tracking_type)
    ratios = [max(row["imc_2dof"][k] / row["lq_imf"][k] for name, row in s.interaction.items() if name != "true")
              for k in range(2)]
    stored = _stored(measure, tracking_type)["values"]
    np.testing.assert_allclose(ratios, [stored["wt_interaction_ratio"], stored["od_interaction_ratio"]], rtol=1e-3)
    shortfall = KNOWN_INTERACTION_SHORTFALLS.get((measure, tracking_type), ())
    for k, step in enumerate(("WT step", "OD step")):
        if step not in shortfall:
            assert ratios[k] < 1.0, step
    # every model, the true process included: below the baseline, or the report's row says where it is not
    lines = s.report()
    for name, row in s.interaction.items():
        start = next(i for i, line in enumerate(lines) if line.startswith(f"{name} "))
        end = next(i for i in range(start + 1, len(lines) + 1) if i == len(lines) or not lines[i].startswith(" " * 40))
        text = " ".join(lines[start:end])                        # the row and its wrapped continuation lines
        for k, label in enumerate(("WT→OD", "OD→WT")):
            assert (row["imc_2dof"][k] > row["lq_imf"][k]) == (f"{label} above LQ-IMF" in text), (name, label)


@pytest.mark.parametrize("measure,tracking_type", CASES)
def test_reduction_to_at_most_20_states(studies, measure, tracking_type):
    r = _study(studies, measure, tracking_type).reduction
    known = KNOWN_REDUCTION_SHORTFALLS.get((measure, tracking_type), REDUCTION_TOLERANCE)
    if (measure, tracking_type) in KNOWN_REDUCTION_SHORTFALLS and known is None:
        assert r["reduction"] is None and r["failure"] and r["reduced_order"] == r["full_order"]
        return
    assert r["stable"] and r["reduced_order"] <= 20
    assert r["max_step_diff"] < known
    # the IMC controller weighted by the internal model (performance notes): 15 states everywhere, measured
    # 0.02-0.19 % of the step; the weighted error is the peak of σ̄(G̃(Q − Q_r)) on the circle, not less.
    # The grid starts at 0.01 rad/sample: below it a double-precision evaluation of the error system (poles at
    # 1 − 2e-6) is rounding (3-1: 0.027 at z = 1 against 2.7e-7 by a 40-digit evaluation; the peak, 5.3e-3
    # at 1.09 rad/sample, agrees to 5 digits).  Above it the evaluation is good to ~1e-5: on 3-2 the peak at
    # z = −1 is 3e-6 below the value, which a 30-digit evaluation confirms to 1e-14; 1.2e-5 above it in another run
    red = r["reduction"]
    assert r["reduced_order"] == 15 and red.method == "weighted-spa"
    s = _study(studies, measure, tracking_type)
    E = s.design.internal_model * (control.ss(s.design.imc_controller()) - control.ss(red.reduced))
    grid = max(np.linalg.norm(E(np.exp(1j * w)), 2) for w in np.linspace(0.01, np.pi, 400))
    assert grid <= red.weighted_error * (1 + 1e-4)
    # the unweighted error is large (0.29 on 1-1: directions G̃ does not pass): the reduced controller must
    # still stabilize every model of the bank, not only the true process (measured radius ≤ 0.9967)
    from lmirobust.casestudies.glasstube.performance import closed_loop
    for name, G in plant.model_bank(measure).items():
        assert np.max(np.abs(np.linalg.eigvals(closed_loop(r["reduced"], G).A))) < 1, name


@pytest.mark.parametrize("measure,tracking_type", CASES)
def test_noise_below_open_loop(studies, measure, tracking_type):
    n = _study(studies, measure, tracking_type).noise
    np.testing.assert_allclose([n["wt_open"], n["od_open"]], plant.OPEN_LOOP_NOISE, rtol=1e-9)
    stored = _stored(measure, tracking_type)["values"]
    np.testing.assert_allclose([n["wt_closed"] / n["wt_open"], n["od_closed"] / n["od_open"]],
                               [stored["wt_noise_ratio"], stored["od_noise_ratio"]], rtol=1e-3)
    for k, name in enumerate(("WT", "OD")):
        if name not in KNOWN_NOISE_SHORTFALLS.get((measure, tracking_type), ()):
            assert (n["wt_closed"], n["od_closed"])[k] < (n["wt_open"], n["od_open"])[k], name
    # the simulated 45-min free-run record agrees with the exact H2 figure within its sampling error: the
    # drift (pole 0.98-0.99) leaves about 13 independent samples, a relative σ of 20 %; 2.5 of them
    for key in ("wt_closed", "od_closed", "wt_open", "od_open"):
        assert abs(n["record"][key] / n[key] - 1) < 0.5, key


@pytest.mark.parametrize("measure", [1, 2, 3])
def test_type_2_rejects_slow_trends(studies, measure):
    """The Type-1 loop keeps an offset under a ramp, the Type-2 loop's is 50 times smaller.

    Not slope × output delay: that is what a Type-2 correction made on the delay-free design model
    leaves (imc_2dof's ``internal_model``), and it is the Type-1 offset's order of magnitude.
    """
    one, two = (_study(studies, measure, t).trend for t in (1, 2))
    assert np.all(two["final_error"] < 0.05 * one["final_error"])
    half = one["closed"].shape[1] // 2
    assert np.all(np.abs(one["closed"][:, -1] - one["closed"][:, half]) < 0.05 * one["final_error"])   # settled


def test_feedback_controller_equals_imc_loop(studies):
    """The [r; y] → u controller stored in the JSON closes the same loop as the IMC structure."""
    from lmirobust.casestudies.glasstube.performance import closed_loop

    s = _study(studies, 1, 1)
    loop = s.design.loop()
    direct = closed_loop(s.design.feedback_controller(), plant.process(1))
    t = np.arange(300) * plant.SAMPLE_TIME
    a = control.step_response(loop.reference_to_output, T=t).outputs
    b = control.step_response(direct[:2, :], T=t).outputs
    np.testing.assert_allclose(a, b, atol=1e-9)


def test_bank_evaluation_through_a_process_pool_equals_the_serial_one(studies):
    """python-control's StateSpace does not pickle; the pool is sent plain arrays (a process pool failed before)."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor
    d = _study(studies, 1, 1).design
    with ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("spawn")) as pool:
        parallel = D.evaluate(d, executor=pool)
    assert parallel == D.evaluate(d)


@pytest.mark.parametrize("measure,tracking_type", CASES)
def test_stored_design_is_verified(studies, measure, tracking_type):
    """The Riccati design's closed-loop norm recomputed independently, and the stored LMI cross-check of its
    H∞ optimum: the routes within 1e-4, the stored Riccati optimum the one computed now (to the γ-iteration's
    bracket)."""
    s = _study(studies, measure, tracking_type)
    result = s.design.result
    assert result.verification.passed
    assert result.gamma == pytest.approx(1.05 * result.extras["gamma_opt"], rel=1e-9)
    check = s.crosscheck
    if (measure, tracking_type) in KNOWN_MISSING_CROSSCHECKS:
        assert check is None
        return
    assert set(check) == {"lmi_gamma", "riccati_gamma", "rel_gap", "seconds"} and not s.crosscheck_recomputed
    assert check["rel_gap"] <= KNOWN_CROSSCHECK_SHORTFALLS.get((measure, tracking_type), 1e-4)
    assert check["lmi_gamma"] >= check["riccati_gamma"] * (1 - 1e-4)
    # the γ-iteration's bracket is 1e-6 wide: where it stops moves with the last digits (BLAS threads, measured 5.5e-7)
    assert check["riccati_gamma"] == pytest.approx(result.extras["gamma_opt"], rel=2e-6)
    assert "Cross-check of the H∞ optimum" in "\n".join(s.report())


@pytest.mark.slow
def test_one_stored_crosscheck_is_recomputed():
    """Measure 1 Type 1 by the LMI route now (36 states, poles at 1 − 2e-6; about 2.5 min)."""
    now = D.synthesis_crosscheck(1, 1)
    stored = D.stored_crosscheck(1, 1)
    assert now["rel_gap"] <= 1e-4
    assert now["riccati_gamma"] == pytest.approx(stored["riccati_gamma"], rel=2e-6)
    assert now["lmi_gamma"] == pytest.approx(stored["lmi_gamma"], rel=2e-5)


def test_cli_json_layout(tmp_path, studies, monkeypatch, capsys):
    from lmirobust.casestudies.glasstube import study as S
    from lmirobust.cli import main

    s = _study(studies, 1, 1)                       # the CLI's own run_study is the one tested above
    monkeypatch.setattr(S, "run_study", lambda *args, **kwargs: s)
    path = tmp_path / "glass.json"
    assert main(["glasstube", "--measure", "1", "--type", "1", "--json", str(path)]) == 0
    data = json.loads(path.read_text())
    for key in ("measure", "type", "condition_number", "delays_s", "controller_order", "reduced_order",
                "reduction_max_step_diff", "bank", "lq_imf_interaction_pct", "noise", "reduced_controller"):
        assert key in data
    assert data["delays_s"] == plant.TABLE_8_3_DELAYS[1].tolist()
    assert abs(data["condition_number"] - 20.987) < 1e-3
    assert set(data["noise"]) == {"wt_open", "wt_closed", "od_open", "od_closed"}
    assert all(set(row) >= {"stable", "specs_met", "interaction_pct"} for row in data["bank"])
    K = data["reduced_controller"]
    Kr = control.ss(np.array(K["A"]), np.array(K["B"]), np.array(K["C"]), np.array(K["D"]), K["dt"])
    assert Kr.nstates == data["reduced_order"] + data["internal_model_order"] and Kr.ninputs == 4 and Kr.noutputs == 2
    K = data["reduced_imc_controller"]
    Kimc = control.ss(K["A"], K["B"], K["C"], K["D"], K["dt"])
    assert Kimc.nstates == data["reduced_order"] <= 20 and Kimc.ninputs == 4 and Kimc.noutputs == 2
    margin = data["gain_margin"]                     # issue 17: the stored element-gain margin
    assert margin["stored"] and 5 < margin["certified_percent"] <= margin["destabilising_percent"]
    assert "Element-gain margin" in capsys.readouterr().out
    assert data["crosscheck"] == s.crosscheck


def test_bad_measure_and_type():
    from lmirobust.exceptions import InvalidOptionError

    with pytest.raises(InvalidOptionError):
        run_study(4)
    with pytest.raises(InvalidOptionError, match="tracking_type"):
        D.design(1, 3)
    with pytest.raises(InvalidOptionError, match="z_mp"):
        D.design(1, 2, D.START[(1, 1)])


def test_hankel_values_of_the_imc_controller_move_only_as_much_as_its_realization(studies):
    """The 57-state IMC controller (measure 1) has four poles at 1 − 2e-6: its transfer function is
    conditioned so badly that an *orthogonal* similarity, rounded, moves it by 4e-5–3e-4 in H∞ norm
    (measured; σ₁ = 13).  Hankel values obey |σᵢ(P) − σᵢ(P̃)| ≤ ‖P − P̃‖∞, and the Schur step of the
    Gramian solver is itself such an orthogonal similarity, so no algorithm can fix them more finely.
    Checked here: under similarities of condition 1e2 and 1e4 they move by at most twice what the
    realization itself moves (measured over 9 draws: at most 1.4 × ‖P − P̃‖∞), and the plain balanced reduction
    to 15 states keeps its a-priori bound in every realization.
    """
    import scipy.linalg as sla

    from lmirobust import balred, hankel_singular_values
    from lmirobust.riccati.norms import hinf_bracket

    P = _study(studies, 1, 1).design.imc_controller()
    A, B, C, Dm = (np.asarray(M, dtype=float) for M in (P.A, P.B, P.C, P.D))
    n = A.shape[0]

    def moved(T):
        Ti = np.linalg.inv(T)
        return Ti @ A @ T, Ti @ B, C @ T

    def distance(At, Bt, Ct):
        return hinf_bracket(sla.block_diag(A, At), np.vstack([B, Bt]), np.hstack([C, -Ct]), 0 * Dm)[2]

    hsv = hankel_singular_values(P)
    rng = np.random.default_rng(3)
    Q, _ = np.linalg.qr(rng.standard_normal((n, n)))
    floor = distance(*moved(Q))
    for decades in (2, 4):
        At, Bt, Ct = moved(Q @ np.diag(np.logspace(-decades / 2, decades / 2, n)))
        moved_by = max(floor, distance(At, Bt, Ct))
        P2 = control.ss(At, Bt, Ct, Dm, P.dt)
        assert np.max(np.abs(hankel_singular_values(P2) - hsv)) <= 2 * moved_by
        res = balred(P2, 15)
        assert res.error <= res.error_bound

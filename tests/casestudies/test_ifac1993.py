"""The IFAC 1993 benchmark: plant readings, vertices, the time-varying simulator, stored MOI designs, the CLI."""

import itertools
import json

import control
import numpy as np
import pytest

import lmirobust as lr

from lmirobust.casestudies.ifac1993 import (NOMINAL_PARAMETERS, STRESS_LEVELS, ifac1993_complete_continuous,
                                            ifac1993_nominal_continuous, ifac1993_uncertain, parameter_box,
                                            vertex_parameters)
from lmirobust.casestudies.ifac1993.benchmark import (THESIS_TABLES, benchmark_row, corner_stability,
                                                      method_controller, published_controllers)
from lmirobust.casestudies.ifac1993.designs import BOUNDS, METHOD_BOUNDS, METHODS, PEAK_STEP, stored_designs, validate
from lmirobust.casestudies.ifac1993.simulation import _schedule, simulate_benchmark, step_metrics
from lmirobust.cli import main
from lmirobust.sampled_data import sampled_step

S = control.tf("s")
STORED = [(m, int(s)) for m, levels in stored_designs().items() for s in levels]


def test_complete_plant_is_the_nominal_plant_times_the_extra_lag():
    rng = np.random.default_rng(0)
    for _ in range(5):
        p = {k: v * rng.uniform(0.8, 1.2) for k, v in NOMINAL_PARAMETERS.items()}
        Ta = rng.uniform(0.01, 0.5)
        Gt = ifac1993_complete_continuous(Ta, **p)
        G = ifac1993_nominal_continuous(**p)
        for s in 1j * rng.uniform(0.01, 30, 4):
            assert complex(np.squeeze(Gt(s))) == pytest.approx(complex(np.squeeze(G(s))) / (Ta * s + 1), rel=1e-10)
    # T_a = 0 is (4.1) itself, in the realisation of the uncertain model
    G0 = ifac1993_complete_continuous(0.0)
    Gu = ifac1993_uncertain({"K": 0.1}, dt=None).sample({"K": 1.0})
    np.testing.assert_allclose(np.asarray(G0.A), np.asarray(Gu.A), atol=1e-14)


def test_stress_boxes_are_nested_and_vertices_lie_on_them():
    for level in (1, 2):
        for k, h in STRESS_LEVELS[level].items():
            assert h <= STRESS_LEVELS[level + 1][k]
    assert STRESS_LEVELS[1]["K"] == 0 and STRESS_LEVELS[3]["K"] > STRESS_LEVELS[2]["K"] > 0
    for level in (1, 2, 3):
        box = parameter_box(level)
        thesis, corners = vertex_parameters(level), vertex_parameters(level, "corners")
        varying = sum(hi > lo for lo, hi in box.values())
        assert len(thesis) == 6 and len(corners) == 2 ** varying
        for p in thesis + corners:
            assert all(box[k][0] - 1e-12 <= v <= box[k][1] + 1e-12 for k, v in p.items())
        assert len({tuple(sorted(p.items())) for p in thesis}) == 6


def test_stress_one_parameters_are_drawn_in_the_box_and_held_between_set_point_steps():
    times = np.arange(200) * 0.1
    steps = np.array([0.0, 10.0])
    sched = _schedule(1, np.random.default_rng(1), times, 100.0, steps)
    box = parameter_box(1)
    assert all(box[k][0] <= p[k] <= box[k][1] for p in sched for k in p)
    assert sched[0] == sched[99] and sched[100] == sched[199] and sched[0] != sched[100]
    sched3 = _schedule(3, np.random.default_rng(1), times, 100.0, steps)
    assert max(abs(p["K"] - 1) for p in sched3) <= STRESS_LEVELS[3]["K"] + 1e-12


def test_simulator_without_variation_and_noise_is_the_sampled_data_step():
    K, _, _ = published_controllers(1)["pi"]
    run = simulate_benchmark(K, 1, runs=1, noise=0.0, vary=False, oversample=10)
    assert run.max_abs_u < 5                                    # no saturation: the linear loop
    step = sampled_step(ifac1993_complete_continuous(), K, duration=10.0, oversample=10)
    np.testing.assert_allclose(run.y[0, :100 * 10], step.y[:-1, 0], atol=1e-9)


def test_simulation_is_reproducible_by_seed():
    K, _, _ = published_controllers(1)["pi"]
    a, b = simulate_benchmark(K, 2, runs=3, seed=5), simulate_benchmark(K, 2, runs=3, seed=5)
    c = simulate_benchmark(K, 2, runs=3, seed=6)
    np.testing.assert_array_equal(a.y, b.y)
    assert not np.array_equal(a.y, c.y)


def test_simulation_through_an_executor_equals_the_serial_one():
    from concurrent.futures import ProcessPoolExecutor
    K, _, _ = published_controllers(1)["pi"]
    serial = simulate_benchmark(K, 3, runs=4, seed=2)
    with ProcessPoolExecutor(2) as pool:
        parallel = simulate_benchmark(K, 3, runs=4, seed=2, executor=pool)
    np.testing.assert_array_equal(serial.y, parallel.y)
    assert serial.max_rise_time == parallel.max_rise_time


def test_step_metrics_on_hand_made_signals():
    t = np.linspace(0, 20, 2001)
    r = np.where(t < 10, 1.0, -1.0)
    up = -1 + 2 * (1 - np.exp(-t / 1.5))
    down = 1 - 2 * (1 - np.exp(-(t - 10) / 1.5))
    y = np.where(t < 10, up, down)
    m = step_metrics(t, y, r)
    # from −1: 0.8 at 1.5 ln 10; −0.8 is left at 1.5 ln(2/1.8); settling at 1.5 ln 40
    assert m["rise_from_step"] == pytest.approx(1.5 * np.log(10), abs=0.011)
    assert m["rise"] == pytest.approx(1.5 * np.log(10) - 1.5 * np.log(2 / 1.8), abs=0.021)
    assert m["settling"] == pytest.approx(1.5 * np.log(40), abs=0.011)


def test_corner_stability_detects_a_destabilising_gain():
    from lmirobust.design.moi.parameterisations import two_input
    from lmirobust.systems import c2d
    stable, _ = corner_stability(two_input(c2d(0.5 + 0.2 / S, 0.1, method="bilinear")), 3)
    unstable, radius = corner_stability(two_input(c2d(6.0 + 0.2 / S, 0.1, method="bilinear")), 3)
    assert stable and not unstable and radius > 1


@pytest.mark.parametrize("method,stress", STORED, ids=[f"{m}-{s}" for m, s in STORED])
def test_stored_design_rebuilds_and_is_stable_on_every_corner(method, stress):
    K, adaptive, record = method_controller(method, stress)     # raises if the functionals moved
    stable, radius = corner_stability(K, stress)
    assert stable, f"{method} at stress {stress}: closed-loop pole modulus {radius} on a corner of the box"
    assert record["values"]["corner_radius"] < 1
    if stress < 3:
        assert record["admissible"], record["relaxation"]


@pytest.mark.parametrize("stress", [1, 2, 3])
def test_stored_designs_keep_the_limits_on_the_validation_runs(stress):
    """Independent runs (not the tables' seed 0), stored with every record and recomputed here: every design of
    levels 1–2 keeps |y| ≤ 1.5 and |u| ≤ 5; at level 3 the records say which do not (honest numbers)."""
    failed, stored_failed = {}, set()
    for method, levels in stored_designs().items():
        record = levels.get(str(stress))
        if record is None:
            continue
        assert "validation" in record, (method, stress)
        if not record["validation"]["passed"]:
            stored_failed.add(method)
        for name in [method, "adaptive"] if method == "mixsyn" else [method]:    # adaptive: mixsyn + Fig. 4.4
            check = validate(name, stress, method_controller(name, stress)[0])
            if name == method:
                assert check == pytest.approx(record["validation"], rel=1e-9), name
            if not check["passed"]:
                failed[name] = (check["max_abs_y"], check["max_abs_u"])
    if stress < 3:
        assert not failed, failed
    else:
        assert set(failed) - {"adaptive"} == stored_failed, (failed, stored_failed)


def test_design_steps_back_when_a_point_fails_validation(monkeypatch):
    """The first admissible point fails: ε₁ = ε₂ are lowered; every tightened point fails: none is kept."""
    from lmirobust.casestudies.ifac1993 import designs
    verdicts = iter([False, True])
    monkeypatch.setattr(designs, "validate", lambda *args: {"passed": next(verdicts, False)})
    start = stored_designs()["pi"]["1"]["parameters"]
    result = designs.design("pi", 1, p0=start, max_evaluations=12, tighten=2, restarts=0)
    assert result.admissible
    peak = METHOD_BOUNDS[("pi", 1)]["peak"]
    assert result.bounds["overshoot"] == result.bounds["undershoot"] == pytest.approx(peak - PEAK_STEP)
    assert result.bounds["rise_time"] == BOUNDS[1]["rise_time"]
    assert result.bounds["settling_time"] == METHOD_BOUNDS[("pi", 1)]["settling_time"]
    assert next(verdicts, "spent") == "spent"


def _rows(stress):
    rows = {}
    for method in METHODS:
        try:
            K, adaptive, _ = method_controller(method, stress)
        except lr.InvalidOptionError:                  # no stored design at this level (μ at level 3)
            continue
        rows[method] = benchmark_row(method, stress, K, adaptive=adaptive, runs=15, seed=0)[0]
    return rows


def test_level_one_every_design_keeps_the_limits_and_rises_within_2_7_s():
    rows = _rows(1)
    assert set(rows) == set(METHODS)
    for method, row in rows.items():
        assert row["within_limit"] and row["max_abs_u"] <= 5.0, method
    slow = {m: r["max_rise_time"] for m, r in rows.items() if r["max_rise_time"] > 2.7}
    assert not slow, slow


def test_level_two_rise_times_against_table_4_2():
    rows = _rows(2)
    for method, row in rows.items():
        assert row["corners_stable"], method
    no_worse = {m for m, (_, _, rise) in THESIS_TABLES[2].items() if m in rows and rows[m]["max_rise_time"] <= rise}
    assert no_worse >= {"pid", "lqg", "mixsyn", "lsdp", "lsdp-2dof"}, {m: r["max_rise_time"] for m, r in rows.items()}
    # μ misses Table 4.2's 2.7 s (docs: the frontier with the demand within ±5 is 2.80-2.86 s here), but is,
    # as in the thesis, the fastest design, paid for in peaks
    fastest_other = min(r["max_rise_time"] for m, r in rows.items() if m != "mu")
    assert rows["mu"]["max_rise_time"] < fastest_other and rows["mu"]["max_rise_time"] < 3.0, rows["mu"]
    within = {m for m, r in rows.items() if r["within_limit"]}
    assert within == set(rows), {m: r["max_abs_y"] for m, r in rows.items()}


def test_a_level_three_design_keeps_the_output_within_limits_and_rises_by_6_6_s():
    rows = _rows(3)
    assert any(r["within_limit"] and r["max_rise_time"] <= 6.6 for r in rows.values()), {
        m: (r["max_abs_y"], r["max_rise_time"]) for m, r in rows.items()}


def test_cli_json_layout(tmp_path, capsys):
    out = tmp_path / "row.json"
    assert main(["ifac93", "--stress", "1", "--method", "pi", "--runs", "3", "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert data["stress"] == 1 and len(data["rows"]) == 1
    row = data["rows"][0]
    for key in ("method", "max_overshoot", "max_undershoot", "max_rise_time", "max_settling_time", "max_abs_y",
                "max_abs_u", "runs", "controller"):
        assert key in row
    assert row["method"] == "pi" and row["runs"] == 3
    K = row["controller"]
    assert set(K) == {"A", "B", "C", "D", "dt"} and np.array(K["B"]).shape[1] == 2 and K["dt"] == 0.1
    assert "pi" in capsys.readouterr().out


def test_cli_table_prints_every_method_beside_the_thesis(tmp_path, capsys):
    out = tmp_path / "table.json"
    assert main(["ifac93", "--table", "1", "--runs", "2", "--json", str(out), "--plot", str(tmp_path / "F.png")]) == 0
    text = capsys.readouterr().out
    assert "thesis" in text and "pi (4.42)" in text
    methods = [r["method"] for r in json.loads(out.read_text())["rows"]]
    assert set(methods) <= set(METHODS) and "lqg" in methods
    # --plot with --table: one figure per method (it used to plot the first method only, silently)
    assert sorted(p.name for p in tmp_path.glob("F-*.png")) == sorted(f"F-{m}.png" for m in set(methods))


def test_cli_refuses_an_unknown_method_and_a_missing_stress(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["ifac93", "--stress", "1", "--method", "fuzzy"])
    assert exc.value.code == 2
    assert main(["ifac93", "--method", "pi"]) == 2
    assert main(["ifac93", "--table", "1", "--method", "pi"]) == 2          # --method would be ignored
    assert "--method is for one design" in capsys.readouterr().err


def _response(sys, theta):
    return np.atleast_2d(sys(np.exp(1j * theta)))


def test_ifac1993_lft_equals_the_transfer_function_4_1(rng):
    from lmirobust.casestudies import ifac1993_nominal_continuous, ifac1993_uncertain

    G = ifac1993_uncertain({"K": 0.2, "T1": 0.5, "T2": 0.05, "w0": 1.0, "zeta": 0.1}, dt=0.1)
    assert set(G.repetitions) == {"K", "T1", "T2", "w0", "zeta"}
    for _ in range(3):
        values = {"K": rng.uniform(0.8, 1.2), "T1": rng.uniform(4.5, 5.5), "T2": rng.uniform(0.35, 0.45),
                  "w0": rng.uniform(4, 6), "zeta": rng.uniform(0.2, 0.4)}
        direct = control.sample_system(control.ss(ifac1993_nominal_continuous(**values)), 0.1, method="bilinear")
        for theta in (0.01, 0.5, 2.0):
            assert abs(_response(G.sample(values), theta) - _response(direct, theta)).max() < 1e-10
    with pytest.raises(lr.InvalidOptionError, match="unknown parameters"):
        ifac1993_uncertain({"gain": 0.1})


def test_design_problem_refuses_an_unknown_method():
    from lmirobust.casestudies.ifac1993.designs import design_problem

    with pytest.raises(lr.InvalidOptionError, match="unknown method"):
        design_problem("fuzzy", 1)


def test_nominal_plant_is_the_transfer_function_4_1():
    from conftest import resonant_lag_plant

    from lmirobust.casestudies import ifac1993_nominal

    np.testing.assert_allclose(lr.hinf_norm(ifac1993_nominal(0.1) - resonant_lag_plant(0.1)).value, 0.0, atol=1e-12)


# --- the LMI route on the stored designs (--crosscheck) ---------------------------------------------------

def test_every_stored_synthesis_step_is_solved_by_both_routes_within_1e_4():
    for method, records in stored_designs().items():
        for stress, record in records.items():
            check = record["crosscheck"]
            if method in ("pi", "pid"):
                assert check is None, (method, stress)
            else:
                assert set(check) == {"lmi_gamma", "riccati_gamma", "rel_gap", "seconds"}
                assert check["rel_gap"] <= 1e-4, (method, stress, check)


def test_one_stored_crosscheck_is_recomputed():
    from lmirobust.casestudies.ifac1993.designs import synthesis_crosscheck

    stored = stored_designs()["mixsyn"]["1"]["crosscheck"]
    now = synthesis_crosscheck("mixsyn", 1)
    assert now["riccati_gamma"] == pytest.approx(stored["riccati_gamma"], rel=1e-7)
    assert now["lmi_gamma"] == pytest.approx(stored["lmi_gamma"], rel=1e-6)
    assert now["rel_gap"] <= 1e-4


def test_cli_crosscheck_prints_both_levels_and_stores_them_in_the_rows(tmp_path, capsys):
    out = tmp_path / "cc.json"
    assert main(["ifac93", "--stress", "1", "--method", "lsdp", "--runs", "2", "--crosscheck", "--json",
                 str(out)]) == 0
    text = capsys.readouterr().out
    assert "LMI 2.28603" in text and "Riccati 2.28603" in text and "gap" in text
    row = json.loads(out.read_text())["rows"][0]
    assert row["crosscheck"]["rel_gap"] <= 1e-4 and row["crosscheck"]["seconds"] > 0


@pytest.mark.parametrize("stress", [1, 2, 3])
@pytest.mark.parametrize("method", ["mixsyn", "adaptive"])
def test_mixsyn_tracks_a_constant_set_point_at_the_nominal_plant(method, stress):
    """|y(∞) − r| ≤ 1e-4 at the nominal plant: W₁'s near-integrator (ε = NEAR_INTEGRATOR = 1e-5 rad/s) leaves
    ≈ 2e-5 (it was 1.9e-3 with ε = 1e-3).  The steady state from the loop's DC gains, y = g K_r/(1 − g K_y)
    with g = G(0) and K = [K_r, K_y] at z = 1, and again from the simulation's initial steady state."""
    K, adaptive, _ = method_controller(method, stress)
    g = float(np.real(control.dcgain(ifac1993_complete_continuous())))
    Kr, Ky = np.real(np.atleast_2d(K(1.0))).ravel()
    y = g * Kr / (1.0 - g * Ky)
    assert abs(y - 1.0) <= 1e-4, y
    run = simulate_benchmark(K, stress, runs=1, noise=0.0, vary=False, adaptive=adaptive, duration=1.0)
    assert run.y[0, 0] == pytest.approx(-y, abs=1e-8)       # the runs start at rest at r = −1


def test_worst_case_column_over_the_level_2_box(tmp_path):
    """``--worst-case``: the worst frozen-parameter step of the box, at least every one of the 32 corners
    (simulated here one by one); the stored level-2 LSDP design exceeds |y| = 1.5 there (issue: robust over
    the whole box), at T1 4.7, T2 0.5, ω0 2.5, K 1.15."""
    import itertools

    from lmirobust.casestudies.ifac1993 import benchmark as Bm
    from lmirobust.casestudies.ifac1993.plant import ifac1993_complete_continuous, parameter_box
    from lmirobust.design.moi import functionals as F
    from lmirobust.sampled_data import sampled_step

    out = tmp_path / "wc.json"
    assert main(["ifac93", "--stress", "2", "--method", "lsdp", "--runs", "2", "--worst-case", "--json",
                 str(out)]) == 0
    worst = json.loads(out.read_text())["rows"][0]["worst_case"]
    assert set(worst) == {"max_abs_y", "max_abs_u", "max_rise_time", "parameters"}
    # the stored worst case (regenerate --worst-case) is what this recomputation gives
    assert main(["ifac93", "--stress", "2", "--method", "lsdp", "--runs", "2", "--json", str(out)]) == 0
    stored = json.loads(out.read_text())["rows"][0]["worst_case"]
    for key in ("max_abs_y", "max_abs_u", "max_rise_time"):
        assert stored[key] == pytest.approx(worst[key], rel=1e-6), key
    K = Bm.method_controller("lsdp", 2).controller
    box = parameter_box(2)
    corners = [dict(zip(box, c)) for c in itertools.product(*box.values())]
    peaks = [F.max_abs_output(sampled_step(ifac1993_complete_continuous(**p), K, duration=20.0)) for p in corners]
    assert len(corners) == 32 and worst["max_abs_y"] >= max(peaks) - 1e-9
    assert worst["max_abs_y"] > 1.5
    assert worst["parameters"]["w0"] == pytest.approx(2.5) and worst["parameters"]["K"] == pytest.approx(1.15)


def test_every_stored_design_has_a_held_out_validation():
    """``regenerate --holdout``: 1000 time-varying runs with a seed no design step used (the tables use 0, the
    MOI acceptance 1993), stored per record and carried by the JSON rows as ``validation``."""
    from lmirobust.casestudies.ifac1993 import benchmark as Bm
    from lmirobust.casestudies.ifac1993.designs import HOLDOUT, VALIDATION

    assert HOLDOUT["seed"] not in (0, VALIDATION["seed"]) and HOLDOUT["runs"] >= 1000
    records = stored_designs()
    for method, levels in records.items():
        for stress, record in levels.items():
            holdout = record["holdout"]
            assert (holdout["runs"], holdout["seed"]) == (HOLDOUT["runs"], HOLDOUT["seed"]), (method, stress)
            assert holdout["passed"] == (holdout["max_abs_y"] <= 1.5 and holdout["max_abs_u"] <= 5.0), (method, stress)
    # the first 50 of those runs, recomputed, cannot be worse than all 1000 stored
    K = Bm.method_controller("lsdp", 2).controller
    again = validate("lsdp", 2, K, runs=50, seed=HOLDOUT["seed"])
    assert again["max_abs_y"] <= records["lsdp"]["2"]["holdout"]["max_abs_y"] * (1 + 1e-9)


def _sampled_radius(K, values):
    """Spectral radius of the frozen ZOH loop (4.2) at parameter values, closed by the simulator's own map."""
    from lmirobust.sampled_data import closed_loop_at_samples

    return lr.spectral_radius(closed_loop_at_samples(ifac1993_complete_continuous(**values), K).A)


@pytest.mark.parametrize("method,stress", STORED)
def test_stored_margin_of_the_sampled_loop_holds_on_a_grid_and_is_destabilised_where_it_says(method, stress, rng):
    """``zoh_margin`` (``regenerate --margins``): every corner and 40 random points of certified·box give a stable
    ZOH loop; the worst parameters put a pole on the circle (stable at 99.9 %, unstable at 100.1 % of the ray).
    Level 1: the whole box is certified."""
    record = stored_designs()[method][str(stress)]["zoh_margin"]
    lower, upper = record["certified"], record["destabilising"]
    assert 0 < lower <= upper
    if stress == 1:
        assert lower >= 1
    K = method_controller(method, stress).controller
    half = {k: v for k, v in STRESS_LEVELS[stress].items() if v > 0}
    corners = list(itertools.product((-1.0, 1.0), repeat=len(half)))
    points = corners + [tuple(rng.uniform(-1, 1, len(half))) for _ in range(40)]
    radii = [_sampled_radius(K, {**NOMINAL_PARAMETERS, **{k: NOMINAL_PARAMETERS[k] + lower * h * d
                                                         for (k, h), d in zip(half.items(), p)}}) for p in points]
    assert max(radii) < 1
    worst = record["worst_parameters"]

    def toward(scale):
        return {k: NOMINAL_PARAMETERS[k] + scale * (worst.get(k, NOMINAL_PARAMETERS[k]) - NOMINAL_PARAMETERS[k])
                for k in NOMINAL_PARAMETERS}
    assert _sampled_radius(K, toward(0.999)) < 1 <= _sampled_radius(K, toward(1.001))


def test_margins_flag_certifies_the_sampled_loop_now(monkeypatch):
    """``ifac93 --margins`` recomputes ``zoh_margin`` for each row by ``parametric_margin`` (here one level, to be
    quick); the row carries the certificate's [certified, destabilising] and the table shows it."""
    from lmirobust.casestudies.ifac1993 import benchmark as Bm, study

    real = Bm.parametric_margin
    calls = []

    def one_level(K, stress):
        calls.append(stress)
        return real(K, stress, level=0.5)
    monkeypatch.setattr(Bm, "parametric_margin", one_level)
    report = study.run_study(1, ["pi"], runs=1, margins=True)
    row = report.rows[0]
    assert calls == [1] and row["zoh_margin"][0] == 0.5
    assert row["zoh_margin"][1] == pytest.approx(stored_designs()["pi"]["1"]["zoh_margin"]["destabilising"], rel=1e-9)

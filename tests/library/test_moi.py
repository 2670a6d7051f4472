"""The method of inequalities: the moving boundaries process, the functionals, the sampled-data loop."""

from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

import control
import numpy as np
import pytest

import lmirobust as lr
from lmirobust.design.moi import functionals as F
from lmirobust.design.moi import Inequality, moi, on_step
from lmirobust.design.moi.parameterisations import PARAMETERISATIONS, PI, two_input
from lmirobust.sampled_data import closed_loop_at_samples, error_feedback, sampled_step
from conftest import resonant_lag_continuous, resonant_lag_corners, resonant_lag_plant

S = control.tf("s")
SCHEMES = ("simplex", "rosenbrock")


# ---------------------------------------------------------------- MBP on analytic sets

def _disc(centre, radius):
    return Inequality("disc", lambda p: (p["x"] - centre[0]) ** 2 + (p["y"] - centre[1]) ** 2, radius**2)


@pytest.mark.parametrize("scheme", SCHEMES)
def test_mbp_finds_a_point_of_a_known_admissible_region(scheme):
    ineqs = [_disc((2.0, 3.0), 0.5), Inequality("halfplane", lambda p: p["x"] + p["y"], 5.2, rigid=False)]
    res = moi(ineqs, {"x": -4.0, "y": -4.0}, {"x": (-5, 5), "y": (-5, 5)}, scheme=scheme, seed=3)
    x, y = res.parameters["x"], res.parameters["y"]
    assert res.admissible and not res.relaxation
    assert (x - 2) ** 2 + (y - 3) ** 2 <= 0.25 and x + y <= 5.2
    # the accepted moves never made a satisfied inequality violated or a violated one worse (4.9)
    values = [np.array(list(m.values.values())) for m in res.history]
    bounds = np.array([0.25, 5.2])
    for before, after in zip(values, values[1:]):
        moving = np.where(before <= bounds, bounds, before)
        assert np.all(after <= moving + 1e-12)


@pytest.mark.parametrize("scheme", SCHEMES)
def test_a_budget_smaller_than_one_iteration_keeps_the_progress_made(scheme):
    """The simplex iteration spends up to 40q trials; a budget that ends inside it keeps its best move."""
    names = ("a", "b", "c", "d")
    ineqs = [Inequality("distance", lambda p: sum((p[k] - 1.17) ** 2 for k in names), 1e-8)]
    start = dict.fromkeys(names, -3.3)
    res = moi(ineqs, start, dict.fromkeys(names, (-5.0, 5.0)), scheme=scheme, max_evaluations=60)
    assert res.evaluations <= 61 and not res.admissible
    assert res.history and res.values["distance"] < 0.5 * 4 * 4.47 ** 2    # moved, and the result says where


@pytest.mark.parametrize("scheme", SCHEMES)
def test_an_empty_admissible_set_ends_with_a_relaxation_report(scheme):
    ineqs = [Inequality("x below -1", lambda p: p["x"], -1.0), Inequality("x above 1", lambda p: -p["x"], -1.0,
                                                                          rigid=False)]
    res = moi(ineqs, {"x": 0.3}, {"x": (-5, 5)}, scheme=scheme, max_evaluations=500)
    assert not res.admissible
    assert res.evaluations < 500                          # stopped by stalling, not by the budget
    assert {r.name for r in res.relaxation} == {"x below -1", "x above 1"}
    assert sum(r.excess for r in res.relaxation) == pytest.approx(2.0, abs=1e-6)   # x anywhere: excesses sum to 2
    assert not res.relaxation[0].rigid                    # relaxable bounds are listed first
    assert "relax" in res.report()


@pytest.mark.parametrize("scheme", SCHEMES)
def test_stage_one_from_an_unstable_start(scheme):
    # "poles" 2 − a: a stability point needs a > 1; the admissible set is |a − 3| ≤ 0.1
    res = moi([Inequality("near 3", lambda p: abs(p["a"] - 3), 0.1)], {"a": -2.0}, {"a": (-5, 5)},
              stability=lambda p: abs(2 - p["a"]), scheme=scheme)
    assert res.admissible and abs(res.parameters["a"] - 3) <= 0.1
    assert res.stage1_evaluations > 1
    assert [m.stage for m in res.history][0] == 1 and res.history[-1].stage == 2


def test_log_scale_and_bounds_are_respected():
    res = moi([Inequality("f", lambda p: abs(np.log10(p["w"]) - 2.5), 0.05)], {"w": 1.0}, {"w": (0.1, 1e4)},
              log_scale=True, seed=0)
    assert res.admissible and 0.1 <= res.parameters["w"] <= 1e4


def test_seeded_runs_are_reproducible():
    ineqs = [_disc((1.0, -2.0), 0.2)]
    runs = [moi(ineqs, {"x": 3.0, "y": 3.0}, {"x": (-5, 5), "y": (-5, 5)}, seed=7) for _ in range(2)]
    assert runs[0].parameters == runs[1].parameters and runs[0].evaluations == runs[1].evaluations


def test_bad_inputs_are_typed_errors():
    ineq = [_disc((0.0, 0.0), 1.0)]
    with pytest.raises(lr.InvalidOptionError, match="lower bound"):
        moi(ineq, {"x": 0.0, "y": 0.0}, {"x": (1, -1), "y": (-1, 1)})
    with pytest.raises(lr.InvalidOptionError, match="outside its bounds"):
        moi(ineq, {"x": 3.0, "y": 0.0}, {"x": (-1, 1), "y": (-1, 1)})
    with pytest.raises(lr.AssumptionError, match="NaN"):
        moi([Inequality("bad", lambda p: float("nan"), 1.0)], {"x": 0.0}, {"x": (-1, 1)})
    with pytest.raises(lr.InvalidOptionError, match="scheme"):
        moi(ineq, {"x": 0.0, "y": 0.0}, {"x": (-1, 1), "y": (-1, 1)}, scheme="genetic")
    with pytest.raises(lr.InvalidOptionError, match="positive"):
        moi(ineq, {"x": 1.0, "y": 0.0}, {"x": (0, 2), "y": (-1, 1)}, log_scale=["x"])


# ---------------------------------------------------------------- design mode

def _pi_problem():
    G = resonant_lag_plant(0.1)
    ineqs = [Inequality("overshoot", on_step(F.overshoot), 1.2), Inequality("undershoot", on_step(F.undershoot), 1.3),
             Inequality("rise", on_step(F.rise_time), 6.0, rigid=False)]
    return PI(G), ineqs, resonant_lag_corners(1.0)


def test_a_failing_design_step_is_a_rejected_trial():
    par, ineqs, plants = _pi_problem()

    def sometimes_infeasible(p):
        if p["kp"] > 1.0:
            raise lr.InfeasibleError("γ not reached")
        return par(p)

    res = moi(ineqs, {"kp": 0.5, "ki": 0.2}, par.bounds(), design=sometimes_infeasible, plants=plants,
              log_scale=True, seed=1, max_evaluations=150)
    assert res.rejected > 0 and "InfeasibleError" in res.last_rejection
    assert res.parameters["kp"] <= 1.0


def test_design_mode_from_an_unstable_start_reaches_a_stability_point():
    par, ineqs, plants = _pi_problem()
    start = {"kp": 8.0, "ki": 5.0}                       # destabilises the loop
    assert max(abs(np.linalg.eigvals(closed_loop_at_samples(plants[0], par(start).controller).A))) > 1
    res = moi(ineqs, start, par.bounds(), design=par, plants=plants, log_scale=True, seed=0, max_evaluations=300)
    assert res.stability_point and res.stage1_evaluations > 1
    assert res.admissible


@pytest.mark.parametrize("pool_type", [ThreadPoolExecutor, ProcessPoolExecutor])
def test_executor_gives_the_serial_result(pool_type):
    par, ineqs, plants = _pi_problem()
    args = dict(design=par, plants=plants, log_scale=True, seed=2, max_evaluations=40)
    serial = moi(ineqs, {"kp": 0.4, "ki": 0.1}, par.bounds(), **args)
    with pool_type(2) as pool:           # a process pool needs picklable trials (StateSpace is not)
        parallel = moi(ineqs, {"kp": 0.4, "ki": 0.1}, par.bounds(), executor=pool, **args)
    assert serial.parameters == parallel.parameters and serial.values == parallel.values


def test_a_dask_client_works_through_the_executor_interface():
    distributed = pytest.importorskip("distributed")
    par, ineqs, plants = _pi_problem()
    args = dict(design=par, plants=plants, log_scale=True, seed=2, max_evaluations=30)
    serial = moi(ineqs, {"kp": 0.4, "ki": 0.1}, par.bounds(), **args)
    with distributed.Client(processes=False, n_workers=1, threads_per_worker=2, dashboard_address=None) as client:
        parallel = moi(ineqs, {"kp": 0.4, "ki": 0.1}, par.bounds(), executor=client.get_executor(), **args)
    assert serial.parameters == parallel.parameters and serial.values == parallel.values


@pytest.mark.parametrize("name", sorted(PARAMETERISATIONS))
def test_every_parameterisation_gives_a_stabilising_two_input_controller_at_its_start(name):
    par = PARAMETERISATIONS[name](resonant_lag_plant(0.1))
    K = par(par.p0).controller
    assert K.ninputs == 2 and K.noutputs == 1 and K.dt == 0.1
    G = resonant_lag_continuous()
    loop = closed_loop_at_samples(G, K)
    assert max(abs(np.linalg.eigvals(loop.A))) < 1
    # zero steady-state error: r → y has unit gain at z = 1
    assert np.real(np.squeeze(control.ss(loop.A, loop.B, loop.C[:1], loop.D[:1], 0.1)(1.0))) == pytest.approx(1, abs=2e-3)


# ---------------------------------------------------------------- functionals against closed forms

def test_first_order_lag_rise_and_settling_times():
    tau = 1.7
    resp = sampled_step(1 / (tau * S + 1), dt=0.01, oversample=10, duration=20)
    # y = −1 + 2(1 − e^{−t/τ}): y = 0.8 at τ ln 10, |y − 1| = 0.05 at τ ln 40
    assert F.rise_time(resp) == pytest.approx(tau * np.log(10), abs=1e-5)
    assert F.settling_time(resp) == pytest.approx(tau * np.log(40), abs=1e-5)
    assert F.overshoot(resp) == pytest.approx(1 - 2 * np.exp(-20 / tau), abs=1e-12)
    assert F.undershoot(resp) == pytest.approx(1.0)
    assert F.iae(resp) == pytest.approx(2 * tau, rel=1e-4)


@pytest.mark.parametrize("zeta", [0.2, 0.5, 0.7])
def test_second_order_overshoot(zeta):
    wn = 2.0
    resp = sampled_step(wn**2 / (S**2 + 2 * zeta * wn * S + wn**2), dt=0.01, oversample=20, duration=15)
    peak = 1 + 2 * np.exp(-np.pi * zeta / np.sqrt(1 - zeta**2))   # the step is of height 2
    assert F.overshoot(resp) == pytest.approx(peak, abs=1e-6)


def test_bandwidth_and_peaks_of_a_discrete_loop():
    G = resonant_lag_plant(0.1)
    K = lr.c2d(0.5 + 0.2 / S, 0.1, method="bilinear")
    loop = lr.feedback_loop(G, K)
    bw = F.bandwidth(loop.T)
    assert abs(np.squeeze(loop.T(np.exp(1j * bw * 0.1)))) == pytest.approx(np.sqrt(0.5), rel=1e-6)
    assert F.peak_sensitivity(loop) == pytest.approx(lr.hinf_norm(loop.S).value, rel=1e-6)
    assert F.peak_complementary_sensitivity(loop) >= 1.0


# ---------------------------------------------------------------- the sampled-data simulator

def test_sampled_step_equals_python_control_at_and_between_samples():
    G = control.ss(resonant_lag_continuous())
    K = lr.c2d(2.3 + 0.52 / S, 0.1, method="bilinear")
    resp = sampled_step(G, error_feedback(K), duration=10, oversample=10)
    # sample instants: the ZOH-discretised loop (python-control)
    T = control.feedback(control.sample_system(G, 0.1, "zoh") * K, 1)
    k = np.arange(101)
    ref = control.forced_response(T, k * 0.1, np.full(101, 2.0)).outputs - 1
    np.testing.assert_allclose(resp.y[resp.samples, 0], ref, atol=1e-9)
    # between samples: the plant sampled at dt/10 (exact for the held input) driven by our held input
    h = 0.01
    Gh = control.sample_system(G, h, "zoh")
    x0 = -np.linalg.solve(np.asarray(G.A), np.asarray(G.B)[:, 0] * -1.0)       # steady state at u = −1/G(0) = −1
    fine = control.forced_response(Gh, resp.t, resp.u[:, 0], X0=x0)
    np.testing.assert_allclose(fine.outputs, resp.y[:, 0], atol=1e-9)


def test_a_one_dof_controller_and_its_two_input_form_agree():
    K = lr.c2d(1.0 + 0.3 / S, 0.1, method="bilinear")
    a, b = error_feedback(K), two_input(K)
    np.testing.assert_allclose(np.squeeze(a(0.3 + 0.4j)), np.squeeze(b(0.3 + 0.4j)), atol=1e-12)


def test_two_input_form_with_a_prefilter_is_K_F_and_minus_K():
    K = lr.c2d(1.0 + 0.3 / S, 0.1, method="bilinear")
    Fp = lr.c2d((0.2 * S + 1) / (0.5 * S + 1), 0.1, method="bilinear")
    both = two_input(K, Fp)
    z = np.exp(0.7j * 0.1)
    got = np.squeeze(both(z))
    want = [complex(np.squeeze(K(z))) * complex(np.squeeze(Fp(z))), -complex(np.squeeze(K(z)))]
    np.testing.assert_allclose(got, want, rtol=1e-12)


def test_step_functionals_are_invariant_under_state_coordinates_of_plant_and_controller():
    from lmirobust.design.moi.cases import stability_functional, worst_over_plants
    from lmirobust.design.moi.parameterisations import LQG
    rng = np.random.default_rng(11)

    def transformed(sys, cond):
        n = sys.nstates
        U, _ = np.linalg.qr(rng.standard_normal((n, n)))
        V, _ = np.linalg.qr(rng.standard_normal((n, n)))
        T = U @ np.diag(np.logspace(0, np.log10(cond), n)) @ V
        Ti = np.linalg.inv(T)
        return control.StateSpace(Ti @ sys.A @ T, Ti @ sys.B, sys.C @ T, sys.D, sys.dt)

    built = LQG(resonant_lag_plant(0.1))(LQG.p0)
    plants = resonant_lag_corners(1.5)
    funcs = [on_step(F.overshoot), on_step(F.undershoot), on_step(F.rise_time), on_step(F.settling_time),
             on_step(F.max_abs_input), stability_functional]
    ref = worst_over_plants(built, plants, funcs, 30.0, 10)
    moved = worst_over_plants(type(built)(transformed(built.controller, 1e4), built.values),
                              [transformed(control.ss(P), 1e3) for P in plants], funcs, 30.0, 10)
    np.testing.assert_allclose(moved, ref, rtol=1e-7)

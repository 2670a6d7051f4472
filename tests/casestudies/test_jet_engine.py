"""The jet-engine study (thesis §9.6.2, surrogate): its plant, specifications, failure scenario, CLI and figures."""


import control
import numpy as np
import pytest

import lmirobust as lr


# --- the jet engine (§9.6.2) --------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def jet_design():
    from lmirobust.casestudies import jet_engine as J

    return J.design(method="riccati", check=False)


def test_jet_engine_surrogate_has_the_printed_properties():
    from lmirobust.casestudies import jet_engine as J

    G = J.jet_engine_continuous()
    poles = np.sort_complex(np.linalg.eigvals(np.asarray(G.A)))
    assert np.allclose(np.sort(poles.real), [-78.7, -10.5, -4.8, -4.8])
    assert G.noutputs == G.ninputs == 3
    zeros = control.zeros(G)
    assert np.all(np.real(zeros) < 0)                      # minimum phase
    assert J.jet_engine().dt == pytest.approx(0.02)
    Ka = J.align_gain(np.asarray(G(10j)))
    M = np.asarray(G(10j)) @ Ka
    assert np.allclose(np.abs(np.diag(M)), 1.0, atol=0.35)


def test_jet_engine_specifications_are_reported(jet_design):
    from lmirobust.casestudies import jet_engine as J

    specs = J.specifications(jet_design)
    assert set(specs) == {"steady_state_error", "interaction", "tracking_bandwidth", "Ti_rolloff_start_dB",
                          "Ti_at_30_dB", "diagnostic_tracking_dB", "command_rejection", "command_transient"}
    for spec in specs.values():
        assert set(spec) == {"value", "bound", "pass"}
    # the stored weights (MOI against these specifications with margins) meet every one of them
    assert all(spec["pass"] for spec in specs.values()), specs


def test_jet_engine_failure_scenario_and_reduction(jet_design):
    from lmirobust.casestudies import jet_engine as J

    sc = J.failure_scenario(jet_design)
    t = sc["t"]
    before = t < J.SCENARIO["step_failure_time"]
    assert np.max(np.abs(sc["eta"][:, before])) < 0.2 * J.SCENARIO["command_size"]     # the command is rejected
    settle = (t > J.SCENARIO["step_failure_time"] + 1.5) & (t < J.SCENARIO["ramp_failure_time"])
    assert np.allclose(sc["eta"][0, settle], J.SCENARIO["step_failure_size"], atol=0.05)  # abrupt failure tracked
    assert np.abs(sc["eta"][2, -1] - sc["n_a"][2, -1]) < 0.1 * sc["n_a"][2, -1]           # ramp tracked with lag
    assert np.allclose(sc["y_p"][1, settle], 1.0, atol=0.06)                               # command held
    reduction, diff = J.reduce_controller(jet_design, 15)
    assert reduction.reduced.nstates == 15 and diff < 0.01           # measured 0.80 % (the weights are tuned for it)
    assert reduction.error <= reduction.error_bound
    with pytest.raises(lr.AssumptionError, match="does not stabilize"):   # a NaN response difference before
        J.reduce_controller(jet_design, 13)


JET_JSON_KEYS = {"gamma_lmi", "gamma_riccati", "controller_order", "reduced_order", "reduction_max_response_diff",
                 "specs", "crosscheck"}


@pytest.mark.slow
def test_jetengine_cli_json_by_the_lmi_route(tmp_path):
    """The design by the LMI route, cross-checked now (the γ-iteration takes 1-5 min)."""
    import json

    from lmirobust import cli

    out = tmp_path / "jet.json"
    assert cli.main(["jetengine", "--method", "lmi", "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert set(data) == JET_JSON_KEYS
    assert abs(data["gamma_lmi"] - data["gamma_riccati"]) <= 1e-4 * data["gamma_riccati"]
    assert data["reduced_order"] <= 15 and data["reduction_max_response_diff"] < 0.01   # measured 0.89 %
    assert all(spec["pass"] for spec in data["specs"].values())       # the LMI controller: Ti at 30 rad/s −20.4 dB


def test_jetengine_cli_json_by_the_riccati_route(tmp_path, jet_design):
    import json

    from lmirobust import cli
    from lmirobust.casestudies import jet_engine as J

    out = tmp_path / "jet.json"
    assert cli.main(["jetengine", "--json", str(out)]) == 0                  # the default: Riccati, stored check
    data = json.loads(out.read_text())
    assert set(data) == JET_JSON_KEYS
    check = data["crosscheck"]
    assert set(check) == {"lmi_gamma", "riccati_gamma", "rel_gap", "seconds"} and check["rel_gap"] <= 1e-4
    assert data["gamma_lmi"] == check["lmi_gamma"]
    # the stored check is of this design: its Riccati γ is the one computed now (another BLAS: last digits)
    assert check["riccati_gamma"] == pytest.approx(jet_design.gamma_opt, rel=1e-9)
    assert data["gamma_riccati"] == pytest.approx(jet_design.gamma_opt, rel=1e-9)
    assert data["controller_order"] == jet_design.controller.nstates and data["reduced_order"] <= 15
    assert data["specs"] == J.specifications(jet_design)


@pytest.mark.slow
def test_lmi_route_never_calls_a_level_above_the_optimum_infeasible(jet_design):
    """At γ 1e-4 above the Riccati optimum clarabel called the jet-engine LMIs infeasible (measured; 4-5 min).

    The level is achievable (the Riccati controller verifies there), so the error must be a solver failure
    that says so, not ``InfeasibleError`` claiming γ below the optimum.
    """
    from lmirobust.casestudies import jet_engine as J

    w = J.design_weights()
    try:
        lr.control_diagnostic_syn(J.jet_engine(), w["W"], w["Mo"], w["Wd"], w["Wc"], rho=w["rho"], method="lmi",
                                  gamma=jet_design.gamma_opt * (1 + 1e-4), check=False)
    except lr.SolverError as exc:
        assert "inaccurate this close to the optimum" in str(exc)


def test_demo_row_of_the_jet_engine(jet_design):
    from lmirobust.demo import control_diagnostic_rows

    text = " ".join(" ".join(control_diagnostic_rows(100)).split())
    assert f"γ: Riccati {jet_design.gamma_opt:.6g}, closed loop verified: True" in text
    assert "specifications met: 8 of 8" in text and "lmirobust demo --full" in text
    assert "reduced to 15 within 0.80 % of the failure scenario" in text


"""Integrated control and diagnostics on the jet-engine surrogate (thesis §9.6.2, chapter 9).

One 4-DOF controller ``[η; u] = K [w_c; y]``: ``u`` tracks commands, ``η`` reproduces actuator failures.
The design runs by the Riccati route here (the LMI route takes 2-5 min: ``lmirobust jetengine``, which
also plots the scenario with ``--plot DIR``).

Run:  python examples/jet_engine_diagnostics.py
"""

import numpy as np

from lmirobust.casestudies import jet_engine as J


def main():
    result = J.design(method="riccati")
    print(f"γ = {result.gamma:.5g} by the Riccati route (thesis: 4.355 for its own model); closed loop "
          f"verified: {result.verification.passed}")
    for name, spec in J.specifications(result).items():
        print(f"  {name:<24} {spec['value']:>10.4g}  bound {spec['bound']:>8.4g}  {'pass' if spec['pass'] else 'FAIL'}")

    sc = J.failure_scenario(result)
    t, s = sc["t"], J.SCENARIO
    settled = (t > s["step_failure_time"] + 1.5) & (t < s["ramp_failure_time"])
    print(f"abrupt failure of actuator {s['step_failure_actuator'] + 1} (size {s['step_failure_size']}): "
          f"η{s['step_failure_actuator'] + 1} settles at {np.mean(sc['eta'][s['step_failure_actuator'], settled]):.3f}")
    ramp = s["ramp_failure_actuator"]
    print(f"ramp failure of actuator {ramp + 1}: at t = {t[-1]:.1f} s η{ramp + 1} = {sc['eta'][ramp, -1]:.3f} "
          f"against {sc['n_a'][ramp, -1]:.3f}")

    reduction, diff = J.reduce_controller(result, 15)
    print(f"controller {result.controller.nstates} → {reduction.reduced.nstates} states by coprime factors: "
          f"largest response difference in the scenario {100 * diff:.2f} %")


if __name__ == "__main__":
    main()

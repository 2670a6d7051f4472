"""Write ``data/surrogate.json``, the glass-tube surrogate (see :mod:`lmirobust.casestudies.glasstube.plant`).

Run:  python -m lmirobust.casestudies.glasstube.make_surrogate

Deterministic (seeded).  What it fixes, and from what:

* the input-scaling ratio a_DS/a_MP such that measure 1 (Table 7.2 gains) has the Table 8.2
  condition number 20.987 in the identification scaling (a root of a scalar equation, brentq);
* for measures 2 and 3, the factor c on the MP column that gives 46.317 and 451.218, the WT row
  scaled by the wall thickness (Table 7.1) and the OD row such that the steady-state inputs an OD
  step needs are 90 % of the §8.2.3 bound (measure 1's own ratio, 1.794/2; by tube diameter alone
  measure 3 would need 16.4 against the printed 13, and no Type-1 design could meet it);
* the element dynamics (the surrogate's own choice: lightly damped pairs with a zero, for the
  overshoot and oscillation of Figs 8.1–8.4; measures 2 and 3 slower than 1, measure 3 without
  the real pole so that its order is 8);
* the output delays θ_DS/T − 2 (Table 8.3; the MP column has one more sample, on the input);
* the bank: five random perturbations and the other operating point (module text of ``plant``).
"""

from __future__ import annotations

import json

import numpy as np
import scipy.optimize

from .specs import INPUT_BOUND
from .plant import BANK_GAIN_SPREAD, DATA, SAMPLE_TIME, TABLE_7_2_GAINS, TABLE_8_2_CONDITION, TABLE_8_3_DELAYS, TUBE_DIMENSIONS

#: Element dynamics of measure 1 (seconds): τ (real pole), ω (rad/s), ζ, β (zero); rows WT, OD; columns MP, DS.
DYNAMICS_1 = {"tau": [[25.0, 18.0], [20.0, 15.0]], "omega": [[0.060, 0.070], [0.080, 0.090]],
              "zeta": [[0.35, 0.45], [0.40, 0.50]], "beta": [[30.0, 22.0], [26.0, 10.0]]}
#: Time scale of measures 2 and 3 relative to 1 (bigger tubes, more glass, slower).
TIME_SCALE = {1: 1.0, 2: 1.3, 3: 2.0}
NOISE = {"poles": [0.98, 0.99], "shares": [0.85, 0.9]}
BANK_SPREAD = {"gain": BANK_GAIN_SPREAD, "tau": 0.10, "omega": 0.10, "zeta": 0.10, "beta": 0.10}
SEED = 1992


def _condition(gain, amplitude):
    scaled = gain * amplitude[None, :]
    scaled = scaled / np.linalg.norm(scaled, axis=1, keepdims=True)
    return np.linalg.cond(scaled)


def _amplitude() -> np.ndarray:
    ratio = scipy.optimize.brentq(lambda r: _condition(TABLE_7_2_GAINS, np.array([1.0, r])) - TABLE_8_2_CONDITION[1],
                                  0.03, 0.3, xtol=1e-14)
    return np.array([1.0, ratio])


def _gains(measure, amplitude) -> np.ndarray:
    if measure == 1:
        return TABLE_7_2_GAINS.copy()
    wall = TUBE_DIMENSIONS[measure][1] / TUBE_DIMENSIONS[1][1]

    def gain(c, od=1.0):
        return np.diag([wall, od]) @ TABLE_7_2_GAINS @ np.diag([c, 1.0])

    c = scipy.optimize.brentq(lambda c: _condition(gain(c), amplitude) - TABLE_8_2_CONDITION[measure], 1e-3, 1.0,
                              xtol=1e-14)
    od_step_input = np.max(np.abs(np.linalg.solve(gain(c), [0.0, 1.0])))
    return gain(c, od_step_input / (0.9 * INPUT_BOUND[measure][1]))


def _true(measure, amplitude) -> dict:
    s = TIME_SCALE[measure]
    tau = np.array(DYNAMICS_1["tau"]) * s if measure != 3 else np.zeros((2, 2))
    delays = TABLE_8_3_DELAYS[measure] / SAMPLE_TIME
    return {"gain": _gains(measure, amplitude).tolist(), "tau": tau.tolist(),
            "omega": (np.array(DYNAMICS_1["omega"]) / s).tolist(), "zeta": DYNAMICS_1["zeta"],
            "beta": (np.array(DYNAMICS_1["beta"]) * s).tolist(),
            "output_delay": [int(delays[0, 1]) - 2, int(delays[1, 1]) - 2]}


def _perturbed(true, rng) -> dict:
    out = {"output_delay": list(true["output_delay"])}
    for key, spread in BANK_SPREAD.items():
        out[key] = (np.array(true[key]) * rng.uniform(1 - spread, 1 + spread, (2, 2))).tolist()
    return out


def _other_operating_point(true) -> dict:
    """July 1992: MP column 10 % weaker, dynamics 10 % slower, OD one sample later."""
    gain = np.array(true["gain"]) * np.array([[0.9, 1.0], [0.9, 1.0]])
    return {"gain": gain.tolist(), "tau": (np.array(true["tau"]) * 1.1).tolist(),
            "omega": (np.array(true["omega"]) / 1.1).tolist(), "zeta": true["zeta"],
            "beta": (np.array(true["beta"]) * 1.1).tolist(),
            "output_delay": [true["output_delay"][0], true["output_delay"][1] + 1]}


def surrogate() -> dict:
    """The whole data file as a dict."""
    rng = np.random.default_rng(SEED)
    amplitude = _amplitude()
    data = {"input_scaling": amplitude.tolist(), "sample_time": SAMPLE_TIME}
    for measure in (1, 2, 3):
        true = _true(measure, amplitude)
        bank = {f"p{k + 1}": _perturbed(true, rng) for k in range(5)}
        bank["p6"] = _other_operating_point(true)
        data[str(measure)] = {"true": true, "bank": bank, "noise": NOISE}
    return data


def main():
    DATA.write_text(json.dumps(surrogate(), indent=1) + "\n")
    print(f"wrote {DATA}")


if __name__ == "__main__":
    main()

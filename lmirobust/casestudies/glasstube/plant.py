"""Surrogate of the glass-tube drawing process (thesis chapters 7–8): true process, model bank, noise.

The thesis's process models are proprietary and it prints no matrices, so every model here is a
documented surrogate built to carry what the thesis *does* print.  Inputs u = [MP; DS] (mandrel
pressure, drawing speed), outputs y = [WT; OD] (wall thickness, outer diameter, mm); sample
time T = 2 s (25 samples = 50 s, §8.2.2).

**What comes from the thesis** (and is asserted by the tests):

* Table 7.2 static gains, attached to measure 1: ``[[−0.0229, −6.0477], [0.3112, −65]]`` (signs:
  MP↑ → WT↓, OD↑; DS↑ → WT↓, OD↓).
* Table 8.2 condition numbers 20.987, 46.317, 451.218.  The physical gains of Table 7.2 have
  condition number 1264, so the thesis's numbers are of *scaled* models; the scaling is not
  printed.  Read here as that of the thesis's scaled identification data (§7.4: each signal
  scaled to unit standard deviation): inputs scaled by a = :func:`input_scaling` (the input
  amplitudes of that scaling) and each output by the standard deviation a slow binary input of
  those amplitudes gives it, √Σⱼ(Gᵢⱼ(1)aⱼ)² (:func:`condition_number`); a_MP = 1 and the ratio
  a_DS/a_MP = 0.0901 is what makes measure 1's gains give 20.987.  Measures 2 and 3 are measure 1 with each output scaled by its
  tube size (Table 7.1) and the MP column weakened by the factor that gives the printed
  condition number — the thesis's own explanation of the harder large measures (§8.6: "the
  decreasing influence of the mandrel pressure").
* Table 8.3 delays (seconds): measure 1 WT 10, 8 / OD 6, 4; measure 2 20, 18 / 12, 10; measure 3
  52, 50 / 26, 24.  The measure-3 WT/MP entry reads "S2" in the OCR: taken as 52 s, the reading
  under which every measure has its MP delay one sample (2 s) longer than its DS delay and
  under which the thesis's factorization example (8.6–8.7) is reproduced exactly
  (r = [[25, 12], [24, 11]], τ = (25, 12)).  That example fixes the convention: an element with
  the delay θ has relative degree θ/T − 1 (tests/test_imc.py); here each element is a ZOH lag
  (relative degree 1) behind θ/T − 2 samples of pure delay, realised as one sample on MP and
  θ_DS/T − 2 samples on each output (the delays are separable).
* Table 8.1 nominal orders without delays: 12, 12, 8 — four elements of three (measures 1–2) or
  two (measure 3) states each, no pole shared, so the realisation is minimal.
* The open-loop character of Figs 8.1–8.4: overshoot, oscillation, strong coupling (every element
  has a lightly damped pair and a zero; RGA λ₁₁ = 0.44 at steady state).
* §8.5 open-loop noise levels: 0.0058 mm WT, 0.0508 mm OD (coloured: :func:`noise_model`).

**What is the surrogate's own choice** (stored in ``data/surrogate.json``, written by
``python -m lmirobust.casestudies.glasstube.make_surrogate``): the element dynamics (time
constants, damping, zeros), the noise colour, the input scaling, and the bank of perturbed
models G_pj (§8.4, 8.10): five per measure drawn uniformly with gains ±5 %, time constants,
natural frequencies, damping and zeros ±10 % around the true process, and one more, a "slightly
different operating point" as in the July 1992 re-identification (§8.3: the MP column 10 %
weaker, the dynamics 10 % slower, the OD output one sample later).
"""

from __future__ import annotations

import functools
import json
from pathlib import Path

import control
import numpy as np

from ...delays import add_delays

__all__ = ["SAMPLE_TIME", "MEASURES", "TABLE_7_2_GAINS", "TABLE_8_2_CONDITION", "TABLE_8_3_DELAYS", "input_scaling",
           "OPEN_LOOP_NOISE", "element_parameters", "process", "model_bank", "noise_model", "condition_number",
           "delay_samples_matrix", "static_gain", "uncertain_process"]

SAMPLE_TIME = 2.0
MEASURES = (1, 2, 3)
#: Table 7.2 (measure 1): rows WT, OD; columns MP, DS.
TABLE_7_2_GAINS = np.array([[-0.0229, -6.0477], [0.3112, -65.0]])
#: Table 8.2.
TABLE_8_2_CONDITION = {1: 20.987, 2: 46.317, 3: 451.218}
#: Table 8.3, seconds; rows WT, OD; columns MP, DS (measure-3 WT/MP read as 52, see the module text).
TABLE_8_3_DELAYS = {1: np.array([[10, 8], [6, 4]]), 2: np.array([[20, 18], [12, 10]]),
                    3: np.array([[52, 50], [26, 24]])}
#: Table 7.1 tube dimensions (diameter, wall thickness; mm).
TUBE_DIMENSIONS = {1: (13.0, 1.0), 2: (20.0, 1.0), 3: (30.5, 1.56)}
#: §8.5: open-loop output noise standard deviations (mm), WT and OD.
OPEN_LOOP_NOISE = np.array([0.0058, 0.0508])
NOMINAL_ORDER = {1: 12, 2: 12, 3: 8}

DATA = Path(__file__).with_name("data") / "surrogate.json"
#: The bank's gain spread (a fraction; ``make_surrogate.BANK_SPREAD["gain"]``).
BANK_GAIN_SPREAD = 0.05


@functools.lru_cache(maxsize=1)
def _data() -> dict:
    return json.loads(DATA.read_text())


def element_parameters(measure: int, model: str = "true") -> dict:
    """The stored continuous element parameters of one model (``"true"`` or ``"p1"`` … ``"p6"``)."""
    measure = _measure(measure)
    data = _data()[str(measure)]
    if model == "true":
        return data["true"]
    bank = data["bank"]
    if model not in bank:
        raise KeyError(f"no model {model!r} for measure {measure}; the bank has {sorted(bank)}")
    return bank[model]


def _element(gain, tau, omega, zeta, beta, dt):
    """k(βs + 1)/((τs + 1)(s²/ω² + 2ζs/ω + 1)) (τ = 0: no real pole), zero-order-hold at dt."""
    num = [gain * beta, gain]
    den = np.polymul([1.0 / omega ** 2, 2 * zeta / omega, 1.0], [tau, 1.0] if tau > 0 else [1.0])
    return control.ss(control.c2d(control.tf(num, den), dt, "zoh"))


def _assemble(elements, dt) -> control.StateSpace:
    """[[g11, g12], [g21, g22]] with every element's states kept apart (the minimal realisation here)."""
    As, Bs, Cs, D = [], [], [], np.zeros((2, 2))
    for i in range(2):
        for j in range(2):
            g = elements[i][j]
            As.append(g.A)
            b = np.zeros((g.nstates, 2))
            b[:, [j]] = g.B
            Bs.append(b)
            c = np.zeros((2, g.nstates))
            c[[i], :] = g.C
            Cs.append(c)
            D[i, j] = g.D[0, 0]
    import scipy.linalg as sla

    return control.ss(sla.block_diag(*As), np.vstack(Bs), np.hstack(Cs), D, dt)


def process(measure: int, model: str = "true", delays: bool = True, gains=None) -> control.StateSpace:
    """The surrogate of one measure: the true process or a bank model, with or without its delays.

    Parameters
    ----------
    measure : {1, 2, 3}
    model : str
        ``"true"`` (the process the data come from, also the nominal design model G_m) or a bank
        model ``"p1"`` … ``"p6"`` (``"p6"`` is the other operating point).
    delays : bool
        Include the Table 8.3 delays (one sample on MP, θ_DS/T − 2 samples on each output).
    gains : array_like, optional
        2×2 static gains of the elements in place of the model's (rows WT, OD; columns MP, DS).

    Returns
    -------
    control.StateSpace
        Discrete, T = 2 s, inputs [MP; DS], outputs [WT; OD].
    """
    p = dict(element_parameters(measure, model))
    if gains is not None:
        p["gain"] = np.asarray(gains, dtype=float).reshape(2, 2).tolist()
    elements = [[_element(*(p[key][i][j] for key in ("gain", "tau", "omega", "zeta", "beta")), SAMPLE_TIME)
                 for j in range(2)] for i in range(2)]
    G0 = _assemble(elements, SAMPLE_TIME)
    if not delays:
        return G0
    return add_delays(G0, [1, 0], list(np.asarray(p["output_delay"], dtype=int)))


def uncertain_process(measure: int, percent: float = 100 * BANK_GAIN_SPREAD):
    """The true process with each element's static gain an uncertain parameter ±``percent`` %.

    The bank's gains are drawn within ±5 % (:data:`make_surrogate.BANK_SPREAD`), so the default box
    covers the gain part of every perturbed model G_p1…G_p5 (not their dynamics, ±10 %, whose
    parameters enter the ZOH model through matrix exponentials and have no exact LFT).  A gain
    scales its element's ZOH output, so the family is an exact LFT of the discrete model: each
    gain k_ij + p∣k_ij∣δ_ij (the ureal's value at the normalized δ_ij) adds δ_ij·(p∣k_ij∣·g_ij u_j) to
    y_i, g_ij the unit-gain element: one Δ channel per gain (repetition 1, the rank of its
    contribution), ahead of the output delays.

    Parameters
    ----------
    measure : {1, 2, 3}
    percent : float
        Half-width of every gain's interval, percent of its value.

    Returns
    -------
    lmirobust.UncertainSystem
        Parameters ``k_wt_mp``, ``k_wt_ds``, ``k_od_mp``, ``k_od_ds``; inputs [MP; DS], outputs [WT; OD],
        with the Table 8.3 delays.
    """
    import scipy.linalg

    from ...uncertain import ureal
    from ...uncertain.system import UncertainSystem

    p = element_parameters(measure)
    share = float(percent) / 100
    As, Bs, Cz, Cy, channels = [], [], [], [], []
    for i, out in enumerate(("wt", "od")):
        for j, inp in enumerate(("mp", "ds")):
            k = p["gain"][i][j]
            g = _element(1.0, *(p[key][i][j] for key in ("tau", "omega", "zeta", "beta")), SAMPLE_TIME)
            As.append(np.asarray(g.A))
            b = np.zeros((g.nstates, 2))
            b[:, [j]] = g.B
            Bs.append(b)
            c = np.zeros((2, g.nstates))
            c[[i], :] = k * np.asarray(g.C)
            Cy.append(c)
            Cz.append(share * abs(k) * np.asarray(g.C))              # the ureal's half-width: value k + |k|·p·δ
            channels.append(ureal(f"k_{out}_{inp}", k, percent=percent))
    n = sum(a.shape[0] for a in As)
    into_y = np.array([[1.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 1.0]])     # w_ij adds to y_i
    M = control.ss(scipy.linalg.block_diag(*As), np.hstack([np.zeros((n, 4)), np.vstack(Bs)]),
                   np.vstack([scipy.linalg.block_diag(*Cz), np.hstack(Cy)]),
                   np.block([[np.zeros((4, 6))], [into_y, np.zeros((2, 2))]]), SAMPLE_TIME)
    M = add_delays(M, [0, 0, 0, 0, 1, 0], [0, 0, 0, 0, *(int(k) for k in p["output_delay"])])
    return UncertainSystem(M, channels)


def model_bank(measure: int, delays: bool = True) -> dict:
    """``{"p1": G_p1, …}``: the perturbed models of one measure (with delays by default)."""
    return {name: process(measure, name, delays) for name in sorted(_data()[str(_measure(measure))]["bank"])}


def delay_samples_matrix(measure: int, model: str = "true") -> np.ndarray:
    """Relative degree of each element minus one, plus two: the Table 8.3 delay in samples (θ/T)."""
    p = element_parameters(measure, model)
    out = np.asarray(p["output_delay"], dtype=int)
    return np.array([[out[i] + (1 if j == 0 else 0) + 2 for j in range(2)] for i in range(2)])


def static_gain(G) -> np.ndarray:
    """G(1) of a discrete system."""
    return np.real(np.asarray(control.evalfr(G, 1.0))).reshape(G.noutputs, G.ninputs)


def input_scaling() -> np.ndarray:
    """Input scaling a = (a_MP, a_DS) of the thesis's unit-variance data: the scaling of the condition number."""
    return np.asarray(_data()["input_scaling"], dtype=float)


def condition_number(gain) -> float:
    """Condition number of a static gain in the identification scaling (see the module text)."""
    scaled = np.asarray(gain) * input_scaling()[None, :]
    scaled = scaled / np.linalg.norm(scaled, axis=1, keepdims=True)
    return float(np.linalg.cond(scaled))


def noise_model(measure: int) -> control.StateSpace:
    """Coloured output noise n = H(z) e with e white, unit variance (4 channels); std of n as in §8.5.

    Output i is a slow first-order drift (pole aᵢ) carrying the share sᵢ of the variance plus white
    noise carrying the rest, nᵢ = σᵢ(√sᵢ xᵢ + √(1−sᵢ) e_{2i+1}), xᵢ⁺ = aᵢxᵢ + √(1−aᵢ²) e_{2i}, so
    that std(nᵢ) = σᵢ = :data:`OPEN_LOOP_NOISE` exactly (the stored aᵢ, sᵢ are the surrogate's).
    """
    spec = _data()[str(_measure(measure))]["noise"]
    a, s = np.asarray(spec["poles"], float), np.asarray(spec["shares"], float)
    B = np.zeros((2, 4))
    C = np.diag(OPEN_LOOP_NOISE * np.sqrt(s))
    D = np.zeros((2, 4))
    for i in range(2):
        B[i, 2 * i] = np.sqrt(1 - a[i] ** 2)
        D[i, 2 * i + 1] = OPEN_LOOP_NOISE[i] * np.sqrt(1 - s[i])
    return control.ss(np.diag(a), B, C, D, SAMPLE_TIME)


def _measure(measure) -> int:
    if measure not in MEASURES:
        from ...exceptions import InvalidOptionError

        raise InvalidOptionError(f"measure must be 1, 2 or 3 (Table 7.1), got {measure!r}")
    return int(measure)

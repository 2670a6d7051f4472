"""IMC for a stable 2×2 process with unequal delays: delay factorization, 2-DOF IMC, model mismatch, FIR check.

Run:  python examples/imc_delays.py
"""

import warnings

import control
import numpy as np

import lmirobust as lr
from lmirobust.delays import delay_samples
from lmirobust.design import imc
from lmirobust.design.imc.fir import imc_fir_syn

T = 2.0
DELAYS = np.array([[10, 8], [6, 4]])       # seconds (thesis Table 8.3, measure 1)
GAINS = np.array([[1.0, -0.6], [0.8, 0.9]])
TAUS = np.array([[20.0, 16.0], [12.0, 14.0]])


def process(gain=1.0, extra_delay=0):
    num, den = [[None] * 2 for _ in range(2)], [[None] * 2 for _ in range(2)]
    for i in range(2):
        for j in range(2):
            a = np.exp(-T / TAUS[i, j])
            d = delay_samples(DELAYS[i, j], T) + extra_delay
            num[i][j] = [gain * GAINS[i, j] * (1 - a)]
            den[i][j] = list(np.polymul([1, -a], [1] + [0] * d))
    return control.ss(control.tf(num, den, T))


def main():
    Gm = process()
    factorization = lr.delay_factorization(Gm)
    print(f"delay factorization: unavoidable delays {factorization.delays.tolist()} samples")
    w1 = lr.discretize_weight(control.tf([1.0, 0.05], [1.0, 1e-3]), T)
    mo = lr.discretize_weight(control.tf([1.0], [15.0, 1.0]), T)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        design = lr.imc_2dof(Gm, control.append(w1, w1), factorization.G_plus * control.append(mo, mo),
                             method="riccati", check=False)
    Q2 = design.controller * imc.type1_scaling(design.controller, Gm, sign=1)
    print(f"2-DOF IMC: γ = {design.gamma:.6f}, NCF margin 1/γ = {1 / design.gamma:.4f}")
    steps = 300
    r = np.vstack([np.ones(steps), 0.5 * np.ones(steps)])
    for label, plant in (("nominal", Gm), ("gain +10 %, +1 sample delay", process(1.1, 1))):
        sim = imc.simulate_imc(Q2, Gm, steps, Gp=plant, Q1=design.prefilter, sign=1, reference=r)
        print(f"  {label:30s} stable {sim['loop'].stable}, final outputs {np.round(sim['y'][:, -1], 5)}")

    # convexity check on one channel: FIR Youla-Q of growing length against the rational optimum
    g11 = control.ss(Gm[0, 0])
    Wo = lr.performance_weight(2.0, 0.05, 1e-2, T)
    rational = lr.imc_syn(g11, Wo, None, "mixed", method="riccati", check=False)
    print(f"g11, mixed IMC problem: rational optimum γ = {rational.gamma_opt:.6f}")
    for L in (5, 10, 20):
        fir = imc_fir_syn(g11, Wo, None, "mixed", L)
        print(f"  FIR Q with L = {L:2d}: γ = {fir.gamma_opt:.6f} (+{100 * (fir.gamma_opt / rational.gamma_opt - 1):.2f} %)")


if __name__ == "__main__":
    main()

"""Mixed-sensitivity H∞ design for the IFAC 1993 benchmark plant, by the Riccati and the LMI route.

Run:  python examples/mixsyn_ifac1993.py
"""

import control

import lmirobust as lr
from lmirobust.casestudies import ifac1993_nominal


def main():
    T = 0.1
    G = ifac1993_nominal(dt=T)
    W1 = lr.performance_weight(M=2.0, wb=1.0, A=1e-4, dt=T)
    for method in ("riccati", "lmi"):
        res = lr.mixsyn(G, W1, W2=0.1, method=method)
        loop = lr.feedback_loop(G, res.controller, sign=-1)
        print(res.summary())
        print(f"  closed loop stable: {loop.stable}, steady-state gain r -> y: {control.dcgain(loop.T):.6f}\n")


if __name__ == "__main__":
    main()

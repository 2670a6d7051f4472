"""Reduce a non-minimal H∞ controller by balanced singular perturbation (thesis chapter 6).

Run:  python examples/reduce_controller.py
"""

import numpy as np
import scipy.linalg as sla
import control

import lmirobust as lr
from lmirobust.casestudies import ifac1993_nominal


def main():
    T = 0.1
    G = ifac1993_nominal(dt=T)
    K = lr.mixsyn(G, lr.performance_weight(2.0, 1.0, 1e-4, T), W2=0.1, method="riccati").controller
    A = sla.block_diag(K.A, np.diag([0.3, -0.2, 0.55]))
    B = np.vstack([K.B, 1e-9 * np.ones((3, 1))])
    C = np.hstack([K.C, 1e-9 * np.ones((1, 3))])
    Kbig = control.ss(A, B, C, K.D, T)
    print("Hankel singular values:", np.array2string(lr.hankel_singular_values(Kbig), precision=3))
    for order in (3, 4):
        print(lr.balred(Kbig, order).summary())


if __name__ == "__main__":
    main()

"""1-DOF and 2-DOF H∞ loop shaping for the IFAC 1993 benchmark plant (thesis §3.3–3.4, §4.4.4–4.4.6).

Run:  python examples/loop_shaping_ifac1993.py
"""

import control

import lmirobust as lr
from lmirobust.casestudies import ifac1993_nominal


def main():
    T = 0.1
    s = control.tf("s")
    G = ifac1993_nominal(dt=T)
    W1 = lr.c2d(3.33 + 1 / s, T, method="bilinear")                    # PI form of the thesis's (4.46), a = 1
    for method in ("riccati", "lmi"):
        one = lr.ncfsyn(G, W1, method=method, factor=1.1)
        print(f"[{method}] 1-DOF: γ_o = {one.gamma_opt:.6f}, γ = {one.gamma:.6f}, "
              f"margin ≥ {one.margin:.4f} (achieved {one.achieved_margin:.4f})")
        two = lr.lsdp_2dof(G, W1, 1 / (1.5 * s + 1) ** 2, rho=1.0, method=method)
        print(f"[{method}] 2-DOF: γ = {two.gamma:.6f}, ‖T_ry − Mo‖∞ = {two.model_error:.4f}")


if __name__ == "__main__":
    main()

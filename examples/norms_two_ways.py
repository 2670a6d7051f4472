"""Discrete H∞ and H2 norms of the IFAC 1993 benchmark plant by both routes.

Run:  python examples/norms_two_ways.py
"""

import lmirobust as lr
from lmirobust.casestudies import ifac1993_nominal


def main():
    G = ifac1993_nominal(dt=0.1)
    for fn in (lr.hinf_norm, lr.h2_norm):
        check = lr.crosscheck(fn, G)
        print(check.closed_form.summary())
        print(check.lmi.summary())
        print("  ", check.summary())
    report = lr.verify(lr.hinf_norm(G, method="lmi"))
    print(report.summary())


if __name__ == "__main__":
    main()

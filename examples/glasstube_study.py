"""The glass-tube process (thesis chapters 7–8) on its surrogate: identify measure 1, then its stored 2-DOF IMC design.

Run:  python examples/glasstube_study.py [measure] [type]

Prints the rows of Tables 7.4, 8.4 and 8.5, the bank with every violated §8.2.3 bound, and the
interaction of the design beside the LQ-IMF baseline (§8.3) — what ``lmirobust glasstube --identify`` prints.
"""

import sys

from lmirobust.casestudies.glasstube.study import run_study


def main(measure: int = 1, tracking_type: int = 1):
    study = run_study(measure, tracking_type, identify=True)
    print("\n".join(study.report()))
    print(study)
    worst = max(row["interaction_pct"][0] for name, row in study.bank.items() if name != "true")
    baseline = min(row["lq_imf"][0] for name, row in study.interaction.items() if name != "true")
    print(f"WT-step interaction on the perturbed models: at most {worst:.1f} % (LQ-IMF: at least {baseline:.1f} %)")


if __name__ == "__main__":
    main(*(int(a) for a in sys.argv[1:3]))

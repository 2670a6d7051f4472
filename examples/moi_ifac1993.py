"""Method of inequalities on the IFAC 1993 benchmark (thesis chapter 4): a PI design, then the benchmark runs.

Run:  python examples/moi_ifac1993.py
"""

import lmirobust as lr
from lmirobust.casestudies.ifac1993.benchmark import benchmark_row, format_row, HEADER, THESIS_TABLES
from lmirobust.casestudies.ifac1993.designs import design_problem


def main():
    problem = design_problem("pi", stress=1)            # (4.14) on the nominal plant, six vertex plants of (4.2)
    result = lr.moi(problem.inequalities, problem.p0, problem.bounds, design=problem.parameterisation,
                    plants=problem.plants, log_scale=problem.log_scale, seed=0, max_evaluations=300,
                    duration=30.0)
    print(result.report())
    row, _ = benchmark_row("pi", 1, result.design.controller, runs=15, seed=0)
    print(HEADER)
    print(format_row(row, THESIS_TABLES[1]["pi"]))


if __name__ == "__main__":
    main()

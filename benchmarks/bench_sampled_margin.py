"""The certified margin of the IFAC sampled-data loops over their boxes: time, cells, against brute force (issue 33).

Run on demand:  python benchmarks/bench_sampled_margin.py [--stress 1] [--methods pi lqg] [--grid 5]

For each stored design of the stress level, in one process:

* :func:`lmirobust.sampled_stability_margin` certifying the box itself (``level=1``): time and cells;
* the full bracket (``benchmark.parametric_margin``, the stored budget): time, levels, bracket;
* brute force: the spectral radius of the frozen ZOH loop on a ``grid``^k grid of the box (no certificate:
  a grid says nothing between its points), its time and the ratio of the certified route's time to it;
* one worst-case step search over the box (:func:`lmirobust.worst_case_step`, every corner and a search
  inside), for scale.
"""

from __future__ import annotations

import argparse
import itertools
import time

import control
import numpy as np

from lmirobust.casestudies.ifac1993 import benchmark as B
from lmirobust.casestudies.ifac1993.designs import METHODS
from lmirobust.uncertain import sampled_margin as S


def brute_force(controller, stress: int, grid: int) -> float:
    """The largest spectral radius of the frozen ZOH loop on a grid of the box."""
    G = B.uncertain_box_plant(stress)
    loop = S._split_loop(G, control.ss(controller)[:, 1:], 1, 1)
    points = np.linspace(-1, 1, grid)
    return max(S._radius(loop, d) for d in itertools.product(points, repeat=len(G.parameters)))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--stress", type=int, default=1, choices=(1, 2, 3))
    parser.add_argument("--methods", nargs="+", default=[m for m in METHODS if m != "adaptive"])
    parser.add_argument("--grid", type=int, default=5)
    args = parser.parse_args(argv)
    for method in args.methods:
        try:
            K = B.method_controller(method, args.stress).controller
        except Exception as exc:                     # no design at this level
            print(f"{method}: {exc}")
            continue
        t0 = time.perf_counter()
        box_level = B.parametric_margin(K, args.stress, level=1.0, max_cells=40000)
        t_box = time.perf_counter() - t0
        t0 = time.perf_counter()
        full = B.parametric_margin(K, args.stress)
        t_full = time.perf_counter() - t0
        t0 = time.perf_counter()
        radius = brute_force(K, args.stress, args.grid)
        t_grid = time.perf_counter() - t0
        t0 = time.perf_counter()
        B.worst_case_row(K, args.stress)
        t_worst = time.perf_counter() - t0
        cells = box_level.certificate["levels"][0]
        print(f"{method} level {args.stress}: box {cells[1]} in {cells[2]} cells, {t_box:.1f} s "
              f"({t_box / t_grid:.1f}× the {args.grid}^k grid); bracket [{full.margin:.3f}, {full.margin_upper:.3f}] "
              f"in {t_full:.1f} s over {len(full.certificate['levels'])} levels; grid max radius {radius:.5f} "
              f"in {t_grid:.1f} s; one worst-case step search {t_worst:.1f} s")


if __name__ == "__main__":
    main()

"""The ``lmirobust`` console script."""

from __future__ import annotations

import argparse
import re
import textwrap
import sys
import time
from pathlib import Path

__all__ = ["main"]


def _demo(args) -> int:
    from .demo import demo_plants, format_table, run_demo

    start = time.perf_counter()
    plants = demo_plants()
    rows = run_demo(plants)
    width = args.width
    print("\n".join(textwrap.wrap("lmirobust demo: each quantity by the closed-form route and by the LMI route "
                                  "(SLICOT: ab13dd for H∞ norms, ab13md for μ; for μ the closed-form column is the "
                                  "fast Osborne + BFGS route); sample time 0.1 s unless a T is named", width)) + "\n")
    print(format_table(rows, width))
    from .demo import reduction_rows

    print("\nModel reduction (Hammarling Cholesky factors, balanced SPA / truncation):\n")
    print("\n".join(reduction_rows()))
    from .demo import dk_rows

    print("\n" + "\n".join(textwrap.wrap("D-K iteration (μ-synthesis), LV distillation column, input uncertainty + "
                                         "performance, T = 0.1 min:", width)) + "\n")
    print("\n".join(dk_rows(width=width)))
    from .demo import real_parameter_rows

    print("\n" + "\n".join(textwrap.wrap("Real parameters: the IFAC 1993 loop (mixsyn K) over K, T1, T2, ω0, ζ each "
                                         "± 10 % (an assumed box; the thesis's table is damaged in the OCR), "
                                         "bilinear LFT, margin certified on frequency arcs:", width)) + "\n")
    print("\n".join(real_parameter_rows(width)))
    from .demo import control_diagnostic_rows

    print("\n" + "\n".join(textwrap.wrap("Integrated control and diagnostics (chapter 9): the 4-DOF H∞ design of "
                                         "the jet-engine surrogate, Ts = 0.02 s:", width)) + "\n")
    print("\n".join(control_diagnostic_rows(width, both_routes=args.full)))
    failed = [r for r in rows if not r.verified]
    print(f"\n{len(rows)} rows, {len(failed)} failed verification, {time.perf_counter() - start:.1f} s")
    if args.plots:
        _plots(plants, Path(args.plots))
    return 1 if failed else 0


def _slug(name: str) -> str:
    """A file-name form of a plant's name: ``"IFAC 1993 (4.1), ZOH 0.1"`` → ``"ifac-1993-4-1-zoh-0-1"``."""
    return re.sub(r"[^a-z0-9]+", "-", name.lower()).strip("-") or "plant"


def _plots(plants: dict, folder: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .analysis import hinf_norm
    from .plotting import sigma_plot

    folder.mkdir(parents=True, exist_ok=True)
    for name, G in plants.items():
        fig = sigma_plot(G, hinf_norm(G), title=name)
        path = folder / f"sigma-{_slug(name)}.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        print(f"wrote {path}")


def _ifac93(args) -> int:
    import json

    from .casestudies.ifac1993 import benchmark as B
    from .casestudies.ifac1993.designs import METHODS
    from .exceptions import InvalidOptionError

    if (args.table is None) == (args.stress is None):
        print("lmirobust ifac93: give --stress S --method M (one design) or --table S (all methods)", file=sys.stderr)
        return 2
    stress = args.table or args.stress
    if args.table is None and args.method is None:
        print("lmirobust ifac93: --stress needs --method, one of " + ", ".join(METHODS), file=sys.stderr)
        return 2
    methods = [args.method] if args.table is None else [m for m in METHODS if m != "mu" or stress < 3]
    thesis = B.THESIS_TABLES[stress]
    print(f"IFAC 1993 benchmark, stress level {stress}: {args.runs} runs of 20 s, seed {args.seed}; MOI designs "
          f"({'designed now' if args.redesign else 'stored'}); rise = thesis's −0.8→+0.8, rise₀ = (4.38) from the step")
    print(B.HEADER)
    rows, results = [], {}
    for method in methods:
        try:
            K, adaptive, info = B.method_controller(method, stress, redesign=args.redesign, seed=args.seed)
        except InvalidOptionError as exc:            # no stored design for this level: reported, not fatal
            print(f"{method:<15} no design: {exc}")
            continue
        row, result = B.benchmark_row(method, stress, K, adaptive=adaptive, runs=args.runs, seed=args.seed)
        if args.margins:
            margin = B.parametric_margin(K, stress)
            row["real_mu_margin"] = [margin.margin, margin.margin_upper]
        elif isinstance(info, dict) and "real_mu_margin" in info and not adaptive:
            row["real_mu_margin"] = info["real_mu_margin"]
        rows.append(row)
        results[method] = result
        margin_text = ("   μ margin (bilinear family) [{:.3f}, {:.3f}]".format(*row["real_mu_margin"])
                       if "real_mu_margin" in row else "")
        print(B.format_row(row, thesis.get(method)) + margin_text)
    if args.table is not None:
        print(f"\nThe thesis's own controllers where the OCR keeps them (readings: {len(B.READINGS)} noted in "
              "lmirobust.casestudies.ifac1993.benchmark.READINGS):")
        for method, (K, adaptive, eq) in B.published_controllers(stress).items():
            row, _ = B.benchmark_row(method, stress, K, adaptive=adaptive, runs=args.runs, seed=args.seed)
            print(B.format_row({**row, "method": f"{method} ({eq})"[:15]}, thesis.get(method)))
    if args.json:
        Path(args.json).write_text(json.dumps({"stress": stress, "rows": rows}, indent=1) + "\n")
        print(f"wrote {args.json}")
    if args.plot and results:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        method, result = next(iter(results.items()))
        fig = B.benchmark_plot(result, f"IFAC 1993, stress level {stress}, {method}: {result.runs} runs")
        fig.savefig(args.plot, dpi=110)
        plt.close(fig)
        print(f"wrote {args.plot}")
    return 0


def _jetengine(args) -> int:
    import json

    from .casestudies import jet_engine as J

    print("Jet engine (thesis §9.6.2, surrogate model): single-step 4-DOF H∞ control and diagnostics, "
          f"Ts = {J.SAMPLE_TIME} s")
    if args.method == "lmi":
        result = J.design(method="lmi", check=True)
        cross = result.verification.crosscheck
        gamma_lmi, gamma_riccati = float(cross.gamma_lmi), float(cross.gamma_closed_form)
        print(f"γ: LMI {gamma_lmi:.6g}, Riccati {gamma_riccati:.6g} (relative gap {cross.rel_gap:.1e}); "
              f"thesis 4.355 for its own model")
    else:
        result = J.design(method="riccati", check=False)
        gamma_lmi, gamma_riccati = None, float(result.gamma_opt)
        print(f"γ: Riccati {gamma_riccati:.6g} (LMI route not run: --method riccati); thesis 4.355 for its own model")
    specs = J.specifications(result)
    for name, spec in specs.items():
        print(f"  {name:<24} {spec['value']:>10.4g}  bound {spec['bound']:>8.4g}  "
              f"{'pass' if spec['pass'] else 'FAIL'}")
    reduction, diff = J.reduce_controller(result, args.order)
    print(f"controller: {result.controller.nstates} states (thesis 32), reduced to {reduction.reduced.nstates} by "
          f"coprime factors (thesis 13): largest response difference in the failure scenario {100 * diff:.2f} %")
    if args.json:
        payload = {"gamma_lmi": gamma_lmi, "gamma_riccati": gamma_riccati,
                   "controller_order": int(result.controller.nstates),
                   "reduced_order": int(reduction.reduced.nstates), "reduction_max_response_diff": diff,
                   "specs": specs}
        Path(args.json).write_text(json.dumps(payload, indent=1) + "\n")
        print(f"wrote {args.json}")
    if args.plot:
        from .plotting import jet_engine_figures

        for path in jet_engine_figures(result, reduction.reduced, Path(args.plot)):
            print(f"wrote {path}")
    return 0


def _glasstube(args) -> int:
    import json

    from .casestudies.glasstube.study import run_study, write_figures

    study = run_study(args.measure, args.type, identify=args.identify, seed=args.seed, margin=args.margin)
    print("\n".join(study.report()))
    print(study)
    if args.json:
        Path(args.json).write_text(json.dumps(study.to_json(), indent=1) + "\n")
        print(f"wrote {args.json}")
    if args.plot:
        for path in write_figures(study, Path(args.plot)):
            print(f"wrote {path}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="lmirobust",
        description="Discrete-time robust control: every problem solved by LMIs and by closed forms.")
    from . import __version__
    parser.add_argument("--version", action="version", version=f"lmirobust {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    demo = sub.add_parser("demo", help="solve the built-in examples by both routes and print the comparison table")
    demo.add_argument("--plots", metavar="DIR", help="also write PNG figures (singular values, H∞ peak) to DIR, "
                      "one sigma-<plant>.png per demo plant")
    demo.add_argument("--width", type=int, default=100, metavar="N",
                      help="widest line of the tables (default 100; the system names are shortened to fit)")
    demo.add_argument("--full", action="store_true",
                      help="also run the jet-engine 4-DOF design by the LMI route (adds 2-5 min)")
    demo.set_defaults(func=_demo)
    from .casestudies.ifac1993.designs import METHODS
    ifac = sub.add_parser("ifac93", help="the IFAC 1993 benchmark (thesis chapter 4): MOI designs, time-varying "
                          "simulation, Tables 4.1–4.3")
    ifac.add_argument("--stress", type=int, choices=(1, 2, 3), help="stress level of one design (with --method)")
    ifac.add_argument("--method", choices=METHODS, help="design method")
    ifac.add_argument("--table", type=int, choices=(1, 2, 3), help="every method at this stress level, beside the "
                      "thesis's Table 4.1/4.2/4.3")
    ifac.add_argument("--runs", type=int, default=15, help="20-s runs (default 15)")
    ifac.add_argument("--seed", type=int, default=0, help="seed of the parameter variations and the noise")
    ifac.add_argument("--redesign", action="store_true", help="rerun MOI instead of loading the stored design "
                      "(minutes per method)")
    ifac.add_argument("--margins", action="store_true", help="compute the real-μ stability margin over the "
                      "parameter box now (stored designs carry theirs; about 2 min per design, measured 127–141 s)")
    ifac.add_argument("--plot", metavar="FILE", help="write the runs' outputs and inputs to FILE (PNG)")
    ifac.add_argument("--json", metavar="FILE", help="write the rows and controllers to FILE")
    ifac.set_defaults(func=_ifac93)
    jet = sub.add_parser("jetengine", help="integrated control and diagnostics on the jet-engine surrogate "
                         "(thesis chapter 9): 4-DOF H∞ design by both routes, specifications, failure scenario")
    jet.add_argument("--plot", metavar="DIR", help="write the figures (maps, failure scenario) to DIR")
    jet.add_argument("--json", metavar="FILE", help="write γ by both routes, orders and the specifications to FILE")
    jet.add_argument("--order", type=int, default=15, help="order of the reduced controller (default 15)")
    jet.add_argument("--method", choices=("lmi", "riccati"), default="lmi",
                     help="lmi (default): the LMI γ-iteration cross-checked by the Riccati route (2-5 min); "
                          "riccati: the Riccati route alone (seconds; gamma_lmi is null in the JSON)")
    jet.set_defaults(func=_jetengine)
    glass = sub.add_parser("glasstube", help="the glass-tube process (thesis chapters 7–8, surrogate): stored "
                           "2-DOF IMC design on the model bank, LQ-IMF comparison, Tables 7.4, 8.4, 8.5")
    glass.add_argument("--measure", type=int, choices=(1, 2, 3), default=1, help="tube measure (default 1)")
    glass.add_argument("--type", type=int, choices=(1, 2), default=1, help="Type 1 or Type 2 (slow-trend) design")
    glass.add_argument("--identify", action="store_true", help="also run the identification pipeline of chapter 7 "
                       "(Table 7.4)")
    glass.add_argument("--seed", type=int, default=0, help="seed of the free-run record and the experiments")
    glass.add_argument("--margin", action="store_true", help="certify now, instead of reading the stored result, how "
                       "far the four element gains may move before the loop goes unstable (real μ over the ±5 %% "
                       "gain box, every frequency; minutes)")
    glass.add_argument("--plot", metavar="DIR", help="write the step, sigma and trend figures to DIR")
    glass.add_argument("--json", metavar="FILE", help="write the study (bank, orders, noise, reduced controller "
                       "[r; y] → u) to FILE")
    glass.set_defaults(func=_glasstube)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())

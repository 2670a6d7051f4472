"""The ``lmirobust`` console script."""

from __future__ import annotations

import argparse
import re
import textwrap
import sys
import time
from pathlib import Path

__all__ = ["main"]


def _status(text: str) -> None:
    """Say on stderr what is running before a long step, when someone is watching (a terminal, or
    ``LMIROBUST_PROGRESS=1``; the rule of the progress bars, :mod:`lmirobust._progress`)."""
    from ._progress import progress_enabled

    if progress_enabled(None):
        print(f"... {text}", file=sys.stderr, flush=True)


def _demo(args) -> int:
    from .demo import demo_plants, format_table, run_demo

    start = time.perf_counter()
    width = args.width
    print("\n".join(textwrap.wrap("lmirobust demo: each quantity by the closed-form route and by the LMI route "
                                  "(SLICOT: ab13dd for H∞ norms, ab13md for μ; for μ the closed-form column is the "
                                  "fast Osborne + BFGS route); sample time 0.1 s unless a T is named", width)) + "\n",
          flush=True)
    _status("norms, syntheses, μ and IMC designs by both routes (about 10 s)")
    plants = demo_plants()
    rows = run_demo(plants)
    print(format_table(rows, width))
    from .demo import reduction_rows

    print("\nModel reduction (Hammarling Cholesky factors, balanced SPA / truncation):\n", flush=True)
    print("\n".join(reduction_rows()))
    from .demo import dk_rows

    print("\n" + "\n".join(textwrap.wrap("D-K iteration (μ-synthesis), LV distillation column, input uncertainty + "
                                         "performance, T = 0.1 min:", width)) + "\n", flush=True)
    _status("D-K iteration (about 15 s)")
    print("\n".join(dk_rows(width=width)))
    from .demo import real_parameter_rows

    print("\n" + "\n".join(textwrap.wrap("Real parameters: the IFAC 1993 loop (mixsyn K) over K, T1, T2, ω0, ζ each "
                                         "± 10 % (an assumed box; the thesis's table is damaged in the OCR), "
                                         "bilinear LFT, margin certified on frequency arcs:", width)) + "\n",
          flush=True)
    _status("the robust-stability margin over the parameter box, certified on frequency arcs (about 20 s)")
    print("\n".join(real_parameter_rows(width)))
    from .demo import control_diagnostic_rows

    print("\n" + "\n".join(textwrap.wrap("Integrated control and diagnostics (chapter 9): the 4-DOF H∞ design of "
                                         "the jet-engine surrogate, Ts = 0.02 s:", width)) + "\n", flush=True)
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

    from .casestudies.ifac1993.designs import METHODS
    from .casestudies.ifac1993.figures import benchmark_plot
    from .casestudies.ifac1993.study import run_study

    if (args.table is None) == (args.stress is None):
        print("lmirobust ifac93: give --stress S --method M (one design) or --table S (all methods)", file=sys.stderr)
        return 2
    if args.table is None and args.method is None:
        print("lmirobust ifac93: --stress needs --method, one of " + ", ".join(METHODS), file=sys.stderr)
        return 2
    if args.table is not None and args.method is not None:
        print("lmirobust ifac93: --method is for one design (--stress S --method M); --table S runs every method",
              file=sys.stderr)
        return 2
    stress = args.table or args.stress
    study = run_study(stress, None if args.table is not None else [args.method], runs=args.runs, seed=args.seed,
                      redesign=args.redesign, margins=args.margins, crosscheck=args.crosscheck, echo=print,
                      worst_case=args.worst_case)
    if args.json:
        Path(args.json).write_text(json.dumps(study.to_json(), indent=1) + "\n")
        print(f"wrote {args.json}")
    if args.plot and study.results:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        target = Path(args.plot)
        for method, result in study.results.items():      # with --table one file per method: F-<method>.png
            path = target if len(study.results) == 1 else target.with_name(f"{target.stem}-{method}{target.suffix}")
            fig = benchmark_plot(result, f"IFAC 1993, stress level {stress}, {method}: {result.runs} runs")
            fig.savefig(path, dpi=110)
            plt.close(fig)
            print(f"wrote {path}")
    return 0


def _write_study(study, args, write_figures, *, one_line: bool = False, printed: int = 0) -> int:
    """Print a study's report (but its first ``printed`` lines, shown before the work) and its one-line form,
    and write its ``--json`` and ``--plot`` outputs."""
    import json

    print("\n".join(study.report()[printed:]))
    if one_line:
        print(study)
    if args.json:
        Path(args.json).write_text(json.dumps(study.to_json(), indent=1) + "\n")
        print(f"wrote {args.json}")
    if args.plot:
        for path in write_figures(study, Path(args.plot)):
            print(f"wrote {path}")
    return 0


def _jetengine(args) -> int:
    from .casestudies.jet_engine.figures import write_figures
    from .casestudies.jet_engine.study import HEADER, run_study

    print(HEADER, flush=True)                  # before the design: the LMI route takes minutes
    return _write_study(run_study(args.method, args.order, crosscheck=args.crosscheck), args, write_figures, printed=1)


def _glasstube(args) -> int:
    from .casestudies.glasstube.figures import write_figures
    from .casestudies.glasstube.study import run_study

    if args.crosscheck:
        print(f"Glass tube, measure {args.measure}, Type {args.type}: solving the design's H∞ problem by the LMI "
              "route (1-7 min) ...", flush=True)
    _status(f"glass tube, measure {args.measure}, Type {args.type}: the stored design, its loop on the model bank "
            "and the true process" + (" and the identification" if args.identify else "") + " (10–30 s)")
    study = run_study(args.measure, args.type, identify=args.identify, seed=args.seed, margin=args.margin,
                      crosscheck=args.crosscheck)
    return _write_study(study, args, write_figures, one_line=True)


class _Parser(argparse.ArgumentParser):
    """argparse, with a refused argument said in one line on stderr (no usage block), exit status 2."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="lmirobust",
        description="Discrete-time robust control: every problem solved by LMIs and by closed forms.")
    from . import __version__
    parser.add_argument("--version", action="version", version=f"lmirobust {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for add in (_add_demo, _add_ifac93, _add_jetengine, _add_glasstube):
        add(sub)
    return parser


def _add_demo(sub) -> None:
    """The ``demo`` subcommand."""
    demo = sub.add_parser("demo", help="solve the built-in examples by both routes and print the comparison table")
    demo.add_argument("--plots", metavar="DIR", help="also write PNG figures (singular values, H∞ peak) to DIR, "
                      "one sigma-<plant>.png per demo plant")
    demo.add_argument("--width", type=_count(40), default=100, metavar="N",
                      help="widest line of the tables (default 100; the system names are shortened to fit)")
    demo.add_argument("--full", action="store_true",
                      help="also run the jet-engine 4-DOF design by the LMI route (adds 2-5 min)")
    demo.set_defaults(func=_demo)


def _add_ifac93(sub) -> None:
    """The ``ifac93`` subcommand."""
    from .casestudies.ifac1993.methods import METHODS
    ifac = sub.add_parser("ifac93", help="the IFAC 1993 benchmark (thesis chapter 4): MOI designs, time-varying "
                          "simulation, Tables 4.1–4.3")
    ifac.add_argument("--stress", type=int, choices=(1, 2, 3), help="stress level of one design (with --method)")
    ifac.add_argument("--method", choices=METHODS, help="design method")
    ifac.add_argument("--table", type=int, choices=(1, 2, 3), help="every method at this stress level, beside the "
                      "thesis's Table 4.1/4.2/4.3")
    ifac.add_argument("--runs", type=_count(1), default=15, help="20-s runs (default 15)")
    ifac.add_argument("--seed", type=int, default=0, help="seed of the parameter variations and the noise")
    ifac.add_argument("--redesign", action="store_true", help="rerun MOI instead of loading the stored design "
                      "(minutes per method)")
    ifac.add_argument("--margins", action="store_true", help="certify the stability margin of the sampled (ZOH) "
                      "loop over the parameter box now (stored designs carry theirs; 1–3 min per design, measured "
                      "58–153 s)")
    ifac.add_argument("--crosscheck", action="store_true", help="solve each design's synthesis step again by the "
                      "LMI and the Riccati route now and print both levels and the gap (stored designs carry theirs; "
                      "about a second per design)")
    ifac.add_argument("--plot", metavar="FILE", help="write the runs' outputs and inputs to FILE (PNG; with --table one "
                      "file per method, FILE-<method>.png)")
    ifac.add_argument("--worst-case", action="store_true", help="compute the worst frozen-parameter step of the "
                      "level's box now (every corner and a search inside; 5-10 s per design) instead of reading "
                      "the stored one (shown under each row, worst_case in the JSON rows)")
    ifac.add_argument("--json", metavar="FILE", help="write the rows and controllers to FILE")
    ifac.set_defaults(func=_ifac93)


def _add_jetengine(sub) -> None:
    """The ``jetengine`` subcommand."""
    jet = sub.add_parser("jetengine", help="integrated control and diagnostics on the jet-engine surrogate "
                         "(thesis chapter 9): 4-DOF H∞ design by both routes, specifications, failure scenario")
    jet.add_argument("--plot", metavar="DIR", help="write the figures (maps, failure scenario) to DIR")
    jet.add_argument("--json", metavar="FILE", help="write γ by both routes, orders and the specifications to FILE")
    jet.add_argument("--order", type=_count(1), default=15, help="order of the reduced controller (default 15)")
    jet.add_argument("--method", choices=("riccati", "lmi"), default="riccati",
                     help="riccati (default): the Riccati route, seconds, with the stored cross-check of the LMI "
                          "route; lmi: the LMI γ-iteration cross-checked by the Riccati route (2-5 min)")
    jet.add_argument("--crosscheck", action="store_true", help="solve the design's H∞ problem by the LMI route now "
                     "(2-5 min) instead of reading the stored cross-check")
    jet.set_defaults(func=_jetengine)


def _add_glasstube(sub) -> None:
    """The ``glasstube`` subcommand."""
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
    glass.add_argument("--crosscheck", action="store_true", help="solve the design's H∞ problem by the LMI route "
                       "now (2-5 min) instead of reading the stored cross-check")
    glass.add_argument("--plot", metavar="DIR", help="write the step, sigma and trend figures to DIR")
    glass.add_argument("--json", metavar="FILE", help="write the study (bank, orders, noise, reduced controller "
                       "[r; y] → u) to FILE")
    glass.set_defaults(func=_glasstube)


def _count(minimum: int):
    """An argparse type: an integer ≥ ``minimum`` (refused before any work, in one line)."""
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"{value} is below {minimum}")
        return value
    return parse


def main(argv: list[str] | None = None) -> int:
    """Run one command; a library error is one line on stderr (``lmirobust COMMAND: error: …``), exit status 2."""
    from .exceptions import LmiRobustError

    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return args.func(args)
    except LmiRobustError as exc:
        print(f"lmirobust {args.command}: error: {str(exc).splitlines()[0]}", file=sys.stderr)
        return 2
    except BrokenPipeError:          # the reader went away (``lmirobust … | head``): stop quietly
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1


if __name__ == "__main__":
    sys.exit(main())

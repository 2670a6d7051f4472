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
    demo.set_defaults(func=_demo)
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

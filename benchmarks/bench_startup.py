"""Start-up cost: ``lmirobust --help`` and ``import lmirobust`` against ``python -c "import control"``.

Run on demand:  python benchmarks/bench_startup.py [--repeat 5]

Each command runs in a fresh interpreter (best of ``--repeat``), interleaved, in the same run.  Target
(the first-hour issue): ``lmirobust --help`` below half of ``import control`` alone.  The public names
are imported on first use (:mod:`lmirobust._lazy`), so neither python-control nor cvxpy is loaded by
``--help``.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time

COMMANDS = {
    "import control": [sys.executable, "-c", "import control"],
    "import lmirobust": [sys.executable, "-c", "import lmirobust"],
    "lmirobust --help": [sys.executable, "-c", "from lmirobust.cli import main; main(['--help'])"],
}


def best_times(repeat: int) -> dict:
    times = {name: float("inf") for name in COMMANDS}
    for _ in range(repeat):
        for name, command in COMMANDS.items():
            start = time.perf_counter()
            subprocess.run(command, check=False, capture_output=True)
            times[name] = min(times[name], time.perf_counter() - start)
    return times


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    times = best_times(parser.parse_args().repeat)
    base = times["import control"]
    for name, seconds in times.items():
        print(f"{name:18s} {seconds:7.3f} s   {seconds / base:6.2f}× import control")
    verdict = "met" if times["lmirobust --help"] < 0.5 * base else "NOT met"
    print(f"target lmirobust --help < 0.5 × import control: {verdict}")


if __name__ == "__main__":
    main()

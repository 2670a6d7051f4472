"""The IFAC 1993 study as one call: every method's row at a stress level, beside Tables 4.1–4.3.

:func:`run_study` is what ``lmirobust ifac93`` runs: the stored (or redesigned) MOI controller of each
method, its benchmark row (15 runs of 20 s), the thesis's own controllers where the OCR keeps them,
and the real-μ margin over the level's box when asked.
"""

from __future__ import annotations

import textwrap
from dataclasses import dataclass, field

from ...exceptions import InvalidOptionError
from . import benchmark as B
from ...design.moi.parameterisations import design_crosscheck
from .designs import METHODS, design_problem, synthesis_crosscheck

#: Width of the report's prose lines (the table rows are at most 100 characters too).
WIDTH = 100

__all__ = ["IfacStudy", "run_study", "table_methods"]


def table_methods(stress: int) -> list[str]:
    """The methods of the thesis's table at ``stress`` (μ has no level-3 design: Table 4.3 has no μ row)."""
    return [m for m in METHODS if m != "mu" or stress < 3]


@dataclass(frozen=True)
class IfacStudy:
    """Rows of one stress level.

    Attributes
    ----------
    stress, runs, seed : int
    redesign : bool
        The MOI designs were rerun instead of loaded.
    rows : list of dict
        One row per method with a design (the ``--json`` layout: see :func:`~.benchmark.benchmark_row`), with
        ``crosscheck`` ``{"lmi_gamma", "riccati_gamma", "rel_gap", "seconds"}`` of its synthesis step (``None``
        for PI and PID).
    results : dict
        Method → :class:`~.simulation.BenchmarkResult` of its row.
    lines : list of str
        The report, in the order it was made (a method without a design is a line, not an error).
    """

    stress: int
    runs: int
    seed: int
    redesign: bool
    rows: list = field(default_factory=list)
    results: dict = field(default_factory=dict)
    lines: list = field(default_factory=list)

    def report(self) -> list[str]:
        """The lines ``lmirobust ifac93`` prints."""
        return list(self.lines)

    def to_json(self) -> dict:
        """The ``--json`` payload: ``{"stress", "rows"}`` (keys read by tests outside this repository)."""
        return {"stress": self.stress, "rows": self.rows}


def _header(stress, runs, seed, redesign) -> list[str]:
    intro = (f"IFAC 1993 benchmark, stress level {stress}: {runs} runs of 20 s, seed {seed}; MOI designs "
             f"({'designed now' if redesign else 'stored'}).  {B.LEGEND}")
    return textwrap.wrap(intro, WIDTH) + [B.HEADER]


def _method_row(method, stress, runs, seed, redesign, margins, crosscheck, worst_case=False):
    """``(row, result)`` of one method; ``InvalidOptionError`` when it has no design at this level."""
    K, adaptive, info = B.method_controller(method, stress, redesign=redesign, seed=seed)
    row, result = B.benchmark_row(method, stress, K, adaptive=adaptive, runs=runs, seed=seed)
    if worst_case and not adaptive:
        row["worst_case"] = B.worst_case_row(K, stress)
    elif isinstance(info, dict) and "worst_case" in info and not adaptive:
        row["worst_case"] = info["worst_case"]
    if isinstance(info, dict) and "holdout" in info and not adaptive:
        row["validation"] = {k: info["holdout"][k] for k in ("runs", "seed", "max_abs_y", "max_abs_u", "passed")}
    if margins and not adaptive:
        margin = B.parametric_margin(K, stress)
        row["zoh_margin"] = [margin.margin, margin.margin_upper]
    elif isinstance(info, dict) and "zoh_margin" in info and not adaptive:
        row["zoh_margin"] = [info["zoh_margin"]["certified"], info["zoh_margin"]["destabilising"]]
    if isinstance(info, dict) and "real_mu_margin" in info and not adaptive:
        row["real_mu_margin"] = info["real_mu_margin"]
    if crosscheck and redesign:
        parameterisation = design_problem(method, stress).parameterisation
        row["crosscheck"] = design_crosscheck(parameterisation, info.parameters)
    elif crosscheck:
        row["crosscheck"] = synthesis_crosscheck(method, stress)
    elif isinstance(info, dict) and "crosscheck" in info:
        row["crosscheck"] = info["crosscheck"]
    return row, result


def _crosscheck_text(row) -> str:
    """``LMI γ …, Riccati γ …, gap …`` of a row's cross-check, for the ``--crosscheck`` table."""
    check = row.get("crosscheck")
    if check is None:
        return "    cross-check: no synthesis step"
    return (f"    cross-check: LMI {check['lmi_gamma']:.8g}, Riccati {check['riccati_gamma']:.8g}, gap "
            f"{check['rel_gap']:.1e} ({check['seconds']:.2f} s)")


def _worst_case_text(worst) -> str:
    """The ``--worst-case`` line under a row: the worst frozen parameters of the box and where."""
    where = " ".join(f"{k}={v:.3g}" for k, v in worst["parameters"].items())
    return (f"    worst frozen: |y| {worst['max_abs_y']:.3f} at {where}; |u| {worst['max_abs_u']:.2f}, "
            f"rise₀ {worst['max_rise_time']:.2f}")


def _validation_text(validation) -> str:
    """The held-out validation line under a row (``regenerate --holdout``)."""
    v = validation
    verdict = "within the limits" if v["passed"] else "BREAKS |y| ≤ 1.5 or |u| ≤ 5"
    return (f"    held-out: {v['runs']} time-varying runs (seed {v['seed']}): |y| {v['max_abs_y']:.3f}, "
            f"|u| {v['max_abs_u']:.2f}, {verdict}")


def _published_lines(stress, runs, seed, thesis) -> list[str]:
    lines = [""] + textwrap.wrap(f"The thesis's own controllers where the OCR keeps them (readings: "
                                 f"{len(B.READINGS)} noted in lmirobust.casestudies.ifac1993.benchmark.READINGS):",
                                 WIDTH)
    for method, (K, adaptive, eq) in B.published_controllers(stress).items():
        row, _ = B.benchmark_row(method, stress, K, adaptive=adaptive, runs=runs, seed=seed)
        lines.append(B.format_row({**row, "method": f"{method} ({eq})"[:14]}, thesis.get(method)))
    return lines


def run_study(stress: int, methods=None, *, runs: int = 15, seed: int = 0, redesign: bool = False,
              margins: bool = False, crosscheck: bool = False, published: bool | None = None,
              echo=None, worst_case: bool = False) -> IfacStudy:
    """Every method's benchmark row at ``stress`` (Tables 4.1–4.3).

    Parameters
    ----------
    stress : {1, 2, 3}
    methods : sequence of str, optional
        Default: the methods of the thesis's table (:func:`table_methods`).
    runs, seed : int
        20-s runs of the benchmark and the seed of their variations and noise.
    redesign : bool
        Rerun MOI instead of loading the stored designs (minutes per method).
    margins : bool
        Certify the margin of the sampled (ZOH) loop over the box now (:func:`~.benchmark.parametric_margin`)
        instead of reading the stored one; ``row["zoh_margin"]`` = ``[certified, destabilising]``.
    crosscheck : bool
        Solve each design's synthesis step again now by the LMI and the Riccati route (about a second per
        design) instead of reading the stored cross-check; the report shows both levels and the gap.
    published : bool, optional
        Also the rows of the thesis's own controllers (default: when ``methods`` is the whole table).
    echo : callable, optional
        Called with each report line as soon as it is made (the CLI passes ``print``).
    worst_case : bool
        Compute the worst frozen-parameter step of the level's box now (:func:`lmirobust.worst_case_step`:
        every corner and a search inside, 5–10 s per design) instead of reading the stored one:
        ``row["worst_case"]`` = ``{"max_abs_y", "max_abs_u", "max_rise_time", "parameters"}``
        (``parameters`` where max ``|y|`` is reached), shown under each row.

    Returns
    -------
    IfacStudy
        Each row also carries, from the stored record, ``worst_case`` (above) and ``validation`` =
        ``{"runs", "seed", "max_abs_y", "max_abs_u", "passed"}``: the held-out time-varying runs
        (:data:`~lmirobust.casestudies.ifac1993.designs.HOLDOUT`, a seed no design step used); both are
        shown under the row.
    """
    table = methods is None
    methods = table_methods(stress) if table else list(methods)
    study = IfacStudy(stress, runs, seed, redesign)

    def say(line):
        study.lines.append(line)
        if echo is not None:
            echo(line)

    for line in _header(stress, runs, seed, redesign):
        say(line)
    thesis = B.THESIS_TABLES[stress]
    for method in methods:
        try:
            row, result = _method_row(method, stress, runs, seed, redesign, margins, crosscheck, worst_case)
        except InvalidOptionError as exc:            # no stored design for this level: reported, not fatal
            say(f"{method:<15} no design: {exc}")
            continue
        study.rows.append(row)
        study.results[method] = result
        say(B.format_row(row, thesis.get(method), row.get("zoh_margin")))
        if "worst_case" in row:
            say(_worst_case_text(row["worst_case"]))
        if "validation" in row:
            say(_validation_text(row["validation"]))
        if crosscheck:
            say(_crosscheck_text(row))
    if table if published is None else published:
        for line in _published_lines(stress, runs, seed, thesis):
            say(line)
    return study

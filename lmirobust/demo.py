"""The main job behind ``lmirobust demo``: every quantity by both routes, side by side.

Each row solves one problem on one built-in discrete plant by the closed-form
route and by the LMI route, and shows their relative gap, the independent
verification, and the times.  Later problem families add rows here.
"""

from __future__ import annotations

import inspect
import textwrap
import time
from dataclasses import dataclass

import control
import numpy as np

from .analysis import h2_norm, hinf_norm
from .casestudies import ifac1993_nominal
from .systems import c2d
from .verify import SYNTHESIS_TOL, relative_gap, verify

__all__ = ["demo_plants", "DemoRow", "run_demo", "run_loop_shaping_rows", "run_mu_rows", "run_imc_rows", "dk_rows", "format_table"]


def _matlab_mimo_example() -> control.StateSpace:
    """The 3-state, 2x2 example of python-control's norm tests, sampled (ZOH) at 0.1 s.

    Its discrete H∞ norm 4.276759162964228 and H2 norm 0.707434962289554 were
    computed in MATLAB (python-control ``sysnorm_test.py``).
    """
    A = np.array([[-1.017041847539126, -0.224182952826418, 0.042538079149249],
                  [-0.310374015319095, -0.516461581407780, -0.119195790221750],
                  [-1.452723568727942, 1.7995860837102088, -1.491935830615152]])
    B = np.array([[0.312858596637428, -0.164879019209038],
                  [-0.864879917324456, 0.627707287528727],
                  [-0.030051296196269, 1.093265669039484]])
    C = np.array([[1.109273297614398, 0.077359091130425, -1.113500741486764],
                  [-0.863652821988714, -1.214117043615409, -0.006849328103348]])
    return c2d(control.ss(A, B, C, np.zeros((2, 2))), 0.1, method="zoh")


def _random_mimo(seed: int = 7, n: int = 8, m: int = 3, p: int = 2) -> control.StateSpace:
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((n, n))
    A *= 0.9 / np.max(np.abs(np.linalg.eigvals(A)))
    return control.ss(A, rng.standard_normal((n, m)), rng.standard_normal((p, n)), rng.standard_normal((p, m)), 0.05)


def demo_plants() -> dict:
    """Built-in discrete plants: name → StateSpace."""
    s = control.tf("s")
    return {
        "IFAC 1993 (4.1), ZOH": ifac1993_nominal(0.1),
        "MIMO 2x2 (MATLAB ref.)": _matlab_mimo_example(),
        "Skogestad W1, A=1e-4": c2d((s / 2 + 1) / (s + 1e-4), 0.1, method="bilinear"),
        "random 2x3, n=8, T=.05": _random_mimo(),
    }


@dataclass
class DemoRow:
    """One line of the demo table."""

    system: str
    quantity: str
    closed_form: float
    lmi: float
    rel_gap: float
    verified: bool
    t_closed_form: float
    t_lmi: float
    reference: float | None = None


def _timed(fn, *args, **kwargs):
    start = time.perf_counter()
    result = fn(*args, **kwargs)
    return result, time.perf_counter() - start


def _slycot_hinf(G):
    try:
        from slycot import ab13dd
    except ImportError:
        return None
    n, m, p = G.nstates, G.ninputs, G.noutputs
    gpeak, _ = ab13dd("D", "I", "N", "D", n, m, p, G.A, np.eye(n), G.B, G.C, G.D, 1e-12)
    return float(gpeak)


def run_demo(plants: dict | None = None, synthesis: bool = True) -> list[DemoRow]:
    """Compute every row of the demo table (norms, then synthesis problems)."""
    rows = []
    for name, G in (plants or demo_plants()).items():
        for quantity, fn, cf in (("H∞ norm", hinf_norm, "pencil"), ("H2 norm", h2_norm, "gramian")):
            a, ta = _timed(fn, G, method=cf)
            b, tb = _timed(fn, G, method="lmi")
            report = verify(b)
            ref = _slycot_hinf(G) if hinf_norm is fn else None
            rows.append(DemoRow(name, quantity, a.value, b.value, relative_gap(a.value, b.value), report.passed,
                                ta, tb, ref))
    extra = run_synthesis_rows() + run_loop_shaping_rows() + run_mu_rows() + run_imc_rows() if synthesis else []
    return rows + extra


def synthesis_problems() -> dict:
    """Built-in synthesis problems: name → (function, args)."""
    from .design import mixsyn, performance_weight
    from .robust_stabilization import ncf_gamma_opt
    from .synthesis import h2_syn, hinf_syn

    G = ifac1993_nominal(0.1)
    W1 = performance_weight(2.0, 1.0, 1e-4, 0.1)
    rng = np.random.default_rng(3)
    A = rng.standard_normal((4, 4))
    A *= 1.1 / np.max(np.abs(np.linalg.eigvals(A)))
    P = control.ss(A, rng.standard_normal((4, 3)), rng.standard_normal((3, 4)), rng.standard_normal((3, 3)), 0.1)
    P.D[2, 2] = 0.0
    return {
        "NCF γo (3.55), IFAC": (ncf_gamma_opt, (G,)),
        "H∞ syn., unstable n=4": (hinf_syn, (P, 1, 1)),
        "H2 syn., unstable n=4": (h2_syn, (P, 1, 1)),
        "mixsyn IFAC, W2 = 0.1": (mixsyn, (G, W1, 0.1)),
    }


def run_synthesis_rows() -> list[DemoRow]:
    """γ by the Riccati route and by the LMI route for each synthesis problem."""
    from .robust_stabilization import ncf_gamma_opt

    rows = []
    for name, (fn, args) in synthesis_problems().items():
        options = {} if fn is ncf_gamma_opt else {"check": False}
        # The Riccati optimum is the upper end of a bracket of relative width rtol (default 1e-6); the
        # demo compares the routes to 1e-6, so the bracket must be narrower than that.
        tight = {"rtol": 1e-9} if "rtol" in inspect.signature(fn).parameters else {}
        b, tb = _timed(fn, *args, method="riccati", **tight)
        a, ta = _timed(fn, *args, method="lmi", **options)
        ga = getattr(a, "gamma_opt", None) or a.gamma
        gb = getattr(b, "gamma_opt", None) or b.gamma
        verified = all(getattr(r, "verification", None) is None or r.verification.passed for r in (a, b))
        rows.append(DemoRow(name, "H2 cost" if a.norm == "h2" else "optimal γ", gb, ga, relative_gap(ga, gb),
                            verified, tb, ta))
    return rows


def run_mu_rows() -> list[DemoRow]:
    """μ upper bound: fast route (Osborne + BFGS) against the LMI route, with SLICOT AB13MD as reference."""
    from ._frequency import frequency_response
    from .casestudies import distillation_robust_performance
    from .mu import mu_upper_bound
    from .synthesis import hinf_syn
    from .systems import lft

    problem = distillation_robust_performance(0.1)
    K = hinf_syn(problem.plant, 2, 2, method="riccati").controller
    N = lft(problem.plant, K, 2, 2)
    rng = np.random.default_rng(5)
    M6 = rng.standard_normal((6, 6)) + 1j * rng.standard_normal((6, 6))
    cases = {"distillation RP, 0.35": (frequency_response(N.A, N.B, N.C, N.D, 0.35 * N.dt),
                                                         problem.blocks),
             "complex 6x6, 1+2+3": (M6, [[1, 1], [2, 2], [3, 3]])}
    rows = []
    for name, (M, blocks) in cases.items():
        fast, tf = _timed(mu_upper_bound, M, blocks, method="fast", check=False)
        lmi, tl = _timed(mu_upper_bound, M, blocks, method="lmi", check=False)
        rows.append(DemoRow(name, "μ upper", fast.value, lmi.value, relative_gap(fast.value, lmi.value),
                            relative_gap(fast.value, lmi.value) <= 1e-4, tf, tl, _slycot_mu(M, blocks)))
    return rows


def run_loop_shaping_rows() -> list[DemoRow]:
    """Loop shaping on the IFAC 1993 plant: the optimal controller (3.81) and the 2-DOF design, both routes."""
    from .design import lsdp_2dof, ncfsyn
    from .robust_stabilization import ncf_gamma_opt

    G = ifac1993_nominal(0.1)
    rows = []
    # each route timed on its own: the closed-form design, then the LMI minimisation that checks its γ_o
    res, t_cf = _timed(ncfsyn, G, None, None, method="riccati", factor=1, check=False)
    lmi, t_lmi = _timed(ncf_gamma_opt, res.shaped_plant, method="lmi")
    gap = relative_gap(lmi.value, res.gamma_opt)
    rows.append(DemoRow(f"ncfsyn opt. (3.81) {res.kinf.nstates}/{G.nstates}", "optimal γ",
                        res.gamma_opt, lmi.value, gap, res.verification.passed and gap <= SYNTHESIS_TOL, t_cf, t_lmi))
    W1 = control.tf([1.0, 1.0], [1.0, 1e-3])
    Mo = control.tf([1.0], [0.5, 1.0])
    b, tb = _timed(lsdp_2dof, G, W1, Mo, 1.0, method="riccati", check=False)
    a, ta = _timed(lsdp_2dof, G, W1, Mo, 1.0, method="lmi", check=False)
    rows.append(DemoRow("lsdp_2dof IFAC, 2-DOF", "optimal γ", b.gamma_opt, a.gamma_opt,
                        relative_gap(a.gamma_opt, b.gamma_opt), a.verification.passed and b.verification.passed,
                        tb, ta))
    return rows


def run_imc_rows() -> list[DemoRow]:
    """IMC model matching (thesis 5.54–5.57) and NCF-IMC (5.64–5.67): closed form against LMI."""
    from .design import imc_ncfsyn, imc_syn, performance_weight
    from .design.imc.ncf import ncf_imc_plant
    from .synthesis import hinf_syn

    dt = 0.1
    G = control.ss(c2d(control.tf([1.0], [1.0, 1.0]), dt, method="zoh") * c2d(control.tf([2.0], [1.0, 2.0]), dt,
                                                                            method="zoh"))
    Wo = performance_weight(2.0, 1.0, 1e-4, dt)
    rows = []
    b, tb = _timed(imc_syn, G, Wo, None, "mixed", method="riccati", check=False)
    a, ta = _timed(imc_syn, G, Wo, None, "mixed", method="lmi", check=False)
    rows.append(DemoRow("IMC 2-block, 2nd order", "optimal γ", b.gamma_opt, a.gamma_opt,
                        relative_gap(a.gamma_opt, b.gamma_opt), a.verification.passed and b.verification.passed,
                        tb, ta))
    res, t_cf = _timed(imc_ncfsyn, G, None, None, method="riccati", factor=1.1, check=False)
    P = ncf_imc_plant(res.extras["shaped_plant"])[0]
    lmi, t_lmi = _timed(hinf_syn, P, G.noutputs, G.ninputs, method="lmi", check=False)
    gap = relative_gap(lmi.gamma_opt, res.gamma_opt)
    rows.append(DemoRow("NCF-IMC γo vs IMC LMI", "optimal γ", res.gamma_opt, lmi.gamma_opt, gap,
                        res.verification.passed and gap <= SYNTHESIS_TOL, t_cf, t_lmi))
    return rows


def _slycot_mu(M, blocks):
    try:
        from slycot import ab13md
    except ImportError:
        return None
    sizes = np.array([b[0] for b in blocks])
    return float(ab13md(np.asarray(M, dtype=complex), sizes, np.full(len(sizes), 2))[0])


def dk_rows(max_iter: int = 4, width: int = 100) -> list[str]:
    """Lines of the D-K table: the distillation robust-performance problem, Riccati K-steps."""
    import warnings

    from .casestudies import distillation_robust_performance
    from .design import musyn
    from .exceptions import LmiRobustWarning

    problem = distillation_robust_performance(0.1)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", LmiRobustWarning)
        result, t = _timed(musyn, problem.plant, 2, 2, problem.blocks, order=4, method="riccati",
                           max_iter=max_iter)
    lines = [f"{'iteration':>9s} {'scaled γ':>12s} {'peak μ':>12s} {'D order':>8s} {'K order':>8s}"]
    for h in result.history:
        lines.append(f"{h['iteration']:9d} {h['gamma']:12.6f} {h['mu_peak']:12.6f} {h['scaling_order']:8d} "
                     f"{h['controller_order']:8d}")
    lines += textwrap.wrap(f"final: peak μ {result.mu_peak:.6f} ≤ γ {result.gamma:.6f}; LMI at the peak: "
                           f"{result.mu_sweep.peak_check.crosscheck.summary()}; {t:.1f} s", width,
                           subsequent_indent="  ")
    lines += textwrap.wrap(f"stop: {result.stop_reason}", width, subsequent_indent="  ")
    return lines


#: Width of the fixed columns of :func:`format_table` (everything but the system name).
_FIXED_COLUMNS = 78


def format_table(rows: list[DemoRow], width: int = 100) -> str:
    """The demo table as text, at most ``width`` (≥ 90) columns wide (system names are shortened to fit).

    Columns: system, quantity, the closed-form and LMI values (9 significant digits), their
    relative gap, whether every independent check passed, the time of each route in ms and
    SLICOT's value where it computes the same quantity (AB13DD, AB13MD).
    """
    name = max(12, width - _FIXED_COLUMNS)
    head = (f"{'system':{name}s} {'quantity':10s} {'closed form':>12s} {'LMI':>12s} {'rel.gap':>7s} {'ok':>3s} "
            f"{'cf ms':>7s} {'LMI ms':>7s} {'SLICOT':>12s}")
    lines = [head, "-" * len(head)]
    for r in rows:
        ref = f"{r.reference:12.9g}" if r.reference is not None else f"{'':12s}"
        system = r.system if len(r.system) <= name else r.system[:name - 1] + "…"
        lines.append(f"{system:{name}s} {r.quantity:10s} {r.closed_form:12.9g} {r.lmi:12.9g} {r.rel_gap:7.1e} "
                     f"{'yes' if r.verified else 'NO':>3s} {1e3 * r.t_closed_form:7.1f} {1e3 * r.t_lmi:7.1f} {ref}")
    return "\n".join(lines)


def reduction_rows() -> list[str]:
    """Lines of the model-reduction table: a padded, non-minimal H∞ controller reduced by SPA and truncation."""
    import scipy.linalg as sla

    from .design import mixsyn, performance_weight
    from .reduction import balred

    G = ifac1993_nominal(0.1)
    K = mixsyn(G, performance_weight(2.0, 1.0, 1e-4, 0.1), W2=0.1, method="riccati", check=False).controller
    A = sla.block_diag(K.A, np.diag([0.3, -0.2, 0.55]), [[0.7]])
    B = np.vstack([K.B, 1e-9 * np.ones((3, 1)), [[0.0]]])
    C = np.hstack([K.C, 1e-9 * np.ones((1, 3)), [[1.0]]])
    Kbig = control.ss(A, B, C, K.D, 0.1)
    lines = [f"{'system':26s} {'method':9s} {'order':>5s} {'bound 2Σσ_tail':>14s} {'+ floor':>10s} "
             f"{'H-inf error':>11s} {'|ΔDC gain|':>10s} {'t [ms]':>7s}"]
    for method in ("spa", "truncate"):
        for order in (3, 4):
            res, t = _timed(balred, Kbig, order, method=method)
            ddc = float(np.max(np.abs(control.dcgain(res.reduced) - control.dcgain(Kbig))))
            floor = "-" if res.error_floor is None else f"{res.error_floor:.3e}"
            lines.append(f"{'mixsyn K + 4 padding modes':26s} {method:9s} {order:5d} {res.error_bound:14.3e} "
                         f"{floor:>10s} {res.error:11.3e} {ddc:10.1e} {1e3 * t:7.1f}")
    lines.append("(floor: the measured error of the balancing itself, shown when only rounding-level Hankel\n"
                 " values were removed; error ≤ bound + floor)")
    return lines


def real_parameter_rows(width: int = 100, percent: float = 10.0) -> list[str]:
    """Lines of the real-parameter section: the IFAC loop's margin over a box of its five parameters.

    The box (± ``percent`` % of every nominal value) is an assumption: the thesis's interval table is
    damaged in the OCR.  The controller is the mixed-sensitivity design of the synthesis rows.
    """
    from .casestudies import NOMINAL_PARAMETERS, ifac1993_uncertain
    from .design import mixsyn, performance_weight
    from .uncertain.robust import parametric_stability_margin

    box = {name: abs(value) * percent / 100 for name, value in NOMINAL_PARAMETERS.items()}
    G = ifac1993_uncertain(box, dt=0.1)
    K = mixsyn(G.nominal, performance_weight(2.0, 1.0, 1e-4, 0.1), W2=0.1, method="riccati", check=False).controller
    result, t = _timed(parametric_stability_margin, G.lft(-K, 1, 1))
    return textwrap.wrap(result.summary() + f"; {t:.1f} s", width, subsequent_indent="  ")


def control_diagnostic_rows(width: int = 100, both_routes: bool = False) -> list[str]:
    """Lines of the 4-DOF section: the jet-engine surrogate's single-step design (§9.6.2).

    ``both_routes=True`` (``lmirobust demo --full``): the LMI route runs the γ-iteration and
    ``check=True`` solves the same augmented plant (9.55) by the Riccati route and compares the
    optimal γ (four clarabel solves of about 300 interior-point iterations on the 28-state plant,
    2–5 min: the rest of the demo takes about 1.5 min).  Otherwise the Riccati route designs it, its
    closed loop verified independently (pencil H∞ norm, stability), and the line says how to run the
    LMI route; the 4-DOF routes are compared on random plants in the tests and notebook 09.
    """
    from .casestudies import jet_engine as J

    if both_routes:
        result, t = _timed(J.design, method="lmi", check=True)
        cross = result.verification.crosscheck
        routes = (f"γ: LMI {cross.gamma_lmi:.6g}, Riccati {cross.gamma_closed_form:.6g} "
                  f"(gap {cross.rel_gap:.1e})")
    else:
        result, t = _timed(J.design, method="riccati", check=False)
        routes = (f"γ: Riccati {result.gamma_opt:.6g}, closed loop verified: {result.verification.passed} "
                  "(LMI route: lmirobust demo --full or lmirobust jetengine, 2–5 min)")
    specs = J.specifications(result)
    passed = sum(spec["pass"] for spec in specs.values())
    reduction, diff = J.reduce_controller(result)
    line = (f"{routes}; 4-DOF controller {result.controller.nstates} states, reduced to "
            f"{reduction.reduced.nstates} within {100 * diff:.2f} % of the failure scenario; §9.6.2 specifications "
            f"met: {passed} of {len(specs)} (lmirobust jetengine lists them); {t:.1f} s")
    return textwrap.wrap(line, width, subsequent_indent="  ")

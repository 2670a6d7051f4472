"""Tables 4.1–4.3: the thesis's published numbers, its readable controllers, and the rows of ours.

``THESIS_TABLES`` are Tables 4.1–4.3 as printed (largest overshoot, largest undershoot, longest rise
time; ``inf`` for "> 10").  The thesis's rise time in these tables is "the time for the output to
go from −0.8 to +0.8" (§4.5); the rows here give it (``max_rise_time``) and the rise time of (4.38)
from the step instant (``max_rise_time_from_step``).

``published_controllers(stress)`` rebuilds the controllers of §4.5.2 whose numbers survive the
OCR.  Where a digit is lost the value chosen is said in :data:`READINGS`; the others are printed
in the thesis only in part (the PI-weight numerators of (4.46) and (4.52), the level-2 PID (4.47),
the level-2 W₂ of (4.51)) and are not rebuilt.
"""

from __future__ import annotations

from typing import NamedTuple

import control

from ...design.moi.parameterisations import LQG, NEAR_INTEGRATOR, two_input
from ...sampled_data import closed_loop_at_samples
from ...systems import c2d, spectral_radius
from .._store import system_json as controller_json
from .figures import benchmark_plot
from .plant import (DEFAULT_SAMPLE_TIME, ifac1993_complete_continuous, ifac1993_nominal, parameter_box,
                    vertex_plants)
from .simulation import simulate_benchmark

__all__ = ["THESIS_TABLES", "READINGS", "published_controllers", "benchmark_row", "corner_stability",
           "controller_json", "MethodDesign", "method_controller", "format_row", "benchmark_plot", "HEADER",
           "parametric_margin", "bilinear_family_margin", "uncertain_box_plant", "worst_case_row"]

INF = float("inf")
THESIS_TABLES = {
    1: {"pi": (1.1, 1.4, 2.6), "lqg": (1.1, 1.26, 2.7), "mixsyn": (1.25, 1.3, 2.6), "lsdp": (1.1, 1.25, 2.7),
        "lsdp-prefilter": (1.2, 1.26, 2.6), "lsdp-2dof": (1.15, 1.26, 2.6), "mu": (1.2, 1.3, 2.2)},
    2: {"pid": (1.1, 1.26, 6.0), "lqg": (1.2, 1.3, 3.6), "mixsyn": (1.26, 1.3, 3.6), "lsdp": (1.1, 1.16, 4.0),
        "lsdp-2dof": (1.2, 1.17, 3.7), "mu": (1.4, 1.37, 2.7)},
    3: {"pid": (1.1, 1.25, INF), "lqg": (1.25, 1.18, INF), "mixsyn": (1.15, 1.2, INF), "lsdp": (1.3, 1.25, 10.0),
        "lsdp-prefilter": (1.3, 1.3, 9.0), "lsdp-2dof": (1.1, 1.16, 10.0), "adaptive": (1.3, 1.3, 6.6)},
}

READINGS = {
    "pi (4.42)": "K(s) = 2.30 + 0.52/s",
    "lqg (4.43), (4.48), (4.55)": "ρ_f's power of ten is lost in the OCR; 10⁻³ is used",
    "mixsyn (4.56)": "W₁'s s-coefficient 10.69·10⁻? with ? lost; 10⁻³ is used; the 0.53·10⁻⁶ pole is moved to "
                     "10⁻⁵ rad/s (NEAR_INTEGRATOR: closer to s = 0 the LMI route cannot solve it to 1e-4)",
}

_S = control.tf("s")


def _bilinear(sys, dt):
    """A controller or weight designed in s, on the bilinear map at ``dt`` (as the thesis, §4.4.3)."""
    return c2d(control.ss(sys), dt, method="bilinear")


def published_controllers(stress: int, dt: float = DEFAULT_SAMPLE_TIME) -> dict:
    """The thesis's readable controllers of one stress level, as 2-input discrete controllers.

    Parameters
    ----------
    stress : {1, 2, 3}
    dt : float

    Returns
    -------
    dict
        ``{method: (controller, adaptive, equations)}``.
    """
    from ...design.loopshaping import lsdp_2dof, ncfsyn
    from ...design.mixsyn import mixsyn

    G = ifac1993_nominal(dt)
    lqg = LQG(G)
    out = {}
    if stress == 1:
        out["pi"] = (two_input(_bilinear(2.30 + 0.52 / _S, dt)), False, "4.42")
        out["lqg"] = (lqg({"qc": 40.08, "rho_c": 1.0, "qf": 1.0, "rho_f": 1e-3}).controller, False, "4.43")
    if stress == 2:
        out["lqg"] = (lqg({"qc": 38.08, "rho_c": 0.818, "qf": 1.217, "rho_f": 2.823e-3}).controller, False, "4.48")
    if stress == 3:
        out["lqg"] = (lqg({"qc": 28.07, "rho_c": 0.590, "qf": 1.659, "rho_f": 5.079e-3}).controller, False, "4.55")
        W1 = _bilinear((10.69e-3 * _S + 0.157) / ((_S + 0.6356) * (_S + NEAR_INTEGRATOR)), dt)
        W2 = _bilinear((61.5 * _S + 240) / (_S + 400), dt)
        K = two_input(mixsyn(G, W1, W2, method="riccati", check=False).controller)
        out["mixsyn"] = (K, False, "4.56–4.57")
        out["adaptive"] = (K, True, "4.56–4.57 + Fig. 4.4")
        Wl = _bilinear((3.244 * _S**2 + 1.844 * _S + 1.662) / (_S * (1.570 * _S**2 + 1.666 * _S + 1)), dt)
        out["lsdp"] = (two_input(-control.ss(ncfsyn(G, Wl, method="riccati", factor=1.0, check=False).controller)),
                       False, "4.58")
        Wp = _bilinear((3.390 * _S**2 + 1.760 * _S + 1.627) / (_S * (1.459 * _S**2 + 1.817 * _S + 1)), dt)
        Kp = _bilinear((0.579 * _S**2 + 1.092 * _S + 1) / (0.127 * _S**2 + 0.647 * _S + 1), dt)
        Kfb = -control.ss(ncfsyn(G, Wp, method="riccati", factor=1.0, check=False).controller)
        out["lsdp-prefilter"] = (two_input(Kfb, Kp), False, "4.59–4.60")
        W2dof = c2d(control.ss(420 * (_S + 0.0342) / (_S * (148 * _S + 1))), dt, method="zoh")  # see LSDP2DOF
        res = lsdp_2dof(G, W2dof, 1 / (2.8 * _S + 1), rho=1.2, method="riccati", check=False)
        out["lsdp-2dof"] = (res.controller, False, "4.61")
    return out


def corner_stability(controller, stress: int) -> tuple[bool, float]:
    """Closed-loop stability on every corner of the stress level's box (complete plant (4.2)).

    Parameters
    ----------
    controller : StateSpace
        ``[r; y] → u``.
    stress : {1, 2, 3}

    Returns
    -------
    tuple
        ``(stable on every corner, largest closed-loop pole modulus)``.
    """
    radius = max(spectral_radius(closed_loop_at_samples(G, controller).A) for G in vertex_plants(stress, "corners"))
    return radius < 1.0, radius


def benchmark_row(method: str, stress: int, controller, *, adaptive: bool = False, runs: int = 15, seed=0):
    """Simulate and return the JSON row (``controller`` included) and the :class:`BenchmarkResult`.

    Parameters
    ----------
    method : str
    stress : {1, 2, 3}
    controller : StateSpace
        ``[r; y] → u``.
    adaptive : bool
        With the gain-adaptive scheme of Fig. 4.4.
    runs : int
    seed : int

    Returns
    -------
    tuple
        ``(row, result)``.
    """
    result = simulate_benchmark(controller, stress, runs=runs, seed=seed, adaptive=adaptive)
    stable, radius = corner_stability(controller, stress)
    row = {**result.row(method), "max_rise_time_from_step": result.max_rise_time_from_step,
           "within_limit": result.within_limit, "corners_stable": stable, "corner_spectral_radius": radius,
           "controller": controller_json(controller)}
    return row, result


class MethodDesign(NamedTuple):
    """A method's controller at a stress level (:func:`method_controller`); unpacks as ``(K, adaptive, info)``."""

    controller: control.StateSpace
    adaptive: bool              # the level-3 adaptive scheme (Fig. 4.4) around the mixsyn design
    info: object                # the stored record (dict) or the MoiResult of a new search


def method_controller(method: str, stress: int, *, redesign: bool = False, seed: int = 0, progress=None):
    """The controller of a method at a stress level: the stored MOI design, or a new one.

    Parameters
    ----------
    method : str
        One of :data:`lmirobust.casestudies.ifac1993.designs.METHODS`.
    stress : {1, 2, 3}
    redesign : bool
        Run MOI now (minutes) instead of loading the stored design.
    seed : int
        Seed of a new MOI run.
    progress : bool or None
        Progress bar of a new MOI run.

    Returns
    -------
    MethodDesign
        ``(controller, adaptive, info)``; ``info`` is the stored record or the :class:`MoiResult`.
    """
    from .designs import design, stored_design

    adaptive = method == "adaptive"
    if redesign:
        result = design(method, stress, seed=seed, progress=progress)
        return MethodDesign(result.design.controller, adaptive, result)
    built, record = stored_design(method, stress)
    return MethodDesign(built.controller, adaptive, record)


def format_row(row: dict, thesis=None, margin=None) -> str:
    """One line of a table (at most 100 characters): our numbers, the thesis's (overshoot, undershoot, rise)
    if any, and the box margin of the sampled loop ``[certified, destabilising]`` if given (:data:`HEADER`)."""
    text = (f"{row['method']:<14} {row['max_overshoot']:5.3f} {row['max_undershoot']:5.3f} "
            f"{row['max_rise_time']:5.2f} {row['max_rise_time_from_step']:5.2f} {row['max_settling_time']:5.2f} "
            f"{row['max_abs_y']:5.3f} {row['max_abs_u']:5.2f} {'yes' if row['within_limit'] else 'NO':>4} "
            f"{'yes' if row['corners_stable'] else 'NO':>4}")
    rise = "" if thesis is None else ("> 10" if thesis[2] == INF else f"{thesis[2]:.1f}")
    text += " |" + ("" if thesis is None else f" {thesis[0]:.2f} {thesis[1]:.2f} {rise:>4}").ljust(16)
    if margin is not None:
        text += " [{:.3f}, {:.3f}]".format(*margin)
    return text.rstrip()


#: The header of :func:`format_row`'s columns (explained by :data:`LEGEND`).
HEADER = (f"{'method':<14} {'over.':>5} {'undr.':>5} {'rise':>5} {'rise₀':>5} {'settl':>5} {'|y|':>5} {'|u|':>5} "
          f"{'≤1.5':>4} {'crnr':>4} |{' ov.  un. rise':<16} box margin")
#: What the columns of :data:`HEADER` are.
LEGEND = ("Columns, each the worst over the runs: overshoot, undershoot, rise (the thesis's −0.8 → +0.8), rise₀ "
          "(4.38, from the step), settling time (within the 10-s half-period of the set-point square wave: 9.98 means "
          "not settled before the next step), max |y|, max |u|; |y| ≤ 1.5 in every run; stable at every corner "
          "of the box; | the thesis's overshoot, undershoot and rise; the stability margin of the sampled (ZOH) loop "
          "over the box (certified at every frozen parameter, destabilising).")


def worst_case_row(controller, stress: int, *, max_evaluations: int = 150) -> dict:
    """The worst frozen-parameter step (−1 → +1, 20 s) of the level's box: max ``|y|``, max ``|u|``, rise₀ (4.38).

    Each by :func:`lmirobust.worst_case_step` on the complete plant (4.2), ZOH-sampled with
    ``controller`` — every corner of the box and a search inside.  ``parameters``: where max ``|y|`` is
    reached.  Frozen parameters only: the benchmark's own simulation covers the time-varying ones.
    """
    from ...design.moi import functionals as F
    from ...uncertain.worst_case import worst_case_step

    box = parameter_box(stress)

    def plant(p):
        return ifac1993_complete_continuous(**p)

    worst = worst_case_step(plant, controller, box, {"max_abs_y": F.max_abs_output, "max_abs_u": F.max_abs_input,
                                                     "max_rise_time": F.rise_time},
                            duration=20.0, starts=2, max_evaluations=max_evaluations)
    return {**{k: float(v.value) for k, v in worst.items()}, "parameters": worst["max_abs_y"].parameters}


def parametric_margin(controller, stress: int, *, level: float | None = None, max_cells: int = 1500,
                      max_levels: int = 8):
    """The stability margin of the sampled-data loop that runs, over the stress level's parameter box.

    The complete plant (4.2) with every parameter of :data:`STRESS_LEVELS` uncertain, held by a
    zero-order hold at the controller's sample time: :func:`lmirobust.sampled_stability_margin`
    certifies stability at every frozen parameter of ``margin``·box by a cover of cells (its module
    notes), and finds destabilising parameters on the rays to the corners (verified by the crossing
    of the spectral radius).  The stored margins (``regenerate --margins``) use the defaults: at most
    ``max_cells`` cells per level and ``max_levels`` levels, so a level the cells cannot settle within
    that budget is reported below the true margin, never above it.

    Parameters
    ----------
    controller : StateSpace
        ``[r; y] → u``; the loop is closed through its ``y`` column.
    stress : {1, 2, 3}
    level : float, optional
        Certify this level only (e.g. 1: the box itself).
    max_cells, max_levels : int
        The budget of :func:`~lmirobust.sampled_stability_margin`.

    Returns
    -------
    RobustStabilityMargin
    """
    from ...uncertain.sampled_margin import sampled_stability_margin

    K = control.ss(controller)
    return sampled_stability_margin(uncertain_box_plant(stress), K[:, 1:], level=level, max_cells=max_cells,
                                    max_levels=max_levels)


def bilinear_family_margin(controller, stress: int):
    """The real-μ stability margin of the *bilinear neighbour* of the loop over the stress level's box.

    The plant family is (4.2) with every parameter of :data:`STRESS_LEVELS` uncertain, discretised by
    the bilinear map, which keeps the family an exact LFT of the parameters.  The designs run on the
    ZOH-sampled plant, whose family is not an LFT of the parameters, and the two maps differ by
    more than frequency warping (the hold adds about half a sample of phase lag: 14° at the 5 rad/s
    resonance).  So this is the margin of a neighbouring family, not a certificate for the sampled-data
    loop (that is :func:`parametric_margin`): measured on the stored LSDP + prefilter design at level 2,
    the bilinear family is destabilised at 0.77 of the box, while the ZOH loop is certified over 0.74 of it
    and no ray to a corner destabilises it before 1.016.

    Parameters
    ----------
    controller : StateSpace
        ``[r; y] → u``; the loop is closed through its ``y`` column.
    stress : {1, 2, 3}

    Returns
    -------
    RobustStabilityMargin
    """
    from ...uncertain.robust import parametric_stability_margin

    K = control.ss(controller)
    return parametric_stability_margin(uncertain_box_plant(stress, dt=float(K.dt)).lft(K[:, 1:], 1, 1))


def uncertain_box_plant(stress: int, dt: float | None = None):
    """The complete plant (4.2) with the parameters of the stress level's box uncertain: continuous
    (``dt=None``, for the ZOH loop) or its exact bilinear LFT at ``dt``.

    Parameters
    ----------
    stress : {1, 2, 3}
    dt : float, optional

    Returns
    -------
    UncertainSystem
    """
    from .plant import EXTRA_LAG, STRESS_LEVELS, ifac1993_uncertain

    box = {k: v for k, v in STRESS_LEVELS[stress].items() if v > 0}
    return ifac1993_uncertain(box, dt=dt, extra_lag=EXTRA_LAG)

"""μ-synthesis by D-K iteration (thesis §2.4.5), with full complex blocks.

One iteration, with N = F_l(P, K) the closed loop w → z and D(z) the current
fitted scalings (D = I at the start):

1. **μ/D-step.** At each grid frequency, the fast D-scaling bound of the *scaled*
   closed loop D N D⁻¹ gives a correction D̂(ω). As the thesis prescribes, the
   scalings are multiplied *before* fitting, ``d_total(ω) = |d_fit(e^{jωT})|·d̂(ω)``,
   and the product is fitted afresh to the original plant, so the scaled plant
   never accumulates the states of earlier fits. (Since μ is invariant under
   commuting scalings, d_total is the optimal scaling of N itself, found from a
   better-conditioned start.)
2. **Fit.** Each dᵢ(ω), normalised so that the last block's scaling is 1, is fitted
   by a stable, minimum-phase dᵢ(z) of the chosen order
   (:func:`lmirobust.design.dfit.fit_magnitude`: log-magnitude least squares over
   reflection coefficients, so stability and minimum phase hold by construction).
3. **K-step.** ``hinf_syn`` on P_D = diag(D_L(z), I) · P · diag(D_R(z)⁻¹, I), by
   either route; its γ is the H∞ norm of the scaled closed loop, which bounds the
   peak μ of the new N (μ ≤ σ̄(D N D⁻¹) ≤ ‖D N D⁻¹‖∞ at every frequency).

The iteration stops when the peak μ upper bound fails to decrease by ``rtol``
relative (keeping the best controller), when a K-step fails its verification
(it warns and keeps the best so far), or at ``max_iter`` (then it warns).

Measured on :func:`lmirobust.casestudies.distillation_robust_performance`
(T = 0.1 min, 4th-order fits, Riccati K-steps): peak μ 1.2232 → 1.0477 → 1.0431 →
… → 1.0343 in 8 iterations, decreasing at every step (Skogestad & Postlethwaite
report 0.974 for the continuous-time problem; the discrete H∞ optimum tends to
the continuous one, 1.1798, as T → 0: 1.2232 at 0.1, 1.2005 at 0.05). With
2nd-order fits the same run stalls at 1.1287: the fit order matters more than the
number of iterations.
"""

from __future__ import annotations

import warnings

import control
import numpy as np

from .._frequency import frequency_response
from .._validation import sample_time
from ..exceptions import (DimensionError, InfeasibleError, InvalidOptionError, LmiRobustWarning, SolverError,
                          UnsupportedError, VerificationError)
from ..blocks import as_structure
from ..mu.bounds import mu_upper_bound
from ..mu.sweep import frequency_grid, mu_sweep
from ..results import MusynResult
from ..synthesis import hinf_syn
from .._progress import progress_bar
from ..systems import GeneralizedPlant, generalized_plant, lft
from .dfit import fit_magnitude

__all__ = ["musyn"]


def musyn(P, nmeas: int | None, ncon: int | None, blocks, omega=None, *, order: int = 4, method: str = "lmi", check=True,
          max_iter: int = 10, rtol: float = 1e-3, progress: bool | None = None) -> MusynResult:
    """D-K iteration: a controller that minimises the peak μ of the closed loop (thesis §2.4.5).

    Parameters
    ----------
    P : system or GeneralizedPlant
        Discrete plant with inputs [w; u] and outputs [z; y]; Δ closes w = Δ z.
    nmeas, ncon : int or None
        Measurements (last outputs) and controls (last inputs); ``None`` takes them from a
        ``GeneralizedPlant`` ``P``.
    blocks : array_like
        The structure of Δ (mussv convention), performance block included (last); full
        blocks only.
    omega : array_like, optional
        Frequency grid in rad/s (default :func:`lmirobust.mu.frequency_grid`).
    order : int
        Order of each fitted scaling dᵢ(z).
    method, check
        Route and check of each K-step (as in :func:`lmirobust.hinf_syn`).
    max_iter : int
        Bound on the D-K iterations.
    rtol : float
        Relative decrease of the peak μ below which the iteration stops.
    progress : bool or None
        tqdm progress bar over the iterations; ``None`` (default) shows it only when run
        interactively (a terminal or a notebook).

    Returns
    -------
    MusynResult
        ``controller`` (u = K y), ``closed_loop`` (the unscaled N), ``gamma`` (H∞ norm of the scaled
        closed loop, verified), ``mu_peak``, ``mu_sweep`` (final N, with the LMI check at the
        peak), ``scalings`` (dᵢ(z)), ``history`` (one dict per iteration: ``gamma``, ``mu_peak``,
        ``scaling_order``, ``controller_order``), ``stop_reason``.

    Raises
    ------
    DimensionError
        The structure does not match the w/z channels of P.
    UnsupportedError
        Repeated scalar blocks (their D is a matrix function; fit not implemented).
    """
    gp = generalized_plant(P, nmeas, ncon, "musyn")
    structure = _full_block_structure(gp, blocks)
    if not isinstance(order, (int, np.integer)) or order < 0:
        raise InvalidOptionError(f"order must be a non-negative integer, got {order!r}")
    if not isinstance(max_iter, (int, np.integer)) or max_iter < 1:
        raise InvalidOptionError(f"max_iter must be a positive integer, got {max_iter!r}")
    omega = frequency_grid(gp.system) if omega is None else np.asarray(omega, dtype=float)
    bar = progress_bar(progress, total=max_iter, desc="D-K iteration", unit="it")
    try:
        best, history, stop_reason = _dk_iteration(gp, structure, omega, order=order, max_iter=max_iter, rtol=rtol,
                                                   method=method, check=check, bar=bar)
    finally:
        bar.total = bar.n   # stopped early: the bar ends full
        bar.close()
    return _result(best, history, stop_reason, structure, omega, method)


def _full_block_structure(gp, blocks):
    """The block structure, if the D-step can fit it (full complex blocks) and it fits ``gp``'s w and z."""
    structure = as_structure(blocks)
    if structure.has_real:
        raise UnsupportedError("musyn's D-step fits complex D-scalings only; real parameter blocks [-r, 0] need "
                               "D-G scalings fitted over frequency (not built). Design for a complex cover of the "
                               "parameters ([1, 0] per real scalar) and analyse the design with the real structure: "
                               "lmirobust.mu_sweep(N, blocks) or robust_stability(...) take [-r, 0]")
    if any(b.scalar for b in structure.blocks):
        raise UnsupportedError("musyn fits scalar dᵢ(z) for full blocks only; a repeated scalar block needs a "
                               "matrix-valued D(z). Replace [r, 0] by r blocks [1, 1] (a conservative cover)")
    if (gp.nz, gp.nw) != (structure.m_rows, structure.m_cols):
        raise DimensionError(f"P has {gp.nz} performance outputs and {gp.nw} disturbance inputs, but the block "
                             f"structure {structure.as_array().tolist()} needs {structure.m_rows} and "
                             f"{structure.m_cols} (z = Σ block columns, w = Σ block rows)")
    return structure


def _dk_iteration(gp, structure, omega, *, order, max_iter, rtol, method, check, bar):
    """K-steps and D-steps until the peak μ stops decreasing: ``(best, history, stop_reason)``.

    ``best`` = ``(K-step result, peak μ, scalings, N)`` of the lowest peak; a failed K-step after a first
    success ends the iteration with a warning (the best so far is kept).
    """
    dt = sample_time(gp.system)
    theta = omega * dt
    scalings = [_unit(dt)] * len(structure)
    history, best, previous = [], None, np.inf
    for it in range(1, max_iter + 1):
        try:
            step = hinf_syn(_scaled_plant(gp, structure, scalings), gp.ny, gp.nu, method=method, check=check,
                            progress=False)
        except (VerificationError, InfeasibleError, SolverError) as exc:
            if best is None:
                raise
            stop_reason = (f"the K-step of iteration {it} failed ({type(exc).__name__}: {str(exc).splitlines()[0]}); "
                           "the best controller so far is returned (a lower scaling order may help)")
            warnings.warn(f"musyn: {stop_reason}", LmiRobustWarning, stacklevel=3)
            return best, history, stop_reason
        N = lft(gp.system, step.controller, gp.ny, gp.nu)
        mu_peak, d_total = _d_step(N, structure, scalings, theta)
        history.append({"iteration": it, "gamma": step.gamma, "mu_peak": mu_peak,
                        "scaling_order": sum(s.nstates for s in scalings), "controller_order": step.controller.nstates})
        bar.update(1)
        if best is None or mu_peak < best[1]:
            best = (step, mu_peak, tuple(scalings), N)
        if mu_peak > previous * (1 - rtol):
            return best, history, (f"peak μ decreased by less than rtol={rtol:g} at iteration {it} ({mu_peak:.6g} "
                                   f"after {previous:.6g}); the best controller is returned")
        previous = mu_peak
        scalings = [fit_magnitude(theta, d, order, dt) for d in d_total[:-1]] + [_unit(dt)]
    stop_reason = f"iteration bound max_iter={max_iter} reached while the peak μ was still decreasing"
    warnings.warn(f"musyn: {stop_reason}; raise max_iter for a lower peak", LmiRobustWarning, stacklevel=3)
    return best, history, stop_reason


def _result(best, history, stop_reason, structure, omega, method) -> MusynResult:
    step, mu_peak, scalings, N = best
    sweep = mu_sweep(N, structure, omega, check=True)
    if sweep.peak_upper > step.gamma * (1 + 1e-6):
        raise VerificationError(f"musyn: the peak μ bound {sweep.peak_upper:.8g} exceeds the verified scaled norm "
                                f"{step.gamma:.8g}, which it cannot for a valid scaling; the result is not trusted")
    return MusynResult(controller=step.controller, closed_loop=N, gamma=step.gamma, method=method,
                       certificates=step.certificates, solver=step.solver, verification=step.verification,
                       norm="hinf", gamma_opt=step.gamma_opt, history=tuple(history), mu_peak=sweep.peak_upper,
                       mu_sweep=sweep, scalings=scalings, stop_reason=stop_reason)


def _d_step(N, structure, scalings, theta):
    """Peak μ of N on the grid and the multiplied scalings d_total,i(θ) (last block normalised to 1)."""
    A, B, C, D = (np.asarray(m, dtype=float) for m in (N.A, N.B, N.C, N.D))
    d_fit = np.array([[abs(complex(frequency_response(s.A, s.B, s.C, s.D, t)[0, 0])) for t in theta]
                      for s in scalings])
    peaks, totals, start = [], [], None
    for k, t in enumerate(theta):
        left = np.concatenate([np.full(b.cols, d_fit[i, k]) for i, b in enumerate(structure.blocks)])
        right = np.concatenate([np.full(b.rows, d_fit[i, k]) for i, b in enumerate(structure.blocks)])
        M = (left[:, None] * frequency_response(A, B, C, D, t)) / right[None, :]
        bound = mu_upper_bound(M, structure, method="fast", check=False, start=start)
        start = bound.certificate.get("params")
        peaks.append(bound.value)
        d_hat = np.array([abs(bound.D_right[cs, cs][0, 0]) for cs in structure.col_slices])
        total = d_fit[:, k] * d_hat
        totals.append(total / total[-1])
    return float(np.max(peaks)), np.array(totals).T


def _unit(dt) -> control.StateSpace:
    return control.ss(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), [[1.0]], dt)


def _scaled_plant(gp: GeneralizedPlant, structure, scalings) -> control.StateSpace:
    """diag(D_L(z), I_y) · P · diag(D_R(z)⁻¹, I_u), with D_L = ⊕ dᵢ I_cᵢ and D_R = ⊕ dᵢ I_rᵢ."""
    dt = gp.dt
    left = [s for s, b in zip(scalings, structure.blocks) for _ in range(b.cols)]
    right = [_inverse(s) for s, b in zip(scalings, structure.blocks) for _ in range(b.rows)]
    identity_y = control.ss(np.zeros((0, 0)), np.zeros((0, gp.ny)), np.zeros((gp.ny, 0)), np.eye(gp.ny), dt)
    identity_u = control.ss(np.zeros((0, 0)), np.zeros((0, gp.nu)), np.zeros((gp.nu, 0)), np.eye(gp.nu), dt)
    if all(s.nstates == 0 and float(s.D[0, 0]) == 1.0 for s in scalings):
        return gp.system
    return control.append(*left, identity_y) * gp.system * control.append(*right, identity_u)


def _inverse(s: control.StateSpace) -> control.StateSpace:
    """1/d(z) = (A − B D⁻¹ C, B D⁻¹, −D⁻¹ C, D⁻¹): stable because d is minimum phase."""
    d_inv = 1.0 / float(s.D[0, 0])
    return control.ss(s.A - s.B @ s.C * d_inv, s.B * d_inv, -s.C * d_inv, [[d_inv]], s.dt)

"""μ bounds of a discrete system over frequency; robust stability and robust performance (thesis 2.95).

Frequencies are in rad/s like python-control: M(e^{jωT}) with ω ∈ [0, π/T].
The fast upper bound is warm-started from the previous frequency's scaling (the
optimal D varies smoothly with ω away from peaks); the LMI route reuses one
compiled cvxpy problem for the whole grid. With ``executor=`` the grid is cut
into contiguous chunks (one per worker, so warm starts still chain inside a
chunk) and each chunk is submitted with ``executor.submit``; any
``concurrent.futures.Executor`` works (threads, processes, a Dask client's
``get_executor()``). The functions submitted are module-level, so they pickle.
"""

from __future__ import annotations

import warnings

import control
import numpy as np

from .._frequency import frequency_response, not_stable
from .._progress import progress_bar
from .._validation import choice, discrete_system, sample_time
from ..exceptions import AssumptionError, DimensionError, InvalidOptionError, LmiRobustWarning
from ..results import MuSweep, RobustAnalysis
from ..blocks import as_structure
from .bounds import lower_from_scaling, mu_upper_bound

__all__ = ["mu_sweep", "frequency_grid", "robust_stability", "robust_performance"]


def frequency_grid(sys, n: int = 200) -> np.ndarray:
    """A log grid from 10⁻⁴·π/T to π/T (rad/s), with the pole angles of ``sys`` added (those on the circle removed)."""
    sys = discrete_system(sys, "sys")
    dt = sample_time(sys)
    nyquist = np.pi / dt
    lam = np.linalg.eigvals(sys.A) if sys.nstates else np.zeros(0)
    poles = np.abs(np.angle(lam)) / dt
    grid = np.concatenate([[0.0], np.logspace(-4, 0, n) * nyquist, poles[poles > 0]])
    grid = np.unique(np.clip(grid, 0.0, nyquist))
    return grid[~_at_circle_poles(sys.A, grid * dt)]      # the response is infinite there


def mu_sweep(sys, blocks, omega=None, *, method: str = "fast", lower: bool = True, check: bool = True,
             executor=None, progress: bool | None = None) -> MuSweep:
    """μ upper (and lower) bounds of ``sys(e^{jωT})`` over the grid ``omega``.

    Parameters
    ----------
    sys : discrete system, FrequencyResponseData or (responses, omega)
        (Σc outputs) × (Σr inputs).  A system is evaluated on the grid; it may have poles
        on or outside the unit circle (μ of its frequency response is defined wherever the
        response is finite), with a warning: the robust-stability reading of μ needs a
        stable M (:func:`robust_stability` refuses such an M).  Frequency-response data, as
        MATLAB's ``mussv`` takes them, are a ``control.FrequencyResponseData`` or a pair of an
        array of ``M(e^{jω_kT})`` (shape ``(N, rows, cols)``) and the ``N`` frequencies; the
        frequencies are only carried along (``omega`` must then be ``None``).
    blocks : array_like
        Block structure, ``mussv`` convention (see :func:`mu_upper_bound`).  With real blocks
        ``[-r, 0]`` the bounds hold at the grid points only, and real μ can be nonzero at
        isolated frequencies between them (a single real parameter crosses at one θ): for a
        margin that holds on every frequency use :func:`robust_stability` on an
        :class:`~lmirobust.UncertainSystem`, which certifies frequency arcs.
    omega : array_like, optional
        Frequencies in rad/s within [0, π/T]; default :func:`frequency_grid` (without the
        angles of poles on the unit circle, where the response is infinite).
    method : {"fast", "lmi"}
        Route of the upper bound at every frequency.
    lower : bool
        Also compute the power-iteration lower bound.
    check : bool
        Re-solve the peak frequency by the other route and keep it in ``peak_check``.
    executor : concurrent.futures.Executor, optional
        Spread the frequencies over its workers.
    progress : bool or None
        tqdm progress bar (serial sweeps); ``None`` (default) shows it only when run
        interactively (a terminal or a notebook).

    Returns
    -------
    MuSweep

    Raises
    ------
    TimebaseError, DimensionError, AssumptionError, InvalidOptionError
        Continuous-time or wrongly shaped ``sys``, a frequency at a pole on the unit circle,
        frequencies outside [0, π/T].
    """
    responses, omega = _responses(sys, omega)
    structure = as_structure(blocks)
    if responses.shape[1:] != (structure.m_rows, structure.m_cols):
        raise DimensionError(f"sys is {responses.shape[1]}x{responses.shape[2]} but the block structure "
                             f"{structure.as_array().tolist()} needs {structure.m_rows}x{structure.m_cols} "
                             "(outputs = sum of block columns, inputs = sum of block rows)")
    choice(method, "method", ("fast", "lmi"))
    blocks_array = structure.as_array()
    if executor is None:
        rows = _sweep_chunk(responses, blocks_array, method, lower, progress)
    else:
        chunks = [c for c in np.array_split(responses, max(1, getattr(executor, "_max_workers", 2))) if len(c)]
        futures = [executor.submit(_sweep_chunk, c, blocks_array, method, lower, False) for c in chunks]
        rows = [row for f in futures for row in f.result()]
    upper = np.array([r[0] for r in rows])
    low = np.array([r[1] for r in rows])
    k = int(np.argmax(upper))
    peak_check = None
    if check:
        other = "lmi" if method == "fast" else "fast"
        peak_check = mu_upper_bound(responses[k], structure, method=other, check=True)
    return MuSweep(omega=omega, upper=upper, lower=low, D=[r[2] for r in rows], D_right=[r[3] for r in rows],
                   blocks=blocks_array, method=method, peak_upper=float(upper[k]), peak_frequency=float(omega[k]),
                   peak_lower=float(np.nanmax(low)) if lower else float("nan"), peak_check=peak_check)


def _responses(sys, omega):
    """``(M(e^{jω_kT}) stacked, ω)`` from a system and a grid, or from frequency-response data."""
    if isinstance(sys, control.FrequencyResponseData) or (isinstance(sys, tuple) and len(sys) == 2):
        if omega is not None:
            raise InvalidOptionError("frequency-response data carry their own frequencies: leave omega=None")
        if isinstance(sys, control.FrequencyResponseData):
            data, freqs = np.moveaxis(np.asarray(sys.frdata), -1, 0), np.asarray(sys.omega, dtype=float)
        else:
            data, freqs = np.asarray(sys[0], dtype=complex), np.atleast_1d(np.asarray(sys[1], dtype=float))
        if data.ndim != 3 or data.shape[0] != freqs.size or freqs.ndim != 1 or freqs.size == 0:
            raise DimensionError(f"frequency-response data must be an (N, rows, cols) array with N frequencies; "
                                 f"got shapes {data.shape} and {freqs.shape}")
        if not (np.all(np.isfinite(data)) and np.all(np.isfinite(freqs))):
            raise AssumptionError("the frequency-response data have NaN or Inf entries")
        return data, freqs
    sys = discrete_system(sys, "sys")
    marginal = sys.nstates and not_stable(sys.A)
    if marginal:
        radius = float(np.max(np.abs(np.linalg.eigvals(sys.A))))
        warnings.warn(f"sys has a pole at |z| = {radius:.6g} >= 1: μ is computed on the frequency response, but "
                      "it bounds robust stability only for a stable M (robust_stability refuses this M)",
                      LmiRobustWarning, stacklevel=3)
    omega = _checked_grid(sys, omega)
    A, B, C, D = (np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D))
    thetas = omega * sample_time(sys)
    if marginal:
        _refuse_poles_on_grid(A, thetas, omega)
    return np.array([frequency_response(A, B, C, D, t) for t in thetas]), omega


def _at_circle_poles(A, thetas) -> np.ndarray:
    """Which ``thetas`` (rad/sample) lie within 1e-9 of the angle of a pole on the unit circle."""
    lam = np.linalg.eigvals(A) if np.size(A) else np.zeros(0)
    angles = np.abs(np.angle(lam[np.abs(np.abs(lam) - 1) < 1e-9]))
    thetas = np.asarray(thetas, dtype=float)
    if angles.size == 0:
        return np.zeros(thetas.shape, dtype=bool)
    return np.min(np.abs(thetas[:, None] - angles[None, :]), axis=1) < 1e-9


def _refuse_poles_on_grid(A, thetas, omega):
    """``AssumptionError`` for a frequency at a pole on the unit circle (M is infinite there)."""
    hits = _at_circle_poles(A, thetas)
    if np.any(hits):
        raise AssumptionError(f"ω = {omega[np.argmax(hits)]:.6g} rad/s is at a pole on the unit circle, where the "
                              "frequency response is infinite: leave it out of omega")


def _sweep_chunk(responses, blocks_array, method, lower, progress):
    """Bounds at each frequency of one contiguous chunk, warm-starting the fast route along it."""
    structure = as_structure(blocks_array)
    rows, start = [], None
    for M in progress_bar(progress, iterable=responses, desc="μ sweep", unit="freq", leave=False):
        up = mu_upper_bound(M, structure, method=method, check=False, start=start)
        if up.method == "fast" and "params" in up.certificate:      # the complex route's warm start
            start = up.certificate["params"]
        lo = np.nan
        if lower:
            lo = lower_from_scaling(M, structure, up.D, up.D_right, n_random=0, max_iter=100).value
            if lo < up.value * (1 - 1e-3):
                # e.g. a real M (θ = 0, π) keeps real start vectors real: add complex random starts
                lo = max(lo, lower_from_scaling(M, structure, up.D, up.D_right, n_random=3, max_iter=300).value)
            if up.value < lo <= up.value * (1 + 1e-12):
                lo = up.value  # equal bounds that differ by round-off only
        rows.append((up.value, lo, up.D, up.D_right))
    return rows


def _checked_grid(sys, omega) -> np.ndarray:
    if omega is None:
        return frequency_grid(sys)
    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    nyquist = np.pi / sample_time(sys)
    if omega.ndim != 1 or omega.size == 0 or not np.all(np.isfinite(omega)):
        raise InvalidOptionError("omega must be a non-empty 1-D array of finite frequencies in rad/s")
    if np.any(omega < 0) or np.any(omega > nyquist * (1 + 1e-12)):
        raise InvalidOptionError(f"omega must lie in [0, π/T] = [0, {nyquist:.6g}] rad/s for a discrete system "
                                 "(frequencies above Nyquist alias onto this interval)")
    return omega


def robust_stability(M, blocks=None, omega=None, **kwargs):
    """Robust stability of the loop M–Δ: stable for every structured ‖Δ‖∞ < 1/peak μ.

    An uncertain closed loop (:class:`~lmirobust.UncertainSystem`) goes through
    :func:`lmirobust.robust_stability`, which dispatches here for a plain system.

    Parameters
    ----------
    M : stable discrete system
        The map the uncertainty sees (N11 of the N–Δ form), ``Σc × Σr`` of the structure.
    blocks : array_like
        The structure of Δ (MATLAB ``mussv`` convention: ``[r, c]`` full, ``[r, 0]`` repeated
        complex scalar).
    omega : array_like, optional
        Frequencies in rad/s; default a grid refined near lightly damped poles.
    **kwargs
        Passed to :func:`lmirobust.mu_sweep` (``method``, ``executor``, ``progress``, ...).

    Returns
    -------
    RobustAnalysis
        ``robust_stability`` (the μ sweep with its bounds) and ``stability_margin`` =
        1/peak upper bound (guaranteed on the grid; 1/peak lower bound is the largest size that
        is certainly not tolerated).

    Raises
    ------
    AssumptionError
        ``M`` is unstable (μ analysis assumes a nominally stable loop).
    """
    if blocks is None:
        raise DimensionError("robust_stability(M, blocks): give the block structure of Δ (or pass an UncertainSystem "
                             "to lmirobust.robust_stability)")
    sweep = mu_sweep(_stable_system(M, "M"), blocks, omega, **kwargs)
    return RobustAnalysis(robust_stability=sweep, robust_performance=None, nominal_performance=None,
                          stability_margin=_inverse(sweep.peak_upper), performance_level=None)


def robust_performance(N, blocks, nperf_in: int, nperf_out: int, omega=None, **kwargs) -> RobustAnalysis:
    """Robust performance of N (thesis 2.95): μ over the structure augmented by a full performance block.

    Parameters
    ----------
    N : stable discrete system
        Inputs [w_Δ; w_perf], outputs [z_Δ; z_perf] (performance channels last).
    blocks : array_like
        Structure of the uncertainty alone (it sees N11).
    nperf_in, nperf_out : int
        Sizes of w_perf and z_perf; the fictitious performance block Δ_P is
        nperf_in × nperf_out (it maps z_perf back to w_perf).
    omega : array_like, optional
        Frequencies in rad/s, as in :func:`robust_stability`.
    **kwargs
        Passed to :func:`lmirobust.mu_sweep`.

    Returns
    -------
    RobustAnalysis
        ``robust_stability`` (μ of N11), ``robust_performance`` (μ of N with Δ̂ = diag(Δ, Δ_P)),
        ``nominal_performance`` (σ̄ of N22 at each frequency), ``performance_level`` = peak μ of
        the augmented problem: the performance ‖F_u(N, Δ)‖∞ < β holds for every ‖Δ‖∞ ≤ 1/β when
        β > that peak (main loop theorem).
    """
    N = _stable_system(N, "N")
    structure = as_structure(blocks)
    if N.ninputs != structure.m_cols + nperf_in or N.noutputs != structure.m_rows + nperf_out:
        raise DimensionError(f"N is {N.noutputs}x{N.ninputs}, but the uncertainty needs {structure.m_rows}x"
                             f"{structure.m_cols} and the performance channels {nperf_out}x{nperf_in}")
    augmented = np.vstack([structure.as_array(), [[nperf_in, nperf_out]]])
    n11 = N[: structure.m_rows, : structure.m_cols]
    n22 = N[structure.m_rows:, structure.m_cols:]
    rs = mu_sweep(n11, structure, omega, **kwargs)
    rp = mu_sweep(N, augmented, rs.omega, **kwargs)
    dt = sample_time(N)
    A, B, C, D = (np.asarray(m, dtype=float) for m in (n22.A, n22.B, n22.C, n22.D))
    nominal = np.array([np.linalg.norm(frequency_response(A, B, C, D, w * dt), 2) for w in rs.omega])
    return RobustAnalysis(robust_stability=rs, robust_performance=rp, nominal_performance=nominal,
                          stability_margin=_inverse(rs.peak_upper), performance_level=rp.peak_upper)


def _stable_system(sys, name):
    """A stable discrete system, or ``AssumptionError``: μ reads as robust stability only for a stable map."""
    if isinstance(sys, control.FrequencyResponseData) or (isinstance(sys, tuple) and len(sys) == 2):
        raise AssumptionError(f"{name} is frequency-response data: robust stability needs the system itself, "
                              "whose stability can be checked; use mu_sweep on the data for the bounds alone")
    sys = discrete_system(sys, name)
    if sys.nstates and not_stable(sys.A):
        radius = float(np.max(np.abs(np.linalg.eigvals(sys.A))))
        raise AssumptionError(f"{name} has a pole at |z| = {radius:.6g} >= 1: μ analysis needs a stable M "
                              "(close the nominal loop with a stabilising controller first)")
    return sys


def _inverse(value: float) -> float:
    return float("inf") if value == 0 else 1.0 / value

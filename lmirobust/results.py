"""Result objects: every computation returns one of these, never a tuple.

All are frozen dataclasses.  ``summary()`` gives a short human-readable text;
``repr`` stays one line per object (matrices are shown by shape only).
"""

from __future__ import annotations

import dataclasses
import numbers
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = [
    "SolverInfo",
    "CoprimeFactors",
    "NormResult",
    "VerificationReport",
    "CrossCheck",
    "SynthesisResult",
    "LoopMaps",
    "ReductionResult",
    "LoopShapingResult",
    "TwoDofResult",
    "MuResult",
    "MuSweep",
    "MusynResult",
    "RobustAnalysis",
    "ImcLoop",
    "ImcResult",
]


_MAX_ITEMS = 6


def _short(value: Any) -> str:
    """One-line representation: arrays and systems by shape, floats with 6 digits."""
    if isinstance(value, np.ndarray):
        return f"<array {value.shape}>"
    if hasattr(value, "nstates") and hasattr(value, "ninputs"):
        return f"<{type(value).__name__} {value.noutputs}x{value.ninputs}, {value.nstates} states, dt={value.dt}>"
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, dict):
        items = [f"{k!r}: {_short(v)}" for k, v in list(value.items())[:_MAX_ITEMS]]
        more = f", ... {len(value)} keys" if len(value) > _MAX_ITEMS else ""
        return "{" + ", ".join(items) + more + "}"
    if isinstance(value, (tuple, list)):
        if len(value) > 3:
            kinds = sorted({_short(v) if not isinstance(v, (float, int)) else type(v).__name__ for v in value})
            return f"<{type(value).__name__} of {len(value)}: {' | '.join(kinds[:2])}{' | ...' if len(kinds) > 2 else ''}>"
        return "(" + ", ".join(_short(v) for v in value) + ")"
    if isinstance(value, str) and len(value) > 80:
        return repr(value[:77] + "...")
    if dataclasses.is_dataclass(value):
        return f"<{type(value).__name__}>"
    return repr(value)


class _ReprMixin:
    """``repr``: the fields in one line, arrays and systems by shape; ``str`` (what ``print`` shows): the
    one-line ``summary()`` where the result has one."""

    def __repr__(self) -> str:
        parts = (f"{f.name}={_short(getattr(self, f.name))}" for f in dataclasses.fields(self) if f.repr)
        return f"{type(self).__name__}({', '.join(parts)})"

    def __str__(self) -> str:
        summary = getattr(self, "summary", None)
        return summary() if callable(summary) else repr(self)


@dataclass(frozen=True, repr=False)
class SolverInfo(_ReprMixin):
    """What the SDP solver reported.

    Attributes
    ----------
    solver : str
        Solver name as cvxpy knows it (``"CLARABEL"``).
    status : str
        cvxpy status string (``"optimal"``, ``"optimal_inaccurate"``, ...).
    objective : float
        Optimal objective value as returned.
    margin : float
        Strictness margin ``eps`` used for strict LMIs (``M ≻ eps·I``).
    solve_time : float
        Wall-clock seconds spent in ``Problem.solve`` (compile + solve).
    iterations : int or None
        Interior-point iterations, when the solver reports them.
    """

    solver: str
    status: str
    objective: float
    margin: float
    solve_time: float
    iterations: int | None = None


class _ScalarMixin:
    """A result that stands for one number, ``value``: ``float(r)``, ``r < 2``, ``f"{r:.3f}"``, ``round(r, 3)``.

    Equality with a plain number compares ``value``; two results compare equal when their
    values, methods and kinds agree (the certificates are not compared).
    """

    def __float__(self) -> float:
        return float(self.value)

    def __format__(self, spec: str) -> str:
        return format(float(self), spec) if spec else repr(self)

    def __round__(self, ndigits=None):
        return round(float(self), ndigits)

    def _other(self, other):
        if isinstance(other, _ScalarMixin):
            return float(other)
        if isinstance(other, numbers.Real):
            return float(other)
        return None

    def __eq__(self, other):
        if isinstance(other, type(self)):
            return (self.value, self.method, self._kind()) == (other.value, other.method, other._kind())
        value = self._other(other)
        return NotImplemented if value is None else float(self) == value

    def __lt__(self, other):
        value = self._other(other)
        return NotImplemented if value is None else float(self) < value

    def __le__(self, other):
        value = self._other(other)
        return NotImplemented if value is None else float(self) <= value

    def __gt__(self, other):
        value = self._other(other)
        return NotImplemented if value is None else float(self) > value

    def __ge__(self, other):
        value = self._other(other)
        return NotImplemented if value is None else float(self) >= value

    __hash__ = None


@dataclass(frozen=True, repr=False, eq=False)
class NormResult(_ScalarMixin, _ReprMixin):
    """A system norm.

    It behaves as its ``value`` where a number is natural: ``float(r)``, comparisons with
    numbers and with other results, format specifications and ``round``.

    Attributes
    ----------
    value : float
        The norm (``inf`` for an unstable system).
    frequency : float or None
        Frequency in rad/s where the H∞ peak is attained (``None`` for H2).
    method : str
        ``"pencil"``, ``"gramian"`` or ``"lmi"``.
    certificate : dict
        What proves the value: the BRL matrix ``P`` (LMI), the pencil bounds
        ``lower``/``upper`` (pencil), the Gramian (H2).
    norm : str
        ``"hinf"`` or ``"h2"``.
    system : control.StateSpace
        The system the norm was computed for (used by :func:`lmirobust.verify`).
    solver : SolverInfo or None
        Solver details for the LMI route.
    """

    value: float
    frequency: float | None
    method: str
    certificate: dict = field(default_factory=dict)
    norm: str = "hinf"
    system: Any = field(default=None, repr=False)
    solver: SolverInfo | None = None

    @property
    def gamma(self) -> float:
        """Alias of ``value``, so that norms and syntheses compare alike."""
        return self.value

    def _kind(self):
        return self.norm

    def summary(self) -> str:
        """A short human-readable account of the result.

        Returns
        -------
        str
            One line, or a few for results that carry a verification report.
        """
        where = "" if self.frequency is None else f" at {self.frequency:.6g} rad/s"
        name = "H-infinity" if self.norm == "hinf" else "H2"
        return f"{name} norm = {self.value:.10g}{where} (method: {self.method})"


@dataclass(frozen=True, repr=False)
class CrossCheck(_ReprMixin):
    """The same problem solved by the LMI route and by the closed-form route.

    Attributes
    ----------
    lmi, closed_form : result
        The two results.
    gamma_lmi, gamma_closed_form : float
        Their γ (or norm value).
    rel_gap : float
        ``|γ_lmi − γ_cf| / max(|γ_lmi|, |γ_cf|)`` (0 when both are infinite).
    agree : bool
        ``rel_gap <= tol``.
    tol : float
        The tolerance used.
    quantity : str
        What was compared: ``"optimal γ"`` (syntheses: each route's optimum estimate),
        ``"H∞ norm"``, ``"μ upper bound"``, ... or ``"feasibility at the given γ"``
        when a level was prescribed (then there is no optimum to compare: both
        routes must deliver a controller at that level, and ``rel_gap`` is 0).
    closed_form_route : str
        Name of the second route in messages (``"Riccati"``, ``"pencil"``, ``"fast"``, ...).
    atol : float
        Absolute agreement floor, for problems whose optimum is 0 (``agree`` also holds when
        ``|γ_lmi − γ_cf| ≤ atol``); 0 when none applies.
    """

    lmi: Any
    closed_form: Any
    gamma_lmi: float
    gamma_closed_form: float
    rel_gap: float
    agree: bool
    tol: float
    quantity: str = "optimal γ"
    closed_form_route: str = "closed form"
    atol: float = 0.0

    @property
    def riccati(self):
        """Alias of ``closed_form``."""
        return self.closed_form

    def record(self, seconds: float) -> dict:
        """The layout the case studies store and print beside a design.

        Parameters
        ----------
        seconds : float
            The LMI route's time.

        Returns
        -------
        dict
            ``{"lmi_gamma", "riccati_gamma", "rel_gap", "seconds"}`` (seconds rounded to 0.01 s).
        """
        return {"lmi_gamma": self.gamma_lmi, "riccati_gamma": self.gamma_closed_form, "rel_gap": self.rel_gap,
                "seconds": round(float(seconds), 2)}

    def summary(self) -> str:
        """A short human-readable account of the result.

        Returns
        -------
        str
            One line, or a few for results that carry a verification report.
        """
        if self.quantity.startswith("feasibility"):
            return (f"cross-check: no optimum to compare at a prescribed level; both routes (LMI and "
                    f"{self.closed_form_route}) delivered a controller at γ = {self.gamma_lmi:.10g}")
        verdict = "agree" if self.agree else "DISAGREE"
        tol = f"tol {self.tol:.0e}" + (f", or absolute {self.atol:.1e}" if self.atol else "")
        return (f"cross-check of the {self.quantity}: LMI {self.gamma_lmi:.10g}, {self.closed_form_route} "
                f"{self.gamma_closed_form:.10g}, relative gap {self.rel_gap:.2e} ({tol}): {verdict}")


@dataclass(frozen=True, repr=False)
class VerificationReport(_ReprMixin):
    """Outcome of the independent checks of a result.

    Attributes
    ----------
    passed : bool
        All checks passed.
    stable : bool
        The relevant system (closed loop, or the analysed system) is stable.
    spectral_radius : float
        Its spectral radius.
    claimed : float
        The γ (or norm) the result claims.
    achieved : float
        The value recomputed independently.
    certificate_min_eig : float or None
        Smallest eigenvalue over the certificate matrices that must be ≻ 0.
    residual : float or None
        Largest relative residual (Riccati residual, or LMI violation).
    messages : tuple of str
        One line per check, failed ones first.
    crosscheck : CrossCheck or None
        The second route, when it was run.
    """

    passed: bool
    stable: bool
    spectral_radius: float
    claimed: float
    achieved: float
    certificate_min_eig: float | None = None
    residual: float | None = None
    messages: tuple = ()
    crosscheck: CrossCheck | None = None

    def summary(self) -> str:
        """A short human-readable account of the result.

        Returns
        -------
        str
            One line, or a few for results that carry a verification report.
        """
        head = "verification PASSED" if self.passed else "verification FAILED"
        lines = [f"{head}: claimed {self.claimed:.10g}, achieved {self.achieved:.10g}, "
                 f"spectral radius {self.spectral_radius:.6g}"]
        lines += [f"  - {m}" for m in self.messages]
        if self.crosscheck is not None:
            lines.append("  - " + self.crosscheck.summary())
        return "\n".join(lines)


@dataclass(frozen=True, repr=False)
class SynthesisResult(_ReprMixin):
    """A verified controller.

    Attributes
    ----------
    controller : control.StateSpace
        The controller, same sample time as the plant.
    closed_loop : control.StateSpace
        The closed loop whose norm ``gamma`` bounds.
    gamma : float
        The bound that the independent check confirms.
    method : str
        ``"lmi"`` or ``"riccati"``.
    certificates : dict
        Matrices that prove the bound (``X``, ``Y``, ``P``, ...).
    solver : SolverInfo or None
        Solver details (LMI route).
    verification : VerificationReport or None
        Filled in before the result reaches the user.
    norm : str
        ``"hinf"`` or ``"h2"``: which closed-loop norm ``gamma`` bounds.
    gamma_opt : float or None
        The route's estimate of the optimal level (the SDP optimum, or the closed-loop norm of the
        LMI route's controller where that is lower; the bisection's lowest accepted γ); ``gamma`` is
        at most a back-off above it.
        :func:`lmirobust.crosscheck` compares these.
    history : tuple
        ``(γ, accepted, reason)`` per level tried by a γ-iteration.
    """

    controller: Any
    closed_loop: Any
    gamma: float
    method: str
    certificates: dict = field(default_factory=dict)
    solver: SolverInfo | None = None
    verification: VerificationReport | None = None
    norm: str = "hinf"
    gamma_opt: float | None = None
    history: tuple = ()

    def summary(self) -> str:
        """A short human-readable account of the result.

        Returns
        -------
        str
            One line, or a few for results that carry a verification report.
        """
        k = self.controller
        optimum = "" if self.gamma_opt is None else f"; optimum estimate γ_opt = {self.gamma_opt:.10g}"
        level = "γ" if self.norm == "hinf" else "γ (closed-loop H2 norm bound)"
        lines = [f"{type(self).__name__}: {level} = {self.gamma:.10g}, the level the returned controller is certified "
                 f"for (method: {self.method}{optimum}), controller {k.noutputs}x{k.ninputs} with {k.nstates} states"]
        if self.verification is not None:
            lines.append(self.verification.summary())
        return "\n".join(lines)


@dataclass(frozen=True, repr=False)
class LoopMaps(_ReprMixin):
    """The closed-loop maps of the feedback loop of ``G`` and ``K``.

    The loop is ``u = sign·K y`` with ``y = G (u + d_i) + d``.  With
    ``S = (I − sign·G K)⁻¹``:

    Attributes
    ----------
    sign : int
        ``-1`` (negative feedback) or ``+1`` (positive feedback, the thesis's
        loop-shaping and IMC convention).
    S : StateSpace
        Output sensitivity, ``d → y``.
    T : StateSpace
        Complementary sensitivity ``G K S = sign·(S − I)``.
    KS : StateSpace
        ``K S``: ``d → K y`` (the control effort, before the sign).
    GS : StateSpace
        ``S G``: ``d_i → y``.
    Si : StateSpace
        Input sensitivity ``(I − sign·K G)⁻¹``: ``d_i → u + d_i``.
    system : StateSpace
        The whole loop from ``[d; d_i]`` to ``[y; K y; u + d_i]``.
    spectral_radius : float
        Of the closed-loop state matrix.
    stable : bool
        Internal stability (``spectral_radius < 1``).
    """

    sign: int
    S: Any
    T: Any
    KS: Any
    GS: Any
    Si: Any
    system: Any
    spectral_radius: float
    stable: bool


@dataclass(frozen=True, repr=False)
class ReductionResult(_ReprMixin):
    """A reduced-order model.

    Attributes
    ----------
    reduced : StateSpace
        The reduced system (same sample time).
    hsv : ndarray
        Hankel singular values of the system that was reduced (descending).
    error_bound : float
        The a-priori H∞ bound ``2·Σ σ_{r+1..n}`` (thesis 6.37, exact arithmetic).
    error : float
        The H∞ error ``‖G − G_r‖∞`` actually achieved, by the pencil routine, for
        ``G`` as given: it includes the rounding of the balancing.
    method : str
        ``"spa"``, ``"truncate"`` or ``"ncf-spa"``/``"ncf-truncate"``.
    factors : object or None
        For coprime-factor reduction: the full and reduced factors.
    error_floor : float or None
        The numerical floor of the bound: ``‖G − G_min‖∞`` for the balanced
        realization ``G_min`` of the numerically minimal states, measured when
        ``error`` exceeds ``error_bound`` (when only rounding-level Hankel values
        were removed; about 1e-11·‖G‖∞ with poles near ``z = 1``), ``None`` when
        the a-priori bound alone covers the error.
    weighted_error : float or None
        For a frequency-weighted reduction (``balred(..., output_weight=, input_weight=)``):
        ``‖W_o(G − G_r)W_i‖∞`` achieved; its ``error_bound`` is ``inf`` (no a-priori bound).
    """

    reduced: Any
    hsv: Any
    error_bound: float
    error: float
    method: str = "spa"
    factors: Any = None
    error_floor: float | None = None
    weighted_error: float | None = None

    @property
    def bound(self) -> float:
        """The bound that holds in floating point: ``error_bound + error_floor`` (triangle inequality)."""
        return self.error_bound + (self.error_floor or 0.0)

    def summary(self) -> str:
        """A short human-readable account of the result.

        Returns
        -------
        str
            One line, or a few for results that carry a verification report.
        """
        if self.weighted_error is not None:
            return (f"{self.method} reduction to {self.reduced.nstates} states: weighted H∞ error "
                    f"{self.weighted_error:.3e}, unweighted {self.error:.3e} (no a-priori bound)")
        floor = "" if self.error_floor is None else f" + numerical floor {self.error_floor:.3e}"
        return (f"{self.method} reduction to {self.reduced.nstates} states: H∞ error {self.error:.3e} "
                f"(a-priori bound {self.error_bound:.3e}{floor})")


@dataclass(frozen=True, repr=False)
class LoopShapingResult(SynthesisResult):
    """A loop-shaping (NCF) design: ``K = W1 K∞ W2`` in the positive-feedback loop ``u = K y``.

    The attributes of :class:`SynthesisResult`, and:

    Attributes
    ----------
    gamma_opt : float
        Optimal ``γ_o`` of the shaped plant (3.55); ``gamma = factor·γ_o``.
    margin : float
        ``1/γ``, the NCF robust-stability margin the design guarantees.
    achieved_margin : float
        ``b(G_s, K∞)`` recomputed on the closed loop of the *shaped* plant (the margin the design
        guarantees is ``margin``).
    shaped_plant : StateSpace
        ``G_s = W2 G W1``.
    kinf : StateSpace
        The controller of the shaped plant.
    reference_gain : ndarray
        Static prefilter for tracking (3.84–3.85): the reference enters between
        ``K∞`` and ``W1`` through this gain, which makes the steady-state gain from
        ``r`` to ``y`` exactly ``I``.
    plant_margin : float
        ``b(G, K)`` of the loop that runs: the plant itself with the whole feedback controller
        (``W1 K∞ W2``; for a 2-DOF design its feedback part), positive feedback.  It differs from
        ``achieved_margin`` because the weights are not part of the plant's coprime factors
        (:func:`lmirobust.ncf_margin` recomputes it).
    """

    margin: float = 0.0
    achieved_margin: float = 0.0
    shaped_plant: Any = None
    kinf: Any = None
    reference_gain: Any = None
    plant_margin: float | None = None

    def summary(self) -> str:
        """:meth:`SynthesisResult.summary` with a line of the three margins after the first.

        Returns
        -------
        str
            A few lines: the level, the margins, the verification report.
        """
        shaped = "" if not self.achieved_margin else f", achieved on the shaped plant b(G_s, K∞) = {self.achieved_margin:.6g}"
        plant = "" if self.plant_margin is None else f", on the plant itself b(G, K) = {self.plant_margin:.6g}"
        lines = super().summary().split("\n")
        lines.insert(1, f"margins: guaranteed 1/γ = {self.margin:.6g}{shaped}{plant}")
        return "\n".join(lines)


@dataclass(frozen=True, repr=False)
class TwoDofResult(LoopShapingResult):
    """A 2-DOF loop-shaping design (thesis §3.4): ``u = W1 (prefilter·r + K₂W2·y)`` (positive feedback).

    The attributes of :class:`LoopShapingResult` (``controller`` is ``[K₁ K₂]`` of the
    shaped plant; ``reference_gain`` the steady-state scaling of ``K₁``), and:

    Attributes
    ----------
    prefilter : StateSpace
        ``K₁ ρ S`` acting on the reference ahead of the shared ``W1``; ``S`` is the static
        scaling that gives ``r → y`` the steady-state gain of the model ``Mo``.
    feedback : StateSpace
        ``W1 K₂ W2``.
    model_error : float
        ``‖(I − G·feedback)⁻¹ G W1 K₁ ρ − Mo‖∞`` before the scaling (≤ γ/ρ² by 3.87).
    """

    prefilter: Any = None
    feedback: Any = None
    model_error: float = 0.0


@dataclass(frozen=True, repr=False, eq=False)
class MuResult(_ScalarMixin, _ReprMixin):
    """A bound on the structured singular value μ(M); behaves as its ``value`` like :class:`NormResult`.

    Attributes
    ----------
    value : float
        The bound.
    D : ndarray or None
        Upper bound: the left scaling D_L (Σc×Σc) with σ̄(D_L M D_R⁻¹) = ``scaled_norm``; for a
        structure of square blocks D_L = D_R = D and the bound is σ̄(D M D⁻¹).
        ``None`` for a lower bound.
    bound : str
        ``"upper"`` or ``"lower"``.
    method : str
        ``"lmi"``, ``"fast"`` (Osborne + BFGS), ``"exact"`` (one full block: σ̄(M); one repeated
        scalar block: ρ(M)) or ``"power"`` (lower bound).
    D_right : ndarray or None
        The right scaling D_R (Σr×Σr).
    scaled_norm : float or None
        σ̄(D_L M D_R⁻¹) recomputed at the returned scaling.
    delta : ndarray or None
        Lower bound: a structured Δ* with σ̄(Δ*) = 1/value and det(I − MΔ*) = 0.
    residual : float or None
        Lower bound: σ_min(I − MΔ*), which should be at round-off level.
    blocks : ndarray
        The block structure (mussv convention).
    crosscheck : CrossCheck or None
        Upper bound with ``check=True``: the LMI and fast values and their gap.
    certificate : dict
        LMI route: the per-block ``X`` = DᵢᴴDᵢ of the preconditioned matrix D0_L M D0_R⁻¹/‖·‖ with
        the Osborne scalings ``D0``, the Dinkelbach ``iterations`` and certified relative ``gap``; fast
        route: ``params``; power iteration: ``iterations``, ``converged``.
    solver : SolverInfo or None
    """

    value: float
    D: Any
    bound: str
    method: str
    D_right: Any = None
    scaled_norm: float | None = None
    delta: Any = None
    residual: float | None = None
    blocks: Any = None
    crosscheck: CrossCheck | None = None
    certificate: dict = field(default_factory=dict)
    solver: SolverInfo | None = None

    def _kind(self):
        return self.bound

    def summary(self) -> str:
        """A short human-readable account of the result.

        Returns
        -------
        str
            One line, or a few for results that carry a verification report.
        """
        return f"μ {self.bound} bound = {self.value:.10g} (method: {self.method})"


@dataclass(frozen=True, repr=False)
class MuSweep(_ReprMixin):
    """μ bounds of a discrete system over a frequency grid.

    Attributes
    ----------
    omega : ndarray
        Frequencies in rad/s (θ = ω·dt).
    upper, lower : ndarray
        The bounds at each frequency (``lower`` is NaN where it was not asked for).
    D : list of ndarray
        The left scaling D_L(ω) at each frequency (the right one is in ``D_right``).
    D_right : list of ndarray
    blocks : ndarray
    method : str
        Route of the upper bound.
    peak_upper, peak_frequency : float
        max over the grid of ``upper`` and where it is attained.
    peak_lower : float
        max over the grid of ``lower``.
    peak_check : MuResult or None
        The LMI upper bound at the peak (when the sweep ran the fast route with ``check=True``),
        whose ``crosscheck`` compares the two routes there.
    """

    omega: Any
    upper: Any
    lower: Any
    D: Any
    D_right: Any = None
    blocks: Any = None
    method: str = "fast"
    peak_upper: float = float("nan")
    peak_frequency: float = float("nan")
    peak_lower: float = float("nan")
    peak_check: MuResult | None = None

    def summary(self) -> str:
        """A short human-readable account of the result.

        Returns
        -------
        str
            One line, or a few for results that carry a verification report.
        """
        return (f"μ sweep over {len(self.omega)} frequencies: peak upper bound {self.peak_upper:.6g} at "
                f"{self.peak_frequency:.6g} rad/s, peak lower bound {self.peak_lower:.6g}")

    def plot(self, ax=None):
        """Plot both bounds against frequency with the peak marked (see :func:`lmirobust.plotting.mu_plot`).

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axis to draw on (a new figure otherwise).

        Returns
        -------
        matplotlib.figure.Figure
        """
        from .plotting import mu_plot

        return mu_plot(self, ax=ax)


@dataclass(frozen=True, repr=False)
class RobustAnalysis(_ReprMixin):
    """Robust stability / robust performance of an N–Δ loop (thesis 2.95).

    Attributes
    ----------
    robust_stability : MuSweep
        μ of N11 (the map the uncertainty sees).
    robust_performance : MuSweep or None
        μ of N over diag(Δ, Δ_P) with the full performance block Δ_P.
    nominal_performance : ndarray or None
        σ̄(N22(e^{jωT})) on the same grid.
    stability_margin : float
        1 / peak μ of N11: the loop is stable for every structured ‖Δ‖∞ < this.
    performance_level : float or None
        Peak μ of the augmented problem: robust performance holds (at level 1) when it is < 1.
    """

    robust_stability: MuSweep
    robust_performance: MuSweep | None
    nominal_performance: Any
    stability_margin: float
    performance_level: float | None

    def summary(self) -> str:
        """A short human-readable account of the result.

        Returns
        -------
        str
            One line, or a few for results that carry a verification report.
        """
        lines = [f"robust stability: peak μ {self.robust_stability.peak_upper:.6g}, "
                 f"margin {self.stability_margin:.6g}"]
        if self.robust_performance is not None:
            lines.append(f"robust performance: peak μ {self.performance_level:.6g} "
                         f"({'met' if self.performance_level < 1 else 'not met'} at level 1); nominal "
                         f"performance peak {np.max(self.nominal_performance):.6g}")
        return "\n".join(lines)


@dataclass(frozen=True, repr=False)
class MusynResult(SynthesisResult):
    """A D-K iteration result (``gamma`` bounds the H∞ norm of the D-scaled closed loop).

    Attributes
    ----------
    mu_peak : float
        Peak over the grid of the μ upper bound of the final closed loop (≤ ``gamma``).
    mu_sweep : MuSweep
        μ bounds of the final closed loop.
    scalings : tuple of control.StateSpace
        The fitted stable, minimum-phase dᵢ(z), one per block (the last is 1).
    stop_reason : str
        Why the iteration stopped.
    """

    mu_peak: float = float("nan")
    mu_sweep: MuSweep | None = None
    scalings: tuple = ()
    stop_reason: str = ""


@dataclass(frozen=True, repr=False)
class ImcLoop(_ReprMixin):
    """The maps of an IMC loop with plant G_p and model G_m (see :func:`lmirobust.design.imc.imc_loop`).

    Attributes
    ----------
    system : StateSpace
        Inputs [r; d; n] (reference, output disturbance, measurement noise), outputs [y; u; d̂].
    reference_to_output, disturbance_to_output, noise_to_output : StateSpace
    reference_to_input, disturbance_to_input : StateSpace
    sign : int
    spectral_radius : float
    stable : bool
    """

    system: Any
    reference_to_output: Any
    disturbance_to_output: Any
    noise_to_output: Any
    reference_to_input: Any
    disturbance_to_input: Any
    sign: int
    spectral_radius: float
    stable: bool


@dataclass(frozen=True, repr=False)
class ImcResult(SynthesisResult):
    """A synthesised IMC controller: ``controller`` *is* Q (u = sign·Q d̂).

    Attributes
    ----------
    feedback : StateSpace
        The equivalent feedback controller K (u = sign·K y).
    problem : str
        ``"sensitivity"``, ``"mixed"``, ``"four_block"``, ``"ncf"``, ``"2dof"``, ``"fir"``.
    sign : int
    prefilter : StateSpace or None
        Q₁ of a 2-DOF IMC controller.
    extras : dict
        Problem-specific data (conjecture checks, FIR coefficients, ...).
    """

    feedback: Any = None
    problem: str = ""
    sign: int = 1
    prefilter: Any = None
    extras: dict = field(default_factory=dict)


@dataclass(frozen=True, repr=False)
class ControlDiagnosticResult(SynthesisResult):
    """A 4-DOF control/diagnostic design (thesis §9.6): ``[η; u] = K [w_c; y]``, positive feedback.

    The attributes of :class:`SynthesisResult` (``gamma`` and ``verification`` are those of the
    synthesis on the augmented plant 9.55), and:

    Attributes
    ----------
    blocks : dict
        ``K11`` (``w_c → η``), ``K12`` (``y → η``), ``K21`` (``w_c → u``), ``K22`` (``y → u``) of
        ``controller``, sharing its states.
    kinf : StateSpace
        The synthesis controller ``[β; y] → [η; u_s]`` of the shaped plant, before the scalings.
    shaped_plant : StateSpace
        ``G W``.
    shaped_controller : StateSpace
        ``[w_c; y] → [η; u_s]`` after the steady-state scalings (``controller`` is it followed by ``W``).
    weight : StateSpace
        The discrete precompensator ``W``.
    maps : dict
        Closed-loop maps (9.5) on the shaped loop (failures at the shaped input), ``T_<out>_<in>`` with
        ``out`` in ``yp, u, eta`` and ``in`` in ``wc, d, na, ns``, and ``Ti`` (input complementary
        sensitivity ``K22 G (I − K22 G)⁻¹``).
    scalings : dict
        ``S21``, ``S12``, ``K11_correction`` and the raw ``T_ηn_a(1)``.
    synthesis : SynthesisResult
        The underlying :func:`~lmirobust.hinf_syn` result.
    """

    blocks: dict = field(default_factory=dict)
    kinf: Any = None
    shaped_plant: Any = None
    shaped_controller: Any = None
    weight: Any = None
    maps: dict = field(default_factory=dict)
    scalings: dict = field(default_factory=dict)
    synthesis: Any = None


@dataclass(frozen=True)
class CoprimeFactors:
    """Normalized coprime factors of ``G``.

    Attributes
    ----------
    N, M : StateSpace
        Left factors, ``G = M⁻¹N``.
    N_right, M_right : StateSpace
        Right factors, ``G = N_right M_right⁻¹``.
    P, Q : ndarray
        The filter and control Riccati solutions (3.28–3.29).
    H, Z2 : ndarray
        Output injection and normalizing factor of the left factorization.
    """

    N: Any
    M: Any
    N_right: Any
    M_right: Any
    P: np.ndarray
    Q: np.ndarray
    H: np.ndarray
    Z2: np.ndarray
    extras: dict = field(default_factory=dict)

    def normalization_error(self, points: int = 400) -> float:
        """``max_θ max(‖NN* + MM* − I‖, ‖N_r*N_r + M_r*M_r − I‖)`` on a frequency grid.

        Parameters
        ----------
        points : int
            Grid points on ``θ ∈ [0, π]``.

        Returns
        -------
        float
            The largest deviation from normalization (round-off level for exact factors).
        """
        worst = 0.0
        for theta in np.linspace(0.0, np.pi, points):
            z = np.exp(1j * theta)
            L = np.hstack([np.atleast_2d(self.N(z)), np.atleast_2d(self.M(z))])
            R = np.vstack([np.atleast_2d(self.N_right(z)), np.atleast_2d(self.M_right(z))])
            worst = max(worst, np.linalg.norm(L @ L.conj().T - np.eye(L.shape[0]), 2),
                        np.linalg.norm(R.conj().T @ R - np.eye(R.shape[1]), 2))
        return float(worst)

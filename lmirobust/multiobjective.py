r"""Multi-objective output feedback (LMI only, certified brackets): :func:`h2hinfsyn`.

The problem — one controller, an H∞ bound on one channel, an H2 cost on another, the closed-loop poles
in a region of the z-plane — has no closed form.  What is returned is therefore certified three ways
instead of by a second route:

1. the **SDP's bounds** (``ChannelBound.bound``): the solver's point is re-checked LMI by LMI on the
   data it was posed on (:meth:`lmirobust.lmi.LmiProblem.certify`), and the closed-loop Lyapunov matrix
   ``P = Π₂Π₁⁻¹`` rebuilt from it is checked on the *closed loop of the plant as given* (bounded-real,
   Gramian and region inequalities of :mod:`lmirobust.lmi.multiobjective` evaluated at that ``P``);
2. the **achieved values** (``ChannelBound.achieved``): each channel's norm recomputed on the closed loop
   by the pencil (H∞) and the Gramian (H2), independently of how the controller was found, and
   ``≤ bound``; the closed-loop poles checked against the region;
3. a **bracket** of the objective ``J = a‖T∞‖∞² + b‖T₂‖₂²`` over *all* stabilising controllers:
   ``upper`` is ``J`` of the returned controller (achieved values), ``lower`` is ``a γ∞² + b ν₂²`` with
   ``γ∞`` the Riccati H∞ optimum of the H∞ channel alone and ``ν₂`` the Riccati H2 optimum of the H2
   channel alone (no controller does better on either channel), so the optimum of the mixed problem
   lies in ``[lower, upper]``.  The SDP's own optimal value is not a lower bound of the mixed problem
   (the common Lyapunov matrix restricts it); it is ``sdp_objective``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import control
import numpy as np

from ._assumptions import check_detectable, check_stabilizable
from ._coordinates import StateSimilarity, preconditioning, retry_coordinates
from .exceptions import (AssumptionError, DimensionError, InfeasibleError, InvalidOptionError, SolverError,
                         VerificationError)
from .lmi.layer import LmiCertificate, LmiProblem, block
from .lmi._change_of_variables import lyapunov_matrix
from .lmi.multiobjective import multiobjective_output_feedback, region_lmi
from .regions import LmiRegion, intersection
from .results import SolverInfo, _ReprMixin
from .riccati.hinf import loop_shift
from .riccati.norms import h2_norm_gramian, hinf_norm_pencil
from .synthesis import _without_d22
from .systems import GeneralizedPlant, generalized_plant, lft, spectral_radius

__all__ = ["h2hinfsyn", "MultiObjectiveResult", "ChannelBound"]

#: Relative tolerance of "achieved ≤ bound" (the SDP's bound is met to the solver's accuracy).
BOUND_TOL = 1e-6


@dataclass(frozen=True, repr=False)
class ChannelBound(_ReprMixin):
    """One channel of a multi-objective design.

    Attributes
    ----------
    rows : tuple of int
        Rows of ``z`` in the channel.
    bound : float
        The level the SDP certifies (``‖T‖ < bound``).
    achieved : float
        The norm recomputed on the closed loop (pencil or Gramian).
    optimum : float or None
        The channel's own optimum over all controllers (Riccati), a lower bound of ``achieved``.
    """

    norm: str
    rows: tuple
    bound: float
    achieved: float
    optimum: float | None = None

    def summary(self) -> str:
        """A few lines: the certified and achieved levels.

        Returns
        -------
        str
        """
        opt = "" if self.optimum is None else f", channel optimum alone {self.optimum:.6g}"
        name = "H∞" if self.norm == "hinf" else "H2"
        return f"{name} (z rows {list(self.rows)}): achieved {self.achieved:.6g} ≤ certified {self.bound:.6g}{opt}"


@dataclass(frozen=True, repr=False)
class MultiObjectiveResult(_ReprMixin):
    """A verified multi-objective controller (:func:`h2hinfsyn`).

    Attributes
    ----------
    controller, closed_loop : StateSpace
        ``u = K y`` (lower LFT) and the closed loop ``w → z``.
    hinf, h2 : ChannelBound or None
    bracket : (float, float)
        ``(lower, upper)`` of ``J = a‖T∞‖² + b‖T₂‖²`` over all stabilising controllers (module docstring).
    weights : (float, float)
    poles : ndarray
        Closed-loop eigenvalues.
    region : LmiRegion or None
    sdp_objective : float
        The SDP's optimal ``a g + b trace W`` (an upper bound of ``J`` of the returned controller).
    certificate : LmiCertificate
        The SDP's LMIs at its point; ``closed_loop_certificate`` the same inequalities on the closed loop
        of the plant as given, at the rebuilt Lyapunov matrix.
    """

    controller: Any
    closed_loop: Any
    hinf: ChannelBound | None
    h2: ChannelBound | None
    bracket: tuple
    weights: tuple
    poles: np.ndarray
    region: LmiRegion | None
    sdp_objective: float
    certificate: LmiCertificate
    closed_loop_certificate: LmiCertificate
    solver: SolverInfo | None = None
    messages: tuple = ()
    method: str = "lmi"
    certificates: dict = field(default_factory=dict)

    @property
    def gap(self) -> float:
        """Relative width of the bracket, ``(upper − lower)/upper``."""
        lo, hi = self.bracket
        return (hi - lo) / hi if hi > 0 else 0.0

    def summary(self) -> str:
        """A few lines: the certified and achieved levels.

        Returns
        -------
        str
        """
        k = self.controller
        a, b = self.weights
        lines = [f"MultiObjectiveResult: J = {a:g}‖T∞‖² + {b:g}‖T2‖² in [{self.bracket[0]:.6g}, {self.bracket[1]:.6g}] "
                 f"(gap {self.gap:.1%}), controller {k.noutputs}x{k.ninputs} with {k.nstates} states"]
        lines += [f"  {c.summary()}" for c in (self.hinf, self.h2) if c is not None]
        if self.region is not None:
            worst = float(np.min(self.region.margin(self.poles)))
            lines.append(f"  poles in {self.region.name} (least margin {worst:.3g})")
        return "\n".join(lines)


def h2hinfsyn(P, nmeas: int | None, ncon: int | None, nz2: int, *, weights=(1.0, 1.0), hinf_max=None, h2_max=None,
              region=None, solver: str | None = None, exact: bool = False) -> MultiObjectiveResult:
    r"""Discrete-time mixed H2/H∞ output feedback with pole-region constraints (LMI only).

    As MATLAB's ``h2hinfsyn(P, nmeas, ncon, nz2, W)``: of ``P``'s performance outputs ``z`` the last
    ``nz2`` form the H2 channel ``w → z2``, the others the H∞ channel ``w → z∞`` (both driven by the
    whole ``w``); the controller minimises ``a‖T∞‖∞² + b‖T₂‖₂²`` subject to the optional caps and the
    region, over the change of variables of Scherer, Gahinet & Chilali (1997) in its discrete form with
    one Lyapunov matrix for every objective (:mod:`lmirobust.lmi.multiobjective`: what that costs, and
    why it is exact for a single objective).

    Parameters
    ----------
    P : StateSpace or GeneralizedPlant
        Discrete plant ``[w; u] → [z∞; z2; y]``.
    nmeas, ncon : int or None
        Measurements and controls (the last ones; ``None`` takes them from a ``GeneralizedPlant``).
    nz2 : int
        Number of H2 outputs (0: H∞ only; all of ``z``: H2 only).
    weights : (a, b)
        Non-negative weights of ``‖T∞‖∞²`` and ``‖T₂‖₂²``.
    hinf_max, h2_max : float, optional
        Caps: ``‖T∞‖∞ < hinf_max``, ``‖T₂‖₂ < h2_max``.
    region : LmiRegion or list of LmiRegion, optional
        Closed-loop poles inside (``lmirobust.regions.disc``, ``damping``; a list is their
        intersection).  Stability (the unit disc) is always imposed.
    solver : str, optional
        cvxpy solver (clarabel by default).
    exact : bool
        Re-check the SDP's LMIs in rational arithmetic (:meth:`lmirobust.lmi.LmiProblem.certify`).

    Returns
    -------
    MultiObjectiveResult

    Raises
    ------
    InfeasibleError
        No controller meets the caps and the region with one Lyapunov matrix.
    VerificationError
        A recomputed value exceeds its certified bound, a pole leaves the region, or a certificate fails
        (never expected; it is a check, not a fallback).

    References
    ----------
    C. Scherer, P. Gahinet, M. Chilali, "Multiobjective output-feedback control via LMI optimization",
    IEEE TAC 42 (1997) 896–911.  M. Chilali, P. Gahinet, IEEE TAC 41 (1996) 358–367.

    Examples
    --------
    An unstable plant ``x⁺ = [[1.1, 0.3], [0, 0.7]] x + ...``: H∞ on ``(x₁, u)``, H2 on ``x₁ + 0.5x₂``:

    >>> import control, lmirobust as lr
    >>> A = [[1.1, 0.3], [0.0, 0.7]]
    >>> B = [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 1.0]]                # w = (w1, w2, v), then u
    >>> C = [[1.0, 0.0], [0.0, 0.0], [1.0, 0.5], [1.0, 0.0]]            # z∞ (2 rows), z2, y
    >>> D = [[0, 0, 0, 0], [0, 0, 0, 1], [0, 0, 0, 0.5], [0, 0, 0.1, 0]]
    >>> res = lr.h2hinfsyn(control.ss(A, B, C, D, 1.0), 1, 1, 1)
    >>> res.hinf.achieved <= res.hinf.bound and res.h2.achieved <= res.h2.bound
    True
    >>> res.bracket[0] <= res.bracket[1]
    True
    """
    gp = generalized_plant(P, nmeas, ncon, "h2hinfsyn")
    hinf_rows, h2_rows = _channels(gp, nz2)
    a, b = _weights(weights, hinf_rows, h2_rows)
    region = _region(region)
    check_stabilizable(gp.A, gp.B2)
    check_detectable(gp.C2, gp.A)
    optima = {"hinf": _hinf_optimum(gp, hinf_rows) if hinf_rows else None,
              "h2": _h2_optimum(gp, h2_rows) if h2_rows else None}
    units = {key: value if value is not None and value > 0 else 1.0 for key, value in optima.items()}
    transform = preconditioning(gp)
    preconditioned = transform.apply(gp)
    scaled = _per_unit(_without_d22(preconditioned), hinf_rows, h2_rows, units)
    a_u, b_u = a * units["hinf"] ** 2, b * units["h2"] ** 2
    options = dict(weights=(a_u / (a_u + b_u), b_u / (a_u + b_u)), region=region, solver=solver,
                   hinf_max=None if hinf_max is None else hinf_max / units["hinf"],
                   h2_max=None if h2_max is None else h2_max / units["h2"])
    Ak, Bk, Ck, Dk, bounds, certificates, prob = _in_sdp_coordinates(scaled, hinf_rows, h2_rows, options)
    bounds = {key: value * units[key] for key, value in bounds.items()}
    K = transform.invert(_shifted(Ak, Bk, Ck, Dk, preconditioned.D22, gp.dt))
    closed = lft(gp, K)
    channels, failures = _channel_results(closed, hinf_rows, h2_rows, bounds, optima)
    sdp_certificate = prob.certify(exact=exact)
    if not sdp_certificate.passed:
        failures.append(f"the SDP's point fails an LMI: {sdp_certificate.worst.name} (min eig "
                        f"{sdp_certificate.worst.min_eig:.3g}), so its bounds are not certified")
    cl_certificate = _closed_loop_certificate(closed, transform, certificates, hinf_rows, h2_rows, bounds, region)
    messages = [] if cl_certificate.passed else [
        f"the closed-loop Lyapunov matrix rebuilt in floating point confirms the bounds only to rounding "
        f"({cl_certificate.worst.name}: min eig {cl_certificate.worst.min_eig:.2e}); the bounds rest on the SDP "
        "certificate and the recomputed closed loop"]
    poles = np.linalg.eigvals(closed.A) if closed.nstates else np.zeros(0)
    rho = spectral_radius(closed.A) if closed.nstates else 0.0
    if rho >= 1:
        failures.append(f"closed loop not stable (spectral radius {rho:.6g})")
    if region is not None and poles.size and not region.contains(poles, tol=1e-9):
        failures.append(f"a closed-loop pole lies outside {region.name} (margin {np.min(region.margin(poles)):.3g})")
    if failures:
        raise VerificationError("h2hinfsyn: " + "; ".join(failures))
    hinf, h2 = channels
    upper = a * (hinf.achieved ** 2 if hinf else 0.0) + b * (h2.achieved ** 2 if h2 else 0.0)
    lower = _lower_bound(hinf, h2, a, b)
    sdp_objective = float(prob.info.objective) * (a_u + b_u)
    return MultiObjectiveResult(K, closed, hinf, h2, (lower, upper), (a, b), poles, region, sdp_objective,
                                sdp_certificate, cl_certificate, prob.info, tuple(messages),
                                certificates=certificates)


def _in_sdp_coordinates(gp, hinf_rows, h2_rows, options):
    """The SDP on ``gp``, and when the solver fails, again in the retry coordinates of the H∞ and H2 syntheses
    (:func:`lmirobust._coordinates.retry_coordinates`: LQG-balanced, then Gramian-balanced); the state
    transformation of the solve that succeeded is composed into the certificate ``T`` (``x = T x̂``).

    Measured on a random plant with poles at 0.975 and 0.995 (H∞ optimum 419): clarabel stopped with a
    numerical error in the given coordinates and solved in the LQG-balanced ones.
    """
    try:
        return multiobjective_output_feedback(gp, hinf_rows, h2_rows, **options)
    except SolverError as exc:
        failure = exc
    for _, found in retry_coordinates(gp):
        similarity = StateSimilarity(*found)
        try:
            out = multiobjective_output_feedback(similarity.apply(gp), hinf_rows, h2_rows, **options)
        except SolverError as exc:
            failure = exc
            continue
        certificates = {**out[5], "T": similarity.T @ out[5]["T"]}
        return (*out[:5], certificates, out[6])
    raise SolverError(f"{failure}{_singular_hint(gp, hinf_rows, h2_rows)}") from failure


def _singular_hint(gp, hinf_rows, h2_rows) -> str:
    """Why the SDP may have failed when a channel is singular (``D12`` of its rows without full column rank)."""
    for name, rows in (("H∞", hinf_rows), ("H2", h2_rows)):
        if rows and np.linalg.matrix_rank(gp.D12[list(rows)]) < gp.nu:
            return (f". The {name} channel is singular (D12 of its outputs has rank "
                    f"{np.linalg.matrix_rank(gp.D12[list(rows)])} < {gp.nu} controls): its optimum need not be attained, "
                    "and the SDP then runs off towards unbounded controller gains; penalise u in that channel")
    return ""


def _channels(gp: GeneralizedPlant, nz2) -> tuple:
    nz2 = int(nz2)
    if not 0 <= nz2 <= gp.nz:
        raise DimensionError(f"nz2={nz2}: the plant has {gp.nz} performance outputs z, so 0 <= nz2 <= {gp.nz}")
    return tuple(range(gp.nz - nz2)), tuple(range(gp.nz - nz2, gp.nz))


def _weights(weights, hinf_rows, h2_rows) -> tuple:
    try:
        a, b = (float(w) for w in weights)
    except (TypeError, ValueError) as exc:
        raise InvalidOptionError(f"weights={weights!r}: a pair (a, b) of non-negative numbers") from exc
    if a < 0 or b < 0 or not np.isfinite(a + b):
        raise InvalidOptionError(f"weights={weights!r}: both must be finite and non-negative")
    a, b = (a if hinf_rows else 0.0), (b if h2_rows else 0.0)
    if a == 0 and b == 0:
        raise InvalidOptionError(f"weights={weights!r} with {len(hinf_rows)} H∞ and {len(h2_rows)} H2 outputs: "
                                 "nothing to minimise (give a positive weight to a channel that has outputs)")
    return a, b


def _region(region):
    if region is None:
        return None
    if isinstance(region, LmiRegion):
        return region
    regions = list(region)
    if not all(isinstance(r, LmiRegion) for r in regions):
        raise InvalidOptionError("region: an LmiRegion (lmirobust.regions.disc, damping) or a list of them")
    return intersection(regions)


def _shifted(Ak, Bk, Ck, Dk, D22, dt) -> control.StateSpace:
    """The controller of the plant with ``D22``: ``K = K₀(I + D22K₀)⁻¹`` (``u = K₀ ỹ``, ``ỹ = y − D22u``)."""
    return control.StateSpace(*loop_shift(Ak, Bk, Ck, Dk, D22), dt)


def _channel_plant(gp, rows) -> GeneralizedPlant:
    rows = list(rows)
    return GeneralizedPlant.from_blocks(gp.A, gp.B1, gp.B2, gp.C1[rows], gp.C2, gp.D11[rows], gp.D12[rows], gp.D21,
                                        gp.D22, gp.dt)


def _hinf_optimum(gp, rows) -> float | None:
    """A lower bound of the H∞ channel's optimum over all controllers: the highest level the Riccati
    γ-iteration rejected because an existence condition failed (a numerical rejection proves nothing), at
    least Parrott's bound."""
    from .riccati.hinf import parrott_lower_bound, proven_infeasible_level
    from .synthesis import hinf_syn
    channel = _channel_plant(gp, rows)
    try:
        res = hinf_syn(channel, method="riccati", check=False)
    except (AssumptionError, InfeasibleError):
        return None
    return proven_infeasible_level(res.history, default=parrott_lower_bound(channel))


def _h2_optimum(gp, rows) -> float | None:
    """The H2 channel's optimum (the Riccati H2 controller is optimal; its cost, less rounding)."""
    from .synthesis import h2_syn
    try:
        res = h2_syn(_channel_plant(gp, rows), method="riccati", check=False)
    except (AssumptionError, InfeasibleError):
        return None
    return float(res.gamma_opt) * (1 - 1e-9)


def _channel_results(closed, hinf_rows, h2_rows, bounds, optima):
    """Each channel's achieved norm on the closed loop, against its bound, with its own optimum."""
    failures, out = [], []
    A, B, C, D = (np.asarray(M) for M in (closed.A, closed.B, closed.C, closed.D))
    for norm, rows in (("hinf", hinf_rows), ("h2", h2_rows)):
        if not rows:
            out.append(None)
            continue
        rows = list(rows)
        T = control.StateSpace(A, B, C[rows], D[rows], closed.dt)
        achieved = (hinf_norm_pencil(T) if norm == "hinf" else h2_norm_gramian(T)).value
        bound = bounds[norm]
        if not achieved <= bound * (1 + BOUND_TOL):
            failures.append(f"closed-loop {norm} norm {achieved:.10g} exceeds the certified bound {bound:.10g}")
        out.append(ChannelBound(norm, tuple(rows), bound, float(achieved), optima[norm]))
    return out, failures


def _per_unit(gp, hinf_rows, h2_rows, units):
    """``gp`` with each channel's outputs divided by its unit (its closed-form optimum): the SDP's levels are then
    of order one whatever the plant's units (measured: an H∞ optimum of 419, γ² ≈ 1.8e5, made clarabel stop with a
    numerical error; per unit it solves).  Every bound scales back exactly."""
    scale = np.ones(gp.nz)
    scale[list(hinf_rows)] = 1.0 / units["hinf"]
    scale[list(h2_rows)] = 1.0 / units["h2"]
    S = np.diag(scale)
    return GeneralizedPlant.from_blocks(gp.A, gp.B1, gp.B2, S @ gp.C1, gp.C2, S @ gp.D11, S @ gp.D12, gp.D21, gp.D22,
                                        gp.dt)


def _lower_bound(hinf, h2, a, b) -> float:
    total = 0.0
    for channel, weight in ((hinf, a), (h2, b)):
        if channel is not None and weight > 0 and channel.optimum is not None:
            total += weight * min(channel.optimum, channel.achieved) ** 2
    return total


def _closed_loop_certificate(closed, transform, certificates, hinf_rows, h2_rows, bounds, region) -> LmiCertificate:
    """The SDP's inequalities on the closed loop of the plant as given, at ``𝒫 = Π₂Π₁⁻¹`` (in the given
    plant states; the controller's states are the SDP's), with the bounds as certified (``BOUND_TOL``)."""
    c = certificates
    n = c["X"].shape[0]
    P_scaled = lyapunov_matrix(c["X"], c["Y"], c["M"], c["N"])
    Ti = np.eye(P_scaled.shape[0])
    Ti[:n, :n] = np.linalg.inv(np.diag(transform.t) @ c["T"])          # x_given = diag(t) T x̂
    cert = LmiProblem("closed-loop Lyapunov certificate")
    P = cert.symmetric(P_scaled.shape[0], "P_cl")
    P_given = Ti.T @ P_scaled @ Ti
    P.value = (P_given + P_given.T) / 2
    A, B, C, D = (np.asarray(m) for m in (closed.A, closed.B, closed.C, closed.D))
    cert.lmi(P, ">", 0, name="P_cl ≻ 0")
    if hinf_rows:
        r = list(hinf_rows)
        g = (bounds["hinf"] * (1 + BOUND_TOL)) ** 2
        cert.lmi(block([[P, P @ A, P @ B, None], ["*", P, None, C[r].T], ["*", "*", np.eye(B.shape[1]), D[r].T],
                        [None, "*", "*", g * np.eye(len(r))]]), ">", 0, name="H∞ bounded real (closed loop)")
    if h2_rows:
        r, W, nw = list(h2_rows), c["W"], B.shape[1]
        W = W + (((bounds["h2"] * (1 + BOUND_TOL)) ** 2 - np.trace(W)) / W.shape[0]) * np.eye(W.shape[0])
        cert.lmi(block([[P, P @ A, P @ B], ["*", P, None], ["*", "*", np.eye(nw)]]), ">", 0,
                 name="H2 Gramian (closed loop)")
        cert.lmi(block([[W, C[r], D[r]], ["*", P, None], ["*", "*", np.eye(nw)]]), ">", 0,
                 name="H2 cost (closed loop)")
    if region is not None:
        cert.lmi(region_lmi(region, P, P @ A), "<", 0, name=f"{region.name} (closed loop)")
    return cert.certify()

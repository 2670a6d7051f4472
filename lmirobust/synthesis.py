"""Public synthesis functions: H∞ and H2 output feedback, H∞ state feedback, LQG.

Each function solves by ``method="lmi"`` (default) or ``method="riccati"``,
returns a :class:`SynthesisResult`, and verifies it before returning: closed
loop stable, closed-loop norm recomputed by the pencil (H∞) or Gramian (H2)
routine and ``≤ γ(1 + tol)``, certificates positive semidefinite.  With
``check=True`` the LMI route is also cross-checked against the Riccati route
(their optimal γ must agree to :data:`lmirobust.verify.SYNTHESIS_TOL`, H2
costs to 1e-6); ``method="riccati"`` runs the LMI too only with
``check="full"``.  ``check=False`` skips the second route, never the
closed-loop checks.  Controllers close the lower LFT ``u = K y`` (no sign).
"""

from __future__ import annotations

import dataclasses
from types import SimpleNamespace

import control
import numpy as np

from . import _validation as checks
from ._coordinates import StateSimilarity, preconditioning, retry_coordinates
from ._assumptions import check_hinf_plant, check_rank, check_stabilizable, check_unit_circle_rank
from .exceptions import AssumptionError, DimensionError, InfeasibleError, InvalidOptionError, SolverError
from .lmi.h2 import h2_output_feedback, h2_state_feedback_lmi
from .lmi.hinf import hinf_output_feedback, hinf_state_feedback_lmi
from .results import CrossCheck, SynthesisResult
from .riccati.h2 import h2_controller
from .riccati.imc import df_output_feedback, is_disturbance_feedforward
from .riccati.hinf import (NUMERICAL, Rejection, central_controller, gamma_iteration, loop_shift, parrott_lower_bound,
                            state_feedback)
from .riccati.norms import h2_norm_gramian, hinf_norm_below, hinf_norm_pencil
from .systems import GeneralizedPlant, generalized_plant, lft, spectral_radius
from .verify import SYNTHESIS_TOL, compare_routes, enforce, verify

__all__ = ["hinf_syn", "h2_syn", "hinf_state_feedback", "h2_state_feedback", "lqg"]

H2_TOL = 1e-6
_METHODS = ("lmi", "riccati")


def _without_d22(gp: GeneralizedPlant) -> GeneralizedPlant:
    """The plant with ``D22 = 0`` (loop shifting puts ``D22`` back into the controller)."""
    return GeneralizedPlant.from_blocks(gp.A, gp.B1, gp.B2, gp.C1, gp.C2, gp.D11, gp.D12, gp.D21,
                                        np.zeros_like(gp.D22), gp.dt)


def _in_lmi_coordinates(route, gp, *args):
    """Run an LMI ``route`` on ``gp``; if the SDP fails, again in LQG-balanced, then in Gramian-balanced
    state coordinates.

    The similarities ``x = T x̃`` (:func:`lmirobust._coordinates.retry_coordinates`) are unique up to the signs of the states,
    so a retry sees the same numbers whatever coordinates the plant came in.  They are retries, not the
    first attempt: on plants with weights near z = 1 the balanced coordinates are less accurate (the
    measurements are on the "How verification works" page); a failed SDP costs its time again.  A
    state similarity leaves every controller as it is; the retried result's LMI certificates (``R``,
    ``S``, ``X_cl``) are those of the balanced coordinates, and ``T`` is added as the certificate
    ``lqg_balancing`` or ``gramian_balancing``.
    """
    try:
        return route(gp, *args)
    except SolverError as exc:
        failure = exc
    for name, found in retry_coordinates(gp):
        similarity = StateSimilarity(*found)
        try:
            result = route(similarity.apply(gp), *args)
        except SolverError as exc:
            failure = exc
            continue
        K = similarity.invert(result.controller)
        return dataclasses.replace(result, controller=K, closed_loop=lft(gp, K),
                                   certificates={**result.certificates, name: similarity.T})
    raise failure


def _in_original(result, gp, transform):
    """A result designed on ``transform.apply(gp)``, expressed for the plant as given."""
    K = transform.invert(result.controller)
    return dataclasses.replace(result, controller=K, closed_loop=lft(gp, K))


def _controller(gp, Ak, Bk, Ck, Dk) -> control.StateSpace:
    Ak, Bk, Ck, Dk = loop_shift(Ak, Bk, Ck, Dk, gp.D22)
    return control.StateSpace(Ak, Bk, Ck, Dk, gp.dt)


def _check_options(method, check, gamma):
    checks.choice(method, "method", _METHODS)
    if check not in (True, False, "full"):
        raise InvalidOptionError(f"check={check!r} is not one of True, False, 'full'")
    if gamma is None:
        return None
    gamma = checks.positive_float(gamma, "gamma")
    if gamma > checks.MAX_ENTRY:
        raise InvalidOptionError(f"gamma={gamma:.3g} is beyond {checks.MAX_ENTRY:.0e}: γ² overflows in double "
                                 "precision; give a level of the size of the problem's norms (or gamma=None for the "
                                 "optimum)")
    return gamma


def _check_iteration(rtol, max_iter):
    """The γ-iteration's ``rtol`` (``0 < rtol < 1``) and ``max_iter`` (≥ 1), or a typed error naming them."""
    return checks.tolerance(rtol, "rtol", upper=1.0), checks.count(max_iter, "max_iter")


# --- H∞ output feedback ----------------------------------------------------------------------------------

def _hinf_level(gp, design, level):
    """The Riccati central controller at ``level`` if its closed loop is stable with norm ≤ level.

    When the two-Riccati formulas fail and the plant is of disturbance-feedforward type (D21
    invertible, A − B1 D21⁻¹ C2 stable), the exact feedforward controller of
    :func:`lmirobust.riccati.imc.df_output_feedback` (X-Riccati only) is tried at the same level:
    the filter Riccati equation of such plants carries their stable but near-unit-circle modes
    and fails where the problem is easy (measured on IMC and 2-DOF plants: up to 10³× the optimum).
    """
    central = central_controller(design, level)
    if central.ok:
        found, reason = _verified_level(gp, design, level, central.Ak, central.Bk, central.Ck, central.Dk, central)
        if found is not None:
            return found, None
    else:
        rho = central.certificates.get("rho_XY")
        reason = Rejection(central.reason, None if rho is None else 1.0 - rho)
    if is_disturbance_feedforward(design.A, design.B1, design.C2, design.D21):
        out, df_reason = df_output_feedback(design.A, design.B1, design.B2, design.C1, design.C2, design.D11,
                                            design.D12, design.D21, level)
        if out is not None:
            Ak, Bk, Ck, Dk, fi = out
            certificate = SimpleNamespace(certificates={"X": fi["X"], "route": "disturbance feedforward",
                                                        "residuals": {"X": fi["residual_X"]}})
            found, df_reason = _verified_level(gp, design, level, Ak, Bk, Ck, Dk, certificate)
            if found is not None:
                return found, None
        reason = f"{reason}; disturbance feedforward: {df_reason}"
    return None, reason


@dataclasses.dataclass(frozen=True)
class _Accepted:
    """A level's verified controller, kept as matrices; :meth:`build` makes the systems (once, at the end)."""

    gp: GeneralizedPlant
    matrices: tuple
    certificate: object

    def build(self):
        K = _controller(self.gp, *self.matrices)
        return K, lft(self.gp, K), self.certificate


def _verified_level(gp, design, level, Ak, Bk, Ck, Dk, certificate):
    """Accept the controller if its closed loop (of ``design``, D22 = 0, before loop shifting) is stable
    with norm ≤ level: numpy closed-loop matrices and one pencil test (:func:`hinf_norm_below`)."""
    Acl, Bcl, Ccl, Dcl = _closed_loop(design, Ak, Bk, Ck, Dk)
    if spectral_radius(Acl) >= 1:
        return None, f"{NUMERICAL} the controller does not stabilise the closed loop"
    if not hinf_norm_below(Acl, Bcl, Ccl, Dcl, level * (1 + 1e-8)):
        return None, f"{NUMERICAL} the closed-loop norm exceeds γ"
    return _Accepted(gp, (Ak, Bk, Ck, Dk), certificate), None


def _coupling_margin(accepted) -> float | None:
    """``1 − ρ(X∞Y∞)/γ²`` of an accepted level (the γ-iteration's secant indicator), if Y∞ was computed."""
    rho = getattr(accepted.certificate, "certificates", {}).get("rho_XY")
    return None if rho is None else 1.0 - rho


def _closed_loop(design, Ak, Bk, Ck, Dk):
    """Closed-loop matrices of a D22 = 0 plant with ``u = K y`` (states: plant, then controller)."""
    d = design
    A = np.block([[d.A + d.B2 @ Dk @ d.C2, d.B2 @ Ck], [Bk @ d.C2, Ak]])
    B = np.vstack([d.B1 + d.B2 @ Dk @ d.D21, Bk @ d.D21])
    C = np.hstack([d.C1 + d.D12 @ Dk @ d.C2, d.D12 @ Ck])
    return A, B, C, d.D11 + d.D12 @ Dk @ d.D21


def _hinf_riccati(gp, gamma, rtol, max_iter, progress, scale):
    """``scale``: the *unpreconditioned* plant's gamma_scale (the state balancing of
    :func:`lmirobust._coordinates.preconditioning` changes B1/C1 norms by up to 1e11 on delay chains, measured, and with
    them any floor derived from the balanced plant)."""
    design = _without_d22(gp)
    if gamma is not None:
        found, reason = _hinf_level(gp, design, gamma)
        if found is None:
            best = gamma_iteration(lambda g: _hinf_level(gp, design, g), parrott_lower_bound(gp), rtol=1e-4,
                                   max_iter=max_iter).gamma
            raise InfeasibleError(f"γ = {gamma:.10g} is below the optimum ({reason}); the smallest achievable γ is "
                                  f"about {best:.8g}", gamma=gamma, status=reason)
        K, closed, central = found.build()
        return SynthesisResult(K, closed, gamma, "riccati", central.certificates, gamma_opt=None)
    it = gamma_iteration(lambda g: _hinf_level(gp, design, g), parrott_lower_bound(gp), rtol=rtol,
                         max_iter=max_iter, progress=progress, label="H∞ γ-iteration", floor=1e-7 * scale,
                         indicator=_coupling_margin)
    K, closed, central = it.controller.build()
    return SynthesisResult(K, closed, it.gamma, "riccati", central.certificates, gamma_opt=it.gamma,
                           history=it.history)


#: The LMI route's controller is rebuilt within this (relative) of the SDP optimum, or the result says why not.
LMI_BACKOFF_PROMISE = 1e-4


def _hinf_lmi(gp, gamma, solver, refine=False):
    design = _without_d22(gp)
    tried = []
    try:
        for sol in hinf_output_feedback(design, gamma, solver=solver, refine=refine):
            K = _controller(gp, sol.Ak, sol.Bk, sol.Ck, sol.Dk)
            closed = lft(gp, K)
            achieved = hinf_norm_pencil(closed).value if spectral_radius(closed.A) < 1 else np.inf
            tried.append((sol.gamma, achieved))
            if achieved <= sol.gamma * (1 + 1e-8):
                certificates = dict(sol.certificates)
                if gamma is None:
                    certificates["backoff"] = sol.gamma / sol.gamma_lmi - 1.0 if sol.gamma_lmi > 0 else 0.0
                    if certificates["backoff"] > LMI_BACKOFF_PROMISE:
                        certificates["backoff_reason"] = (
                            f"no controller rebuilt within {LMI_BACKOFF_PROMISE:.0e} of the SDP optimum verified on "
                            f"its closed loop (levels and closed-loop norms tried: {tried[:-1]}); this one is "
                            f"{certificates['backoff']:.1e} above it")
                return SynthesisResult(K, closed, sol.gamma, "lmi", certificates, sol.solver,
                                       gamma_opt=_lmi_optimum(sol.gamma_lmi, achieved) if gamma is None else None)
    except InfeasibleError as exc:
        if gamma is None:
            raise
        best = next(hinf_output_feedback(design, None, solver=solver)).gamma_lmi
        if gamma >= best:
            # measured on the jet-engine plant (28 states): infeasible at 1e-4 above the LMI optimum
            raise SolverError(f"the synthesis LMIs at γ = {gamma:.10g} were reported infeasible, but the LMI "
                              f"minimisation reaches γ = {best:.10g} below it: the SDP solver is inaccurate this "
                              f"close to the optimum (relative margin {gamma / best - 1:.1e}); ask for a larger γ "
                              "or use method='riccati'") from exc
        raise InfeasibleError(f"γ = {gamma:.10g} is below the optimum (the synthesis LMIs are infeasible); the "
                              f"smallest achievable γ is about {best:.8g}", gamma=gamma, status=exc.status) from exc
    hint = ""
    if gamma is None and tried == []:
        hint = (" (if the optimal γ is near 0 - a 1-block problem with invertible D12 and D21 - the LMI "
                "certificates grow without bound)")
    raise SolverError("the LMI route could not rebuild a controller that achieves its γ "
                      f"(levels and closed-loop norms tried: {tried}){hint}; the plant is too ill-conditioned for the "
                      "SDP solver at this accuracy: use method='riccati'")


def _lmi_optimum(gamma_sdp, achieved):
    """The LMI route's estimate of the optimal γ: the SDP optimum, or the closed-loop norm its verified
    controller achieves where that is lower.

    Both are upper bounds on the optimum (a controller achieves the one; LMIs feasible at γ promise a
    controller below γ), so the smaller is the better estimate.  An SDP stops above a level its own
    controller achieves when the solve ranked first is not the one the controller came from (measured: an
    IMC plant with a weight pole at z = 0.999, SDP 2.4e-4 and the achieved norm 1.7e-5 above the
    Riccati optimum).
    """
    return min(float(gamma_sdp), float(achieved))


def route_crosscheck(primary, other, tol, atol=0.0) -> CrossCheck:
    """Compare the routes' optimum estimates; ``atol`` covers problems whose optimal γ is 0.

    At a prescribed γ neither route estimates an optimum: the check is that both deliver a
    controller at that level (the other route raises ``InfeasibleError`` otherwise), and the
    report says so instead of comparing γ with itself.
    """
    lmi, cf = (primary, other) if primary.method == "lmi" else (other, primary)
    return compare_routes(lmi, cf, tol=tol, atol=atol, prescribed=lmi.gamma_opt is None and cf.gamma_opt is None)


def _finish(primary, run_other, method, check, tol, strict, verify_tol=None, atol=0.0):
    crosscheck = None
    if (check is True and method == "lmi") or check == "full":
        crosscheck = route_crosscheck(primary, run_other(), tol, atol)
    return enforce(primary, verify(primary, tol=verify_tol, crosscheck=crosscheck), strict)


def hinf_syn(P, nmeas: int | None = None, ncon: int | None = None, method: str = "lmi", gamma: float | None = None, *, check=True,
             strict: bool = True, rtol: float = 1e-6, max_iter: int = 200, progress: bool | None = None,
             solver: str | None = None) -> SynthesisResult:
    """Discrete-time H∞ output-feedback synthesis (thesis §2.4.4, eqs. 2.74–2.91).

    Parameters
    ----------
    P : system or GeneralizedPlant
        Discrete generalized plant ``[w; u] → [z; y]``.
    nmeas, ncon : int, optional
        Number of measurements (last outputs) and controls (last inputs); taken from ``P``
        when it is a :class:`~lmirobust.GeneralizedPlant` (given and different, they re-split
        it, with a warning).
    method : {"lmi", "riccati"}
        ``"lmi"``: projection LMIs (Gahinet & Apkarian) minimised by clarabel,
        controller rebuilt from the LMI solution (Parrott completion); ``"riccati"``:
        central controller from the X- and Z-Riccati equations, γ by bisection with
        regula-falsi steps on the coupling margin 1 − ρ(X∞Y∞)/γ² where it binds.
    gamma : float, optional
        ``None``: the (near-)optimal controller; a number: the controller at that
        level (``InfeasibleError`` below the optimum, with the optimum in the message).
    check : {True, False, "full"}
        ``True`` (default): with ``method="lmi"`` the Riccati route is solved too and the optimal γ of
        the two must agree to :data:`lmirobust.verify.SYNTHESIS_TOL`; ``"full"``: the second route for
        ``method="riccati"`` as well; ``False``: no second route.  The closed-loop checks run always
        (:mod:`lmirobust.synthesis`).
    strict : bool
        A failed verification raises ``VerificationError`` (``False``: warns).
    rtol : float
        Relative tolerance of the Riccati γ-iteration.
    max_iter : int
        Bound on the levels the γ-iteration tries.
    progress : bool or None
        tqdm progress bar for the Riccati γ-iteration; ``None`` (default) shows it only
        when run interactively (a terminal or a notebook); its total is the number of
        levels still needed once a bracket is found.
    solver : str, optional
        cvxpy solver for the LMI route (default clarabel).

    Returns
    -------
    SynthesisResult
        ``controller`` (``u = K y``), ``closed_loop`` (``w → z``), ``gamma`` (the
        verified bound), ``gamma_opt`` (the route's optimum estimate),
        ``certificates`` (``X``, ``Z``, ``Y`` or ``R``, ``S``, ``X_cl``; for the optimal LMI
        design also ``backoff`` = ``gamma/gamma_opt − 1``, at most 1e-4 unless
        ``backoff_reason`` says why no controller that close verified),
        ``history`` (γ-iteration), ``verification``.  ``rtol`` must lie in (0, 1).

    Raises
    ------
    AssumptionError
        (A, B2) not stabilisable, (C2, A) not detectable, D12/D21 rank
        deficient, a unit-circle zero (A4/A5).
    InfeasibleError
        ``gamma`` below the optimum.
    VerificationError
        An independent check failed.

    Examples
    --------
    >>> import control, numpy as np, lmirobust as lr
    >>> P = control.ss([[0.5]], [[1.0, 1.0]], [[1.0], [1.0]], [[0.0, 1.0], [1.0, 0.0]], 1.0)
    >>> res = lr.hinf_syn(P, 1, 1, method="riccati")
    >>> bool(res.verification.passed)
    True
    """
    gp = generalized_plant(P, nmeas, ncon, "hinf_syn")
    gamma = _check_options(method, check, gamma)
    rtol, max_iter = _check_iteration(rtol, max_iter)
    check_hinf_plant(gp)
    transform = preconditioning(gp)
    scaled = transform.apply(gp)
    run = {"riccati": lambda: _in_original(_hinf_riccati(scaled, gamma, rtol, max_iter, progress, gp.gamma_scale()),
                                           gp, transform),
           "lmi": lambda: _hinf_syn_lmi(gp, gamma, solver)}
    primary = run[method]()
    other = "riccati" if method == "lmi" else "lmi"
    return _finish(primary, run[other], method, check, SYNTHESIS_TOL, strict, atol=1e-6 * gp.gamma_scale())




def _hinf_syn_lmi(gp, gamma, solver, refine=False):
    """The LMI route of :func:`hinf_syn` on a checked plant, unverified; ``refine``: see :func:`hinf_output_feedback`.

    The control and measurement channels are normalised in the plant's own state units, and if every SDP
    fails there, in the balanced ones (:func:`lmirobust._coordinates.preconditioning`, ``channels``).
    """
    try:
        transform = preconditioning(gp)
        return _in_original(_in_lmi_coordinates(_hinf_lmi, transform.apply(gp), gamma, solver, refine), gp, transform)
    except SolverError:
        transform = preconditioning(gp, channels="balanced")
    return _in_original(_in_lmi_coordinates(_hinf_lmi, transform.apply(gp), gamma, solver, refine), gp, transform)


# --- H2 output feedback -----------------------------------------------------------------------------------

def _h2_riccati(gp):
    try:
        ctrl = h2_controller(_without_d22(gp))
    except ValueError as exc:
        raise InfeasibleError(f"no H2-optimal controller: {exc}", status="riccati") from exc
    K = _controller(gp, ctrl.Ak, ctrl.Bk, ctrl.Ck, ctrl.Dk)
    closed = lft(gp, K)
    cost = h2_norm_gramian(closed).value
    return SynthesisResult(K, closed, cost * (1 + 1e-12), "riccati", ctrl.certificates, norm="h2", gamma_opt=cost)


def _h2_lmi(gp, solver):
    Ak, Bk, Ck, Dk, cost, certificates, info = h2_output_feedback(_without_d22(gp), solver=solver)
    K = _controller(gp, Ak, Bk, Ck, Dk)
    return SynthesisResult(K, lft(gp, K), cost, "lmi", certificates, info, norm="h2", gamma_opt=cost)


def h2_syn(P, nmeas: int | None = None, ncon: int | None = None, method: str = "lmi", *, check=True, strict: bool = True,
           solver: str | None = None) -> SynthesisResult:
    """Discrete-time H2-optimal output feedback (thesis §2.3, 2.19–2.34).

    ``gamma`` of the result is the closed-loop H2 norm (``sqrt`` of the LQG cost
    for unit-intensity white ``w``); the discrete-time optimum has a feedthrough
    ``D_K`` (the controller uses the current measurement).

    Parameters
    ----------
    P, nmeas, ncon, method, check, strict, solver
        As in :func:`hinf_syn`; the routes must agree to 1e-6.

    Returns
    -------
    SynthesisResult
        With ``norm="h2"``; certificates ``X``, ``Y`` (Riccati) or ``X``, ``Y``,
        ``W`` (LMI).
    """
    gp = generalized_plant(P, nmeas, ncon, "h2_syn")
    _check_options(method, check, None)
    check_hinf_plant(gp)
    transform = preconditioning(gp)
    scaled = transform.apply(gp)
    run = {"riccati": lambda: _in_original(_h2_riccati(scaled), gp, transform),
           "lmi": lambda: _in_original(_in_lmi_coordinates(_h2_lmi, scaled, solver), gp, transform)}
    primary = run[method]()
    other = "riccati" if method == "lmi" else "lmi"
    # The LMI minimises trace W = ‖T_zw‖₂² to the solver's absolute accuracy (~1e-9 for unit data), so an
    # optimum at 0 (square invertible D12 and D21) comes out as ‖·‖₂ ≈ 3e-5: an absolute floor of
    # 1e-4·gamma_scale on the norm (measured 5.4e-5 against the Riccati 3e-8 on such a plant).
    return _finish(primary, run[other], method, check, H2_TOL, strict, verify_tol=1e-6, atol=1e-4 * gp.gamma_scale())




def lqg(G, Q, R, W, V, method: str = "lmi", *, check=True, strict: bool = True, solver: str | None = None):
    """Discrete LQG controller: ``x⁺ = Ax + Bu + w``, ``y = Cx + Du + v``, cost ``E[xᵀQx + uᵀRu]``.

    Solved as the H2 problem (2.19) with ``z = [Q^{1/2}x; R^{1/2}u]`` and
    ``[w; v] = [W^{1/2}; V^{1/2}]·(unit white noise)``; the controller is the
    Kalman predictor/filter with the LQR gain (and the discrete-time
    feedthrough from the current measurement).

    Parameters
    ----------
    G : system
        Discrete plant with ``n`` states, ``m`` inputs, ``p`` outputs.
    Q : (n, n) positive semidefinite
    R : (m, m) positive definite
    W : (n, n) positive semidefinite (process noise covariance)
    V : (p, p) positive definite (measurement noise covariance)
    method, check, strict, solver
        As in :func:`h2_syn`.

    Returns
    -------
    SynthesisResult
        ``controller`` with ``u = K y`` (the LQR gain appears with its sign:
        ``u = −K_lqr x̂``), ``gamma`` = sqrt of the optimal cost; certificates
        add ``K_lqr`` and ``L_kalman`` (predictor gain).
    """
    Gs = checks.discrete_system(G, "G")
    n, m, p = Gs.nstates, Gs.ninputs, Gs.noutputs
    Q = _psd(Q, "Q", n)
    R = _psd(R, "R", m, definite=True)
    W = _psd(W, "W", n)
    Vn = _psd(V, "V", p, definite=True)
    root = _psd_root
    B1 = np.hstack([root(W), np.zeros((n, p))])
    D21 = np.hstack([np.zeros((p, n)), root(Vn)])
    C1 = np.vstack([root(Q), np.zeros((m, n))])
    D12 = np.vstack([np.zeros((n, m)), root(R)])
    gp = GeneralizedPlant.from_blocks(Gs.A, B1, Gs.B, C1, Gs.C, np.zeros((n + m, n + p)), D12, D21, Gs.D, Gs.dt)
    res = h2_syn(gp, p, m, method=method, check=check, strict=strict, solver=solver)
    A, B, C = (np.asarray(M, float) for M in (Gs.A, Gs.B, Gs.C))
    from .riccati.h2 import kalman_gains, lqr_gain
    F, _, _ = lqr_gain(A, B, Q, R)
    L, _, _ = kalman_gains(A, C, W, Vn)
    extra = {"K_lqr": None if F is None else -F, "L_kalman": L}
    return dataclasses.replace(res, certificates={**res.certificates, **extra})



def _psd(M, name, size, definite=False):
    M = checks.real_matrix(M, name, shape=(size, size))
    if np.linalg.norm(M - M.T) > 1e-10 * max(1.0, np.linalg.norm(M)):
        raise AssumptionError(f"{name} must be symmetric")
    low = np.min(np.linalg.eigvalsh((M + M.T) / 2))
    if low < -1e-12 * max(1.0, np.linalg.norm(M)) or (definite and low <= 0):
        raise AssumptionError(f"{name} must be positive {'definite' if definite else 'semidefinite'} "
                                f"(smallest eigenvalue {low:.3e})")
    return (M + M.T) / 2


def _psd_root(M):
    w, U = np.linalg.eigh(M)
    return (U * np.sqrt(np.clip(w, 0.0, None))) @ U.T


# --- H∞ state feedback -------------------------------------------------------------------------------------

def _sf_blocks(P, ncon):
    ss = checks.discrete_system(P, "P")
    if isinstance(ncon, bool) or not isinstance(ncon, (int, np.integer)) or not 1 <= ncon < ss.ninputs:
        raise DimensionError(f"ncon={ncon!r} is out of range for P, which has {ss.ninputs} inputs: it must be "
                               f"between 1 and {ss.ninputs - 1}, so that at least one input is a disturbance w")
    nw = ss.ninputs - ncon
    A, B, C, D = (np.asarray(M, float) for M in (ss.A, ss.B, ss.C, ss.D))
    return ss, A, B[:, :nw], B[:, nw:], C, D[:, :nw], D[:, nw:]


def _sf_result(ss, A, B1, B2, C1, D11, D12, K, gamma, method, certificates, info=None, gamma_opt=None, history=()):
    n = A.shape[0]
    controller = control.StateSpace(np.zeros((0, 0)), np.zeros((0, n)), np.zeros((K.shape[0], 0)), K, ss.dt)
    closed = control.StateSpace(A + B2 @ K, B1, C1 + D12 @ K, D11, ss.dt)
    return SynthesisResult(controller, closed, gamma, method, certificates, info, gamma_opt=gamma_opt,
                           history=history)


def hinf_state_feedback(P, ncon: int, method: str = "lmi", gamma: float | None = None, *, check=True,
                        strict: bool = True, rtol: float = 1e-6, max_iter: int = 200, solver: str | None = None):
    """Static H∞ state feedback ``u = K x`` (thesis §3.2.1, 3.11–3.20).

    Parameters
    ----------
    P : system
        Discrete plant ``[w; u] → z`` whose state is measured; the last ``ncon``
        inputs are controls.
    ncon : int
    method, gamma, check, strict, rtol, max_iter, solver
        As in :func:`hinf_syn`.

    Returns
    -------
    SynthesisResult
        ``controller`` is the static gain ``K`` (a StateSpace with no states and
        ``D = K``, input ``x``); ``closed_loop = (A + B2K, B1, C1 + D12K, D11)``;
        the Riccati route also returns the full-information law (3.20) in
        ``certificates["K_full_information"]``.
    """
    ss, A, B1, B2, C1, D11, D12 = _sf_blocks(P, ncon)
    gamma = _check_options(method, check, gamma)
    rtol, max_iter = _check_iteration(rtol, max_iter)
    check_stabilizable(A, B2)
    check_rank(D12, "column", "D12", "some control direction is free of cost: add a control weight to z")
    check_unit_circle_rank(A, B2, C1, D12, "column", "[A − zI, B2; C1, D12]",
                           "a zero on the unit circle from u to z (assumption A4): the optimal γ is not attained")

    def riccati():
        def level_ok(g):
            sf = state_feedback(A, B1, B2, C1, D11, D12, g)
            if not sf.ok:
                return None, sf.reason
            closed = control.StateSpace(A + B2 @ sf.K, B1, C1 + D12 @ sf.K, D11, ss.dt)
            value = hinf_norm_pencil(closed).value
            if spectral_radius(closed.A) >= 1 or not value <= g * (1 + 1e-8):
                return None, f"the closed-loop norm {value:.10g} exceeds γ"
            return sf, None
        if gamma is not None:
            sf, reason = level_ok(gamma)
            if sf is None:
                raise InfeasibleError(f"γ = {gamma:.10g} is below the state-feedback optimum ({reason})",
                                      gamma=gamma, status=reason)
            return _sf_result(ss, A, B1, B2, C1, D11, D12, sf.K, gamma, "riccati", sf.certificates)
        lower = float(np.linalg.norm(D11, 2))
        it = gamma_iteration(level_ok, lower, rtol=rtol, max_iter=max_iter, label="state-feedback γ-iteration")
        return _sf_result(ss, A, B1, B2, C1, D11, D12, it.controller.K, it.gamma, "riccati",
                          it.controller.certificates, gamma_opt=it.gamma, history=it.history)

    def lmi():
        K, g, certificates, info = hinf_state_feedback_lmi(A, B1, B2, C1, D11, D12, gamma, solver=solver)
        return _sf_result(ss, A, B1, B2, C1, D11, D12, K, g, "lmi", certificates, info,
                          gamma_opt=g if gamma is None else None)

    run = {"riccati": riccati, "lmi": lmi}
    primary = run[method]()
    other = "riccati" if method == "lmi" else "lmi"
    return _finish(primary, run[other], method, check, SYNTHESIS_TOL, strict)




def h2_state_feedback(P, ncon: int, method: str = "lmi", *, check=True, strict: bool = True,
                      solver: str | None = None) -> SynthesisResult:
    """Optimal H2 static state feedback ``u = K x`` (the LQ regulator of thesis 2.24 in H2 form).

    Parameters
    ----------
    P : system
        Discrete plant ``[w; u] → z`` whose state is measured; the last ``ncon`` inputs are controls.
    ncon, method, check, strict, solver
        As in :func:`hinf_state_feedback`; the routes must agree to 1e-6.

    Returns
    -------
    SynthesisResult
        ``norm="h2"``; ``gamma`` = the closed-loop H2 norm; the Riccati route's ``K``
        is the LQR gain for ``Q = C1ᵀC1``, ``R = D12ᵀD12``, ``S = C1ᵀD12``.
    """
    from .riccati.h2 import lqr_gain

    ss, A, B1, B2, C1, D11, D12 = _sf_blocks(P, ncon)
    _check_options(method, check, None)
    check_stabilizable(A, B2)
    check_rank(D12, "column", "D12", "some control direction is free of cost: add a control weight to z")

    def finish(K, method_name, certificates, info=None):
        result = _sf_result(ss, A, B1, B2, C1, D11, D12, K, 0.0, method_name, certificates, info)
        cost = h2_norm_gramian(result.closed_loop).value
        return dataclasses.replace(result, gamma=cost * (1 + 1e-12), gamma_opt=cost, norm="h2")

    def riccati():
        F, X, residual = lqr_gain(A, B2, C1.T @ C1, D12.T @ D12, C1.T @ D12)
        if F is None:
            raise InfeasibleError(f"the LQ Riccati equation has no stabilizing solution ({residual})")
        return finish(F, "riccati", {"X": X, "residuals": {"X": residual}})

    def lmi():
        K, cost, certificates, info = h2_state_feedback_lmi(A, B1, B2, C1, D11, D12, solver=solver)
        result = finish(K, "lmi", certificates, info)
        return dataclasses.replace(result, gamma=max(cost, result.gamma_opt), gamma_opt=cost)

    run = {"riccati": riccati, "lmi": lmi}
    primary = run[method]()
    other = "riccati" if method == "lmi" else "lmi"
    return _finish(primary, run[other], method, check, H2_TOL, strict, verify_tol=1e-6)



"""Independent checks of results, and the LMI-versus-closed-form cross-check.

:func:`verify` never trusts the route that produced a result:

* a norm is recomputed by the *other* route (pencil ↔ LMI, Gramian ↔ LMI) and
  its certificate is checked by ``eigvalsh`` (BRL matrix ≺ 0 and ``P ≻ 0`` for
  the LMI; Lyapunov residual and ``W_o ⪰ 0`` for the Gramian);
* a synthesis result is checked on its closed loop: spectral radius < 1, the
  closed-loop H∞ (or H2) norm recomputed by the pencil (or Gramian) routine and
  ``≤ γ·(1 + tol)``, certificate matrices positive (semi)definite, Riccati
  residuals small.

:func:`crosscheck` runs any public function by both routes and compares γ.

The route registry
------------------
:data:`ROUTES` is the one table of which public function is solved by which two routes (the
``method=`` values of each), what quantity the two must agree on and to what tolerance; a function
with one route has an entry that says how it is verified instead.  :func:`crosscheck` reads it, and
every :class:`~lmirobust.results.CrossCheck` of the library is built by :func:`compare_routes`.
Adding a two-route problem is then: its LMI back-end in :mod:`lmirobust.lmi`, its closed form in
:mod:`lmirobust.riccati`, the front door that takes ``method=`` (and compares the two with
:func:`compare_routes` when asked to check), and one :class:`Routes` entry here.
"""

from __future__ import annotations

import dataclasses
import numbers
import warnings
from dataclasses import dataclass

import numpy as np

from .exceptions import InvalidOptionError, VerificationError, VerificationWarning
from .lmi.norms import brl_matrix, h2_norm_lmi, hinf_norm_lmi
from .results import CrossCheck, NormResult, SynthesisResult, VerificationReport
from .riccati.norms import h2_norm_gramian, hinf_norm_pencil
from .systems import spectral_radius

__all__ = ["verify", "crosscheck", "compare_routes", "Routes", "ROUTES", "relative_gap", "NORM_TOL", "SYNTHESIS_TOL",
           "MU_TOL", "enforce", "with_crosscheck"]

#: Relative agreement required between the two routes for a norm.
NORM_TOL = 1e-6
#: Relative agreement required between the two routes for a synthesis γ.
SYNTHESIS_TOL = 1e-4
#: Relative agreement required between the two routes for a μ upper bound.
MU_TOL = 1e-4
#: Names of certificate matrices that must be positive semidefinite.
PSD_CERTIFICATES = ("P", "X", "Y", "Wo", "W", "Q", "R", "S", "X_cl")


def relative_gap(a: float, b: float) -> float:
    """``|a − b| / max(|a|, |b|)``; 0 when both are equal (including both infinite)."""
    if a == b:
        return 0.0
    if not (np.isfinite(a) and np.isfinite(b)):
        return np.inf
    scale = max(abs(a), abs(b))
    return abs(a - b) / scale if scale > 0 else 0.0


def _compared_value(result) -> float:
    """The number two routes are compared on: a float as it is, ``gamma_opt`` when a result has one, else
    ``gamma``, else ``value`` (norms, μ bounds)."""
    if isinstance(result, numbers.Real):
        return float(result)
    opt = getattr(result, "gamma_opt", None)
    if opt is not None:
        return float(opt)
    gamma = getattr(result, "gamma", None)
    return float(result.value if gamma is None else gamma)


def compare_routes(lmi, closed_form, *, tol: float, quantity: str = "optimal γ", route: str = "Riccati",
                   atol: float = 0.0, prescribed: bool = False, value: str = "") -> CrossCheck:
    """The cross-check of two routes' results: their compared values, relative gap and agreement.

    Parameters
    ----------
    lmi, closed_form : result or float
        What each route returned (a float for a closed form that is a number, such as γ_o).
    tol : float
        Relative agreement required.
    quantity : str
        What is compared, for messages (``"optimal γ"``, ``"H∞ norm"``, ``"μ upper bound"``, ...).
    route : str
        Name of the second route in messages.
    atol : float
        Absolute agreement floor, for problems whose optimum is 0.
    prescribed : bool
        The level was prescribed (no optimum to compare): the check is that both routes delivered a
        result at that level; ``rel_gap`` is 0.
    value : str
        The attribute to compare (default: :func:`_compared_value`'s choice).

    Returns
    -------
    CrossCheck
    """
    if prescribed:
        return CrossCheck(lmi=lmi, closed_form=closed_form, gamma_lmi=lmi.gamma, gamma_closed_form=closed_form.gamma,
                          rel_gap=0.0, agree=True, tol=tol, quantity="feasibility at the given γ",
                          closed_form_route=route)
    read = (lambda r: float(getattr(r, value))) if value else _compared_value
    ga, gb = read(lmi), read(closed_form)
    gap = relative_gap(ga, gb)
    return CrossCheck(lmi=lmi, closed_form=closed_form, gamma_lmi=ga, gamma_closed_form=gb, rel_gap=gap,
                      agree=bool(gap <= tol or abs(ga - gb) <= atol), tol=tol, quantity=quantity,
                      closed_form_route=route, atol=atol)


def _min_eig(certificates: dict) -> float | None:
    eigs = [np.min(np.linalg.eigvalsh((M + M.T) / 2)) / max(1.0, np.linalg.norm(M, 2))
            for key, M in certificates.items()
            if key in PSD_CERTIFICATES and isinstance(M, np.ndarray) and M.size and M.ndim == 2]
    return float(min(eigs)) if eigs else None


def _norm_certificate(result: NormResult) -> tuple[float | None, float | None, list[str]]:
    """``(min_eig, residual, messages)`` for the certificate of a norm result."""
    sys, cert = result.system, result.certificate
    if result.method == "lmi" and "realization" in cert and cert["P"].size:
        A, B, C, D = cert["realization"]
        P, bound = cert["P"], result.value - cert["truncation_bound"]
        if result.norm == "hinf":
            lmi = brl_matrix(A, B, C, D, P, bound)
            what = "bounded-real LMI"
        else:
            lmi = A @ P @ A.T + B @ B.T - P
            what = "Gramian bound APAᵀ + BBᵀ − P"
        worst = float(np.max(np.linalg.eigvalsh((lmi + lmi.T) / 2)) / max(1.0, np.linalg.norm(lmi, 2)))
        return _min_eig(cert), max(worst, 0.0), [f"{what}: max eigenvalue (relative) {worst:.2e}"]
    if result.method == "gramian" and "Wo" in cert and cert["Wo"].size:
        A, C = np.asarray(sys.A, float), np.asarray(sys.C, float)
        Wo = cert["Wo"]
        res = A.T @ Wo @ A - Wo + C.T @ C
        rel = float(np.linalg.norm(res) / max(np.linalg.norm(C.T @ C), np.finfo(float).tiny))
        return _min_eig(cert), rel, [f"Lyapunov residual (relative) {rel:.2e}"]
    return _min_eig(cert), None, []


def _other_route(result: NormResult) -> NormResult:
    if result.norm == "hinf":
        return hinf_norm_pencil(result.system) if result.method == "lmi" else hinf_norm_lmi(result.system)
    return h2_norm_gramian(result.system) if result.method == "lmi" else h2_norm_lmi(result.system)


_NORM_NAMES = {"hinf": "H∞ norm", "h2": "H2 norm", "ncf": "optimal γ_o (3.55)"}


def _verify_norm(result: NormResult, tol: float) -> VerificationReport:
    sys = result.system
    rho = spectral_radius(sys.A)
    other = _other_route(result)
    gap = relative_gap(result.value, other.value)
    min_eig, residual, messages = _norm_certificate(result)
    lmi, cf = (result, other) if result.method == "lmi" else (other, result)
    check = compare_routes(lmi, cf, tol=tol, quantity=_NORM_NAMES.get(result.norm, result.norm), route=cf.method)
    ok_cert = (min_eig is None or min_eig > -1e-9) and (residual is None or residual < 1e-6)
    failures = []
    if gap > tol:
        failures.append(f"the {other.method} route gives {other.value:.12g}, relative gap {gap:.2e} > {tol:.0e}")
    if not ok_cert:
        failures.append(f"certificate check failed (min eig {min_eig}, residual {residual})")
    if (rho < 1) != np.isfinite(result.value):
        failures.append(f"value {result.value} contradicts spectral radius {rho:.6g}")
    return VerificationReport(passed=not failures, stable=rho < 1, spectral_radius=rho, claimed=result.value,
                              achieved=other.value, certificate_min_eig=min_eig, residual=residual,
                              messages=tuple(failures + messages), crosscheck=check)


def _verify_synthesis(result: SynthesisResult, tol: float, crosscheck: CrossCheck | None) -> VerificationReport:
    closed = result.closed_loop
    rho = spectral_radius(closed.A)
    failures, notes = [], []
    if rho >= 1:
        failures.append(f"closed loop not stable: spectral radius {rho:.6g} >= 1")
        achieved = np.inf
    else:
        norm = hinf_norm_pencil(closed) if result.norm == "hinf" else h2_norm_gramian(closed)
        achieved = norm.value
        if achieved > result.gamma * (1 + tol):
            failures.append(f"closed-loop {result.norm} norm {achieved:.12g} exceeds γ = {result.gamma:.12g}")
        else:
            notes.append(f"closed-loop {result.norm} norm {achieved:.12g} <= γ = {result.gamma:.12g}")
    min_eig = _min_eig(result.certificates)
    if min_eig is not None and min_eig < -1e-8:
        failures.append(f"a certificate matrix is not positive semidefinite (min relative eigenvalue {min_eig:.2e})")
    residuals = result.certificates.get("residuals", {})
    residual = float(max(residuals.values())) if residuals else None
    if residual is not None:
        # Near the optimal γ the Z-Riccati equation is ill-conditioned; the controller is judged on its
        # closed loop above, the residual only has to show that the equation was really solved.
        if residual > 1e-2:
            failures.append(f"Riccati residual {residual:.2e}: the equation was not solved")
        notes.append(f"largest relative Riccati residual {residual:.2e}")
    if crosscheck is not None and not crosscheck.agree:
        failures.append(_DISAGREE + crosscheck.summary())
    return VerificationReport(passed=not failures, stable=rho < 1, spectral_radius=rho, claimed=result.gamma,
                              achieved=achieved, certificate_min_eig=min_eig, residual=residual,
                              messages=tuple(failures + notes), crosscheck=crosscheck)


_DISAGREE = "the two routes disagree: "


def with_crosscheck(report: VerificationReport, crosscheck: CrossCheck) -> VerificationReport:
    """``report`` with a second route's cross-check added, its disagreement failing it, the closed loop not recomputed.

    Parameters
    ----------
    report : VerificationReport
        The independent checks already made.
    crosscheck : CrossCheck
        The comparison to add.

    Returns
    -------
    VerificationReport
    """
    failure = () if crosscheck.agree else (_DISAGREE + crosscheck.summary(),)
    return dataclasses.replace(report, crosscheck=crosscheck, passed=report.passed and crosscheck.agree,
                               messages=failure + tuple(report.messages))


def verify(result, *, tol: float | None = None, crosscheck: CrossCheck | None = None) -> VerificationReport:
    """Check a result independently of the route that produced it.

    Parameters
    ----------
    result : NormResult or SynthesisResult
    tol : float, optional
        Relative tolerance: agreement of the two routes for a norm (default
        :data:`NORM_TOL`), closed-loop norm ``≤ γ(1 + tol)`` for a synthesis
        (default 1e-6).
    crosscheck : CrossCheck, optional
        For a synthesis result: the second route's outcome, included in the
        report (its disagreement fails the report).

    Returns
    -------
    VerificationReport
        ``passed`` and the figures behind it; nothing is raised here (see
        :func:`enforce`).
    """
    if isinstance(result, NormResult):
        return _verify_norm(result, NORM_TOL if tol is None else tol)
    if isinstance(result, SynthesisResult):
        return _verify_synthesis(result, 1e-6 if tol is None else tol, crosscheck)
    raise InvalidOptionError(f"verify takes a NormResult or a SynthesisResult, got {type(result).__name__}")


def enforce(result, report: VerificationReport, strict: bool = True):
    """Attach ``report`` to ``result``; raise ``VerificationError`` (or warn if not ``strict``) on failure."""
    if not report.passed:
        text = "independent verification failed:\n" + report.summary()
        if strict:
            raise VerificationError(text, report=report)
        warnings.warn(text, VerificationWarning, stacklevel=3)
    if dataclasses.is_dataclass(result) and hasattr(result, "verification"):
        return dataclasses.replace(result, verification=report)
    return result


@dataclass(frozen=True)
class Routes:
    """One entry of the route registry: how a public function is solved twice, or verified once.

    Attributes
    ----------
    lmi, closed_form : str or None
        The ``method=`` values of the two routes (``None`` for a function with one route).
    route : str
        Name of the closed-form route in messages (``"Riccati"``, ``"pencil"``, ``"fast"``, ...).
    quantity : str
        What the two routes must agree on.
    tol : float
        Their relative agreement.
    verified_by : str
        For a function with one route: how its result is checked instead.
    options : tuple of (name, value)
        Keyword arguments both routes are called with (``check=False`` where the function would
        otherwise run both routes itself).
    value : str
        The attribute of the results that is compared (default: ``gamma_opt``, else ``gamma``, else
        ``value``).
    """

    lmi: str | None = "lmi"
    closed_form: str | None = "riccati"
    route: str = "Riccati"
    quantity: str = "optimal γ"
    tol: float = SYNTHESIS_TOL
    verified_by: str = ""
    options: tuple = ()
    value: str = ""

    @property
    def two_routes(self) -> bool:
        """Whether :func:`crosscheck` can run this function by two routes."""
        return self.lmi is not None and self.closed_form is not None


def _one_route(how: str) -> Routes:
    return Routes(lmi=None, closed_form=None, route="", quantity="", tol=0.0, verified_by=how)


_SYNTHESIS = Routes()
#: The route registry: public function name → :class:`Routes` (module docstring).
ROUTES = {
    "hinf_norm": Routes("lmi", "pencil", "pencil", "H∞ norm", NORM_TOL),
    "h2_norm": Routes("lmi", "gramian", "gramian", "H2 norm", NORM_TOL),
    "ncf_gamma_opt": Routes("lmi", "riccati", "riccati", "optimal γ_o (3.55)", NORM_TOL),
    "mu_upper_bound": Routes("lmi", "fast", "fast (Osborne + BFGS)", "μ upper bound", MU_TOL,
                             options=(("check", False),)),
    **dict.fromkeys(("hinf_syn", "h2_syn", "hinf_state_feedback", "h2_state_feedback", "lqg", "mixsyn", "ncfsyn",
                     "lsdp_2dof", "imc_syn", "imc_ncfsyn", "imc_2dof", "lq_imf", "control_diagnostic_syn",
                     "h2_control_diagnostic", "musyn"), _SYNTHESIS),
    "mu_sweep": Routes("lmi", "fast", "fast (Osborne + BFGS)", "peak μ upper bound", MU_TOL,
                       options=(("check", False),), value="peak_upper"),
    "mu_lower_bound": _one_route("a lower bound is its own certificate: the returned Δ* has σ̄(Δ*) = 1/value and "
                                 "MuResult.residual = σ_min(I − MΔ*) ≈ 0 (det(I − MΔ*) = 0); compare it with "
                                 "mu_upper_bound, which has two routes"),
    "hankel_singular_values": _one_route("a closed form (Hammarling Cholesky factors); tested against SLICOT AB09AD "
                                         "and for invariance under state transformations"),
    "balred": _one_route("the result's ``error`` is the achieved H∞ error recomputed by the pencil and checked "
                         "against the a-priori bound 2·Σ tail σ (ReductionResult.error_bound)"),
    "ncf_reduce": _one_route("the factor error is recomputed by the pencil and checked against the a-priori bound "
                             "(ReductionResult.error, .error_bound)"),
    "ncf": _one_route("CoprimeFactors.normalization_error() checks NN~ + MM~ = I; the Riccati solutions are "
                      "cross-checked through ncf_gamma_opt"),
    "ncf_margin": _one_route("b(G, K) = 1/‖lft(ncf_plant(G), K)‖∞ by the pencil; for a second route run "
                             "crosscheck(lr.hinf_norm, lft(ncf_plant(G), K)) on that loop"),
    "delay_factorization": _one_route("an exact construction from the cofactors of G and their relative degrees (no "
                                      "numerical solve to check); tested on the thesis's example (8.2–8.4)"),
    "robust_stability": _one_route("certified by one D-G upper bound of mixed μ per frequency arc (the arcs "
                                   "cover the whole circle) and the worst parameters verified by a pole on the "
                                   "circle or a stability crossing"),
    "sampled_stability_margin": _one_route("certified by a cover of the parameter box with cells, each passing a "
                                           "small-gain test on the exact ZOH loop at its centre against a bound of "
                                           "the sampled plant's variation over the cell; the destabilising "
                                           "parameters verified by a crossing of the spectral radius"),
    "worst_case_gain": _one_route("bracketed by a mixed-μ upper bound and a verified worst parameter point"),
    "imc_fir_syn": _one_route("a convex FIR bound on the rational optimum, verified on its closed loop"),
    "diskmargin": Routes("lmi", "pencil", "pencil", "disk margin", NORM_TOL, value="alpha"),
    "h2hinfsyn": _one_route("LMI only (no closed form exists): the SDP's point is re-checked LMI by LMI "
                            "(LmiProblem.certify), each channel's norm is recomputed on the closed loop by the "
                            "pencil and the Gramian and must not exceed its certified bound, the poles are checked "
                            "against the region, and the objective is bracketed below by the Riccati optimum of "
                            "each channel alone (MultiObjectiveResult.bracket)"),
    "polytopic_state_feedback": _one_route("LMI only: the SDP's point is re-checked LMI by LMI, every plant's "
                                           "closed loop (and 32 random points of their convex hull) is recomputed "
                                           "by the pencil or the Gramian and must not exceed the certified level, "
                                           "and the level is bracketed below by each plant's own Riccati optimum"),
    "gapmetric": _one_route("the ν-gap is the pencil's peak of the chordal distance, bracketed by its value at the "
                            "peak frequency, with the winding number of det G2~G1 counted from generalized "
                            "eigenvalues (not a grid); the gap is bracketed by two H∞ model-matching syntheses "
                            "(the level their Q reaches on the closed loop, the highest level proved infeasible)"),
    "robustness_report": _one_route("a report of other functions' certified numbers: every closed-loop norm by both "
                                    "routes (crosscheck), disk margins, b(G, K), ν-gaps with the closed loop of each "
                                    "model checked, the box margin certified as robust_stability's"),
    "worst_case_step": _one_route("the value returned is attained by the response returned (at least every "
                                  "corner's); a finite search does not certify that nothing inside is worse"),
}


def routes_of(fn) -> Routes:
    """The registry entry of ``fn`` (a public lmirobust function, or its name).

    Raises
    ------
    InvalidOptionError
        ``fn`` is not in the registry.
    """
    name = fn if isinstance(fn, str) else getattr(fn, "__name__", repr(fn))
    if name not in ROUTES:
        raise InvalidOptionError(f"{name} is not in lmirobust's route registry (lmirobust.verify.ROUTES): it is "
                                 "not a problem solved twice; registered: " + ", ".join(sorted(ROUTES)))
    return ROUTES[name]


def crosscheck(fn, *args, rtol: float | None = None, **kwargs) -> CrossCheck:
    """Run ``fn`` by the LMI route and by the closed-form route and compare their γ.

    The two routes are those :data:`ROUTES` names for ``fn``: ``fn(*args, method="lmi", **kwargs)``
    against ``fn(*args, method="riccati", **kwargs)`` for syntheses, ``"pencil"`` for
    :func:`hinf_norm`, ``"gramian"`` for :func:`h2_norm`, ``"fast"`` for :func:`mu_upper_bound`.  For
    syntheses the routes' optimum estimates ``gamma_opt`` are compared (each controller's verified
    ``gamma`` may sit a small back-off above it).

    Parameters
    ----------
    fn : callable
        A public lmirobust function with two routes.
    *args, **kwargs
        Passed to ``fn`` by both routes.
    rtol : float, optional
        Agreement tolerance (default: the registry's, :data:`NORM_TOL` for norms,
        :data:`SYNTHESIS_TOL` for syntheses).

    Returns
    -------
    CrossCheck
        Both results, ``rel_gap`` and ``agree``.

    Raises
    ------
    InvalidOptionError
        ``fn`` has one route (the message says how it is verified instead) or is not registered.

    Examples
    --------
    >>> import control, lmirobust as lr
    >>> cc = lr.crosscheck(lr.hinf_norm, control.tf([0.5], [1, -0.5], 0.1))
    >>> cc.agree
    True
    """
    entry = routes_of(fn)
    if not entry.two_routes:
        raise InvalidOptionError(f"{fn.__name__} has one route, so there is nothing to cross-check: "
                                 f"{entry.verified_by}")
    kwargs = {**dict(entry.options), **kwargs}
    a = fn(*args, method=entry.lmi, **kwargs)
    b = fn(*args, method=entry.closed_form, **kwargs)
    prescribed = (isinstance(a, SynthesisResult) and getattr(a, "gamma_opt", None) is None
                  and getattr(b, "gamma_opt", None) is None)
    return compare_routes(a, b, tol=entry.tol if rtol is None else rtol, quantity=entry.quantity, route=entry.route,
                          prescribed=prescribed, value=entry.value)

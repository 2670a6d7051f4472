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
"""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np

from .exceptions import InvalidOptionError, VerificationError, VerificationWarning
from .lmi.analysis import brl_matrix, h2_norm_lmi, hinf_norm_lmi
from .results import CrossCheck, NormResult, SynthesisResult, VerificationReport
from .riccati.norms import h2_norm_gramian, hinf_norm_pencil
from .systems import spectral_radius

__all__ = ["verify", "crosscheck", "relative_gap", "NORM_TOL", "SYNTHESIS_TOL", "enforce", "with_crosscheck"]

#: Relative agreement required between the two routes for a norm.
NORM_TOL = 1e-6
#: Relative agreement required between the two routes for a synthesis γ.
SYNTHESIS_TOL = 1e-4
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
_ROUTE_NAMES = {"riccati": "Riccati", "pencil": "pencil", "gramian": "Gramian", "fast": "fast"}


def _verify_norm(result: NormResult, tol: float) -> VerificationReport:
    sys = result.system
    rho = spectral_radius(sys.A)
    other = _other_route(result)
    gap = relative_gap(result.value, other.value)
    min_eig, residual, messages = _norm_certificate(result)
    lmi, cf = (result, other) if result.method == "lmi" else (other, result)
    check = CrossCheck(lmi=lmi, closed_form=cf, gamma_lmi=lmi.value, gamma_closed_form=cf.value, rel_gap=gap,
                       agree=gap <= tol, tol=tol, quantity=_NORM_NAMES.get(result.norm, result.norm), closed_form_route=cf.method)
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


def _optimum(result) -> float:
    """The γ two routes are compared on: ``gamma_opt`` when the result has one, else ``gamma``."""
    opt = getattr(result, "gamma_opt", None)
    return float(result.gamma if opt is None else opt)


def crosscheck(fn, *args, rtol: float | None = None, **kwargs) -> CrossCheck:
    """Run ``fn`` by the LMI route and by the closed-form route and compare their γ.

    ``fn(*args, method="lmi", **kwargs)`` is compared with
    ``fn(*args, method=fn.closed_form_method, **kwargs)`` (``"riccati"`` for
    synthesis functions, ``"pencil"`` for :func:`hinf_norm`, ``"gramian"`` for
    :func:`h2_norm`).  For syntheses the routes' optimum estimates
    ``gamma_opt`` are compared (each controller's verified ``gamma`` may sit a
    small back-off above it).

    Parameters
    ----------
    fn : callable
        A public lmirobust function with a ``method`` argument.
    *args, **kwargs
        Passed to ``fn`` by both routes.
    rtol : float, optional
        Agreement tolerance (default :data:`NORM_TOL` for norms,
        :data:`SYNTHESIS_TOL` otherwise).

    Returns
    -------
    CrossCheck
        Both results, ``rel_gap`` and ``agree``.

    Examples
    --------
    >>> import control, lmirobust as lr
    >>> cc = lr.crosscheck(lr.hinf_norm, control.tf([0.5], [1, -0.5], 0.1))
    >>> cc.agree
    True
    """
    closed_form = getattr(fn, "closed_form_method", "riccati")
    a = fn(*args, method="lmi", **kwargs)
    b = fn(*args, method=closed_form, **kwargs)
    ga, gb = _optimum(a), _optimum(b)
    if rtol is None:
        rtol = NORM_TOL if isinstance(a, NormResult) else SYNTHESIS_TOL
    gap = relative_gap(ga, gb)
    if isinstance(a, NormResult):
        return CrossCheck(lmi=a, closed_form=b, gamma_lmi=ga, gamma_closed_form=gb, rel_gap=gap, agree=gap <= rtol,
                          tol=rtol, quantity=_NORM_NAMES.get(a.norm, a.norm), closed_form_route=closed_form)
    quantity = "optimal γ"
    if getattr(a, "gamma_opt", None) is None and getattr(b, "gamma_opt", None) is None:
        quantity = "feasibility at the given γ"
    return CrossCheck(lmi=a, closed_form=b, gamma_lmi=ga, gamma_closed_form=gb, rel_gap=gap, agree=gap <= rtol,
                      tol=rtol, quantity=quantity, closed_form_route=_ROUTE_NAMES.get(closed_form, closed_form))

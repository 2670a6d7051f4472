"""Normalized-coprime-factor robust stabilization: the optimal margin by two routes, and b(G, K).

See :mod:`lmirobust.ncf` for the factorizations and the derivations.
"""

from __future__ import annotations

import control
import numpy as np

from . import _validation as checks
from .exceptions import SolverError
from .ncf import ncf_gamma_closed_form, ncf_plant
from .results import NormResult
from .riccati.norms import hinf_norm_pencil
from .systems import lft, spectral_radius

__all__ = ["ncf_gamma_opt", "ncf_margin", "margin_on_plant"]


def ncf_gamma_opt(G, method: str = "lmi", *, solver: str | None = None) -> NormResult:
    """Optimal NCF robust-stability level ``γ_o`` of a discrete plant (thesis 3.55).

    Parameters
    ----------
    G : system
        Discrete plant (stable or not).
    method : {"lmi", "riccati"}
        ``"riccati"``: the closed form ``√(1 + λmax(PQ))`` from the discrete
        Riccati solutions (3.28–3.29), checked against ``(1 − ‖[N M]‖_H²)^{-1/2}``;
        ``"lmi"``: the 4-block H∞ problem ``min_K ‖[K; I](I − GK)⁻¹M⁻¹‖∞`` solved
        by the H∞ synthesis LMIs (the optimal controller is in the certificate).
    solver : str, optional
        cvxpy solver for the LMI route.

    Returns
    -------
    NormResult
        ``value = γ_o`` (``gamma`` alias), ``norm="ncf"``; the largest achievable
        margin is ``1/γ_o``.

    Examples
    --------
    >>> import control, lmirobust as lr
    >>> G = control.tf([1], [1, -1.5], 0.1)
    >>> cc = lr.crosscheck(lr.ncf_gamma_opt, G, rtol=1e-5)
    >>> cc.agree
    True
    """
    checks.choice(method, "method", ("lmi", "riccati"))
    if method == "riccati":
        gamma, certificate = ncf_gamma_closed_form(G)
        return NormResult(gamma, None, "riccati", certificate, "ncf", checks.discrete_system(G, "G"))
    return _ncf_gamma_lmi(checks.discrete_system(G, "G"), solver)


def _ncf_gamma_lmi(ss, solver):
    """γ_o by the H∞ synthesis LMIs on the 4-block plant of the state-scaled ``G``, compared with the closed form.

    ``γ_o`` does not depend on the state coordinates, but the SDP does: with
    ``B = [[1e3], [1e3]]``, ``C = [[1e-3, .5e-3]]`` clarabel stopped at 4.03 for an optimum of
    2.2276 (measured).  The states of a badly scaled realization (a state scaled by 16 or more) are
    first scaled by powers of 2 (:func:`lmirobust._frequency.system_balance`).  The SDP's optimum is then compared
    with the closed form (3.55): a level more than 1e-4 (relative) above it is the
    solver's failure, raised as ``SolverError`` rather than returned.
    """
    from ._frequency import balanced_matrices
    from .synthesis import hinf_syn

    A, B, C, D, t = balanced_matrices(ss.A, ss.B, ss.C, ss.D)
    # Scalings of every state within a factor 16 of 1 are left alone: they do not help the SDP and move its optimum by ~1e-5.
    scaled = control.ss(A, B, C, D, ss.dt) if t.size and max(np.max(t), 1 / np.min(t)) >= 16 else ss
    plant = ncf_plant(scaled)
    result = hinf_syn(plant, plant.ny, plant.nu, method="lmi", check=False, solver=solver)
    closed_form, _ = ncf_gamma_closed_form(ss)
    if result.gamma_opt > closed_form * (1 + 1e-4):
        raise SolverError(f"the LMI route's γ_o = {result.gamma_opt:.10g} is above the closed form's "
                          f"{closed_form:.10g} (3.55) by more than 1e-4: the SDP did not reach its optimum; use "
                          "ncf_gamma_opt(G, method='riccati')")
    return NormResult(result.gamma_opt, None, "lmi", {"controller": result.controller, "synthesis": result,
                                                      "closed_form": closed_form}, "ncf", ss, result.solver)


ncf_gamma_opt.closed_form_method = "riccati"


def ncf_margin(G, K) -> float:
    """Stability margin ``b(G, K) = 1/‖[K; I](I − GK)⁻¹M⁻¹‖∞`` of the positive-feedback loop ``u = K y``.

    Returns 0 when ``K`` does not stabilize ``G`` (the margin is then zero by definition).
    """
    return margin_on_plant(ncf_plant(G), K)


def margin_on_plant(plant, K) -> float:
    """``b(G, K)`` from the NCF plant of ``G`` already built (:func:`lmirobust.ncf.ncf_plant`)."""
    closed = lft(plant, K)
    if spectral_radius(closed.A) >= 1.0:
        return 0.0
    value = hinf_norm_pencil(closed).value
    return float(1.0 / value) if np.isfinite(value) and value > 0 else 0.0

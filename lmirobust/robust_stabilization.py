"""Normalized-coprime-factor robust stabilization: the optimal margin by two routes, and b(G, K).

See :mod:`lmirobust.ncf` for the factorizations and the derivations.
"""

from __future__ import annotations

import numpy as np

from . import _validation as checks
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
    from .synthesis import hinf_syn

    plant = ncf_plant(G)
    result = hinf_syn(plant, plant.ny, plant.nu, method="lmi", check=False, solver=solver)
    return NormResult(result.gamma_opt, None, "lmi", {"controller": result.controller, "synthesis": result},
                      "ncf", checks.discrete_system(G, "G"), result.solver)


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

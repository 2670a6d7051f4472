"""Normalized-coprime-factor robust stabilization: the optimal margin by two routes, and b(G, K).

See :mod:`lmirobust.ncf` for the factorizations and the derivations.
"""

from __future__ import annotations

import warnings

import control
import numpy as np

from . import _validation as checks
from .exceptions import DimensionError, InvalidOptionError, LmiRobustWarning, SolverError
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
    from ._assumptions import check_hinf_plant
    from .synthesis import _hinf_syn_lmi

    A, B, C, D, t = balanced_matrices(ss.A, ss.B, ss.C, ss.D)
    # Scalings of every state within a factor 16 of 1 are left alone: they do not help the SDP and move its optimum by ~1e-5.
    scaled = control.ss(A, B, C, D, ss.dt) if t.size and max(np.max(t), 1 / np.min(t)) >= 16 else ss
    plant = ncf_plant(scaled)
    check_hinf_plant(plant)
    result = _hinf_syn_lmi(plant, None, solver, refine=True)     # γ_o itself is asked for: refined
    closed_form, _ = ncf_gamma_closed_form(ss)
    if result.gamma_opt > closed_form * (1 + 1e-4):
        raise SolverError(f"the LMI route's γ_o = {result.gamma_opt:.10g} is above the closed form's "
                          f"{closed_form:.10g} (3.55) by more than 1e-4: the SDP did not reach its optimum; use "
                          "ncf_gamma_opt(G, method='riccati')")
    return NormResult(result.gamma_opt, None, "lmi", {"controller": result.controller, "synthesis": result,
                                                      "closed_form": closed_form}, "ncf", ss, result.solver)




def ncf_margin(G, K, sign: int = -1) -> float:
    """Normalized-coprime-factor stability margin ``b(G, K)`` of the feedback loop ``u = sign·K y``.

    One route, verified independently: b(G, K) = 1/‖lft(ncf_plant(G), K)‖∞ by the pencil; for a second
    route run crosscheck(lr.hinf_norm, lft(ncf_plant(G), K)) on that loop.

    ``b(G, K) = 1/‖[K_+; I](I − G K_+)⁻¹M⁻¹‖∞`` with ``K_+ = sign·K`` the controller of the
    equivalent positive-feedback loop and ``G = M⁻¹N`` the normalized left coprime factors
    (thesis 3.45–3.47).  ``b`` does not depend on which way the loop is written once the sign is
    folded into ``K``; MATLAB's ``ncfmargin(P, C, sign)`` has the same argument and default.

    Parameters
    ----------
    G : system
        Discrete plant, ``p × m``.
    K : system
        Controller, ``m × p``, same sample time.
    sign : {-1, +1}
        ``-1`` (default, as MATLAB): negative feedback ``u = −K y``, the loop of
        :func:`lmirobust.mixsyn`'s controller; ``+1``: positive feedback ``u = K y``, the
        thesis's loop-shaping and IMC convention (:func:`lmirobust.ncfsyn`, ``lsdp_2dof``).

    Returns
    -------
    float
        ``b(G, K)`` in ``[0, 1]``; ``0.0`` when the loop is unstable (the margin is then zero
        by definition).

    Warns
    -----
    LmiRobustWarning
        The loop is unstable with the given ``sign`` but stable with the other one (the usual
        slip between the two conventions); the warning gives the margin with the other sign.

    Raises
    ------
    DimensionError, TimebaseError, InputTypeError
        ``K`` is not ``m × p``, has another sample time, or is not a system.

    Examples
    --------
    >>> import control, lmirobust as lr
    >>> G = control.tf([1.0], [1.0, -0.5], 1.0)
    >>> round(lr.ncf_margin(G, control.tf([0.3], [1], 1.0)), 4)        # u = −0.3 y
    0.6376
    >>> round(lr.ncf_margin(G, control.tf([-0.3], [1], 1.0), sign=+1), 4)
    0.6376
    """
    ss = checks.discrete_system(G, "G")
    if isinstance(sign, bool) or sign not in (-1, 1):
        raise InvalidOptionError(f"sign={sign!r} must be -1 (negative feedback u = −K y) or +1 (positive, u = K y)")
    Kss = checks.discrete_system(K, "K")
    if Kss.ninputs != ss.noutputs or Kss.noutputs != ss.ninputs:
        raise DimensionError(f"K is {Kss.noutputs}x{Kss.ninputs} but G is {ss.noutputs}x{ss.ninputs}: K must be "
                             f"{ss.ninputs}x{ss.noutputs} (it maps G's outputs to its inputs)")
    checks.same_timebase(("G", ss), ("K", Kss))
    plant = ncf_plant(ss)
    margin = margin_on_plant(plant, sign * Kss)
    if margin == 0.0:
        other = margin_on_plant(plant, -sign * Kss)
        if other > 0.0:
            names = {-1: "negative feedback u = −K y", 1: "positive feedback u = K y"}
            warnings.warn(f"K does not stabilize G with sign={sign:+d} ({names[sign]}), so b(G, K) = 0; with "
                          f"sign={-sign:+d} ({names[-sign]}) the loop is stable and b = {other:.6g}. Controllers "
                          "of ncfsyn, lsdp_2dof and the IMC designs are for sign=+1", LmiRobustWarning, stacklevel=2)
    return margin


def margin_on_plant(plant, K) -> float:
    """``b(G, K)`` from the NCF plant of ``G`` already built (:func:`lmirobust.ncf.ncf_plant`)."""
    closed = lft(plant, K)
    if spectral_radius(closed.A) >= 1.0:
        return 0.0
    value = hinf_norm_pencil(closed).value
    return float(1.0 / value) if np.isfinite(value) and value > 0 else 0.0

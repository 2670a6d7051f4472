"""Public analysis functions: discrete H∞ and H2 norms by either route."""

from __future__ import annotations

from . import _validation as V
from .lmi.norms import h2_norm_lmi, hinf_norm_lmi
from .results import NormResult
from .riccati.norms import h2_norm_gramian, hinf_norm_pencil

__all__ = ["hinf_norm", "h2_norm"]


def hinf_norm(sys, method: str = "pencil", tol: float = 1e-9, *, solver: str | None = None) -> NormResult:
    """H∞ norm of a discrete-time system.

    Parameters
    ----------
    sys : StateSpace, TransferFunction or (A, B, C, D, dt)
        Discrete-time system (``dt > 0`` or ``dt=True``).
    method : {"pencil", "lmi"}
        ``"pencil"``: symplectic-pencil iteration (closed-form route, fast, with
        the peak frequency); ``"lmi"``: minimise γ in the bounded-real LMI
        (returns the certificate ``P``).
    tol : float
        Relative accuracy of the pencil iteration.
    solver : str, optional
        cvxpy solver for ``method="lmi"``.

    Returns
    -------
    NormResult
        ``value`` (``inf`` if the system is not stable), ``frequency`` (rad/s,
        pencil only; for ``dt=True`` the sample time is taken as 1, so it is in rad/sample,
        in ``[0, π]``), ``method``, ``certificate``.

    Raises
    ------
    TimebaseError
        Continuous-time or ``dt=None`` system.
    DimensionError, AssumptionError, InputTypeError
        Malformed system.

    References
    ----------
    Thesis §2.2 (H∞ norm); Bruinsma & Steinbuch (1990); SLICOT AB13DD.

    Examples
    --------
    >>> import control, lmirobust as lr
    >>> G = control.tf([0.5], [1, -0.5], 0.1)      # 0.5/(z - 0.5): peak 1 at z = 1
    >>> round(lr.hinf_norm(G).value, 9)
    1.0
    """
    V.choice(method, "method", ("pencil", "lmi"))
    tol = V.tolerance(tol, "tol")
    if method == "lmi":
        return hinf_norm_lmi(sys, solver=solver)
    return hinf_norm_pencil(sys, tol=tol)




def h2_norm(sys, method: str = "gramian", *, solver: str | None = None) -> NormResult:
    """H2 norm of a discrete-time system, ``sqrt(Σ_k ‖G_k‖_F²)`` including ``G_0 = D``.

    Parameters
    ----------
    sys : system
        Discrete-time system.
    method : {"gramian", "lmi"}
        ``"gramian"``: discrete Lyapunov equation (closed form); ``"lmi"``:
        Gramian-bound LMIs.
    solver : str, optional
        cvxpy solver for ``method="lmi"``.

    Returns
    -------
    NormResult
        ``value`` (``inf`` if not stable), ``frequency=None``.

    Examples
    --------
    >>> import control, lmirobust as lr
    >>> G = control.tf([1], [1, -0.5], True)       # impulse response 0, 1, 0.5, 0.25, ...
    >>> round(lr.h2_norm(G).value ** 2, 12)        # 1/(1 - 0.25)
    1.333333333333
    """
    V.choice(method, "method", ("gramian", "lmi"))
    if method == "lmi":
        return h2_norm_lmi(sys, solver=solver)
    return h2_norm_gramian(sys)



r"""All stabilizing 4-DOF controllers (Theorem 9.4.1) in the implementable form of Fig. 9.8.

With a stabilizing state feedback ``F`` (``A + BF`` Schur) and an observer gain ``L``
(``A + LC`` Schur) of the plant ``G = (A, B, C, D)``, the observer

.. math::
    \hat x_{k+1} = A\hat x_k + B u_{ck} - Lε_k,\qquad ε_k = y_k - C\hat x_k - D u_{ck},\qquad
    u_{ck} = F\hat x_k + v_k,

and any stable ``Q = [[Q11, Q12], [Q21, Q22]]`` with ``[η; v] = Q [w_c; ε]`` give every internally
stabilizing 4-DOF controller ``K = F_l(J, Q)`` (the Youla parameterization of ``P̄22 = diag(0, G)``,
9.16–9.22, written on the state-space coprime factors).  The unstable dynamics stay in the observer
loop and ``Q`` is any stable system, which is the point of Fig. 9.8.  The residual sees the failures
through the left coprime factors of ``G`` for this ``L``, ``Ñ = (A + LC, B + LD, C, D)`` and
``M̃ = (A + LC, L, C, I)``:

.. math::
    T_{ηn_a} = Q_{12}\tilde N,\qquad T_{ηn_s} = Q_{12}\tilde M,

whatever ``F``, ``Q11``, ``Q21``, ``Q22``: the limits of §9.4.2 (unstable poles of ``G`` are zeros of
``M̃``, non-minimum-phase zeros of ``G`` are zeros of ``Ñ``) — see
:func:`~lmirobust.design.control_diagnostics.diagnostic_limits`.
"""

from __future__ import annotations

import control
import numpy as np

from ... import _validation as checks
from ...exceptions import AssumptionError, DimensionError
from ...ncf import ncf
from ...systems import spectral_radius

__all__ = ["youla_4dof", "left_factors"]


def left_factors(G, L) -> tuple[control.StateSpace, control.StateSpace]:
    """``(Ñ, M̃)`` with ``G = M̃⁻¹Ñ`` for the observer gain ``L`` (module docstring)."""
    A, B, C, D = (np.asarray(M, dtype=float) for M in (G.A, G.B, G.C, G.D))
    p = C.shape[0]
    N = control.StateSpace(A + L @ C, B + L @ D, C, D, G.dt)
    M = control.StateSpace(A + L @ C, L, C, np.eye(p), G.dt)
    return N, M


def youla_4dof(G, ncommands: int, ndiagnostics: int, F=None, L=None):
    """The parameter system ``J`` with ``K = F_l(J, Q)`` for every stable ``Q`` (Theorem 9.4.1).

    Parameters
    ----------
    G : system
        Discrete plant ``p × m`` (stable or not).
    ncommands, ndiagnostics : int
        Sizes of ``w_c`` and ``η``.
    F, L : array, optional
        State-feedback (``m × n``) and observer (``n × p``) gains with ``A + BF`` and ``A + LC``
        Schur; default: the LQ gains of the normalized coprime factorizations (3.28–3.29).

    Returns
    -------
    J : StateSpace
        Inputs ``[w_c; y; η_Q; v]``, outputs ``[η; u_c; w_c; ε]``; ``lmirobust.lft(J, Q, q + p,
        r + m)`` is the 4-DOF controller for ``Q`` (inputs ``[w_c; ε]``, outputs ``[η_Q; v]``).
    N, M : StateSpace
        The left factors ``Ñ``, ``M̃`` of the residual (``T_ηn_a = Q12 Ñ``, ``T_ηn_s = Q12 M̃``).

    Raises
    ------
    AssumptionError
        ``F`` or ``L`` not stabilizing, or ``G`` not stabilizable/detectable.
    """
    Gs = checks.discrete_system(G, "G")
    A, B, C, D = (np.asarray(M, dtype=float) for M in (Gs.A, Gs.B, Gs.C, Gs.D))
    n, m, p = A.shape[0], B.shape[1], C.shape[0]
    q, r = checks.count(ncommands, "ncommands"), checks.count(ndiagnostics, "ndiagnostics")
    if F is None or L is None:                   # the gains of the normalized coprime factorizations
        factors = ncf(Gs)
        F = factors.extras["F"] if F is None else F
        L = factors.H if L is None else L
    F = checks.real_matrix(F, "F", shape=(m, n))
    L = checks.real_matrix(L, "L", shape=(n, p))
    for name, M in (("A + BF", A + B @ F), ("A + LC", A + L @ C)):
        if n and spectral_radius(M) >= 1:
            raise AssumptionError(f"{name} is not Schur (spectral radius {spectral_radius(M):.6g}): F and L must "
                                  "stabilize the plant")
    Z = np.zeros
    AJ = A + B @ F + L @ C + L @ D @ F
    BJ = np.hstack([Z((n, q)), -L, Z((n, r)), B + L @ D])
    CJ = np.vstack([Z((r, n)), F, Z((q, n)), -(C + D @ F)])
    DJ = np.block([[Z((r, q)), Z((r, p)), np.eye(r), Z((r, m))],
                   [Z((m, q)), Z((m, p)), Z((m, r)), np.eye(m)],
                   [np.eye(q), Z((q, p)), Z((q, r)), Z((q, m))],
                   [Z((p, q)), np.eye(p), Z((p, r)), -D]])
    if DJ.shape != (r + m + q + p, q + p + r + m):
        raise DimensionError("internal: J has the wrong shape")
    J = control.StateSpace(AJ, BJ, CJ, DJ, Gs.dt)
    N, M = left_factors(Gs, L)
    return J, N, M

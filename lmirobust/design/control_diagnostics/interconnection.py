r"""The 4-DOF controller and its interconnection (thesis §9.2–9.4, eqs. 9.1–9.18).

Failure models (9.1–9.4)
------------------------
An actuator failure is an additive signal at the plant input, a sensor failure one at the
measurement::

    u_k = u_ck + n_ak   (9.1),      y_k = y_pk + n_sk   (9.2),

with ``n_a = f_a + ν_a`` and ``n_s = f_s + ν_s`` (9.3–9.4): failures ``f`` and noise ``ν``.  A
channel that freezes at zero is ``n_{a,i} = −u_{c,i}``; a bias is a step (abrupt failure) or a
ramp (slowly drifting failure) — :func:`failure_signal` makes both.

Signals (Table 9.1) and the roles of the four blocks (Table 9.2)
----------------------------------------------------------------
``w_c`` commands, ``y`` measurements (controller inputs); ``η`` the diagnostic output and ``u_c``
the actuator commands (controller outputs); ``y_p`` the utilised plant output; ``d`` output
disturbances.  The 4-DOF controller ``[η; u_c] = K [w_c; y]`` with ``K = [[K11, K12], [K21, K22]]``:

* ``K22`` (feedback): robust stability, disturbance and noise rejection, control effort, and both
  control and diagnostic sensitivities;
* ``K21`` (prefilter): command following;
* ``K12`` (measurement → diagnosis): diagnostics in the absence of control;
* ``K11`` (command → diagnosis): the control/diagnostic interaction.

The loop is the thesis's positive-feedback loop ``u_c = K21 w_c + K22 y``.  With
``S_o = (I − G K22)⁻¹`` the nominal maps of Fig. 9.5 (9.5) are

.. math::
    y_p = S_o G K_{21} w_c + S_o d + S_o G n_a + (S_o − I) n_s, \qquad
    η = (K_{11} + K_{12} S_o G K_{21}) w_c + K_{12} S_o (d + n_s) + K_{12} S_o G n_a,

``u_c = (I − K22 G)⁻¹ [K21 w_c + K22 (d + n_s + G n_a)]``: Remarks 9.3.1–9.3.2 (``T_{ηn_s} = T_{ηd}``
and ``T_{ηn_a} = T_{ηn_s} G``) follow.

Generalized regulator form (9.6–9.10)
-------------------------------------
Any standard plant ``P: [w; u] → [e; y]`` becomes the 4-DOF plant ``P̄: [w; w_c; η̂; u] → [e; η; w_c; y]``
with

.. math::
    P̄_{11} = \begin{bmatrix}P_{11} & 0\\ 0 & 0\end{bmatrix},\;
    P̄_{12} = \begin{bmatrix}0 & P_{12}\\ I & 0\end{bmatrix},\;
    P̄_{21} = \begin{bmatrix}0 & I\\ P_{21} & 0\end{bmatrix},\;
    P̄_{22} = \begin{bmatrix}0 & 0\\ 0 & P_{22}\end{bmatrix},

so that ``F_l(P̄, K)`` maps ``[w; w_c] → [e; η]``: the 4-DOF design is a standard H∞/H2 problem
(:func:`four_dof_plant`).  It is well posed iff ``I − K22 P22`` is invertible at ``z = ∞``
(Remark 9.4.1: the other blocks of ``I − K P̄22`` are triangular) — :func:`check_well_posed`.
"""

from __future__ import annotations

import control
import numpy as np

from ... import _validation as checks
from ...exceptions import AssumptionError, DimensionError, InvalidOptionError
from ...systems import GeneralizedPlant, lft, spectral_radius

__all__ = ["failure_plant", "four_dof_plant", "check_well_posed", "nominal_maps", "failure_signal",
           "FOUR_DOF_INPUTS", "FOUR_DOF_OUTPUTS"]

#: Exogenous inputs and outputs of :func:`nominal_maps`'s closed loop, in order (the map names use them).
FOUR_DOF_INPUTS = ("wc", "d", "na", "ns")
FOUR_DOF_OUTPUTS = ("yp", "u", "eta")


def _arrays(ss):
    return (np.asarray(M, dtype=float) for M in (ss.A, ss.B, ss.C, ss.D))


def failure_plant(G) -> GeneralizedPlant:
    """The plant of Fig. 9.2/9.5 with its failure inputs (9.1–9.2), as a standard plant.

    Inputs ``[d; n_a; n_s; u_c]``, outputs ``[y_p; u; y]`` with ``u = u_c + n_a``,
    ``y_p = G u + d`` and ``y = y_p + n_s``; the last ``p`` outputs are measured, the last ``m``
    inputs are controls.

    Parameters
    ----------
    G : system
        Discrete plant, ``p × m``.

    Returns
    -------
    GeneralizedPlant
    """
    Gs = checks.discrete_system(G, "G")
    A, B, C, D = _arrays(Gs)
    p, m, n = C.shape[0], B.shape[1], A.shape[0]
    Ip, Im, Z = np.eye(p), np.eye(m), np.zeros
    Bp = np.hstack([Z((n, p)), B, Z((n, p)), B])
    Cp = np.vstack([C, Z((m, n)), C])
    Dp = np.block([[Ip, D, Z((p, p)), D], [Z((m, p)), Im, Z((m, p)), Im], [Ip, D, Ip, D]])
    return GeneralizedPlant(control.StateSpace(A, Bp, Cp, Dp, Gs.dt), p, m)


def four_dof_plant(P, ncommands: int, ndiagnostics: int) -> GeneralizedPlant:
    """The generalized regulator form of the 4-DOF problem (9.7–9.10).

    Parameters
    ----------
    P : GeneralizedPlant
        Standard plant ``[w; u] → [e; y]``.
    ncommands : int
        Size of the command ``w_c``.
    ndiagnostics : int
        Size of the diagnostic output ``η``.

    Returns
    -------
    GeneralizedPlant
        ``[w; w_c; η̂; u] → [e; η; w_c; y]``, measurements ``[w_c; y]``, controls ``[η̂; u]``;
        ``lft(P̄, K)`` with ``K = [[K11, K12], [K21, K22]]`` (inputs ``[w_c; y]``, outputs
        ``[η; u]``) is the map ``[w; w_c] → [e; η]``.
    """
    if not isinstance(P, GeneralizedPlant):
        raise InvalidOptionError("four_dof_plant needs a GeneralizedPlant (it splits w, u, e and y)")
    q, r = checks.count(ncommands, "ncommands"), checks.count(ndiagnostics, "ndiagnostics")
    n, nw, nu, nz, ny = P.nx, P.nw, P.nu, P.nz, P.ny
    Z = np.zeros
    B = np.hstack([P.B1, Z((n, q)), Z((n, r)), P.B2])
    C = np.vstack([P.C1, Z((r, n)), Z((q, n)), P.C2])
    D = np.block([[P.D11, Z((nz, q)), Z((nz, r)), P.D12],
                  [Z((r, nw)), Z((r, q)), np.eye(r), Z((r, nu))],
                  [Z((q, nw)), np.eye(q), Z((q, r)), Z((q, nu))],
                  [P.D21, Z((ny, q)), Z((ny, r)), P.D22]])
    return GeneralizedPlant(control.StateSpace(P.A, B, C, D, P.dt), q + ny, r + nu)


def _blocks(K, ncommands, ndiagnostics):
    q, r = ncommands, ndiagnostics
    if K.ninputs <= q or K.noutputs <= r:
        raise DimensionError(f"a 4-DOF controller maps [w_c ({q}); y] to [η ({r}); u]: got "
                             f"{K.noutputs}x{K.ninputs}")
    return q, r


def check_well_posed(G, K, ncommands: int) -> None:
    """Remark 9.4.1: the 4-DOF loop is well posed iff ``I − K22(∞) G(∞)`` is invertible.

    Raises
    ------
    AssumptionError
        ``I − D_K22 D_G`` singular: the algebraic loop through the feedthroughs has no solution.
    """
    Gs, Ks = checks.discrete_system(G, "G"), checks.discrete_system(K, "K")
    p, m = Gs.noutputs, Gs.ninputs
    r = Ks.noutputs - m
    _blocks(Ks, ncommands, r)
    DK22 = np.asarray(Ks.D, dtype=float)[r:, ncommands:]
    if DK22.shape != (m, p):
        raise DimensionError(f"K22 must be {m}x{p} (u from y) for a {p}x{m} plant, got {DK22.shape}")
    M = np.eye(m) - DK22 @ np.asarray(Gs.D, dtype=float)
    if np.linalg.cond(M) > 1e12:
        raise AssumptionError("the 4-DOF loop is not well posed (Remark 9.4.1): I − K22(∞)·G(∞) is singular; "
                              "make K22 or the plant strictly proper")


def nominal_maps(G, K, ncommands: int) -> dict:
    """The nominal closed-loop maps (9.5) of the 4-DOF loop, by the LFT of (9.7–9.10).

    Parameters
    ----------
    G : system
        Discrete plant ``p × m``.
    K : system
        4-DOF controller, inputs ``[w_c; y]``, outputs ``[η; u_c]`` (positive feedback).
    ncommands : int
        Size of ``w_c``.

    Returns
    -------
    dict
        ``"system"``: ``[w_c; d; n_a; n_s] → [y_p; u; η]``; ``"T_yp_wc"``, ``"T_yp_d"``,
        ``"T_yp_na"``, ``"T_eta_wc"``, ``"T_eta_na"``, ``"T_eta_ns"``, ``"T_u_wc"`` and the others
        named ``T_<out>_<in>``; ``"spectral_radius"``, ``"stable"``.
    """
    Gs = checks.discrete_system(G, "G")
    Ks = checks.discrete_system(K, "K")
    p, m = Gs.noutputs, Gs.ninputs
    q = checks.count(ncommands, "ncommands")
    r = Ks.noutputs - m
    _blocks(Ks, q, r)
    check_well_posed(Gs, Ks, q)
    base = failure_plant(Gs)
    closed = lft(four_dof_plant(base, q, r), Ks)       # [d; n_a; n_s; w_c] → [y_p; u; η]
    order = np.r_[np.arange(2 * p + m, 2 * p + m + q), np.arange(0, 2 * p + m)]
    system = control.StateSpace(closed.A, closed.B[:, order], closed.C, closed.D[:, order], closed.dt)
    sizes_in = dict(zip(FOUR_DOF_INPUTS, (q, p, m, p)))
    sizes_out = dict(zip(FOUR_DOF_OUTPUTS, (p, m, r)))
    maps = {"system": system}
    col = 0
    for name_in, k in sizes_in.items():
        row = 0
        for name_out, j in sizes_out.items():
            maps[f"T_{name_out}_{name_in}"] = control.StateSpace(
                system.A, system.B[:, col:col + k], system.C[row:row + j], system.D[row:row + j, col:col + k],
                system.dt)
            row += j
        col += k
    rho = spectral_radius(system.A)
    maps.update(spectral_radius=rho, stable=rho < 1)
    return maps


def failure_signal(t, start: float, size, kind: str = "step", rate: float | None = None) -> np.ndarray:
    """An abrupt (step) or slowly drifting (ramp) bias failure (§9.2).

    Parameters
    ----------
    t : array
        Time points.
    start : float
        Onset time.
    size : float or array
        Step height (``kind="step"``) or the slope's direction and scale (``kind="ramp"``).
    kind : {"step", "ramp"}
    rate : float, optional
        Ramp slope per unit time (default 1).

    Returns
    -------
    ndarray
        ``(len(size), len(t))`` (or ``(len(t),)`` for a scalar size).
    """
    t = np.asarray(t, dtype=float)
    size = np.asarray(size, dtype=float)
    if kind == "step":
        shape = (t >= start).astype(float)
    elif kind == "ramp":
        shape = np.maximum(t - start, 0.0) * (1.0 if rate is None else float(rate))
    else:
        raise InvalidOptionError(f"kind must be 'step' or 'ramp', got {kind!r}")
    return np.multiply.outer(size, shape) if size.ndim else size * shape

r"""LMI route of discrete-time multi-objective output feedback: H∞ and H2 channels, pole regions.

The closed loop of the plant (``D22 = 0``; the front door shifts it back) and ``K = (A_K, B_K, C_K, D_K)``
is ``(A_cl, B_cl, C_cl, D_cl)``.  Each objective is a matrix inequality in a closed-loop Lyapunov
matrix ``P ≻ 0``:

* **H∞** on ``w → z∞``: ``‖T∞‖∞² < g`` iff (bounded-real lemma, the form scaled so that ``g`` enters
  linearly — Schur complements of the ``P`` block, then of the ``g I`` block, give
  ``P − A_clᵀPA_cl − … − C_clᵀC_cl/g ≻ 0``, the discrete BRL)

  .. math::
     \begin{bmatrix} P & PA_{cl} & PB_{cl} & 0\\ • & P & 0 & C_{∞}ᵀ\\ • & • & I & D_{∞}ᵀ\\
     0 & • & • & gI\end{bmatrix} ≻ 0;

* **H2** on ``w → z2``: ``‖T2‖₂² < trace W`` iff ``Q = P⁻¹ ≻ A_clQA_clᵀ + B_clB_clᵀ`` and
  ``W ≻ C_2QC_2ᵀ + D_2D_2ᵀ`` (controllability-Gramian bound; in discrete time the feedthrough counts), i.e.

  .. math::
     \begin{bmatrix} P & PA_{cl} & PB_{cl}\\ • & P & 0\\ • & • & I\end{bmatrix} ≻ 0,\qquad
     \begin{bmatrix} W & C_2 & D_2\\ • & P & 0\\ • & • & I\end{bmatrix} ≻ 0

  (Schur complements on the last two blocks, then the congruence ``diag(P⁻¹, P⁻¹, I)``).  This, and not
  the observability form of :mod:`lmirobust.lmi.h2`, is the form that shares ``P`` with the bounded-real
  LMI: in both, ``P⁻¹`` bounds a closed-loop Gramian driven by ``w`` at unit size (the ``I`` block of
  ``w``), so one ``P`` is the natural compromise.  In the observability form the H2 LMI fixes ``P`` at
  the scale of ``z2`` while the bounded-real one fixes ``BᵀPB ≺ I``: measured on random plants, the
  combination was infeasible where each alone solved;
* **region** ``D = {L + Mz + Mᵀz̄ ≺ 0}``: ``L ⊗ P + M ⊗ PA_cl + Mᵀ ⊗ A_clᵀP ≺ 0``
  (:mod:`lmirobust.regions`).

All with **one** ``P`` (Scherer, Gahinet & Chilali 1997): the change of variables of
:mod:`lmirobust.lmi.h2` (congruence with ``Π₁``; ``Π₁ᵀPΠ₁ = [[X, I], [I, Y]]``, ``Π₁ᵀPA_clΠ₁ = Π₂ᵀA_clΠ₁``
affine in ``X, Y, Â, B̂, Ĉ, D̂``) turns every one into an LMI in the same variables.  That is what makes the
problem convex, and what it costs: each objective alone would be certified by its own ``P``; forcing
one ``P`` on all makes the bounds conservative (they bound the achieved norms from above, but the
controller is not the optimum of the mixed problem; the front door brackets the gap).  With a single
objective and no region the LMI is exact (it is the H∞ or the H2 synthesis LMI).

The objective is ``a·g + b·trace W`` (MATLAB's ``h2hinfsyn`` weights ``[a, b]`` on ``‖T∞‖² + ‖T2‖²``),
with optional caps ``g ≤ hinf_max²``, ``trace W ≤ h2_max²``.
"""

from __future__ import annotations

from typing import NamedTuple

import cvxpy as cp
import numpy as np

from ._change_of_variables import blocks, output_blocks, rebuild
from ._core import sym
from .hinf import balancing_similarity
from .layer import LmiProblem, block, trace

__all__ = ["multiobjective_output_feedback", "region_lmi", "CENTRING_SLACK"]

#: The optimum is re-solved for the most interior point within this relative cost
#: (:meth:`lmirobust.lmi.LmiProblem.centre`): the optimum's own point fails the re-check by ~1e-8.
CENTRING_SLACK = 1e-6


def multiobjective_output_feedback(gp, hinf_rows, h2_rows, *, weights=(1.0, 1.0), hinf_max=None, h2_max=None,
                                   region=None, solver=None, margin: float = 1e-9):
    """Solve the common-Lyapunov multi-objective LMI (module docstring) on ``gp`` (``D22 = 0``).

    Parameters
    ----------
    gp : GeneralizedPlant
    hinf_rows, h2_rows : sequence of int
        Rows of ``z`` in the H∞ and in the H2 channel (either may be empty, not both).
    weights : (a, b)
    hinf_max, h2_max : float, optional
        Caps on the channels' norms.
    region : LmiRegion, optional
    solver : str, optional
    margin : float
        Strictness margin.

    Returns
    -------
    (Ak, Bk, Ck, Dk, bounds, certificates, problem)
        ``bounds = {"hinf": √g, "h2": √trace W}`` for the channels posed (the SDP's levels);
        ``certificates`` ``X, Y, M, N`` (and ``W``) in the coordinates ``x = T x̂`` of the second solve
        (``T``); ``problem`` the solved
        :class:`~lmirobust.lmi.layer.LmiProblem` (``certify()`` re-checks it).
    """
    first = _pose(gp, hinf_rows, h2_rows, (float(weights[0]), float(weights[1])), hinf_max, h2_max, region, margin)
    first.problem.solve(solver=solver)
    X, Y = (sym(v.value) for v in first.variables[:2])
    similarity = balancing_similarity(X, Y)
    if similarity is not None:
        gp = similarity.apply(gp)
        first = _pose(gp, hinf_rows, h2_rows, (float(weights[0]), float(weights[1])), hinf_max, h2_max, region,
                      margin)
        first.problem.solve(solver=solver)
    prob = first.problem.centre(CENTRING_SLACK, solver=solver)
    X, Y, Ah, Bh, Ch, Dh = (v.value for v in first.variables)
    Xv, Yv = sym(X), sym(Y)
    Ak, Bk, Ck, Dk, M, N = rebuild(gp, Xv, Yv, Ah, Bh, Ch, Dh, what="multi-objective LMI")
    bounds = {key: float(np.sqrt(max(float(expr.value), 0.0))) for key, expr in first.levels.items()}
    certificates = {"X": Xv, "Y": Yv, "M": M, "N": N,
                    "T": np.eye(gp.nx) if similarity is None else similarity.T}
    if first.W is not None:
        certificates["W"] = sym(first.W.value)
    return Ak, Bk, Ck, Dk, bounds, certificates, prob


class _Posed(NamedTuple):
    problem: LmiProblem
    variables: tuple
    levels: dict
    W: object


def _pose(gp, hinf_rows, h2_rows, weights, hinf_max, h2_max, region, margin) -> _Posed:
    """The LMI problem of the module docstring in ``gp``'s coordinates."""
    n, nu, ny, nw = gp.nx, gp.nu, gp.ny, gp.nw
    prob = LmiProblem("discrete multi-objective synthesis LMI", margin=margin)
    X, Y = prob.symmetric(n, "X"), prob.symmetric(n, "Y")
    Ah, Bh = prob.variable((n, n), "Ahat"), prob.variable((n, ny), "Bhat")
    Ch, Dh = prob.variable((nu, n), "Chat"), prob.variable((nu, ny), "Dhat")
    XI, PiA, PiB = blocks(gp, X, Y, Ah, Bh, Ch, Dh)
    prob.lmi(XI, ">", 0, name="P ≻ 0")
    objective, levels, W = 0, {}, None
    a, b = weights
    if len(hinf_rows):
        CPi, Dcl = output_blocks(gp, list(hinf_rows), X, Ch, Dh)
        g = levels["hinf"] = prob.scalar("g")
        prob.lmi(block([[XI, PiA, PiB, None], ["*", XI, None, CPi.T], ["*", "*", np.eye(nw), Dcl.T],
                        [None, "*", "*", g * np.eye(len(hinf_rows))]]), ">", 0, name="H∞ bounded real")
        objective = objective + a * g
        if hinf_max is not None:
            prob.add(g <= float(hinf_max) ** 2)
    if len(h2_rows):
        CPi, Dcl = output_blocks(gp, list(h2_rows), X, Ch, Dh)
        W = prob.symmetric(len(h2_rows), "W")
        prob.lmi(block([[XI, PiA, PiB], ["*", XI, None], ["*", "*", np.eye(nw)]]), ">", 0, name="H2 Gramian")
        prob.lmi(block([[W, CPi, Dcl], ["*", XI, None], ["*", "*", np.eye(nw)]]), ">", 0, name="H2 cost")
        levels["h2"] = trace(W)
        objective = objective + b * trace(W)
        if h2_max is not None:
            prob.add(trace(W) <= float(h2_max) ** 2)
    if region is not None:
        prob.lmi(region_lmi(region, XI, PiA), "<", 0, name=region.name)
    prob.minimize(objective)
    return _Posed(prob, (X, Y, Ah, Bh, Ch, Dh), levels, W)


def region_lmi(region, XI, PiA):
    """``L ⊗ Π₁ᵀPΠ₁ + M ⊗ Π₂ᵀA_clΠ₁ + Mᵀ ⊗ (Π₂ᵀA_clΠ₁)ᵀ`` (negative definite iff the poles are in the region)."""
    return cp.kron(region.L, XI) + cp.kron(region.M, PiA) + cp.kron(region.M.T, PiA.T)

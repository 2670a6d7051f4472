r"""LMI route of multi-model (polytopic) state feedback ``u = Kx``: one gain for every vertex plant.

Vertices ``(A_i, B1_i, B2_i, C1_i, D11_i, D12_i)``; closed loops ``A_cl,i = A_i + B2_iK``,
``C_cl,i = C1_i + D12_iK``.  Two characterisations, each affine in the vertex data for fixed
variables, so whatever holds at the vertices holds on their convex hull:

**Common Lyapunov matrix** ``Q ≻ 0`` for every vertex, ``Y = KQ`` (dual bounded-real and
controllability-Gramian forms; the congruence ``diag(Q, Q, I, I)`` of the ``P = Q⁻¹`` forms of
:mod:`lmirobust.lmi.multiobjective`):

.. math::
   \begin{bmatrix} Q & A_iQ + B_{2i}Y & B_{1i} & 0\\ • & Q & 0 & (C_{1i}Q + D_{12i}Y)ᵀ\\ • & • & I & D_{11i}ᵀ\\
   0 & • & • & gI\end{bmatrix} ≻ 0 \quad(‖T_i‖_∞² < g),

.. math::
   \begin{bmatrix} Q & A_iQ + B_{2i}Y & B_{1i}\\ • & Q & 0\\ • & • & I\end{bmatrix} ≻ 0,\quad
   \begin{bmatrix} W_i & C_{1i}Q + D_{12i}Y & D_{11i}\\ • & Q & 0\\ • & • & I\end{bmatrix} ≻ 0
   \quad(‖T_i‖_2² < \operatorname{trace} W_i).

**Extended (parameter-dependent) conditions** of de Oliveira, Bernussou & Geromel (1999) for H2 and
de Oliveira, Geromel & Bernussou (2002) for H∞: one slack matrix ``G`` (not symmetric), ``Z = KG`` and
a Lyapunov matrix ``P_i ≻ 0`` per vertex; ``Q`` above becomes ``P_i`` on the diagonal and
``G + Gᵀ − P_i`` in the second block, ``Q`` in the off-diagonal products becomes ``G``:

.. math::
   \begin{bmatrix} P_i & A_iG + B_{2i}Z & B_{1i}\\ • & G + Gᵀ − P_i & 0\\ • & • & I\end{bmatrix} ≻ 0, \dots

Why it certifies: ``(G − P_i)ᵀP_i⁻¹(G − P_i) ⪰ 0`` gives ``G + Gᵀ − P_i ⪯ GᵀP_i⁻¹G``, so the LMI implies the
one with ``GᵀP_i⁻¹G`` in that block; the congruence ``diag(I, G⁻¹, I)`` (``G`` is invertible since
``G + Gᵀ ≻ P_i ≻ 0``) and then ``diag(I, P_i, I)`` give the common-Lyapunov form with ``Q = P_i`` at that
vertex.  Why it is never worse: ``G = P_i = Q``, ``Z = Y`` turns a common-Lyapunov solution into an
extended one.  On the convex hull ``P(α) = Σα_iP_i`` certifies the plant ``Σα_i(A_i, …)``.

The objective is the worst vertex: ``g`` (H∞) or ``max_i trace W_i`` (H2).
"""

from __future__ import annotations

import numpy as np

from .layer import LmiProblem, block, trace

__all__ = ["polytopic_state_feedback_lmi"]


def polytopic_state_feedback_lmi(vertices, objective: str, lyapunov: str, *, solver=None, margin: float = 1e-9):
    """Solve the polytopic state-feedback LMI (module docstring).

    Parameters
    ----------
    vertices : list of (A, B1, B2, C1, D11, D12)
    objective : {"hinf", "h2"}
    lyapunov : {"common", "extended"}

    Returns
    -------
    (K, bound, per_vertex_bounds, certificates, problem)
        ``bound`` the worst vertex's certified level (H∞ norm or H2 norm), ``per_vertex_bounds`` each
        vertex's own certified level (H2: ``√trace W_i``; H∞: the common ``√g``).
    """
    A0, _, B20, *_ = vertices[0]
    n, nu = A0.shape[0], B20.shape[1]
    prob = LmiProblem(f"polytopic {objective} state feedback ({lyapunov} Lyapunov)", margin=margin)
    extended = lyapunov == "extended"
    if extended:
        G, Z = prob.variable((n, n), "G"), prob.variable((nu, n), "Z")
        lyap = [prob.symmetric(n, f"P{i}") for i in range(len(vertices))]
    else:
        G, Z = prob.symmetric(n, "Q"), prob.variable((nu, n), "Y")
        lyap = [G] * len(vertices)
    level = prob.scalar("level")
    vertex_levels = []
    for i, (A, B1, B2, C1, D11, D12) in enumerate(vertices):
        P = lyap[i]
        second = G + G.T - P if extended else P
        AG, CG = A @ G + B2 @ Z, C1 @ G + D12 @ Z
        nw, nz = B1.shape[1], C1.shape[0]
        if extended or i == 0:
            prob.lmi(P, ">", 0, name=f"P{i} ≻ 0" if extended else "Q ≻ 0")
        if objective == "hinf":
            prob.lmi(block([[P, AG, B1, None], ["*", second, None, CG.T], ["*", "*", np.eye(nw), D11.T],
                            [None, "*", "*", level * np.eye(nz)]]), ">", 0, name=f"bounded real, vertex {i}")
            vertex_levels.append(level)
        else:
            W = prob.symmetric(nz, f"W{i}")
            prob.lmi(block([[P, AG, B1], ["*", second, None], ["*", "*", np.eye(nw)]]), ">", 0,
                     name=f"H2 Gramian, vertex {i}")
            prob.lmi(block([[W, CG, D11], ["*", second, None], ["*", "*", np.eye(nw)]]), ">", 0,
                     name=f"H2 cost, vertex {i}")
            prob.add(trace(W) <= level)
            vertex_levels.append(trace(W))
    prob.minimize(level)
    prob.solve(solver=solver).centre(solver=solver)
    Gv = np.asarray(G.value)
    K = np.linalg.solve(Gv.T, np.asarray(Z.value).T).T                  # K = Z G⁻¹
    per_vertex = [float(np.sqrt(max(float(v.value), 0.0))) for v in vertex_levels]
    certificates = {"G" if extended else "Q": Gv, **{f"P{i}": np.asarray(P.value) for i, P in enumerate(lyap)
                                                     if extended}}
    return K, float(np.sqrt(max(float(level.value), 0.0))), per_vertex, certificates, prob

r"""The certificate of an infeasible LMI problem: the solver's dual point, checked on the original data.

Farkas' lemma for LMIs.  Let the problem ask F_i(x) ⪰ m_iI (i = 1..N; F_i affine in the variables x,
m_i the strictness margin an LMI was posed with, 0 for a non-strict one).  If matrices Z_i ⪰ 0 make

.. math::
    ψ(x) = \sum_i \langle Z_i, F_i(x) − m_iI\rangle

*constant* and negative, no x is feasible: at a feasible x every term is ≥ 0.  When the solver reports
infeasibility, cvxpy returns such Z_i as the constraints' dual values.  A floating-point Z makes ψ
affine with a tiny gradient g instead of constant, so what the check can certify is a ball:
ψ(x) ≤ ψ(0) + ‖g₊‖‖x‖ < 0 for ‖x‖ < R = −ψ(0)/‖g₊‖ — no point with ‖x‖ < R is feasible (‖x‖ the
Euclidean norm of all variables' entries, Frobenius for matrices; g₊ drops the components of
non-negative scalar variables where g ≤ 0, since they can only lower ψ).  ``strict``: the same holds
with every m_i = 0, i.e. the LMIs have no solution *with any margin* (F_i(x) ≻ 0 would give ψ > 0).

Each Z_i is checked positive semidefinite (smallest eigenvalue above −8nε‖Z_i‖) and the Z_i are
normalised to Σ tr Z_i = 1.  The check covers the LMIs only: a problem whose infeasibility needs its
plain constraints (:meth:`~lmirobust.lmi.LmiProblem.add`) gets a certificate that does not hold.

Written by hand: cvxpy hands out the dual point but does not verify it; SDP solvers' infeasibility
flags are checked against their own scaled data, not the user's.
"""

from __future__ import annotations

from dataclasses import dataclass

import cvxpy as cp
import numpy as np

from ..results import _ReprMixin
from ._core import sym

__all__ = ["InfeasibilityCertificate", "infeasibility_certificate"]


@dataclass(frozen=True, repr=False)
class InfeasibilityCertificate(_ReprMixin):
    """The checked Farkas certificate of an infeasible LMI problem (module notes).

    Attributes
    ----------
    problem : str
    holds : bool
        Every dual matrix is positive semidefinite and ψ(0) < 0: no point with ‖x‖ < ``radius`` is feasible.
    radius : float
        −ψ(0)/‖g₊‖ (inf when the gradient vanishes exactly).  What the certificate proves is this ball: a
        radius far beyond any sensible size of the variables is a proof of infeasibility in practice
        (clarabel's dual points give 10⁵–10¹¹ on unstable Lyapunov problems); a small one only says that
        the feasible points, if any, are at least that far from 0 (e.g. when a plain constraint, not the
        LMIs, makes the problem infeasible).
    strict : bool
        The certificate also holds with every margin set to 0 (no solution with any margin).
    psi : float
        ψ(0) with the Z_i normalised to Σ tr Z_i = 1.
    gradient : float
        ‖g₊‖.
    min_dual_eig : float
        The smallest eigenvalue of the normalised Z_i.
    """

    problem: str
    holds: bool
    radius: float
    strict: bool
    psi: float
    gradient: float
    min_dual_eig: float

    def summary(self) -> str:
        """One line."""
        if not self.holds:
            return (f"{self.problem}: the solver's infeasibility certificate does NOT check (ψ(0) = {self.psi:.3g}, "
                    f"smallest dual eigenvalue {self.min_dual_eig:.3g})")
        scope = "with any margin" if self.strict else "with the margins posed"
        return (f"{self.problem}: certified infeasible {scope} for every point with ‖x‖ < {self.radius:.3g} "
                f"(Farkas certificate: ψ(0) = {self.psi:.3g}, ‖∇ψ‖ = {self.gradient:.2g})")


def infeasibility_certificate(name: str, lmis) -> InfeasibilityCertificate | None:
    """Check the dual point cvxpy left on the LMIs' constraints after an infeasible solve (module notes).

    Parameters
    ----------
    name : str
        The problem's name.
    lmis : sequence of (Lmi, constraint)
        Each LMI and the cvxpy constraint it was posed as.

    Returns
    -------
    InfeasibilityCertificate or None
        ``None`` when the solver left no dual point.
    """
    duals = [c.dual_value for _, c in lmis]
    if not lmis or any(Z is None for Z in duals):
        return None
    duals = [_symmetric(Z) for Z in duals]
    scale = sum(float(np.trace(Z)) for Z in duals)
    if not scale > 0:
        return None
    duals = [Z / scale for Z in duals]
    min_eig = min(float(np.linalg.eigvalsh(Z)[0]) for Z in duals)
    psd = all(np.linalg.eigvalsh(Z)[0] >= -8 * Z.shape[0] * np.finfo(float).eps * max(np.abs(Z).max(), 1e-300)
              for Z in duals)
    variables = list({v.id: v for m, _ in lmis for v in m.matrix.variables()}.values())
    saved = [v.value for v in variables]
    try:
        for v in variables:
            v.value = np.zeros(v.shape)
        linear = sum(cp.trace(Z @ sym(m.matrix)) for (m, _), Z in zip(lmis, duals))
        psi_strict = float(linear.value)
        margins = sum(m.margin * float(np.trace(Z)) for (m, _), Z in zip(lmis, duals) if m.strict)
        gradient = _gradient_norm(linear, variables)
    finally:
        for v, value in zip(variables, saved):
            v.value = value
    psi = psi_strict - margins
    radius = np.inf if gradient == 0 else max(-psi, 0.0) / gradient
    return InfeasibilityCertificate(name, bool(psd and psi < 0 and radius > 0), float(radius),
                                    bool(psd and psi_strict < 0), psi, gradient, min_eig)


def _symmetric(Z) -> np.ndarray:
    Z = np.atleast_2d(np.asarray(Z, dtype=float))
    return (Z + Z.T) / 2


def _gradient_norm(linear, variables) -> float:
    """‖g₊‖ of the affine scalar ``linear`` over the variables (module notes)."""
    grads = linear.grad
    total = 0.0
    for v in variables:
        g = grads.get(v)
        if g is None:
            continue
        g = np.asarray(g.toarray() if hasattr(g, "toarray") else g, dtype=float).reshape(v.shape, order="F")
        if v.attributes.get("symmetric"):
            g = (g + g.T) / 2
        if v.attributes.get("nonneg"):
            g = np.maximum(g, 0.0)
        total += float(np.sum(g * g))
    return float(np.sqrt(total))

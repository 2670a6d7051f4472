r"""The arc test of the stability margin for loops with many states: a frequency arc as a small complex perturbation.

:mod:`lmirobust.uncertain.robust` certifies an arc θ ∈ [θ₀ − h, θ₀ + h] by making the frequency
one more real parameter, which repeats it n times (n the loop's states): the D-G bound then
optimises an n×n scaling per arc, and for the 87–153-state glass-tube loops one certification did
not finish in 15 minutes.  This module covers an arc instead by the value at its centre plus a
*bounded* perturbation, which the μ test sees as one more full complex block of the size of Δ.

Derivation (written out because it is the whole certificate).

1. **A well-conditioned realization.**  M₁₁ is replaced by its balanced truncation M_r
   (:func:`lmirobust.balred`, ``tol=`` ``rel_tail``·σ₁) and the truncation error
   ε_t ≥ ‖M₁₁ − M_r‖∞ is the larger of the a-priori bound 2Σσ_tail and the error the pencil
   measures.  Balanced coordinates matter: in the IMC loops the original realization has
   ‖(zI − A)⁻¹‖ ≈ 10⁶–10⁹ on the whole circle (the internal model duplicates the plant, the
   weights have poles at 1 − 2·10⁻⁶ with tiny residues), while ‖M₁₁‖ ≤ 0.8; after balancing
   ‖C_r(zI − A_r)⁻¹‖·‖(zI − A_r)⁻¹B_r‖ ≤ 55 (measured, measure 1).
2. **The variation over the arc.**  With R = (z₀I − A_r)⁻¹, z₀ = e^{jθ₀} and z = z₀ + η on the arc
   (∣η∣ ≤ 2 sin(h/2)): zI − A_r = (z₀I − A_r)(I + ηR), so (zI − A_r)⁻¹ = R − η(zI − A_r)⁻¹R, and
   applying it twice,

   .. math::
       M_r(z) − M_r(z_0) = −η\,C_rR^2B_r + η^2\,C_r(zI − A_r)^{-1}R^2B_r,\qquad
       ‖C_r(zI − A_r)^{-1}‖ ≤ \frac{‖C_rR‖}{1 − |η|\,‖R‖}

   (Neumann series, valid for ∣η∣‖R‖ < 1).  Hence on the whole arc
   M₁₁(z) = M_r(z₀) + F with ‖F‖ ≤ f = ∣η∣‖C_rR²B_r‖ + ∣η∣²‖C_rR‖‖R²B_r‖/(1 − ∣η∣‖R‖) + ε_t.
   The first-order term is the true derivative, so f is tight to first order.
3. **The μ test.**  If det(I − (P + F)αΔ) = 0 for some real Δ in the box and ‖F‖ ≤ f
   (P = M_r(z₀)), then with v ≠ 0 in the kernel, a = αΔv, F = fF̃ and b = F̃a:
   [a; b] = diag(Δ, F̃)·N·[a; b] with

   .. math::
       N = \begin{bmatrix} αP & \sqrt{αf}\,I\\ \sqrt{αf}\,I & 0\end{bmatrix}

   (the √(αf) split is a commuting scalar similarity of the F̃ block), so μ of N over
   diag(Δ, F̃), F̃ a full complex block, < 1 certifies the arc at level α.  This is one D-G
   upper bound (:func:`lmirobust.riccati.mixed_mu.mixed_fast_upper_bound`) on a matrix of twice
   the channels, whatever the loop's order.

Why not a certificate perturbation.  Bounding how a fixed D-G certificate of P degrades under F
multiplies f by the scalings' condition number, and the optimal D-G scalings of a purely real
structure run off to infinity (measured on the glass-tube loop, 0.1–0.5 rad: cond X from 10⁶ to
10¹⁵): the arcs never close.  Letting the D-G search see F as a block keeps the scalings bounded.

The price: F̃ is a complex block, so near a frequency where real μ jumps (purely real
structures have such peaks) the arcs must be short; the level search of
:func:`lmirobust.uncertain.robust.parametric_stability_margin` lowers the level where they cannot.
"""

from __future__ import annotations

import numpy as np

from ..blocks import as_structure
from ..riccati.mixed_mu import mixed_fast_upper_bound

__all__ = ["perturbation_cover"]


def _balanced_m11(A, B, C, D, dt, rel_tail: float):
    """``(A_r, B_r, C_r, D_r, ε_t)``: the balanced truncation of M₁₁ and a bound of its error."""
    import control

    from ..reduction import balred

    if A.shape[0] == 0:
        return A, B, C, D, 0.0
    red = balred(control.ss(A, B, C, D, dt), rtol=rel_tail, method="truncate")
    eps = max(float(red.error_bound), float(red.error)) * (1 + 1e-6)
    R = red.reduced
    return (*(np.asarray(X, dtype=float) for X in (R.A, R.B, R.C, R.D)), eps)


def _arc_pieces(Ar, Br, Cr, Dr, eps, a: float, b: float):
    """``(P, f)`` of the module notes for the arc [a, b]; ``(None, inf)`` where the Neumann bound fails."""
    n = Ar.shape[0]
    centre, half = 0.5 * (a + b), 0.5 * (b - a)
    eta = 2 * np.sin(half / 2)
    if n == 0:
        return Dr.astype(complex), eps
    R = np.linalg.solve(np.exp(1j * centre) * np.eye(n) - Ar, np.eye(n))
    norm_R = np.linalg.norm(R, 2)
    if eta * norm_R >= 1:
        return None, np.inf
    CR, RB = Cr @ R, R @ Br
    f = (eta * np.linalg.norm(CR @ RB, 2)
         + eta ** 2 * np.linalg.norm(CR, 2) * np.linalg.norm(R @ RB, 2) / (1 - eta * norm_R) + eps)
    return Dr + CR @ Br, f


def perturbation_cover(A, B, C, D, dt, blocks, *, rel_tail: float = 1e-6):
    """``make_test(level)`` for :func:`lmirobust.uncertain.robust._certified_level` (module notes).

    Parameters
    ----------
    A, B, C, D : ndarray
        M₁₁ of the loop (the Δ channels), stable.
    dt : float
        Its sample time.
    blocks : array_like
        The Δ structure (``[-rᵢ, 0]`` per parameter).
    rel_tail : float
        Balanced truncation of M₁₁ down to an a-priori error of ``rel_tail``·σ₁.

    Returns
    -------
    make_test, info
        ``make_test(level)(a, b)`` is an upper bound of μ(N) over the arc's structure (< 1 certifies
        the arc); ``info`` has ``order`` (of M_r) and ``truncation_error`` (ε_t).
    """
    Ar, Br, Cr, Dr, eps = _balanced_m11(A, B, C, D, dt, rel_tail)
    m = Dr.shape[0]
    structure = as_structure(np.asarray(blocks).tolist() + [[m, m]])
    pieces = {}

    def make_test(level):
        def arc_test(a, b):
            if (a, b) not in pieces:
                pieces[(a, b)] = _arc_pieces(Ar, Br, Cr, Dr, eps, a, b)
            P, f = pieces[(a, b)]
            if P is None:
                return np.inf
            s = np.sqrt(level * f) * np.eye(m)
            N = np.block([[level * P, s], [s, np.zeros((m, m))]])
            return mixed_fast_upper_bound(N, structure, target=1.0)[0]

        return arc_test

    return make_test, {"order": Ar.shape[0], "truncation_error": eps}

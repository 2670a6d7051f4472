"""Lower bound of μ by the power iteration of Packard, Fan & Doyle (1988), complex blocks.

μ(M) = max { ρ(MΔ) : Δ structured, σ̄(Δ) ≤ 1 }, so *any* admissible Δ gives the
valid lower bound ρ(MΔ); the iteration only searches for a good one. Write Δ
(Σr×Σc) for the structured perturbation and M (Σc×Σr). A local maximiser
satisfies M b = β a, Mᴴ z = β w with b = Δa and z = Δᴴw, where for each block
Δᵢ maximises Re(wᵢᴴ Δᵢ aᵢ) over ‖Δᵢ‖ ≤ 1:

* full block: Δᵢ = (wᵢ/‖wᵢ‖)(aᵢ/‖aᵢ‖)ᴴ (rank one, σ̄ = 1);
* repeated scalar: ``δᵢ = conj(wᵢᴴaᵢ)/|wᵢᴴaᵢ|``.

The iteration alternates a ← Mb/‖Mb‖, z ← Δᴴw, w ← Mᴴz/‖Mᴴz‖, b ← Δa, with Δ
rebuilt from (a, w) each time (:meth:`BlockStructure.unit_delta`). Every iterate's
ρ(MΔ) is computed exactly and the best Δ is kept, so the bound never depends on
convergence. The destabilising perturbation returned is Δ* = Δ/λ with λ the
eigenvalue of MΔ of largest modulus: MΔ* has the eigenvalue 1, so
det(I − MΔ*) = 0 and σ̄(Δ*) = 1/ρ(MΔ). Starts: the singular vectors of the
optimally scaled D_L M D_R⁻¹ (where the bound is tight these already satisfy
the alignment conditions: b = D_R⁻¹v, w = D_Rᴴv, from N v = σu, Nᴴu = σv), then
seeded random vectors.
"""

from __future__ import annotations

import numpy as np

from ..blocks import BlockStructure

__all__ = ["power_iteration"]


def power_iteration(M: np.ndarray, structure: BlockStructure, starts: list[tuple[np.ndarray, np.ndarray]],
                    *, max_iter: int = 300, rtol: float = 1e-12) -> tuple[float, np.ndarray, dict]:
    """Run the power iteration from each ``(b, w)`` start and keep the best Δ.

    Returns
    -------
    value : float
        ρ(MΔ) for the best unit-norm structured Δ found.
    delta : ndarray
        That Δ (σ̄(Δ) = 1, structured).
    info : dict
        ``iterations`` (total), ``converged`` (the best start settled to ``rtol``).
    """
    best_value, best_delta, best_converged, total = -1.0, None, False, 0
    for b, w in starts:
        value, delta, iterations, converged = _one_start(M, structure, b, w, max_iter, rtol)
        total += iterations
        if value > best_value:
            best_value, best_delta, best_converged = value, delta, converged
    return best_value, best_delta, {"iterations": total, "converged": best_converged}


def _one_start(M, structure: BlockStructure, b, w, max_iter: int, rtol: float):
    best, best_delta, previous = -1.0, None, -1.0
    stall = 0
    a = _unit(M @ b)
    for k in range(1, max_iter + 1):
        delta = structure.unit_delta(a, w)
        w = _unit(M.conj().T @ (delta.conj().T @ w))
        delta = structure.unit_delta(a, w)
        a = _unit(M @ (delta @ a))
        delta = structure.unit_delta(a, w)
        value = float(np.max(np.abs(np.linalg.eigvals(M @ delta))))
        if value > best:
            best, best_delta = value, delta
        stall = stall + 1 if abs(value - previous) <= rtol * max(value, 1e-300) else 0
        if stall >= 3:
            return best, best_delta, k, True
        previous = value
    return best, best_delta, max_iter, False


def _unit(x: np.ndarray) -> np.ndarray:
    norm = np.linalg.norm(x)
    if norm == 0:
        x = np.ones_like(x)
        norm = np.linalg.norm(x)
    return x / norm

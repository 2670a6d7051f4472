r"""Local refinement of a mixed-μ lower bound: the smallest destabilising structured Δ near a given one.

μ(M) = 1/min{σ̄(Δ) : Δ structured, det(I − MΔ) = 0}.  The segment search of :mod:`lmirobust.mu.mixed`
ends on a destabilising Δ₀ (``MΔ₀`` has the eigenvalue 1) whose size is a sample, not a local minimum:
measured 0.3–1.8 % above the minimum on rank-one problems, where μ is known in closed form.  This
module moves Δ to a local minimum of that problem, written smoothly as

    minimise t  subject to  |δᵢ|² ≤ t² (scalar blocks),  ‖Δⱼ‖_F² ≤ t² (full blocks),
                            λ(MΔ) = 1  (the eigenvalue of MΔ followed from Δ₀'s eigenvalue 1),

over the real δᵢ of the real blocks, the complex δᵢ of the complex scalar blocks and the entries of
the full complex blocks (SLSQP, finite-difference gradients; the problem is small).  The Frobenius norm
bounds σ̄ from above, so every feasible point is a destabilising Δ with σ̄(Δ) ≤ t; at a minimum the
full blocks are rank one and the two norms agree.  It is the same first-order optimality condition
Young & Doyle's mixed power iteration looks for (their alignment conditions), reached by a general
solver instead of their fixed-point map, which was not written here.  For a rank-one M the constraint
is linear, ``Σ bᵢᴴΔᵢaᵢ = 1``, and the problem convex: the local minimum is μ's closed form.

Whatever the solver does, the result is verified as every lower bound is: Δ is rebuilt with its
structure, ``σ_min(I − MΔ)`` must vanish (to 1e-8 relative) and the bound is ``1/σ̄(Δ)`` computed from
the blocks; a refinement that does not verify or does not improve is dropped.
"""

from __future__ import annotations

import numpy as np
import scipy.optimize

from ..blocks import BlockStructure, _blockdiag

__all__ = ["refine_destabilising"]

#: ``σ_min(I − MΔ) ≤ RESIDUAL_TOL·max(1, ‖M‖‖Δ‖)`` verifies a destabilising Δ.
RESIDUAL_TOL = 1e-8


def refine_destabilising(M: np.ndarray, structure: BlockStructure, Delta0: np.ndarray, *, max_iter: int = 200):
    """A locally smallest destabilising Δ from ``Delta0`` (module docstring), or ``None``.

    Parameters
    ----------
    M : (m_rows, m_cols) ndarray
    structure : BlockStructure
    Delta0 : (m_cols, m_rows) ndarray
        A structured Δ with ``det(I − MΔ₀) = 0``.
    max_iter : int
        SLSQP iterations.

    Returns
    -------
    (Delta, residual) or None
        ``None`` when the refined point does not verify or is not smaller than ``Delta0``.
    """
    x0 = _pack(structure, Delta0)
    t0 = block_norm(structure, Delta0)
    target = _nearest_one(M @ Delta0)

    def unpack(v):
        return _unpack(structure, v[1:])

    def eigen_gap(v):
        lam = np.linalg.eigvals(M @ unpack(v))
        k = int(np.argmin(np.abs(lam - target)))
        return np.array([lam[k].real - 1.0, lam[k].imag])

    constraints = [{"type": "eq", "fun": eigen_gap},
                   {"type": "ineq", "fun": lambda v: v[0] ** 2 - _block_sizes(structure, v[1:])}]
    with np.errstate(all="ignore"):
        out = scipy.optimize.minimize(lambda v: v[0], np.concatenate([[t0], x0]), method="SLSQP",
                                      bounds=[(0.0, None)] + [(None, None)] * x0.size, constraints=constraints,
                                      options={"maxiter": int(max_iter), "ftol": 1e-14})
    Delta = unpack(out.x)
    size = block_norm(structure, Delta)
    residual = float(np.linalg.svd(np.eye(structure.m_rows) - M @ Delta, compute_uv=False)[-1])
    if not (np.isfinite(size) and 0 < size < t0 * (1 - 1e-12)):
        return None
    if residual > RESIDUAL_TOL * max(1.0, float(np.linalg.norm(M, 2)) * size):
        return None
    return Delta, residual


def block_norm(structure: BlockStructure, Delta: np.ndarray) -> float:
    """σ̄(Δ) of a block-diagonal Δ: the largest block norm."""
    return max(float(np.linalg.norm(Delta[cs, rs], 2)) for rs, cs in zip(structure.row_slices, structure.col_slices))


def _nearest_one(MD: np.ndarray) -> complex:
    lam = np.linalg.eigvals(MD)
    return complex(lam[int(np.argmin(np.abs(lam - 1.0)))])


def _pack(structure: BlockStructure, Delta: np.ndarray) -> np.ndarray:
    parts = []
    for b, rs, cs in zip(structure.blocks, structure.row_slices, structure.col_slices):
        block = Delta[cs, rs]
        if b.real:
            parts.append([float(np.real(block[0, 0]))])
        elif b.scalar:
            parts.append([float(block[0, 0].real), float(block[0, 0].imag)])
        else:
            parts.append(np.concatenate([block.real.ravel(), block.imag.ravel()]))
    return np.concatenate([np.asarray(p, float) for p in parts])


def _unpack(structure: BlockStructure, x: np.ndarray) -> np.ndarray:
    parts, k = [], 0
    for b in structure.blocks:
        if b.real:
            parts.append(x[k] * np.eye(b.rows))
            k += 1
        elif b.scalar:
            parts.append((x[k] + 1j * x[k + 1]) * np.eye(b.rows))
            k += 2
        else:
            size = b.rows * b.cols
            parts.append((x[k:k + size] + 1j * x[k + size:k + 2 * size]).reshape(b.rows, b.cols))
            k += 2 * size
    return _blockdiag(parts).astype(complex)


def _block_sizes(structure: BlockStructure, x: np.ndarray) -> np.ndarray:
    """``|δᵢ|²`` or ``‖Δⱼ‖_F²`` per block."""
    out, k = [], 0
    for b in structure.blocks:
        if b.real:
            out.append(x[k] ** 2)
            k += 1
        elif b.scalar:
            out.append(x[k] ** 2 + x[k + 1] ** 2)
            k += 2
        else:
            size = b.rows * b.cols
            out.append(float(np.sum(x[k:k + 2 * size] ** 2)))
            k += 2 * size
    return np.array(out)

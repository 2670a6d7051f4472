r"""D-G scalings of mixed μ (real and complex blocks) and the bound a pair (D, G) certifies.

Fan, Tits & Doyle (1991): for a structure with real scalar blocks δᵢI (δᵢ ∈ ℝ) and complex
blocks, μ(M) ≤ β whenever some X = DᴴD in the commutant of the structure (X_L on the Σc
side, X_R on the Σr side, :mod:`lmirobust.mu.blocks`) and some Hermitian G, nonzero only on
the real blocks (Gᵢ any Hermitian rᵢ×rᵢ matrix there), satisfy

.. math::
    M^H X_L M + j\,(G_c M − M^H G_c^H) \preceq β^2 X_R,

where G_c (Σr×Σc) holds Gᵢ at block i's columns (Σr side) and rows (Σc side) of M.

Why it holds (written out because the argument is short): if det(I − MΔ) = 0, some v ≠ 0 has
v = MΔv; with w = Δv ≠ 0 and u = Mw (= v), block by block wᵢ = Δᵢuᵢ.  The G term of
wᴴ(·)w is j(a − ā) = −2 Im a with a = wᴴG_cu = Σ_real wᵢᴴGᵢuᵢ = Σ δᵢ·uᵢᴴGᵢuᵢ, real because
δᵢ is real and Gᵢ Hermitian: it vanishes on real perturbations, whatever G is.  For every
block X commutes with Δᵢ, so wᵢᴴX_{R,i}wᵢ ≤ σ̄(Δ)²·uᵢᴴX_{L,i}uᵢ.  The inequality then gives
σ̄(Δ)⁻²·wᴴX_Rw ≤ wᴴMᴴX_LMw ≤ β²·wᴴX_Rw, i.e. σ̄(Δ) ≥ 1/β: μ ≤ β.  G = 0 is the complex
bound; a nonzero G can only make the test easier on real blocks (a complex δᵢ would make
Im a ≠ 0).

The bound certified by given (X, G): β² = λ_max(H, X_R), H = MᴴX_LM + j(G_cM − MᴴG_cᴴ),
the largest generalized eigenvalue (:func:`dg_bound`, recomputed from the matrices whatever
produced them).  Under a commuting similarity M₀ = D_L M D_R⁻¹ a certificate (X, G) of M₀ is
one of M with X_L → D_LᴴX_LD_L, X_R → D_RᴴX_RD_R and G → D_RᴴGD_L (:func:`transformed`).
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

from .blocks import BlockStructure

__all__ = ["g_embedding", "g_blocks_from_params", "n_g_params", "dg_bound", "transformed", "hermitian_parts"]


def n_g_params(structure: BlockStructure) -> int:
    """Real parameters of G: rᵢ² per real block (rᵢ real diagonal entries, rᵢ(rᵢ−1)/2 complex off-diagonal)."""
    return sum(b.rows ** 2 for b in structure.blocks if b.real)


def g_blocks_from_params(structure: BlockStructure, params: np.ndarray) -> list[np.ndarray]:
    """The Hermitian Gᵢ of each real block from a real parameter vector (:func:`n_g_params` long)."""
    out, k = [], 0
    for b in structure.blocks:
        if not b.real:
            continue
        r = b.rows
        G = np.diag(params[k:k + r]).astype(complex)
        k += r
        upper = np.triu_indices(r, 1)
        n_up = len(upper[0])
        G[upper] = params[k:k + n_up] + 1j * params[k + n_up:k + 2 * n_up]
        k += 2 * n_up
        G = np.triu(G) + np.triu(G, 1).conj().T
        out.append(G)
    return out


def g_embedding(structure: BlockStructure, g_blocks: list[np.ndarray]) -> np.ndarray:
    """G_c (Σr × Σc): each real block's Gᵢ at that block's columns (rows of G_c) and rows (columns of G_c)."""
    Gc = np.zeros((structure.m_cols, structure.m_rows), dtype=complex)
    it = iter(g_blocks)
    for b, rs, cs in zip(structure.blocks, structure.row_slices, structure.col_slices):
        if b.real:
            Gc[cs, rs] = next(it)
    return Gc


def hermitian_parts(M: np.ndarray, X_left: np.ndarray, Gc: np.ndarray) -> np.ndarray:
    """H = MᴴX_LM + j(G_cM − MᴴG_cᴴ), Hermitian."""
    H = M.conj().T @ X_left @ M + 1j * (Gc @ M - M.conj().T @ Gc.conj().T)
    return (H + H.conj().T) / 2


def dg_bound(M: np.ndarray, structure: BlockStructure, X_left: np.ndarray, X_right: np.ndarray,
             Gc: np.ndarray) -> float:
    """The μ upper bound β = sqrt(max(λ_max(H, X_R), 0)) that (X, G) certifies (module notes).

    ``X_right`` must be positive definite; ``X_left`` positive semidefinite.
    """
    H = hermitian_parts(M, X_left, Gc)
    XR = (X_right + X_right.conj().T) / 2
    top = float(scipy.linalg.eigh(H, XR, eigvals_only=True)[-1])
    return float(np.sqrt(max(top, 0.0)))


def transformed(D_left: np.ndarray, D_right: np.ndarray, X_left: np.ndarray, X_right: np.ndarray,
                Gc: np.ndarray, scale: float = 1.0):
    """A certificate of M₀/scale with M₀ = D_L M D_R⁻¹, carried back to M (module notes).

    Returns ``(X_L, X_R, G_c)`` for M with the same bound times ``scale``.
    """
    XL = D_left.conj().T @ X_left @ D_left
    XR = D_right.conj().T @ X_right @ D_right
    G = scale * (D_right.conj().T @ Gc @ D_left)
    return (XL + XL.conj().T) / 2, (XR + XR.conj().T) / 2, G

r"""Uncertainty block structures in MATLAB's ``mussv`` convention, their D-scalings and D-G scalings.

A structure is a list of rows ``[r, c]``:

* ``[r, c]`` with ``c > 0``: a full complex block Δᵢ of size r×c;
* ``[r, 0]``: a repeated complex scalar block δᵢ·I_r;
* ``[-r, 0]``: a repeated *real* scalar block δᵢ·I_r, δᵢ ∈ ℝ (a real parameter; mixed μ,
  :mod:`lmirobust.mu.mixed`).

Δ = blockdiag(Δᵢ) is (Σr)×(Σc), so the matrix it closes the loop with, M in
det(I − MΔ), is (Σc)×(Σr): block i takes the cᵢ *rows* and rᵢ *columns* of M that
belong to it.

The D-scalings that commute with the structure (D_R Δ D_L⁻¹ = Δ) are, block by
block, dᵢ·I on both sides of a full block (dᵢ > 0; I_{cᵢ} on the left, I_{rᵢ} on the
right) and one invertible rᵢ×rᵢ matrix on both sides of a scalar block. Then
det(I − D_L M D_R⁻¹ Δ) = det(I − MΔ), which gives μ(M) ≤ σ̄(D_L M D_R⁻¹)
(thesis 2.97). With X = DᴴD the condition σ̄(D_L M D_R⁻¹) ≤ β reads
Mᴴ X_L M ⪯ β² X_R: the LMI of :mod:`lmirobust.lmi.mu`.

D-G scalings of mixed μ (real and complex blocks)
-------------------------------------------------

Fan, Tits & Doyle (1991): for a structure with real scalar blocks δᵢI (δᵢ ∈ ℝ) and complex
blocks, μ(M) ≤ β whenever some X = DᴴD in the commutant of the structure (X_L on the Σc
side, X_R on the Σr side, above) and some Hermitian G, nonzero only on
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

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from .exceptions import DimensionError, InputTypeError

__all__ = ["Block", "BlockStructure", "as_structure", "g_embedding", "g_blocks_from_params", "n_g_params",
           "dg_bound", "transformed", "hermitian_parts"]


@dataclass(frozen=True)
class Block:
    """One uncertainty block: ``rows``×``cols`` full, or ``rows``-times repeated scalar (``real``: δ ∈ ℝ)."""

    rows: int
    cols: int
    scalar: bool
    real: bool = False

    @property
    def n_params(self) -> int:
        """Real parameters of its scaling: 1 for a full block, r² for a scalar block."""
        return self.rows ** 2 if self.scalar else 1


class BlockStructure:
    """A validated block structure with the index bookkeeping the μ routines share.

    Attributes
    ----------
    blocks : tuple of Block
    m_rows, m_cols : int
        The shape M must have: (Σc, Σr).
    row_slices, col_slices : tuple of slice
        Block i's rows and columns of M.
    """

    def __init__(self, blocks: tuple[Block, ...]):
        self.blocks = blocks
        self.row_slices = _slices([b.cols for b in blocks])
        self.col_slices = _slices([b.rows for b in blocks])
        self.m_rows = sum(b.cols for b in blocks)
        self.m_cols = sum(b.rows for b in blocks)
        self.n_params = sum(b.n_params for b in blocks)
        #: block index of every row / column of M (used by the diagonal fast path)
        self.row_block = np.repeat(np.arange(len(blocks)), [b.cols for b in blocks])
        self.col_block = np.repeat(np.arange(len(blocks)), [b.rows for b in blocks])

    def __len__(self) -> int:
        return len(self.blocks)

    def as_array(self) -> np.ndarray:
        """The structure back in ``mussv`` form (``[r, 0]`` for scalar blocks, ``[-r, 0]`` for real ones)."""
        return np.array([[-b.rows, 0] if b.real else [b.rows, 0 if b.scalar else b.cols] for b in self.blocks],
                        dtype=int)

    @property
    def all_full(self) -> bool:
        """No repeated scalar block (real or complex): the commutant is diagonal."""
        return not any(b.scalar for b in self.blocks)

    @property
    def has_real(self) -> bool:
        """Some block is a real scalar: μ is the mixed μ (:mod:`lmirobust.mu.mixed`)."""
        return any(b.real for b in self.blocks)

    @property
    def bound_is_exact(self) -> bool:
        """True when inf_D σ̄(DMD⁻¹) = μ for every M: 2·(scalar blocks) + (full blocks) ≤ 3.

        (Packard & Doyle 1993, Sec. 9.) A repeated scalar block counts 2, a full block 1.
        """
        n_scalar = sum(b.scalar and b.rows > 1 for b in self.blocks)
        return 2 * n_scalar + (len(self.blocks) - n_scalar) <= 3

    def check_matrix(self, M: np.ndarray, name: str = "M") -> None:
        """Raise :class:`DimensionError` unless M is (Σc)×(Σr)."""
        if M.shape != (self.m_rows, self.m_cols):
            raise DimensionError(
                f"{name} has shape {M.shape}, but the block structure {self.as_array().tolist()} needs "
                f"{self.m_rows}x{self.m_cols}: M must be (sum of block columns) x (sum of block rows), "
                "because Δ = blockdiag(Δi) is (sum of rows) x (sum of columns) and μ concerns det(I - MΔ)")

    # -- scalings ------------------------------------------------------------------------------
    def factors(self, params: np.ndarray) -> list[np.ndarray]:
        """Per-block factors Lᵢ (X_i = Lᵢ Lᵢᴴ) from the real parameter vector.

        A full block has Lᵢ = exp(tᵢ) (1×1); a scalar block of size r has a lower-triangular
        Lᵢ with diagonal exp(sⱼ) and complex strictly-lower entries.
        """
        out, k = [], 0
        for b in self.blocks:
            if not b.scalar:
                out.append(np.array([[np.exp(params[k])]]))
                k += 1
                continue
            r = b.rows
            L = np.diag(np.exp(params[k:k + r])).astype(complex)
            k += r
            low = np.tril_indices(r, -1)
            n_low = len(low[0])
            L[low] += params[k:k + n_low] + 1j * params[k + n_low:k + 2 * n_low]
            k += 2 * n_low
            out.append(L)
        return out

    def scalings(self, factors: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
        """The left and right scalings (D_L, D_R) with D = Lᴴ block by block."""
        left = [_expand(L.conj().T, b.cols, b) for L, b in zip(factors, self.blocks)]
        right = [_expand(L.conj().T, b.rows, b) for L, b in zip(factors, self.blocks)]
        return _blockdiag(left), _blockdiag(right)

    def normalized(self, D_left: np.ndarray, D_right: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Scale both D's so that the last block's scaling has unit spectral norm (D is scale free)."""
        sl = self.col_slices[-1]
        scale = np.linalg.norm(D_right[sl, sl], 2)
        return D_left / scale, D_right / scale

    def unit_delta(self, a: np.ndarray, w: np.ndarray) -> np.ndarray:
        """The structured Δ with σ̄(Δ) = 1 that aligns w (Σr) with a (Σc): the power iteration's step.

        A full block gets the rank-one Δᵢ = (wᵢ/‖wᵢ‖)(aᵢ/‖aᵢ‖)ᴴ, which maximises
        Re(wᵢᴴ Δᵢ aᵢ) over ‖Δᵢ‖ ≤ 1; a scalar block gets ``δᵢ = conj(wᵢᴴaᵢ)/|wᵢᴴaᵢ|``.
        """
        parts = []
        for b, rs, cs in zip(self.blocks, self.row_slices, self.col_slices):
            ai, wi = a[rs], w[cs]
            if b.scalar:
                inner = np.vdot(wi, ai)
                delta = np.conj(inner) / abs(inner) if abs(inner) > 0 else 1.0
                parts.append(delta * np.eye(b.rows))
            else:
                na, nw = np.linalg.norm(ai), np.linalg.norm(wi)
                if na == 0 or nw == 0:
                    parts.append(np.zeros((b.rows, b.cols), dtype=complex))
                else:
                    parts.append(np.outer(wi / nw, (ai / na).conj()))
        return _blockdiag(parts)

    def random_delta(self, rng: np.random.Generator) -> np.ndarray:
        """A random structured Δ with every block of spectral norm 1."""
        parts = []
        for b in self.blocks:
            if b.scalar:
                parts.append(np.exp(2j * np.pi * rng.random()) * np.eye(b.rows))
            else:
                g = rng.standard_normal((b.rows, b.cols)) + 1j * rng.standard_normal((b.rows, b.cols))
                parts.append(g / np.linalg.norm(g, 2))
        return _blockdiag(parts)


def as_structure(blocks) -> BlockStructure:
    """Validate ``blocks`` (mussv convention) and return a :class:`BlockStructure`.

    Raises
    ------
    InputTypeError
        Non-integer entries.
    DimensionError
        Not an n×2 array, no blocks, or zero/negative sizes.
    """
    if isinstance(blocks, BlockStructure):
        return blocks
    array = np.asarray(blocks)
    if array.dtype == object or not np.issubdtype(array.dtype, np.number):
        raise InputTypeError(f"blocks must be an integer array of [rows, cols] pairs, got {blocks!r}")
    array = np.atleast_2d(array)
    if array.ndim != 2 or array.shape[1] != 2 or array.shape[0] == 0:
        raise DimensionError(
            f"blocks must be a non-empty list of [r, c] pairs (mussv convention: [r, c] full r x c block, "
            f"[r, 0] repeated scalar), got shape {array.shape}")
    if not np.all(np.isfinite(array)) or np.any(array != np.round(array)):
        raise InputTypeError(f"block sizes must be integers, got {array.tolist()}")
    parsed = []
    for r, c in array.astype(int).tolist():
        if r < 0 and c == 0:
            parsed.append(Block(rows=-r, cols=-r, scalar=-r > 1, real=True))
            continue
        if r < 0:
            raise DimensionError(f"block [{r}, {c}]: a real block is a repeated real scalar [-r, 0]; full real "
                                 "blocks are not part of the mussv convention (use a complex full block)")
        if r == 0 or c < 0:
            raise DimensionError(f"block [{r}, {c}] has a zero or negative size; every block needs r >= 1 and "
                                 "c >= 1 (full) or c = 0 (repeated scalar)")
        parsed.append(Block(rows=r, cols=r if c == 0 else c, scalar=(c == 0 and r > 1)))
    return BlockStructure(tuple(parsed))


def _slices(sizes: list[int]) -> tuple[slice, ...]:
    edges = np.concatenate([[0], np.cumsum(sizes)]).astype(int)
    return tuple(slice(int(a), int(b)) for a, b in zip(edges[:-1], edges[1:]))


def _expand(Dh: np.ndarray, size: int, block: Block) -> np.ndarray:
    return Dh if block.scalar else Dh[0, 0] * np.eye(size)


def _blockdiag(parts: list[np.ndarray]) -> np.ndarray:
    rows = sum(p.shape[0] for p in parts)
    cols = sum(p.shape[1] for p in parts)
    out = np.zeros((rows, cols), dtype=complex)
    i = j = 0
    for p in parts:
        out[i:i + p.shape[0], j:j + p.shape[1]] = p
        i, j = i + p.shape[0], j + p.shape[1]
    return out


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

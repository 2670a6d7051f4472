r"""Mixed μ (real and complex blocks): both upper-bound routes, the lower bound, and the exact special cases.

Upper bound
    The D-G bound of :mod:`lmirobust.blocks`, by the LMI (:mod:`lmirobust.lmi.mixed_mu`) and by
    BFGS (:mod:`lmirobust.riccati.mixed_mu`); each value is recomputed from its certificate
    (X_L, X_R, G).  One real repeated scalar block alone is exact: μ = ρ_R(M), the largest
    modulus of a *real* eigenvalue (0 if M has none), since det(I − δM) = 0 with δ real
    exactly when 1/δ is a real eigenvalue.

Lower bound
    μ(M) = max over Q in the unit structure (real δᵢ ∈ [−1, 1], complex blocks of norm 1) of
    ρ_R(QM) (Young & Doyle 1990): any real eigenvalue λ of QM gives the destabilising
    Δ = Q/λ (real blocks stay real) and μ ≥ 1/σ̄(Δ).  Young & Doyle's power iteration searches
    the fixed points of that maximisation; it is not written here.  Instead the search follows
    segments of the parameter space of Q — the real δᵢ and, for complex blocks, a phase on the
    unit direction of the all-complex power iteration's Δ — tracks every eigenvalue of QM along
    each segment and bisects where its imaginary part changes sign: a real eigenvalue, hence a
    destabilising real Δ, verified by σ_min(I − MΔ).  The segments are the edges and diagonals
    through the vertices of the real box (real μ is often attained at a vertex) and random
    chords; the number is bounded (``n_segments``).  A search that finds no real eigenvalue
    returns 0, which is a valid (if weak) bound: real μ of a complex M may be 0, and it is
    discontinuous in M, so no local method is exact.  The best segment point is then moved to a local
    minimum of σ̄(Δ) on det(I − MΔ) = 0 (:mod:`lmirobust.mu.refine`; exact on rank-one problems).
"""

from __future__ import annotations

import dataclasses
import functools
import itertools

import numpy as np
import scipy.optimize

from ..lmi.mixed_mu import MixedMuLmi
from ..results import MuResult
from ..riccati.mixed_mu import mixed_fast_upper_bound
from ..verify import compare_routes
from ..blocks import BlockStructure, _blockdiag, as_structure, dg_bound, transformed
from .lower import power_iteration
from .refine import block_norm, refine_destabilising

__all__ = ["mixed_upper_bound", "mixed_lower_bound", "real_spectral_radius", "track_eigenvalues",
           "bisect_real_crossing"]

#: ``|Im λ| ≤ REAL_TOL·|λ|`` counts as a real eigenvalue.
REAL_TOL = 1e-10


def real_spectral_radius(M: np.ndarray) -> float:
    """ρ_R(M): the largest ``|λ|`` over the real eigenvalues of M (0 if none)."""
    eigs = np.linalg.eigvals(M)
    real = eigs[np.abs(eigs.imag) <= REAL_TOL * np.maximum(np.abs(eigs), 1e-300)]
    return float(np.max(np.abs(real))) if real.size else 0.0


def _certificate_result(structure, value, matrices, method, **extra) -> MuResult:
    XL, XR, Gc = matrices
    D_left = np.linalg.cholesky(XL).conj().T
    D_right = np.linalg.cholesky(XR).conj().T
    return MuResult(value=float(value), D=D_left, D_right=D_right, scaled_norm=None, bound="upper", method=method,
                    blocks=structure.as_array(),
                    certificate={"X_left": XL, "X_right": XR, "G": Gc, **extra.pop("certificate", {})}, **extra)


def _exact(M, structure: BlockStructure) -> MuResult | None:
    if len(structure) != 1 or not structure.blocks[0].real:
        return None
    n = structure.m_rows
    return MuResult(value=real_spectral_radius(M), D=np.eye(n), D_right=np.eye(n), scaled_norm=None, bound="upper",
                    method="exact", blocks=structure.as_array())


def _fast(M, structure) -> MuResult:
    value, certificate, info = mixed_fast_upper_bound(M, structure)
    return _certificate_result(structure, value, certificate, "fast", certificate=info)


def _lmi(M, structure, fast: MuResult | None) -> MuResult:
    """The LMI route on M preconditioned by a commuting scaling, certificate carried back.

    The scaling is the complex-μ one the fast route starts from (balanced block norms), not the
    fast route's final D-G scaling: an X that the G term has pulled apart (entries 4.1 to 0.064,
    measured) made clarabel stop inaccurate 1e-3 above the optimum it reaches unpreconditioned.
    """
    fast = fast if fast is not None else _fast(M, structure)
    D0L, D0R = fast.certificate["complex_scaling"]
    M0 = D0L @ np.linalg.solve(D0R.T, M.T).T
    scale = float(np.linalg.norm(M0, 2))
    if scale == 0:
        return fast
    value0, cert0, info = _compiled(structure).solve(M0 / scale, 1.0)
    XL, XR, Gc = transformed(D0L, D0R, *cert0, scale=scale)
    value = dg_bound(M, structure, XL, XR, Gc)
    return _certificate_result(structure, value, (XL, XR, Gc), "lmi", solver=info["solver"],
                               certificate={"iterations": info["iterations"], "gap": info["gap"]})


@functools.lru_cache(maxsize=32)
def _compiled_for(key: tuple) -> MixedMuLmi:
    return MixedMuLmi(as_structure(np.array(key, dtype=int).reshape(-1, 2)))


def _compiled(structure: BlockStructure) -> MixedMuLmi:
    """One compiled D-G LMI per structure, reused across calls and frequencies (as the complex route)."""
    return _compiled_for(tuple(structure.as_array().ravel().tolist()))


def mixed_upper_bound(M: np.ndarray, structure: BlockStructure, *, method: str = "lmi", check: bool = True,
                      tol: float = 1e-4) -> MuResult:
    """The D-G upper bound by ``method``; with ``check`` both routes, compared, the smaller returned."""
    exact = _exact(M, structure)
    if exact is not None:
        return exact
    if not check:
        return _fast(M, structure) if method == "fast" else _lmi(M, structure, None)
    fast = _fast(M, structure)
    lmi = _lmi(M, structure, fast)
    cross = compare_routes(lmi, fast, tol=tol, quantity="mixed-μ upper bound", route="fast (BFGS on D, G)",
                           atol=1e-9 * max(np.linalg.norm(M, 2), 1e-300))
    best = min((lmi, fast), key=lambda r: r.value)
    return dataclasses.replace(best, crosscheck=cross)


# -- lower bound ---------------------------------------------------------------------------------------

class _Parametrisation:
    """Q(p) for the lower-bound search: real δᵢ = pᵢ, complex block = e^{jφ}·(unit direction)."""

    def __init__(self, structure: BlockStructure, directions: list[np.ndarray]):
        self.structure = structure
        self.directions = directions          # unit Δᵢ of each complex block
        self.n_real = sum(b.real for b in structure.blocks)
        self.n_complex = len(structure) - self.n_real

    def Q(self, p: np.ndarray) -> np.ndarray:
        parts, kr, kc = [], 0, self.n_real
        for b, direction in zip(self.structure.blocks, self.directions):
            if b.real:
                parts.append(p[kr] * np.eye(b.rows))
                kr += 1
            else:
                parts.append(np.exp(1j * p[kc]) * direction)
                kc += 1
        return _blockdiag(parts)

    def size(self, p: np.ndarray) -> float:
        """σ̄(Q(p)): the largest ``|δᵢ|`` and 1 for a complex block."""
        real = np.abs(p[:self.n_real])
        return float(max(real.max() if real.size else 0.0, 1.0 if self.n_complex else 0.0))


def track_eigenvalues(eigs: np.ndarray) -> np.ndarray:
    """Eigenvalues along a path (one row per point) reordered so that each column follows one branch.

    Consecutive rows are matched by the assignment of least total distance
    (``scipy.optimize.linear_sum_assignment``).
    """
    tracks = np.array(eigs, dtype=complex)
    for i in range(1, len(tracks)):
        cost = np.abs(tracks[i - 1][:, None] - tracks[i][None, :])
        tracks[i] = tracks[i][scipy.optimize.linear_sum_assignment(cost)[1]]
    return tracks


def bisect_real_crossing(eigs_at, a: float, b: float, lam_a: complex, steps: int = 50):
    """``(t, λ)`` where the eigenvalue branch through ``lam_a`` at ``a`` meets the real axis in ``[a, b]``.

    ``eigs_at(t)`` returns the eigenvalues at ``t``; the branch is followed by nearest neighbour and
    its imaginary part must change sign between ``a`` and ``b``.
    """
    def near(t, target):
        eigs = eigs_at(t)
        return eigs[np.argmin(np.abs(eigs - target))]

    fa, lam = lam_a.imag, lam_a
    for _ in range(steps):
        mid = 0.5 * (a + b)
        lam = near(mid, lam)
        if np.sign(lam.imag) == np.sign(fa):
            a, fa = mid, lam.imag
        else:
            b = mid
        if b - a < 1e-15:
            break
    t = 0.5 * (a + b)
    return t, near(t, lam)


def _segment_crossings(M, par: _Parametrisation, p0, p1, grid: int, floor: float = 0.0):
    """Points on the segment p0 → p1 where an eigenvalue of Q(p)M is real: ``[(p, λ), ...]``."""
    def eigs_at(t):
        return np.linalg.eigvals(par.Q(p0 + t * (p1 - p0)) @ M)

    ts = np.linspace(0.0, 1.0, grid)
    tracks = track_eigenvalues([eigs_at(t) for t in ts])
    found = []
    for j in range(tracks.shape[1]):
        im = tracks[:, j].imag
        scale = np.maximum(np.abs(tracks[:, j]), 1e-300)
        for k in range(grid - 1):
            if min(scale[k], scale[k + 1]) <= floor:      # an eigenvalue at 0 (singular M): no Δ from it
                continue
            if abs(im[k]) <= REAL_TOL * scale[k]:
                found.append((p0 + ts[k] * (p1 - p0), tracks[k, j].real))
            elif im[k] * im[k + 1] < 0:
                t, lam = bisect_real_crossing(eigs_at, ts[k], ts[k + 1], tracks[k, j], steps=60)
                if abs(lam) > 0:
                    found.append((p0 + t * (p1 - p0), lam.real))
    return found


def _segments(par: _Parametrisation, rng, n_segments: int):
    """Edges and diagonals through the vertices of the real box, then random chords (phases random)."""
    k, c = par.n_real, par.n_complex
    vertices = [np.array(v, dtype=float) for v in itertools.product((-1.0, 1.0), repeat=k)] if k <= 6 else []
    out = []

    def phases():
        return rng.uniform(0, 2 * np.pi, c)

    for v in vertices:
        if c:
            out.append((np.concatenate([v, np.zeros(c)]), np.concatenate([v, 2 * np.pi * np.ones(c)])))
        for i in range(k):
            w = v.copy()
            w[i] = -w[i]
            if v[i] < 0:
                ph = phases()
                out.append((np.concatenate([v, ph]), np.concatenate([w, ph])))
    while len(out) < n_segments + len(vertices):
        a = np.concatenate([rng.uniform(-1, 1, k), phases()])
        b = np.concatenate([rng.choice([-1.0, 1.0], k) * rng.uniform(0.5, 1, k), phases()])
        out.append((a, b))
    return out


def mixed_lower_bound(M: np.ndarray, structure: BlockStructure, *, n_segments: int = 24, grid: int = 48,
                      seed: int = 0) -> MuResult:
    """The segment search of the module notes: the best verified destabilising Δ with real δᵢ."""
    rng = np.random.default_rng(seed)
    directions = _complex_directions(M, structure)
    par = _Parametrisation(structure, directions)
    best = (0.0, None)
    floor = 1e-10 * max(float(np.linalg.norm(M, 2)), 1e-300)     # eigenvalues of a singular M at 0 give nothing
    for p0, p1 in _segments(par, rng, n_segments):
        for p, lam in _segment_crossings(M, par, p0, p1, grid, floor):
            if not np.isfinite(lam) or abs(lam) <= floor:
                continue
            Delta = par.Q(p) / lam
            size = float(np.linalg.norm(Delta, 2))
            residual = float(np.linalg.svd(np.eye(structure.m_rows) - M @ Delta, compute_uv=False)[-1])
            if size > 0 and residual <= 1e-8 * max(1.0, np.linalg.norm(M, 2) * size) and 1 / size > best[0]:
                best = (1 / size, (Delta, residual))
    info = {"segments": n_segments, "grid": grid, "seed": seed}
    if best[1] is None:
        return MuResult(value=0.0, D=None, bound="lower", method="segments", blocks=structure.as_array(),
                        certificate=info)
    Delta, residual = best[1]
    method = "segments"
    refined = refine_destabilising(M, structure, Delta)
    if refined is not None:
        Delta, residual = refined
        method = "segments + local refinement"
        info["refined_from"] = best[0]
    value = 1.0 / block_norm(structure, Delta)
    return MuResult(value=value, D=None, bound="lower", method=method, delta=Delta, residual=residual,
                    blocks=structure.as_array(), certificate=info)


def _complex_directions(M, structure: BlockStructure) -> list[np.ndarray]:
    """Unit directions of the complex blocks: from the power iteration with every block taken complex."""
    relaxed = as_structure(np.array([[b.rows, 0 if b.scalar else b.cols] for b in structure.blocks]))
    starts = [tuple(np.ones(structure.m_cols, dtype=complex) for _ in range(2))]
    value, delta, _ = power_iteration(M, relaxed, starts, max_iter=200)
    out = []
    for b, rs, cs in zip(structure.blocks, structure.row_slices, structure.col_slices):
        if b.real:
            out.append(None)
            continue
        block = delta[cs, rs] if value > 0 else np.eye(b.rows, b.cols, dtype=complex)
        norm = np.linalg.norm(block, 2)
        out.append(block / norm if norm > 0 else np.eye(b.rows, b.cols, dtype=complex))
    return out

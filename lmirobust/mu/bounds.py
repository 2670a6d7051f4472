"""Public μ bounds of a constant complex matrix: :func:`mu_upper_bound` and :func:`mu_lower_bound`."""

from __future__ import annotations

import dataclasses
import functools
import warnings

import numpy as np

from .. import _validation as checks
from .._validation import choice, complex_matrix
from ..exceptions import VerificationWarning
from ..lmi.mu import MuLmi, factors_from_x
from ..results import MuResult
from ..riccati.mu import fast_upper_bound, osborne_start
from ..verify import MU_TOL, compare_routes
from ..blocks import BlockStructure, as_structure
from .lower import power_iteration
from .mixed import mixed_lower_bound, mixed_upper_bound

__all__ = ["mu_upper_bound", "mu_lower_bound", "MU_TOL"]

#: Relative tolerance within which the LMI and fast upper bounds must agree.


def mu_upper_bound(M, blocks, *, method: str = "lmi", check: bool = True, start=None) -> MuResult:
    """D-scaling upper bound inf_D σ̄(D_L M D_R⁻¹) of the structured singular value (thesis 2.97).

    Parameters
    ----------
    M : array_like, shape (Σc, Σr)
        Complex matrix; block i owns cᵢ rows and rᵢ columns (``det(I − MΔ)``).
    blocks : array_like of [r, c] pairs
        MATLAB ``mussv`` convention: ``[r, c]`` full complex r×c block, ``[r, 0]`` repeated
        complex scalar δ·I_r, ``[-r, 0]`` repeated real scalar (mixed μ: the D-G bound of
        :mod:`lmirobust.mu.mixed`, both routes).
    method : {"lmi", "fast"}
        ``"lmi"``: the generalized-eigenvalue LMI Mᴴ X_L M ⪯ β² X_R (:mod:`lmirobust.lmi.mu`);
        ``"fast"``: Osborne balancing and BFGS on the log-scalings (:mod:`lmirobust.riccati.mu`).
    check : bool
        Also run the other route and record both in ``crosscheck``; the smaller (both are valid
        bounds) is returned, and a gap above :data:`MU_TOL` warns.
    start : ndarray, optional
        Warm start for the fast route (the ``certificate["params"]`` of a nearby result).

    Returns
    -------
    MuResult
        ``value`` and the scalings ``D`` (= D_L) and ``D_right``. One full block returns σ̄(M)
        with D = I, one repeated scalar block ρ(M) (both exact, ``method="exact"``).

    Raises
    ------
    DimensionError
        M is not (Σc)×(Σr), or the structure is malformed.
    AssumptionError
        NaN or Inf in M.

    Examples
    --------
    >>> import numpy as np
    >>> M = np.array([[1.0, 10.0], [0.1, 1.0]])
    >>> round(mu_upper_bound(M, [[1, 1], [1, 1]]).value, 6)   # D = diag(1, 10) balances M
    2.0
    """
    M = complex_matrix(M, "M")
    structure = as_structure(blocks)
    structure.check_matrix(M)
    choice(method, "method", ("lmi", "fast"))
    if structure.has_real:
        result = mixed_upper_bound(M, structure, method=method, check=check, tol=MU_TOL)
        if result.crosscheck is not None and not result.crosscheck.agree:
            warnings.warn(f"mixed μ upper bound: {result.crosscheck.summary()}; both are valid bounds and the "
                          "smaller is returned", VerificationWarning, stacklevel=2)
        return result
    exact = _exact_upper(M, structure)
    if exact is not None:
        return exact
    if not check:
        return _route(M, structure, method, start)
    fast = _route(M, structure, "fast", start)
    lmi = _route(M, structure, "lmi", start, fast=fast)     # preconditioned with the fast route's scaling
    cross = compare_routes(lmi, fast, tol=MU_TOL, quantity="μ upper bound", route="fast (Osborne + BFGS)")
    gap = cross.rel_gap
    if not cross.agree:
        warnings.warn(f"μ upper bound: LMI {lmi.value:.8g} and fast route {fast.value:.8g} differ by "
                      f"{gap:.1e} (tol {MU_TOL:.0e}); both are valid bounds and the smaller is returned",
                      VerificationWarning, stacklevel=2)
    best = min((lmi, fast), key=lambda r: r.value)
    return _with(best, crosscheck=cross)


def mu_lower_bound(M, blocks, *, n_random: int = 4, seed: int = 0, max_iter: int = 300) -> MuResult:
    """Lower bound of μ from the power iteration (Packard, Fan & Doyle), with the Δ that achieves it.

    One route, verified independently: a lower bound is its own certificate: the returned Δ* has σ̄(Δ*)
    = 1/value and MuResult.residual = σ_min(I − MΔ*) ≈ 0 (det(I − MΔ*) = 0); compare it with
    mu_upper_bound, which has two routes.

    Parameters
    ----------
    M, blocks
        As in :func:`mu_upper_bound`.
    n_random : int
        Random starts in addition to the start from the optimally scaled singular vectors.
    seed : int
        Seed of the random starts (the result is reproducible).
    max_iter : int
        Iteration bound per start; the bound is valid whether or not a start converged
        (``certificate["converged"]`` says).

    Returns
    -------
    MuResult
        ``value`` = ρ(MΔ) for the best unit structured Δ found; ``delta`` = Δ* with
        σ̄(Δ*) = 1/value and det(I − MΔ*) = 0; ``residual`` = σ_min(I − MΔ*).

    Examples
    --------
    >>> import numpy as np
    >>> M = np.array([[1.0, 10.0], [0.1, 1.0]])
    >>> round(mu_lower_bound(M, [[1, 1], [1, 1]]).value, 6)   # equals the upper bound here
    2.0
    """
    n_random, max_iter = checks.count(n_random, "n_random", minimum=0), checks.count(max_iter, "max_iter")
    seed = checks.seed(seed, "seed")
    M = complex_matrix(M, "M")
    structure = as_structure(blocks)
    structure.check_matrix(M)
    if structure.has_real:
        return mixed_lower_bound(M, structure, seed=seed, n_segments=max(8, 6 * n_random))
    _, D_left, D_right, _, _ = fast_upper_bound(M, structure)
    return lower_from_scaling(M, structure, D_left, D_right, n_random=n_random, seed=seed, max_iter=max_iter)


def lower_from_scaling(M, structure: BlockStructure, D_left, D_right, *, n_random: int = 4, seed: int = 0,
                       max_iter: int = 300) -> MuResult:
    """:func:`mu_lower_bound` started from a known (near-)optimal scaling (checked inputs)."""
    if structure.has_real:
        return mixed_lower_bound(M, structure, seed=seed, n_segments=max(8, 6 * n_random))
    rng = np.random.default_rng(seed)
    _, _, Vh = np.linalg.svd(D_left @ np.linalg.solve(D_right.T, M.T).T)
    v = Vh[0].conj()
    starts = [(np.linalg.solve(D_right, v), D_right.conj().T @ v)]
    for _ in range(n_random):
        starts.append(tuple(rng.standard_normal(structure.m_cols) + 1j * rng.standard_normal(structure.m_cols)
                            for _ in range(2)))
    value, delta, info = power_iteration(M, structure, starts, max_iter=max_iter)
    if value <= 0:
        return MuResult(value=0.0, D=None, bound="lower", method="power", blocks=structure.as_array(),
                        certificate=info)
    eigs = np.linalg.eigvals(M @ delta)
    lam = eigs[np.argmax(np.abs(eigs))]
    destabilising = delta / lam
    residual = float(np.linalg.svd(np.eye(structure.m_rows) - M @ destabilising, compute_uv=False)[-1])
    return MuResult(value=float(value), D=None, bound="lower", method="power", delta=destabilising,
                    residual=residual, blocks=structure.as_array(), certificate=info)


def _route(M, structure: BlockStructure, method: str, start, fast: MuResult | None = None) -> MuResult:
    """The bound by one route; the LMI route takes the fast route's result as preconditioner when given."""
    if method == "fast":
        value, D_left, D_right, params, info = fast_upper_bound(M, structure, start)
        D_left, D_right = structure.normalized(D_left, D_right)
        return MuResult(value=float(value), D=D_left, D_right=D_right, scaled_norm=float(value), bound="upper",
                        method="fast", blocks=structure.as_array(), certificate={"params": params, **info})
    # Precondition with a commuting scaling D0 and unit norm, so that the SDP sees entries of similar size
    # (M = [[0, 100], [0.01, 0]] fails in clarabel unscaled). The LMI optimum is unchanged: the commutant is
    # a group, so D·D0 ranges over it as D does. With repeated-scalar blocks D0 must be a full commuting
    # scaling, not a diagonal (Osborne) one: M = D M₀ D⁻¹ with an ill-conditioned D in the commutant made the
    # SDP stop at 27× the infimum (measured); D0 is then the fast route's multi-pass scaling.
    if structure.all_full:
        D0_left, D0_right = structure.scalings(structure.factors(osborne_start(M, structure)))
    elif fast is not None:
        D0_left, D0_right = fast.D, fast.D_right
    else:
        _, D0_left, D0_right, _, _ = fast_upper_bound(M, structure, start)
    M0 = D0_left @ np.linalg.solve(D0_right.T, M.T).T
    scale = float(np.linalg.norm(M0, 2))
    value, X, info = _compiled(structure).solve(M0 / scale, 1.0)
    D1_left, D1_right = structure.scalings(factors_from_x(X))
    D_left, D_right = structure.normalized(D1_left @ D0_left, D1_right @ D0_right)
    return MuResult(value=float(value) * scale, D=D_left, D_right=D_right, scaled_norm=_scaled(M, D_left, D_right),
                    bound="upper", method="lmi", blocks=structure.as_array(), solver=info["solver"],
                    certificate={"X": [x for x in X], "D0": (D0_left, D0_right), "iterations": info["iterations"],
                                 "gap": info["gap"]})


def _scaled(M, D_left, D_right) -> float:
    return float(np.linalg.norm(D_left @ np.linalg.solve(D_right.T, M.T).T, 2))


@functools.lru_cache(maxsize=32)
def _compiled_for(key: tuple) -> MuLmi:
    return MuLmi(as_structure(np.array(key, dtype=int).reshape(-1, 2)))


def _compiled(structure: BlockStructure) -> MuLmi:
    """One compiled LMI per block structure, reused across calls (and frequencies)."""
    return _compiled_for(tuple(structure.as_array().ravel().tolist()))


def _exact_upper(M, structure: BlockStructure) -> MuResult | None:
    if len(structure) != 1 and np.any(M):
        return None
    b = structure.blocks[0]
    I_left, I_right = np.eye(structure.m_rows), np.eye(structure.m_cols)
    if not np.any(M):
        value = 0.0
    elif b.scalar:
        value = float(np.max(np.abs(np.linalg.eigvals(M))))
    else:
        value = float(np.linalg.norm(M, 2))
    return MuResult(value=value, D=I_left, D_right=I_right, scaled_norm=float(np.linalg.norm(M, 2)),
                    bound="upper", method="exact", blocks=structure.as_array())


def _with(result: MuResult, **changes) -> MuResult:
    return dataclasses.replace(result, **changes)

"""The second route of the μ upper bound (``method="fast"``): Osborne balancing, then BFGS on log-scalings.

The ``riccati/`` package holds every non-SDP route; for μ that is this smooth optimisation of the same
bound the SDP of :mod:`lmirobust.lmi.mu` solves (there is no Riccati formula for μ).
Any commuting scaling D gives a valid bound μ(M) ≤ σ̄(D_L M D_R⁻¹), so this route
can only be conservative, never wrong; :mod:`lmirobust.lmi.mu` gives the optimum
and checks it.

Method
------
1. *Osborne balancing* of the matrix of block norms Fᵢⱼ = ‖M[rowsᵢ, colsⱼ]‖_F: the
   scalars dᵢ are updated to equalise the off-diagonal row and column norms of
   dᵢFᵢⱼ/dⱼ, which is the classical cheap approximation to the optimal D
   (Osborne 1960).
2. *BFGS* (``scipy.optimize.minimize``) on f = log σ̄²(D_L M D_R⁻¹) over the
   parameters of :meth:`BlockStructure.factors`. With the top singular triplet
   N v = σ u of N = D_L M D_R⁻¹, put x = D_R⁻¹v and y = Mx; then
   dσ² = yᴴ dX_L y − σ² xᴴ dX_R x (derivative of the generalized eigenvalue of
   (MᴴX_LM, X_R) with xᴴX_Rx = 1). For a full block with Xᵢ = e^{2tᵢ} this gives
   ∂σ²/∂tᵢ = 2e^{2tᵢ}(‖yᵢ‖² − σ²‖xᵢ‖²); for a scalar block with Xᵢ = LᵢLᵢᴴ and
   Gᵢ = yᵢyᵢᴴ − σ²xᵢxᵢᴴ, Hᵢ = GᵢLᵢ, the gradient with respect to the real and
   imaginary parts of Lᵢ is 2·Re Hᵢ and 2·Im Hᵢ. f is convex in log-d for full blocks
   but not smooth where σ̄ is multiple; BFGS copes well with such functions in
   practice (Lewis & Overton 2013), and the LMI route measures what is left.
"""

from __future__ import annotations

import numpy as np
import scipy.optimize

from ..blocks import BlockStructure

__all__ = ["osborne_start", "fast_upper_bound", "scaled_sigma"]

_OSBORNE_SWEEPS = 20


def osborne_start(M: np.ndarray, structure: BlockStructure) -> np.ndarray:
    """Initial scaling parameters from Osborne balancing of the block-norm matrix."""
    nb = len(structure)
    F = np.array([[np.linalg.norm(M[rs, cs]) for cs in structure.col_slices] for rs in structure.row_slices])
    np.fill_diagonal(F, 0.0)
    log_d = np.zeros(nb)
    if nb > 1:
        for _ in range(_OSBORNE_SWEEPS):
            for k in range(nb):
                d = np.exp(log_d)
                row = np.sum((d[k] * F[k, :] / d) ** 2)
                col = np.sum((d * F[:, k] / d[k]) ** 2)
                if row > 0 and col > 0:
                    log_d[k] += 0.25 * np.log(col / row)
        log_d -= log_d[-1]
    params, k = np.zeros(structure.n_params), 0
    for b, t in zip(structure.blocks, log_d):
        if b.scalar:
            params[k:k + b.rows] = t
        else:
            params[k] = t
        k += b.n_params
    return params


def scaled_sigma(M: np.ndarray, structure: BlockStructure, params: np.ndarray, *, scalings: bool = True):
    """σ̄(D_L M D_R⁻¹), its gradient in ``params``, and (D_L, D_R) (``None`` when ``scalings=False``)."""
    if structure.all_full:
        return _scaled_sigma_diagonal(M, structure, params, scalings)
    factors = structure.factors(params)
    D_left, D_right = structure.scalings(factors)
    N = D_left @ np.linalg.solve(D_right.T, M.T).T
    U, s, Vh = np.linalg.svd(N)
    sigma, v = s[0], Vh[0].conj()
    x = np.linalg.solve(D_right, v)
    grad = np.zeros(structure.n_params)
    scaling_gradient(structure, factors, x, M @ x, sigma ** 2, grad)
    return sigma, grad, (D_left, D_right)


def scaling_gradient(structure: BlockStructure, factors, x, y, value: float, grad: np.ndarray) -> int:
    """Fill ``grad[:k]`` with the derivative of the eigenvalue ``value`` of ``(MᴴX_LM, X_R)`` in the D parameters.

    ``x`` is its eigenvector (``xᴴX_Rx = 1``) and ``y = Mx`` (module docstring: ``dσ² = yᴴdX_Ly − σ²xᴴdX_Rx``);
    returns ``k``, the number of D parameters, where the D-G bound's G parameters start.
    """
    k = 0
    for b, L, rs, cs in zip(structure.blocks, factors, structure.row_slices, structure.col_slices):
        yi, xi = y[rs], x[cs]
        if not b.scalar:
            grad[k] = 2 * L[0, 0].real ** 2 * (np.vdot(yi, yi).real - value * np.vdot(xi, xi).real)
            k += 1
            continue
        r = b.rows
        H = (np.outer(yi, yi.conj()) - value * np.outer(xi, xi.conj())) @ L
        grad[k:k + r] = 2 * np.real(np.diag(H)) * np.real(np.diag(L))
        low = np.tril_indices(r, -1)
        n_low = len(low[0])
        grad[k + r:k + r + n_low] = 2 * H[low].real
        grad[k + r + n_low:k + r + 2 * n_low] = 2 * H[low].imag
        k += b.n_params
    return k


def _scaled_sigma_diagonal(M, structure: BlockStructure, params, scalings: bool):
    """The same for full blocks only, where D_L and D_R are diagonal: no solves, no block assembly."""
    d = np.exp(params)
    left, right = d[structure.row_block], d[structure.col_block]
    U, s, Vh = np.linalg.svd(left[:, None] * M / right[None, :])
    sigma = s[0]
    x = Vh[0].conj() / right
    y = M @ x
    nb = len(structure)
    grad = 2 * d ** 2 * (np.bincount(structure.row_block, np.abs(y) ** 2, nb)
                         - sigma ** 2 * np.bincount(structure.col_block, np.abs(x) ** 2, nb))
    pair = (np.diag(left).astype(complex), np.diag(right).astype(complex)) if scalings else None
    return sigma, grad, pair


def fast_upper_bound(M: np.ndarray, structure: BlockStructure, start: np.ndarray | None = None,
                     *, max_iter: int = 200, max_passes: int = 8) -> tuple[float, np.ndarray, np.ndarray, np.ndarray, dict]:
    """Minimise σ̄(D_L M D_R⁻¹) by BFGS from ``start`` (or the Osborne scaling), restarted on the scaled matrix.

    BFGS in the Cholesky parameters of a repeated-scalar block's full scaling stalls far
    from the optimum when ``M = D M₀ D⁻¹`` with an ill-conditioned commuting ``D`` (27× the
    infimum, measured): the parameterisation is badly scaled there.  Because the commutant is
    a group, ``μ`` and the infimum are the same for ``M₁ = D_L M D_R⁻¹`` as for ``M``; so after
    each BFGS pass the matrix is replaced by ``M₁`` and BFGS restarts from the Osborne scaling
    of ``M₁`` — the remaining optimal scaling is then near the identity, where the
    parameterisation is well conditioned.  The passes stop when one improves the bound by
    less than 1e-9 (relative) or after ``max_passes``; the scalings returned are the products.

    Returns
    -------
    value, D_left, D_right, params, info
        ``value`` = σ̄(D_L M D_R⁻¹) recomputed at the returned scaling (a valid bound
        whatever the optimiser did); ``params`` parameterise the product scaling (a warm
        start for a nearby matrix: products of the upper-triangular ``Lᴴ`` stay upper
        triangular); ``info`` has ``iterations``, ``passes`` and ``converged``.
    """
    value, D_left, D_right, params, info = _bfgs_pass(M, structure, start, max_iter)
    iterations, passes = info["iterations"], 1
    if structure.all_full:   # convex in log d, diagonal scalings: one pass reaches the infimum
        max_passes = 1
    while passes < max_passes and value > 0:
        M1 = D_left @ np.linalg.solve(D_right.T, M.T).T
        v1, dl, dr, p1, info1 = _bfgs_pass(M1, structure, None, max_iter)
        passes += 1
        iterations += info1["iterations"]
        if not v1 < value * (1 - 1e-9):
            break
        value, D_left, D_right, params, info = v1, dl @ D_left, dr @ D_right, p1, info1
    value = float(np.linalg.norm(D_left @ np.linalg.solve(D_right.T, M.T).T, 2))
    if passes > 1:
        params = params_from_scaling(structure, D_right)
    return value, D_left, D_right, params, {"iterations": iterations, "passes": passes,
                                            "converged": info["converged"]}


def params_from_scaling(structure: BlockStructure, D_right: np.ndarray) -> np.ndarray:
    """The parameters of :meth:`BlockStructure.factors` whose ``D_R`` is ``D_right`` (block upper triangular).

    Each block of ``D_right`` is ``Lᴴ`` with ``L`` lower triangular; a common phase of a
    diagonal entry is removed (it cancels in ``D_L M D_R⁻¹``).
    """
    params, k = np.zeros(structure.n_params), 0
    for b, cs in zip(structure.blocks, structure.col_slices):
        L = D_right[cs, cs].conj().T
        if not b.scalar:
            params[k] = np.log(abs(L[0, 0]))
            k += 1
            continue
        phase = np.diag(L) / np.abs(np.diag(L))
        L = L / phase[None, :]                      # L·diag(phase)⁻¹: D = Lᴴ gains a unitary left factor
        r = b.rows
        params[k:k + r] = np.log(np.abs(np.diag(L)))
        low = np.tril_indices(r, -1)
        n_low = len(low[0])
        params[k + r:k + r + n_low] = L[low].real
        params[k + r + n_low:k + r + 2 * n_low] = L[low].imag
        k += b.n_params
    return params


def _bfgs_pass(M, structure: BlockStructure, start, max_iter: int):
    """One BFGS minimisation of log σ̄² from ``start`` (or the Osborne scaling of ``M``)."""
    x0 = osborne_start(M, structure) if start is None else np.asarray(start, dtype=float)
    if structure.n_params == 1 or not np.any(M):
        sigma, _, (D_left, D_right) = scaled_sigma(M, structure, x0)
        return sigma, D_left, D_right, x0, {"iterations": 0, "converged": True}

    def objective(params):
        sigma, grad, _ = scaled_sigma(M, structure, params, scalings=False)
        if sigma == 0:
            return -np.inf, np.zeros_like(grad)
        return 2 * np.log(sigma), grad / sigma ** 2

    best = scipy.optimize.minimize(objective, x0, jac=True, method="BFGS",
                                   options={"maxiter": max_iter, "gtol": 1e-10})
    params = best.x if np.all(np.isfinite(best.x)) else x0
    sigma, _, (D_left, D_right) = scaled_sigma(M, structure, params)
    sigma0, _, scal0 = scaled_sigma(M, structure, x0)
    if sigma0 < sigma:
        sigma, (D_left, D_right), params = sigma0, scal0, x0
    return sigma, D_left, D_right, params, {"iterations": int(best.nit), "converged": bool(best.success)}

r"""The non-LMI route of the mixed-μ upper bound: quasi-Newton on the D-G scalings.

The bound of :mod:`lmirobust.blocks`: β²(D, G) = λ_max(H, X_R) with
H = MᴴX_LM + j(G_cM − MᴴG_cᴴ), minimised over the commuting scalings (parameters of
:meth:`BlockStructure.factors`, X = LLᴴ) and the Hermitian Gᵢ of the real blocks
(:func:`lmirobust.blocks.g_blocks_from_params`).  It is the smooth-optimisation counterpart
of the Young–Newlin–Doyle scalings: the same certificate, found by BFGS instead of their
descent on the Osborne-like form.

Gradient: with the top generalized eigenvector x (Hx = β²X_Rx, xᴴX_Rx = 1) and y = Mx,
dβ² = yᴴdX_Ly − β²·xᴴdX_Rx − 2 Im(xᴴ dG_c y), so the D part is the complex route's formula
(:mod:`lmirobust.riccati.mu`) with (x, y), and for a real block with entries of Gᵢ:
∂/∂g_kk = −2 Im(x̄_k y_k), and for g_kl = a + jb (k < l, g_lk = a − jb)
∂/∂a = −2 Im(x̄_k y_l + x̄_l y_k), ∂/∂b = −2 Im(j x̄_k y_l − j x̄_l y_k).
β² is not smooth where the top eigenvalue is multiple; BFGS copes in practice and the LMI
route (:mod:`lmirobust.lmi.mixed_mu`) measures what is left.  Any (D, G) gives a valid bound:
the value returned is recomputed from the returned matrices.

Start: the complex-μ scaling of :func:`lmirobust.riccati.mu.fast_upper_bound` (G = 0, a
valid mixed bound), as a similarity, so that the BFGS parameters start at the identity.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg
import scipy.optimize

from ..blocks import (BlockStructure, dg_bound, g_blocks_from_params, g_embedding, hermitian_parts, n_g_params,
                      transformed)
from .mu import fast_upper_bound, scaling_gradient

__all__ = ["mixed_fast_upper_bound"]


def _eig(M, structure: BlockStructure, params):
    """Generalized eigenvalues and eigenvectors of (H, X_R) and the factors at ``params``."""
    nd = structure.n_params
    factors = structure.factors(params[:nd])
    D_left, D_right = structure.scalings(factors)
    X_left, X_right = D_left.conj().T @ D_left, D_right.conj().T @ D_right
    Gc = g_embedding(structure, g_blocks_from_params(structure, params[nd:]))
    w, V = scipy.linalg.eigh(hermitian_parts(M, X_left, Gc), X_right)
    return w, V, factors


def _objective(M, structure: BlockStructure, params):
    """max(β², 0) and its gradient in ``params = [D parameters, G parameters]``.

    β² itself is unbounded below when the bound is 0 (G → ∞); below 0 nothing is gained, so the
    objective is flat there.  Parameters whose scaling is numerically singular are rejected
    with an infinite value (the line search steps back).
    """
    try:
        w, V, factors = _eig(M, structure, params)
    except (np.linalg.LinAlgError, ValueError):
        return np.inf, np.zeros(params.size)
    if not np.isfinite(w[-1]):
        return np.inf, np.zeros(params.size)
    if w[-1] <= 0:
        return 0.0, np.zeros(params.size)
    return float(w[-1]), _gradient(M, structure, params, factors, float(w[-1]), V[:, -1])


def _gradient(M, structure: BlockStructure, params, factors, value, x):
    """The gradient of the eigenvalue ``value`` with eigenvector ``x`` (xᴴX_Rx = 1) in ``params``."""
    y = M @ x
    grad = np.zeros(params.size)
    k = scaling_gradient(structure, factors, x, y, value, grad)
    for b, rs, cs in zip(structure.blocks, structure.row_slices, structure.col_slices):
        if not b.real:
            continue
        xi, yi = x[cs], y[rs]
        r = b.rows
        grad[k:k + r] = -2 * np.imag(xi.conj() * yi)
        upper = np.triu_indices(r, 1)
        n_up = len(upper[0])
        kk, ll = upper
        cross = xi[kk].conj() * yi[ll]
        back = xi[ll].conj() * yi[kk]
        grad[k + r:k + r + n_up] = -2 * np.imag(cross + back)
        grad[k + r + n_up:k + r + 2 * n_up] = -2 * np.imag(1j * cross - 1j * back)
        k += b.rows ** 2
    return grad


def _certificate(structure, params):
    nd = structure.n_params
    D_left, D_right = structure.scalings(structure.factors(params[:nd]))
    Gc = g_embedding(structure, g_blocks_from_params(structure, params[nd:]))
    return D_left.conj().T @ D_left, D_right.conj().T @ D_right, Gc


class _Reached(Exception):
    """Raised inside the objective when the bound is below the target: the search can stop."""

    def __init__(self, params):
        super().__init__()
        self.params = params


def mixed_fast_upper_bound(M: np.ndarray, structure: BlockStructure, *, max_iter: int = 300, max_passes: int = 4,
                           target: float | None = None):
    """Minimise the D-G bound by BFGS after a complex-μ preconditioning, restarted on the rescaled matrix.

    With ``target`` the search stops as soon as a certificate proves a bound below it (a
    feasibility test μ < target, as the robust-stability certification needs), and the value
    returned is that of the certificate, recomputed.

    Returns
    -------
    value, (X_left, X_right, G_c), info
        ``value`` = :func:`lmirobust.blocks.dg_bound` recomputed at the returned certificate (a valid
        bound whatever the optimiser did); ``info`` has ``iterations``, ``passes``, ``converged``,
        ``complex_bound`` (the G = 0 value it started from) and ``complex_scaling`` (its D_L, D_R).
    """
    complex_value, D_left, D_right, _, _ = fast_upper_bound(M, structure)
    XL, XR = D_left.conj().T @ D_left, D_right.conj().T @ D_right
    Gc = np.zeros((structure.m_cols, structure.m_rows), dtype=complex)
    best = (dg_bound(M, structure, XL, XR, Gc), (XL, XR, Gc))
    total, passes, converged = 0, 0, False
    n = structure.n_params + n_g_params(structure)
    start_info = {"complex_bound": complex_value, "complex_scaling": (D_left, D_right)}
    if complex_value == 0 or n_g_params(structure) == 0 or (target is not None and best[0] < target):
        return best[0], best[1], {"iterations": 0, "passes": 0, "converged": True, **start_info}
    DL, DR, G0 = D_left, D_right, Gc
    for passes in range(1, max_passes + 1):
        M1 = DL @ np.linalg.solve(DR.T, M.T).T
        scale = float(np.linalg.norm(M1, 2)) or 1.0
        M1 = M1 / scale
        # G of the current certificate in the coordinates of M1 (inverse of dg.transformed)
        G1 = np.linalg.solve(DR.conj().T, np.linalg.solve(DL.T, G0.T).T) / scale
        start = np.concatenate([np.zeros(structure.n_params), _g_params(structure, G1)])

        goal = None if target is None else (target / scale) ** 2 * (1 - 1e-6)

        def objective(p):
            value, grad = _objective(M1, structure, p)
            if goal is not None and value < goal:
                raise _Reached(p.copy())
            return value, grad

        try:
            start = _g_ray(M1, structure, objective, start)
            res = scipy.optimize.minimize(objective, start, jac=True, method="BFGS",
                                          options={"maxiter": max_iter, "gtol": 1e-11})
            total += int(res.nit)
            converged = bool(res.success)
            p = res.x if np.all(np.isfinite(res.x)) else start
        except _Reached as reached:
            p, converged = reached.params, True
        X1L, X1R, G1c = _certificate(structure, p)
        XL, XR, Gc = transformed(DL, DR, X1L, X1R, G1c, scale)
        value = dg_bound(M, structure, XL, XR, Gc)
        if not value < best[0] * (1 - 1e-8):
            break
        best = (value, (XL, XR, Gc))
        D1L, D1R = structure.scalings(structure.factors(p[:structure.n_params]))
        DL, DR, G0 = D1L @ DL, D1R @ DR, Gc
    return best[0], best[1], {"iterations": total, "passes": passes, "converged": converged, "n_params": n,
                              **start_info}


def _g_ray(M, structure: BlockStructure, objective, start: np.ndarray) -> np.ndarray:
    """The best point of a log-spaced search along a G descent direction from ``start`` (steps 1e-3 … 1e6).

    Where the infimum needs a large G (M = (1 + jε)I with two real blocks: μ = 0 is reached
    only as G ~ 1/ε grows, and the top eigenvalue is double at G = 0) BFGS from G = 0 does
    not move (measured: stuck at the complex bound).  The direction is minus the sum of the G
    gradients of every eigenvalue in the top cluster (one eigenvector's gradient leaves the
    others where they are), and one coarse line search along it puts BFGS where the descent
    is informative.
    """
    nd = structure.n_params
    w, V, factors = _eig(M, structure, start)
    top = w[-1]
    cluster = np.flatnonzero(w >= top - 1e-6 * max(abs(top), 1e-300))
    value = float(top)
    grad = sum(_gradient(M, structure, start, factors, float(w[j]), V[:, j]) for j in cluster)
    direction = np.zeros_like(start)
    direction[nd:] = -grad[nd:]
    norm = np.linalg.norm(direction)
    if norm == 0:
        return start
    direction /= norm
    best, best_value = start, value
    for alpha in np.logspace(-3, 6, 28):
        trial = start + alpha * direction
        v = objective(trial)[0]
        if v < best_value:
            best, best_value = trial, v
    return best


def _g_params(structure: BlockStructure, Gc: np.ndarray) -> np.ndarray:
    """Parameters of the real blocks' G from an embedded G_c (its Hermitian part on each real block)."""
    out = []
    for b, rs, cs in zip(structure.blocks, structure.row_slices, structure.col_slices):
        if not b.real:
            continue
        G = Gc[cs, rs]
        G = (G + G.conj().T) / 2
        r = b.rows
        upper = np.triu_indices(r, 1)
        out += [np.real(np.diag(G)), G[upper].real, G[upper].imag]
    return np.concatenate(out) if out else np.zeros(0)

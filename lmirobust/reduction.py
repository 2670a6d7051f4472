r"""Discrete-time model reduction (thesis chapter 6): balanced truncation, singular perturbation, coprime factors.

Balancing (square-root method, Laub et al. 1987; thesis 6.30–6.36)
-------------------------------------------------------------------
With Hammarling Cholesky factors ``W_c = R_cᵀR_c``, ``W_o = R_oᵀR_o``
(:mod:`lmirobust.gramians`) and the SVD ``R_o R_cᵀ = U Σ Vᵀ`` (``Σ`` = the Hankel
singular values), ``T = R_cᵀ V Σ^{-1/2}`` and ``T⁻¹ = Σ^{-1/2} Uᵀ R_o`` balance
the system.  Only the states with ``σ_i > n·eps·σ₁`` are ever balanced (the
rest are non-minimal and removed first, with error ≤ 2Σ of their σ), so
``Σ^{-1/2}`` stays bounded even for Hankel values down to 1e-25 (thesis
Table 6.1): nothing is formed from ``BBᵀ`` or ``CᵀC`` and no inverse of a
singular Gramian is needed.

Singular perturbation (thesis 6.15, 6.49–6.50)
-----------------------------------------------
Partition the balanced realization after the ``r`` kept states.  Setting
``x₂(k+1) = x₂(k)`` (the fast states at steady state) gives

.. math::
    A_r = A_{11} + A_{12}(I − A_{22})^{-1}A_{21},\ B_r = B_1 + A_{12}(I − A_{22})^{-1}B_2,

.. math::
    C_r = C_1 + C_2(I − A_{22})^{-1}A_{21},\ D_r = D + C_2(I − A_{22})^{-1}B_2,

which keeps the gain at ``z = 1`` exactly (Lemma 6.2.2) and satisfies the same
bound ``‖G − G_r‖∞ ≤ 2Σσ_{r+1..n}`` as truncation.

Frequency-weighted balancing (Enns 1984)
-----------------------------------------
With an output weight ``W_o`` (the error is seen through it as ``W_o(G − G_r)``) the observability
Gramian is the leading ``n × n`` block of the Gramian of the cascade ``W_o G``,
``A_c = [[A, 0], [B_w C, A_w]]``, ``C_c = [D_w C, C_w]``; with an input weight ``W_i``
(``(G − G_r)W_i``) the controllability Gramian is the leading block of that of ``G W_i``,
``A_c = [[A, B C_w], [0, A_w]]``, ``B_c = [B D_w; B_w]``.  The leading block of ``FᵀF`` is
``F[:, :n]ᵀF[:, :n]``, so the Hammarling factor of the cascade gives a factor of the block without
forming it, and the square-root balancing above runs unchanged on the (non-square) factors.  The
weighted Hankel values carry no a-priori bound and, with a weight, neither truncation nor singular
perturbation is guaranteed to keep the reduced model stable: the result is checked and an unstable
one is a typed error.  Written here because neither scipy nor python-control has it (SLICOT's
``AB09ID`` does; slycot is only an optional extra).

Coprime-factor reduction (§6.4, 6.78–6.81)
------------------------------------------
``G = M⁻¹N`` with the normalized left coprime factors from the filter DARE
(Walker 1990): ``Z = AZAᵀ + BBᵀ − LΛ⁻¹Lᵀ``, ``L = AZCᵀ + BDᵀ``,
``Λ = I + DDᵀ + CZCᵀ``, ``H = −LΛ⁻¹``, ``V = Λ^{-1/2}``,
``[N M] = (A + HC, [B + HD, H], VC, [VD, V])`` — stable whatever ``G`` is.
``[N M]`` is reduced by balancing and ``G_r = M_r⁻¹N_r``; the bound (6.78)
``‖[N − N_r, M − M_r]‖∞ ≤ 2Σσ_{r+1..n}([N M])`` is reported.
"""

from __future__ import annotations

import control
import numpy as np

from . import _validation as checks
from .exceptions import AssumptionError, DimensionError, InvalidOptionError
from .gramians import _scaled, _stable, gramian_factors, hankel_singular_values, stein_cholesky
from .results import ReductionResult
from .ncf import normalized_lcf
from .riccati.norms import hinf_bracket
from .systems import spectral_radius

__all__ = ["hankel_singular_values", "balred", "ncf_reduce"]


def _svd_of_factors(ss, weights=(None, None)):
    Rc, Ro = _weighted_factors(ss, *weights) if any(w is not None for w in weights) else gramian_factors(ss)
    U, hsv, Vt = np.linalg.svd(Ro @ Rc.T, full_matrices=False)
    n = Rc.shape[1]                       # weighted factors have more rows than states: rank ≤ n
    return Rc, Ro, U[:, :n], hsv[:n], Vt[:n].T


def _weighted_factors(ss, output_weight, input_weight):
    """Factors ``(F_c, F_o)`` of the weighted Gramians (module docstring, Enns 1984): ``W = F[:, :n]ᵀF[:, :n]``."""
    A, B, C = (np.asarray(M, dtype=float) for M in (ss.A, ss.B, ss.C))
    n = A.shape[0]
    Ac, Bc = A, B
    if input_weight is not None:
        Aw, Bw, Cw, Dw = (np.asarray(M, dtype=float) for M in (input_weight.A, input_weight.B, input_weight.C,
                                                                 input_weight.D))
        Ac = np.block([[A, B @ Cw], [np.zeros((Aw.shape[0], n)), Aw]])
        Bc = np.vstack([B @ Dw, Bw])
    Ao, Co = A, C
    if output_weight is not None:
        Aw, Bw, Cw, Dw = (np.asarray(M, dtype=float) for M in (output_weight.A, output_weight.B, output_weight.C,
                                                                 output_weight.D))
        Ao = np.block([[A, np.zeros((n, Aw.shape[0]))], [Bw @ C, Aw]])
        Co = np.hstack([Dw @ C, Cw])
    return stein_cholesky(Ac.T, Bc.T)[:, :n], stein_cholesky(Ao, Co)[:, :n]


def _weight(W, name, ss, rows=None, cols=None):
    """A weight as a stable discrete system on the sample time of ``ss`` (``None`` stays ``None``)."""
    if W is None:
        return None
    if isinstance(W, np.ndarray) or np.isscalar(W):
        W = control.ss(np.zeros((0, 0)), np.zeros((0, np.atleast_2d(W).shape[1])),
                       np.zeros((np.atleast_2d(W).shape[0], 0)), np.atleast_2d(W), ss.dt)
    W = checks.discrete_system(W, name)
    checks.same_timebase(("sys", ss), (name, W))
    if W.nstates and spectral_radius(W.A) >= 1.0:
        raise AssumptionError(f"{name} is not stable (spectral radius {spectral_radius(W.A):.6g}): the weighted "
                              "Gramians exist only for stable weights")
    if rows is not None and W.ninputs != rows:
        raise DimensionError(f"{name} has {W.ninputs} inputs but sys has {rows} outputs: the output weight "
                             "filters the outputs of sys")
    if cols is not None and W.noutputs != cols:
        raise DimensionError(f"{name} has {W.noutputs} outputs but sys has {cols} inputs: the input weight "
                             "drives the inputs of sys")
    return W


def _balanced(ss, m, factors):
    """Balanced realization of the ``m`` leading states (those with σ > n·eps·σ₁), from ``_svd_of_factors``."""
    Rc, Ro, U, hsv, V = factors
    root = 1.0 / np.sqrt(hsv[:m])
    T = Rc.T @ V[:, :m] * root[None, :]
    Ti = root[:, None] * U[:, :m].T @ Ro
    A, B, C, D = (np.asarray(M, dtype=float) for M in (ss.A, ss.B, ss.C, ss.D))
    return Ti @ A @ T, Ti @ B, C @ T, D, hsv


def _spa(A, B, C, D, r):
    A11, A12, A21, A22 = A[:r, :r], A[:r, r:], A[r:, :r], A[r:, r:]
    B1, B2, C1, C2 = B[:r], B[r:], C[:, :r], C[:, r:]
    E = np.eye(A22.shape[0]) - A22
    X = np.linalg.solve(E, np.hstack([A21, B2]))
    XA, XB = X[:, :r], X[:, r:]
    return A11 + A12 @ XA, B1 + A12 @ XB, C1 + C2 @ XA, D + C2 @ XB


def _order(hsv, order, tol):
    n = hsv.size
    if (order is None) == (tol is None):
        raise DimensionError("give exactly one of order= and tol=")
    if order is not None:
        if isinstance(order, bool) or not isinstance(order, (int, np.integer)) or not 0 <= order <= n:
            raise DimensionError(f"order={order!r} must be an integer between 0 and the number of states {n}")
        return int(order)
    tol = checks.positive_float(tol, "tol")
    tails = 2.0 * np.concatenate([np.cumsum(hsv[::-1])[::-1], [0.0]])   # tails[r] = 2·Σ σ_{r+1..n}
    return int(np.argmax(tails <= tol))


def _reduce_stable(ss, order, method, tol, weights=(None, None), rtol=None):
    """``(reduced, hsv, bound, error, floor)``; errors ``‖G − G_r‖∞`` by the pencil (:func:`_error`).

    ``floor`` is ``‖G − G_min‖∞`` for the balanced realization ``G_min`` of the numerically
    minimal states (``σ_i > n·eps·σ₁``): the error of the balancing itself.  By the triangle
    inequality ``‖G − G_r‖∞ ≤ floor + ‖G_min − G_r‖∞ ≤ floor + 2Σσ_{r+1..n}``.  It is measured
    only when the achieved error exceeds the a-priori bound (a second pencil, on ``n + minimal``
    states), and is ``None`` when the bound alone already covers the error.
    """
    checks.choice(method, "method", ("spa", "truncate"))
    weighted = any(w is not None for w in weights)
    if rtol is not None and (tol is not None or order is not None):
        raise DimensionError("give exactly one of order=, tol= and rtol=")
    if weighted and (tol is not None or rtol is not None):
        given = "tol=" if tol is not None else "rtol="
        raise InvalidOptionError(f"{given} chooses the order from the a-priori bound, which a weighted reduction "
                                 "does not have: give order=")
    n = ss.nstates
    if n == 0:
        return ss, np.zeros(0), 0.0, 0.0, None
    ss = _scaled(ss)
    factors = _svd_of_factors(ss, weights)
    hsv = factors[3]
    if rtol is not None:
        tol = max(checks.positive_float(rtol, "rtol") * float(hsv[0]), np.finfo(float).tiny)
    r = _order(hsv, order, tol)
    minimal = int(np.sum(hsv > n * np.finfo(float).eps * hsv[0])) if hsv[0] > 0 else 0
    bound = np.inf if weighted else float(2.0 * np.sum(hsv[r:]))
    keep = min(r, minimal)
    A, B, C, D, _ = _balanced(ss, minimal, factors)
    if method == "spa" and keep < minimal:
        Ar, Br, Cr, Dr = _spa(A, B, C, D, keep)
    else:
        Ar, Br, Cr, Dr = A[:keep, :keep], B[:keep], C[:, :keep], D
    if weighted and keep and spectral_radius(Ar) >= 1.0:
        raise AssumptionError(f"the weighted reduction to {keep} states is unstable (spectral radius "
                              f"{spectral_radius(Ar):.6g}): frequency-weighted balancing does not guarantee "
                              "stability; try another order or weight")
    reduced = control.StateSpace(Ar, Br, Cr, Dr, ss.dt)
    given = tuple(np.asarray(M, dtype=float) for M in (ss.A, ss.B, ss.C, ss.D))
    error = _error(given, (Ar, Br, Cr, Dr))
    floor = None
    if error > bound:
        floor = error if keep == minimal else _error(given, (A, B, C, D))
    return reduced, hsv, bound, error, floor


def _error(full, reduced) -> float:
    """``‖G − G_r‖∞`` for the system as given (up to a power-of-2 state scaling) and its reduction.

    The error system ``diag(A, A_r), [B; B_r], [C, −C_r], D − D_r`` is Gramian-balanced
    inside :func:`lmirobust.riccati.norms.hinf_bracket`: its kept states nearly cancel
    against their copies in ``G_r``, and a pencil built on such a realization misses the
    peak (4× low on a 5-state SISO reduction to 1 state, measured) unless the cancelling
    directions are balanced away.  ``G`` enters as given, not in its balanced form, so the
    error includes the rounding of the balancing itself (1e-10·‖G‖ with a pole at
    ``1 − 1e-4``, measured) — the error a user of ``G_r`` in place of ``G`` sees.
    """
    (A, B, C, D), (Ar, Br, Cr, Dr) = full, reduced
    if A.shape[0] == 0:
        return float(np.linalg.norm(D - Dr, 2)) if D.size else 0.0
    Ae = np.block([[A, np.zeros((A.shape[0], Ar.shape[0]))], [np.zeros((Ar.shape[0], A.shape[0])), Ar]])
    return hinf_bracket(Ae, np.vstack([B, Br]), np.hstack([C, -Cr]), D - Dr)[0]


def balred(sys, order: int | None = None, method: str = "spa", *, tol: float | None = None,
           rtol: float | None = None, output_weight=None, input_weight=None) -> ReductionResult:
    """Balanced reduction of a stable discrete system: singular perturbation (default) or truncation.

    One route, verified independently: the result's ``error`` is the achieved H∞ error recomputed by the
    pencil and checked against the a-priori bound 2·Σ tail σ (ReductionResult.error_bound).

    Parameters
    ----------
    sys : system
        Stable discrete-time system (``AssumptionError`` otherwise, pointing to :func:`ncf_reduce`).
    order : int, optional
        Order of the reduced model.
    method : {"spa", "truncate"}
        ``"spa"`` keeps the DC gain (``z = 1``) exactly; ``"truncate"`` is exact at ``z = ∞``.
    tol : float, optional
        Instead of ``order``: the smallest order whose bound ``2·Σσ_tail`` is ≤ ``tol`` (unweighted only).
    rtol : float, optional
        As ``tol``, relative to the largest Hankel singular value σ₁ (``tol = rtol·σ₁``, from the same
        Gramians: no second balancing to learn σ₁).
    output_weight, input_weight : system or array_like, optional
        Stable weights (MATLAB's ``balredOptions('OutputWeight', 'InputWeight')``): the states are
        balanced for the error seen as ``W_o(G − G_r)W_i`` (Enns; module docstring).  Use them when
        the reduced system works through a known map, e.g. a controller seen through its plant.

    Returns
    -------
    ReductionResult
        ``reduced``, ``hsv``, ``error_bound`` (``2·Σσ_{r+1..n}``), ``error``
        (the achieved H∞ error by the pencil routine) and, when the error exceeds the
        a-priori bound (only rounding-level states removed), ``error_floor``: the
        measured error of the balancing itself, so that ``error ≤ bound``
        (``error_bound + error_floor``) always holds.  With weights: ``hsv`` are the weighted
        Hankel values, ``error_bound`` is ``inf`` (there is no a-priori bound), ``error`` is still
        the unweighted ``‖G − G_r‖∞`` and ``weighted_error`` is ``‖W_o(G − G_r)W_i‖∞``.

    Raises
    ------
    AssumptionError
        ``sys`` or a weight is not stable; a weighted reduction came out unstable.
    InvalidOptionError
        ``tol=`` with weights.

    Examples
    --------
    >>> import control, lmirobust as lr
    >>> G = control.ss(control.tf([1, 0.5], [1, -1.2, 0.35], 0.1))
    >>> res = lr.balred(G, 1)
    >>> res.error <= res.bound
    True
    """
    ss = _stable(sys)
    weights = (_weight(output_weight, "output_weight", ss, rows=ss.noutputs),
               _weight(input_weight, "input_weight", ss, cols=ss.ninputs))
    reduced, hsv, bound, error, floor = _reduce_stable(ss, order, method, tol, weights, rtol)
    if all(w is None for w in weights):
        return ReductionResult(reduced, hsv, bound, error, method, error_floor=floor)
    return ReductionResult(reduced, hsv, bound, error, f"weighted-{method}",
                           weighted_error=_weighted_error(ss, reduced, *weights))


def _weighted_error(ss, reduced, output_weight, input_weight) -> float:
    """``‖W_o(G − G_r)W_i‖∞`` by the pencil routine (on the cascade, Gramian-balanced inside)."""
    E = control.ss(ss) - control.ss(reduced)
    if output_weight is not None:
        E = control.ss(output_weight) * E
    if input_weight is not None:
        E = E * control.ss(input_weight)
    A, B, C, D = (np.asarray(M, dtype=float) for M in (E.A, E.B, E.C, E.D))
    if A.shape[0] == 0:
        return float(np.linalg.norm(D, 2)) if D.size else 0.0
    return hinf_bracket(A, B, C, D)[0]


#: ``M_r``'s feedthrough is refused beyond this condition number: ``M_r⁻¹`` would amplify rounding by as much.
SINGULAR_FACTOR_COND = 1e8


def _check_reduced_factors(error, Dm, hsv, order):
    """Refuse reduced factors that define no usable system (:func:`ncf_reduce`'s Raises).

    ``[N M]`` is co-inner (``‖[N M]‖∞ = 1``), so a factor error of 1 or more means ``[N_r M_r]`` may be
    anything, ``M_r`` singular included: ``M_r⁻¹N_r`` is then no approximation, whatever its numbers.  The
    lowest order whose a-priori bound ``2Σ_{k>r}σ_k`` is below 1 is named in the message.
    """
    cond = float(np.linalg.cond(Dm)) if Dm.size else 1.0
    if error < 1.0 and cond <= SINGULAR_FACTOR_COND:
        return
    tails = 2.0 * np.concatenate([np.cumsum(hsv[::-1])[::-1], [0.0]])
    safe = int(np.argmax(tails < 1.0))
    why = (f"the factor error ‖[N − N_r, M − M_r]‖∞ = {error:.4g} is not below 1 (the normalized factors "
           "have norm 1, so the reduced ones need not describe the system at all)" if error >= 1.0 else
           f"the reduced factor M_r is singular at infinity (its feedthrough has condition number {cond:.3g}), "
           "so M_r⁻¹N_r has a feedthrough that amplifies rounding by as much")
    raise InvalidOptionError(f"ncf_reduce to order {order}: {why}; the lowest order whose a-priori factor "
                             f"bound is below 1 is {safe} (bound {tails[safe]:.4g}): ask for order >= {safe}")


def ncf_reduce(sys, order: int | None = None, method: str = "spa", *, tol: float | None = None) -> ReductionResult:
    """Reduce any discrete system (stable or not, minimal or not) through its normalized left coprime factors.

    One route, verified independently: the factor error is recomputed by the pencil and checked against
    the a-priori bound (ReductionResult.error, .error_bound).

    Parameters
    ----------
    sys : system
    order, method, tol
        As in :func:`balred`, applied to ``[N M]``.

    Returns
    -------
    ReductionResult
        ``reduced = M_r⁻¹N_r``; ``hsv`` of ``[N M]``; ``error_bound`` is the
        factor bound (6.78) on ``‖[N − N_r, M − M_r]‖∞`` and ``error`` its achieved
        value; ``factors = {"N", "M", "N_r", "M_r"}``.

    Raises
    ------
    InvalidOptionError
        The achieved factor error is 1 or more, or ``M_r`` is singular at infinity (condition number of
        its feedthrough above :data:`SINGULAR_FACTOR_COND`): the message names the lowest order whose
        a-priori bound is below 1.
    """
    ss = checks.discrete_system(sys)
    N, M, NM = normalized_lcf(ss)[:3]
    NMr, hsv, bound, error, floor = _reduce_stable(NM, order, method, tol)
    m = ss.ninputs
    Ar, Br, Cr, Dr = (np.asarray(X, dtype=float) for X in (NMr.A, NMr.B, NMr.C, NMr.D))
    Bn, Bm, Dn, Dm = Br[:, :m], Br[:, m:], Dr[:, :m], Dr[:, m:]
    _check_reduced_factors(error, Dm, hsv, NMr.nstates)
    Dmi = np.linalg.inv(Dm)
    reduced = control.StateSpace(Ar - Bm @ Dmi @ Cr, Bn - Bm @ Dmi @ Dn, Dmi @ Cr, Dmi @ Dn, ss.dt)
    Nr = control.StateSpace(Ar, Bn, Cr, Dn, ss.dt)
    Mr = control.StateSpace(Ar, Bm, Cr, Dm, ss.dt)
    return ReductionResult(reduced, hsv, bound, error, f"ncf-{method}", {"N": N, "M": M, "N_r": Nr, "M_r": Mr},
                           error_floor=floor)

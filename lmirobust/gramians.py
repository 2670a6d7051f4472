r"""Cholesky factors of discrete Gramians, computed directly (Hammarling 1982; thesis §6.3, 6.56–6.67).

``W_o`` solves ``AᵀW_oA − W_o + CᵀC = 0`` and ``W_c`` solves ``AW_cAᵀ − W_c + BBᵀ = 0``.
Forming ``CᵀC`` squares the condition number and loses every Hankel singular
value below ``sqrt(eps)·σ₁``; Hammarling's method works on ``C`` itself and
returns an upper-triangular ``R`` with ``W = RᵀR``.  scipy has no such routine
(``scipy.linalg.solve_discrete_lyapunov`` returns ``W``), so it is written here;
SLICOT's ``SB03OD`` is the same method and serves as the test oracle.

Algorithm (complex Schur form; derivation for ``SᴴXS − X + RᴴR = 0``)
----------------------------------------------------------------------
With ``A = U S Uᴴ`` (``S`` upper triangular) and ``R`` the triangular factor of
``QR(C U)``, ``X = Uᴴ W_o U`` satisfies ``SᴴXS − X + RᴴR = 0``.  Write
``S = [[λ, s], [0, S₂]]``, ``R = [[r₁₁, r₁₂], [0, R₂₂]]`` (``r₁₁ ≥ 0``) and look for
``X = YᴴY`` with ``Y = [[y, z], [0, Y₂]]``:

* (1,1) block: ``(|λ|² − 1)y² + r₁₁² = 0``, so ``y = r₁₁/α`` with ``α = sqrt(1 − |λ|²)``;
* (1,2) block: with ``v = y s + z S₂`` it reads ``z = λ̄ v + α r₁₂``, hence
  ``v (I − λ̄ S₂) = y s + α r₁₂ S₂`` (a triangular solve, no division by ``y``);
* (2,2) block: ``S₂ᴴ(Y₂ᴴY₂)S₂ − Y₂ᴴY₂ + R₂₂ᴴR₂₂ + uᴴu = 0`` with ``u = α v − λ r₁₂``
  (expanding ``r₁₂ᴴr₁₂ + vᴴv − zᴴz`` with ``α² = 1 − |λ|²`` gives exactly ``uᴴu``),
  so the same step repeats on ``S₂`` with the triangular factor of ``[R₂₂; u]``.

The triangular factor of ``[R₂₂; u]`` is a rank-one update of ``R₂₂``
(``scipy.linalg.qr_insert``, Givens rotations, O(m²)), so the sweep costs O(n³) in all.
Every quantity is a sum of squares: nothing cancels, and tiny Hankel values
keep their relative accuracy.  Finally ``W_o = (YUᴴ)ᴴ(YUᴴ)``; a real triangular
factor follows from the QR decomposition of ``[Re(YUᴴ); Im(YUᴴ)]``.
"""

from __future__ import annotations

import control
import numpy as np
import scipy.linalg as sla

from . import _validation as checks
from ._frequency import balanced_matrices
from .exceptions import AssumptionError
from .systems import spectral_radius

__all__ = ["stein_cholesky", "stein_factors", "gramian_factors", "hankel_singular_values"]


def _triangular_factor(M) -> np.ndarray:
    """Upper-triangular ``R`` with ``RᴴR = MᴴM`` (square, zero-padded), first column made real ≥ 0."""
    n = M.shape[1]
    if M.shape[0] == 0:
        return np.zeros((n, n), dtype=M.dtype)
    R = sla.qr(M, mode="r")[0]
    R = np.vstack([R, np.zeros((max(n - R.shape[0], 0), n), dtype=R.dtype)])[:n]
    return R


#: LAPACK's triangular solve, called directly: the scipy wrapper's checks cost more than the solve here.
_trtrs = sla.get_lapack_funcs("trtrs", dtype=complex)


def _append_row(R, u) -> np.ndarray:
    """Triangular factor of ``[R; u]`` for upper-triangular ``R``: a Givens update, O(m²) instead of a new QR."""
    m = R.shape[0]
    return sla.qr_insert(np.eye(m, dtype=R.dtype), R, u, m, which="row", check_finite=False)[1][:m]


def _complex_schur(A):
    """``(S, U)`` with ``A = U S Uᴴ``, ``S`` upper triangular: the real Schur form made complex (half the cost of
    a complex QR iteration on a real matrix)."""
    return sla.rsf2csf(*sla.schur(A, output="real"), check_finite=False)


def _transposed_schur(S, U):
    """Schur form of ``Aᵀ`` from that of ``A``: ``Aᵀ = (ŪJ)(J SᵀJ)(ŪJ)ᴴ`` with ``J`` the reversal permutation."""
    return S.T[::-1, ::-1].copy(), U.conj()[:, ::-1].copy()


def stein_cholesky(A, C) -> np.ndarray:
    """Upper-triangular real ``R`` with ``W = RᵀR`` and ``AᵀWA − W + CᵀC = 0`` (module docstring).

    Parameters
    ----------
    A : (n, n) Schur-stable
    C : (p, n)

    Raises
    ------
    AssumptionError
        ``A`` is not Schur stable (the equation then has no positive solution).
    """
    A = checks.real_matrix(A, "A", square=True)
    n = A.shape[0]
    C = checks.real_matrix(C, "C", shape=(None, n)) if n else np.zeros((0, 0))
    if n == 0:
        return np.zeros((0, 0))
    return _stein_cholesky_schur(*_complex_schur(A), C)


def _stein_cholesky_schur(S, U, C) -> np.ndarray:
    """:func:`stein_cholesky` for ``A = U S Uᴴ`` given in complex Schur form."""
    n = S.shape[0]
    if np.max(np.abs(np.diag(S))) >= 1.0:
        raise AssumptionError("the Gramian exists only for a Schur-stable A (all |λ| < 1): use ncf_reduce for "
                              "unstable systems")
    R = _triangular_factor(C @ U)
    Y = np.zeros((n, n), dtype=complex)
    for k in range(n):
        lam = S[k, k]
        r11 = R[0, 0]
        phase = r11 / abs(r11) if abs(r11) > 0 else 1.0
        row = R[0] / phase                      # unitary row scaling: RᴴR unchanged, r11 real ≥ 0
        r11, r12 = row[0].real, row[1:]
        alpha = np.sqrt(1.0 - abs(lam) ** 2)
        y = r11 / alpha
        s, S2 = S[k, k + 1:], S[k + 1:, k + 1:]
        rhs = y * s + alpha * np.einsum("i,ij->j", r12, S2)   # not BLAS: a threaded gemv costs more here
        if k < n - 1:
            v, info = _trtrs(np.eye(n - k - 1) - np.conj(lam) * S2, rhs, lower=0, trans=1)
        else:
            v = rhs
        z = np.conj(lam) * v + alpha * r12
        u = alpha * v - lam * r12
        Y[k, k], Y[k, k + 1:] = y, z
        R = _append_row(R[1:, 1:], u) if k < n - 1 else R
    F = Y @ U.conj().T
    return _triangular_factor(np.vstack([F.real, F.imag]))


def gramian_factors(sys):
    """Real upper-triangular ``(R_c, R_o)`` with ``W_c = R_cᵀR_c`` and ``W_o = R_oᵀR_o`` of a stable discrete system.

    One Schur decomposition serves both factors (:func:`_transposed_schur`).
    """
    ss = checks.discrete_system(sys)
    A, B, C = (np.asarray(M, dtype=float) for M in (ss.A, ss.B, ss.C))
    return stein_factors(A, B, C)


def stein_factors(A, B, C):
    """``(R_c, R_o)`` of :func:`gramian_factors` for plain matrices (``A`` Schur stable)."""
    n = A.shape[0]
    if n == 0:
        return np.zeros((0, 0)), np.zeros((0, 0))
    S, U = _complex_schur(A)
    return _stein_cholesky_schur(*_transposed_schur(S, U), B.T), _stein_cholesky_schur(S, U, C)


def _stable(sys, name="sys"):
    ss = checks.discrete_system(sys, name)
    if ss.nstates and spectral_radius(ss.A) >= 1.0:
        raise AssumptionError(f"{name} is not stable (spectral radius {spectral_radius(ss.A):.6g}): balanced "
                              "reduction needs Gramians, which exist only for stable systems; use "
                              "lmirobust.ncf_reduce(sys, order), which reduces its normalized coprime factors")
    return ss


def _scaled(ss):
    """``ss`` with its states scaled by powers of 2 (:func:`lmirobust._frequency.system_balance`).

    The Gramian factors are accurate in the coordinates they are computed in, but the small
    singular values of ``R_o R_cᵀ`` carry an absolute error ``eps·‖R_o‖‖R_c‖``: with
    ``B``, ``C`` graded over decades and a similarity of condition 8e6, ``σ₂ = 5.59e-6`` came
    out as ``8.09e-6`` although the two realizations differ by 1e-16 in H∞ norm (measured).
    An exact diagonal scaling first brings ``‖R_o‖‖R_c‖`` down to the size of ``σ₁``.
    """
    A, B, C, D, _ = balanced_matrices(ss.A, ss.B, ss.C, ss.D)
    return control.StateSpace(A, B, C, D, ss.dt)


def hankel_singular_values(sys) -> np.ndarray:
    """Hankel singular values of a stable discrete system, descending (square-root method, no ``BBᵀ``/``CᵀC``).

    One route, verified independently: a closed form (Hammarling Cholesky factors); tested against
    SLICOT AB09AD and for invariance under state transformations.

    Parameters
    ----------
    sys : system
        Stable discrete system (``AssumptionError`` otherwise).

    Returns
    -------
    ndarray
        ``σ₁ ≥ … ≥ σ_n ≥ 0``, the singular values of ``R_o R_cᵀ`` (Hammarling factors, thesis
        6.30–6.36): invariant under state transformations, accurate down to ``n·eps·σ₁``.

    Examples
    --------
    >>> import control, lmirobust as lr
    >>> hsv = lr.hankel_singular_values(control.tf([1, 0.5], [1, -1.2, 0.35], 0.1))
    >>> bool(hsv[0] >= hsv[1] > 0)
    True
    """
    ss = _stable(sys)
    if ss.nstates == 0:
        return np.zeros(0)
    Rc, Ro = gramian_factors(_scaled(ss))
    return np.linalg.svd(Ro @ Rc.T, full_matrices=False)[1][: ss.nstates]

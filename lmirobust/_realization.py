"""State-space realizations without slycot: MIMO transfer functions and minimal realizations.

python-control realizes a MIMO transfer function and removes uncontrollable or unobservable states only
through slycot (SLICOT's TD04AD and TB01PD); without it ``control.ss(tf)`` raises
``ControlMIMONotImplemented``.  This module does both with numpy, so a plain install (no extras) builds
every plant of the documentation.  The public doors are :func:`lmirobust.tf2ss` and
:func:`lmirobust.minreal`; :func:`lmirobust._validation.as_statespace` uses this for every MIMO transfer
function.  Written by hand because no dependency of the library has it; slycot, where installed, is the
reference the tests compare against.

Method
------
``tf2ss``: each entry ``G_ij`` is realized on its own (python-control's SISO conversion, which needs no
slycot) and the entries are placed side by side — ``A = diag(A_ij)``, input ``j`` drives the blocks of
column ``j``, output ``i`` reads the blocks of row ``i`` — a realization of ``Σ deg G_ij`` states that
is controllable and observable block by block but not as a whole when entries share poles.  ``minreal``
then keeps the controllable part and of it the observable part (Kalman's decomposition).

The controllable subspace ``span[B, AB, A²B, …]`` is found by the orthogonal staircase (Van Dooren 1981;
SLICOT TB01PD works the same way): an SVD of ``B`` gives the ``r₁`` directions the input reaches
(singular values above ``tol``); after the orthogonal similarity that puts them first, the block of ``A``
that maps them into the remaining states is decomposed the same way, and so on until that block has no
singular value above ``tol``.  Every step is an orthogonal similarity of ``A`` itself, so a rank is
decided on data of the size of ``‖A‖``, with rounding of order ``eps·‖A‖``: a Krylov basis built from
the products ``A·Q_k`` amplifies the rounding in a hidden direction with every product (on a plant in
coordinates of condition 10⁶ it kept an uncontrollable mode at 5.7·10⁻⁶ above the threshold 2.4·10⁻⁶).
In the basis ``Q`` of the first ``r`` columns, ``(QᵀAQ, QᵀB, CQ)`` is the controllable part and has the
transfer function of ``(A, B, C)`` because ``AQ = Q(QᵀAQ)`` on an invariant subspace.  The observable
part is the same construction on ``(Aᵀ, Cᵀ)``.
"""

from __future__ import annotations

import control
import numpy as np
import scipy.linalg as sla


def side_by_side(tf: control.TransferFunction) -> control.StateSpace:
    """The entry-by-entry realization of ``tf`` (``Σ deg G_ij`` states, not minimal in general)."""
    flat = [(i, j, control.ss(control.tf(tf.num[i][j], tf.den[i][j], tf.dt)))
            for i in range(tf.noutputs) for j in range(tf.ninputs)]
    A = sla.block_diag(*[np.asarray(b.A, dtype=float).reshape(b.nstates, b.nstates) for _, _, b in flat])
    n = A.shape[0]
    B, C, D = np.zeros((n, tf.ninputs)), np.zeros((tf.noutputs, n)), np.zeros((tf.noutputs, tf.ninputs))
    start = 0
    for i, j, b in flat:
        k = b.nstates
        B[start:start + k, j] = np.asarray(b.B, dtype=float).reshape(k)
        C[i, start:start + k] = np.asarray(b.C, dtype=float).reshape(k)
        D[i, j] = float(np.asarray(b.D, dtype=float).reshape(()))
        start += k
    return control.StateSpace(A.reshape(n, n), B, C, D, tf.dt)


def default_tolerance(A, B, C) -> float:
    """``1e3·n·eps·max(1, ‖A‖, ‖B‖, ‖C‖)``: a rank decision well above rounding."""
    size = max([1.0] + [float(np.linalg.norm(M, 2)) for M in (A, B, C) if M.size])
    return 1e3 * A.shape[0] * np.finfo(float).eps * size


def minimal(A, B, C, tol: float | None = None):
    """``(A, B, C)`` of the controllable and observable part (module docstring); ``D`` is unchanged."""
    A, B, C = (np.asarray(M, dtype=float) for M in (A, B, C))
    if A.shape[0] == 0:
        return A, B, C
    tol = default_tolerance(A, B, C) if tol is None else float(tol)
    Q = staircase_basis(A, B, tol)
    A, B, C = Q.T @ A @ Q, Q.T @ B, C @ Q
    Q = staircase_basis(A.T, C.T, tol)
    return Q.T @ A @ Q, Q.T @ B, C @ Q


def staircase_basis(A, B, tol) -> np.ndarray:
    """Orthonormal basis (``n × r``) of the controllable subspace of ``(A, B)`` by the staircase (module docstring)."""
    A = np.array(A, dtype=float)
    n = A.shape[0]
    Q = np.eye(n)
    found, block = 0, np.asarray(B, dtype=float)
    while found < n and block.size:
        U, s, _ = np.linalg.svd(block, full_matrices=True)
        rank = int(np.sum(s > tol))
        if rank == 0:
            break
        A[found:, :] = U.T @ A[found:, :]
        A[:, found:] = A[:, found:] @ U
        Q[:, found:] = Q[:, found:] @ U
        block = A[found + rank:, found:found + rank]      # what the new states drive in the rest
        found += rank
    return Q[:, :found]

"""Standing assumptions of the synthesis problems (thesis §2.2.2), checked with their meaning.

Each check raises :class:`AssumptionError` whose message names the assumption
and says what its failure means for the design.
"""

from __future__ import annotations

import numpy as np

from .exceptions import AssumptionError

__all__ = ["check_stabilizable", "check_detectable", "check_rank", "check_unit_circle_rank", "check_hinf_plant"]

_RANK_TOL = 1e-10
_UNSTABLE = 1.0 - 1e-10


def _pbh_defect(A, B, lam) -> float:
    """Smallest singular value of ``[A − λI, B]`` relative to its norm."""
    M = np.hstack([A - lam * np.eye(A.shape[0]), B])
    sv = np.linalg.svd(M, compute_uv=False)
    return float(sv[-1] / max(1.0, sv[0])) if sv.size >= A.shape[0] else 0.0


def check_stabilizable(A, B, what: str = "(A, B2)") -> None:
    """PBH test on the eigenvalues with ``|λ| ≥ 1 − 1e-10``."""
    for lam in np.linalg.eigvals(A):
        if abs(lam) >= _UNSTABLE and _pbh_defect(A, B, lam) < _RANK_TOL:
            raise AssumptionError(
                f"{what} is not stabilisable: the mode at z = {lam:.6g} is not reachable from the controls, so no "
                "controller can stabilise this plant (if the mode comes from a weight, move the weight's pole "
                "inside the unit circle; otherwise add an actuator that reaches it)")


def check_detectable(C, A, what: str = "(C2, A)") -> None:
    """PBH test on ``(Aᵀ, Cᵀ)``."""
    for lam in np.linalg.eigvals(A):
        if abs(lam) >= _UNSTABLE and _pbh_defect(A.T, C.T, np.conj(lam)) < _RANK_TOL:
            raise AssumptionError(
                f"{what} is not detectable: the mode at z = {lam:.6g} does not appear in the measurements, so no "
                "controller can stabilise this plant (measure a signal that sees that mode)")


def check_rank(M, kind: str, name: str, meaning: str) -> None:
    """Full column (``kind="column"``) or row rank of ``M``."""
    rows, cols = M.shape
    need = cols if kind == "column" else rows
    sv = np.linalg.svd(M, compute_uv=False)
    rank = int(np.sum(sv > _RANK_TOL * max(1.0, sv[0] if sv.size else 0.0))) if sv.size else 0
    if rank < need:
        raise AssumptionError(f"{name} does not have full {kind} rank ({rank} < {need}): {meaning}")


def check_unit_circle_rank(A, B, C, D, kind: str, name: str, meaning: str) -> None:
    """``[[A − zI, B], [C, D]]`` has full column (row) rank for every ``|z| = 1``.

    The rank can only drop at an invariant zero.  The tall (wide) Rosenbrock
    pencil is made square by a random orthogonal projection, whose eigenvalues
    contain every zero; each candidate on the unit circle is then confirmed by
    the smallest singular value of the unprojected matrix there.
    """
    if kind == "row":
        A, B, C, D = A.T, C.T, B.T, D.T
    n, m = B.shape
    top = np.block([[A, B], [C, D]])
    E = np.block([[np.eye(n), np.zeros((n, m))], [np.zeros((C.shape[0], n + m))]])
    rng = np.random.default_rng(0)
    Q, _ = np.linalg.qr(rng.standard_normal((top.shape[0], n + m)))
    import scipy.linalg as sla

    alpha, beta = sla.eig(Q.T @ top, Q.T @ E, right=False, homogeneous_eigvals=True)
    finite = np.abs(beta) > 1e-12 * np.abs(alpha)
    for z in alpha[finite] / beta[finite]:
        # An exact unit-circle zero (an integrator) is computed within ~1e-12 of the circle; a weight
        # pole at 1 - 1e-7 (the thesis's 1/(s + 1e-6)) is a legitimate zero *inside* and must pass.
        if abs(abs(z) - 1.0) < 1e-9:
            M = top - (z / abs(z)) * E
            sv = np.linalg.svd(M, compute_uv=False)
            if sv[-1] < 1e-10 * max(1.0, sv[0]):
                raise AssumptionError(f"{name} loses rank at z = {z:.6g} on the unit circle: {meaning}")


def check_hinf_plant(gp, *, need_ranks: bool = True) -> None:
    """All standing assumptions of the output-feedback H∞ / H2 problem.

    Tested on the preconditioned plant (:func:`lmirobust._coordinates.preconditioning`): the PBH and
    rank tests compare singular values with the matrices' norms, which state units and channel scalings
    move while the assumptions do not (measured: in state coordinates of condition 3e7 a reachable
    mode of a 6-state plant failed the 1e-10 PBH test as given, and passes balanced).
    """
    from ._coordinates import preconditioning

    gp = preconditioning(gp, channels="balanced").apply(gp)
    check_stabilizable(gp.A, gp.B2)
    check_detectable(gp.C2, gp.A)
    if not need_ranks:
        return
    check_rank(gp.D12, "column", "D12",
               "some control direction does not appear in the performance output z, so the controller could use it "
               "without cost (a singular problem): add a control weight to z")
    check_rank(gp.D21, "row", "D21",
               "some measurement is free of noise, so the optimal controller would differentiate it (a singular "
               "problem): add measurement noise to w")
    check_unit_circle_rank(gp.A, gp.B2, gp.C1, gp.D12, "column", "[A − zI, B2; C1, D12]",
                           "the plant has a zero on the unit circle from u to z (assumption A4), typically a pure "
                           "integrator in a weight: the optimal γ is not attained; shift the weight's pole inside")
    check_unit_circle_rank(gp.A, gp.B1, gp.C2, gp.D21, "row", "[A − zI, B1; C2, D21]",
                           "the plant has a zero on the unit circle from w to y (assumption A5): the optimal γ is not "
                           "attained; shift the offending pole or zero inside the unit circle")

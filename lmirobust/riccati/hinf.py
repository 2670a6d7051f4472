r"""Closed-form route for discrete-time H∞ synthesis (thesis §2.4.4, eqs. 2.74–2.91; §3.2.1).

The plant is ``x⁺ = Ax + B1 w + B2 u``, ``z = C1 x + D11 w + D12 u``,
``y = C2 x + D21 w + D22 u``; ``D22`` is removed first by loop shifting
(``K = K̃ (I + D22 K̃)⁻¹``).  The OCR of (2.74)–(2.91) is garbled, so the
derivation used here is written out (it follows Green & Limebeer 1995, ch. 11,
the method of SLICOT SB10DD).

Step 1 — full information (thesis 3.11–3.20).  With ``B = [B1 B2]``,
``D1 = [D11 D12]`` and ``R = D1ᵀD1 − diag(γ²I, 0)``, let ``X`` be the
stabilizing solution of

.. math:: X = AᵀXA + C1ᵀC1 − Lᵀ Δ⁻¹ L, \quad Δ = R + BᵀXB, \quad L = BᵀXA + D1ᵀC1,

and ``F = [F1; F2] = −Δ⁻¹L``.  Completing the square,

.. math:: |z_k|² − γ²|w_k|² + x_{k+1}ᵀXx_{k+1} − x_kᵀXx_k = |r_k|² − |s_k|²,

with ``r = Δ22^{1/2}(u − F2x) + Δ22^{-1/2}Δ21(w − F1x)``,
``s = ∇^{1/2}(w − F1x)`` and ``∇ = Δ12Δ22⁻¹Δ21 − Δ11``.  This needs the
J-factorization conditions ``Δ22 ≻ 0`` and ``∇ ≻ 0`` (thesis existence
condition 1, with ``X ⪰ 0``).  So ``‖z‖ < γ‖w‖`` iff ``‖r‖ < ‖s‖``.

Step 2 — output estimation.  In terms of ``s``, ``w = F1x + ∇^{-1/2}s`` and

.. math::
    x⁺ = Ãx + B̃s + B2u,\ y = C̃x + D̃s,\ r = Δ22^{1/2}u − ζ,\ ζ = L_1 x + L_s s,

with ``Ã = A + B1F1``, ``B̃ = B1∇^{-1/2}``, ``C̃ = C2 + D21F1``, ``D̃ = D21∇^{-1/2}``,
``L_1 = Δ22^{1/2}F2``, ``L_s = −Δ22^{-1/2}Δ21∇^{-1/2}``.  Choosing
``u = Δ22^{-1/2}ζ̂`` with ``ζ̂_k`` the *a posteriori* (uses ``y_k``) central H∞
estimate of ``ζ_k`` at level 1 makes ``r = ζ̂ − ζ``.  With ``C̄ = [C̃; L_1]``,
``D̄ = [D̃; L_s]`` and ``R̄ = D̄D̄ᵀ − diag(0, I)``, let ``Z`` be the stabilizing
solution of the filtering DARE

.. math:: Z = ÃZÃᵀ + B̃B̃ᵀ − M R_e⁻¹ Mᵀ,\quad R_e = R̄ + C̄ZC̄ᵀ,\quad M = ÃZC̄ᵀ + B̃D̄ᵀ,

(the "Z-Riccati equation" of SB10DD), with ``Z ⪰ 0`` and ``R_e`` of inertia
``(+ny, −nu)``: ``R_{e,yy} ≻ 0`` and ``R_{e,ζζ} − R_{e,ζy}R_{e,yy}⁻¹R_{e,yζ} ≺ 0``.
The central estimator is ``ζ̂ = L_1x̂ + Θe``, ``x̂⁺ = Ãx̂ + B2u + G e`` with
``e = y − C̃x̂``, ``Θ = R_{e,ζy}R_{e,yy}⁻¹`` and ``G = (ÃZC̃ᵀ + B̃D̃ᵀ)R_{e,yy}⁻¹``
(the ζ-innovation of the Krein-space filter is zero for the central choice,
which removes the ζ column of the gain).  Hence the central controller (2.91)

.. math::
    D_K = Δ22^{-1/2}Θ,\ C_K = F2 − D_K C̃,\ A_K = Ã + B2C_K − GC̃,\ B_K = G + B2D_K.

The thesis states the existence conditions in the two Riccati solutions
``X∞`` and ``Y∞`` (the dual equation with ``C = [C1; C2]``) and ``ρ(X∞Y∞) < γ²``;
they are computed too and must agree with the ``Z`` conditions (both are
reported in the certificate).  The γ-iteration accepts a level only when the
controller it gives makes the closed loop stable with H∞ norm ≤ γ, recomputed
by the pencil routine (SB10DD itself can return a controller below the optimum).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ._dare import DareSolution, _gain_and_residual, solve_dare, sqrtm_psd, sym
from .._progress import progress_bar

__all__ = ["CentralController", "central_controller", "loop_shift", "state_feedback", "StateFeedback"]

_DEF_TOL = 1e-9
#: X∞ ⪰ 0 and Z∞ ⪰ 0 are tested to this relative tolerance: a Riccati solution that should be 0 in some
#: direction comes out at ±1e-9 near a weight pole at z = 1 − 1e-7 (the final closed-loop check is exact).
PSD_TOL = 1e-7


@dataclass
class CentralController:
    """Outcome of the central-controller formulas at one γ."""

    gamma: float
    ok: bool
    reason: str | None = None
    Ak: np.ndarray | None = None
    Bk: np.ndarray | None = None
    Ck: np.ndarray | None = None
    Dk: np.ndarray | None = None
    certificates: dict = field(default_factory=dict)


def _min_eig(M) -> float:
    return float(np.min(np.linalg.eigvalsh(sym(M)))) if M.size else np.inf


def _fail(gamma, reason, **certificates) -> CentralController:
    return CentralController(gamma=gamma, ok=False, reason=reason, certificates=certificates)


def full_information(A, B1, B2, C1, D11, D12, gamma, tol):
    """Step 1: X, F1, F2, Δ22, ∇ or a reason."""
    nw = B1.shape[1]
    B = np.hstack([B1, B2])
    D1 = np.hstack([D11, D12])
    R = D1.T @ D1
    R[:nw, :nw] -= gamma**2 * np.eye(nw)
    sol = solve_dare(A, B, C1.T @ C1, R, C1.T @ D1)
    if not sol.ok:
        return None, f"X-Riccati equation: {sol.reason}"
    X, F, Delta = sol.X, sol.F, sol.Delta
    scale = max(1.0, np.linalg.norm(X, 2))
    if _min_eig(X) < -PSD_TOL * scale:
        return None, f"X∞ is not positive semidefinite (min eigenvalue {_min_eig(X):.3e})"
    D22 = Delta[nw:, nw:]
    if _min_eig(D22) <= tol * np.linalg.norm(D22, 2):
        return None, "J-factorization condition fails: D12ᵀD12 + B2ᵀX∞B2 is not positive definite"
    nabla = sym(Delta[:nw, nw:] @ np.linalg.solve(D22, Delta[nw:, :nw]) - Delta[:nw, :nw])
    if _min_eig(nabla) <= tol * gamma**2:
        return None, "J-factorization condition fails: γ²I − (Schur complement of R + BᵀX∞B) is not positive definite"
    return dict(X=X, F1=F[:nw], F2=F[nw:], Delta=Delta, D22=D22, nabla=nabla, residual_X=sol.residual), None


def _dual_y(A, B1, C1, C2, D11, D21, gamma):
    """Y∞ of the thesis (dual equation), or None when it has no stabilizing solution."""
    nz = C1.shape[0]
    C = np.vstack([C1, C2])
    D = np.vstack([D11, D21])
    R = D @ D.T
    R[:nz, :nz] -= gamma**2 * np.eye(nz)
    sol = solve_dare(A.T, C.T, B1 @ B1.T, R, B1 @ D.T)
    return sol.X if sol.ok else None


@dataclass
class _ZSolution:
    X: np.ndarray | None
    Delta: np.ndarray | None
    residual: float
    reason: str | None
    Y: np.ndarray | None

    @property
    def ok(self) -> bool:
        return self.reason is None


def _z_riccati(At, Bt, Cbar, Rbar, S, X, Y, gamma) -> _ZSolution:
    """The Z-Riccati solution, from ``Z = γ⁻²Y(I − γ⁻²XY)⁻¹`` or from its own DARE.

    The identity links the transformed filter equation to the thesis's Y∞ (it
    is checked, not assumed: the candidate with the smaller Z-residual wins).
    Near the optimal γ the Z equation is ill-conditioned while Y∞ is not, so the
    first form keeps the γ-iteration accurate to 1e-6 where QZ on the Z pencil
    leaves residuals of 1e-3.  The identity is tried first; the Z DARE is solved
    only when that candidate is missing, not stabilizing or has a residual above
    1e-12 (a third of the Riccati work per accepted level saved).  With Y∞ ⪰ 0 and
    ρ(X∞Y∞) ≥ γ² the level fails the thesis's coupling condition and no Z is sought.
    """
    if Y is not None and _coupling_fails(X, Y, gamma):
        return _ZSolution(None, None, np.inf, COUPLING_FAILS, Y)
    best = _z_from_y(At, Bt, Cbar, Rbar, S, X, Y, gamma) if Y is not None else None
    direct = None
    if best is None or best.reason is not None or best.residual > 1e-12:
        direct = solve_dare(At.T, Cbar.T, Bt @ Bt.T, Rbar, S, residual_tol=np.inf)
        if direct.X is not None and direct.F is not None and (best is None or direct.residual < best.residual):
            best = direct
    if best is None:
        return _ZSolution(None, None, np.inf, direct.reason or "no stabilizing solution", Y)
    reason = best.reason
    if reason is None and best.residual > 1e-5:
        reason = f"Riccati residual {best.residual:.1e} too large (ill-conditioned equation)"
    return _ZSolution(best.X, best.Delta, best.residual, reason, Y)


def _coupling_fails(X, Y, gamma) -> bool:
    """``Y ⪰ 0`` (within PSD_TOL) and ``ρ(XY) ≥ γ²``: the existence condition (iii) fails."""
    if _min_eig(Y) < -PSD_TOL * max(1.0, np.linalg.norm(Y, 2)):
        return False          # let the Z equation (and its PSD test) decide
    return _rho(X, Y) >= gamma**2


def _rho(X, Y) -> float:
    return float(np.max(np.abs(np.linalg.eigvals(X @ Y)))) if X.size else 0.0


def _z_from_y(At, Bt, Cbar, Rbar, S, X, Y, gamma):
    """The candidate ``Z = γ⁻²Y(I − γ⁻²XY)⁻¹`` with its residual in the Z equation, or None."""
    n = X.shape[0]
    M = np.eye(n) - X @ Y / gamma**2
    if not (np.linalg.cond(M) < 1e14 and np.min(np.real(np.linalg.eigvals(M))) > 0):
        return None
    Z = sym(Y @ np.linalg.inv(M)) / gamma**2
    Delta, F, residual = _gain_and_residual(At.T, Cbar.T, Bt @ Bt.T, Rbar, S, Z)
    if F is None:
        return None
    radius = float(np.max(np.abs(np.linalg.eigvals(At.T + Cbar.T @ F)))) if n else 0.0
    return DareSolution(Z, F, Delta, residual, radius, None if radius < 1 else "the Z solution is not stabilizing")


def central_controller(gp, gamma: float, *, tol: float = _DEF_TOL) -> CentralController:
    """The central H∞ controller (2.91) at level ``gamma`` for a plant with ``D22 = 0``.

    Parameters
    ----------
    gp : GeneralizedPlant
        The plant (its ``D22`` is ignored: loop-shift afterwards with :func:`loop_shift`).
    gamma : float
    tol : float
        Relative tolerance of the definiteness tests.

    Returns
    -------
    CentralController
        ``ok`` with the controller matrices and ``certificates`` (``X``, ``Z``,
        ``Y``, residuals, the thesis's spectral-radius condition), or ``ok=False``
        with the existence condition that failed.
    """
    A, B1, B2, C1, C2, D11, D12, D21 = gp.A, gp.B1, gp.B2, gp.C1, gp.C2, gp.D11, gp.D12, gp.D21
    ny, nu = gp.ny, gp.nu
    fi, reason = full_information(A, B1, B2, C1, D11, D12, gamma, tol)
    if fi is None:
        return _fail(gamma, reason)
    F1, F2, D22h = fi["F1"], fi["F2"], sqrtm_psd(fi["D22"])
    D21_ = fi["Delta"][gp.nw:, :gp.nw]
    nabla_ih = np.linalg.inv(sqrtm_psd(fi["nabla"]))
    At, Bt = A + B1 @ F1, B1 @ nabla_ih
    Ct, Dt = C2 + D21 @ F1, D21 @ nabla_ih
    L1 = D22h @ F2
    Ls = -np.linalg.solve(D22h, D21_) @ nabla_ih
    Cbar, Dbar = np.vstack([Ct, L1]), np.vstack([Dt, Ls])
    Rbar = Dbar @ Dbar.T
    Rbar[ny:, ny:] -= np.eye(nu)
    sol = _z_riccati(At, Bt, Cbar, Rbar, Bt @ Dbar.T, fi["X"], _dual_y(A, B1, C1, C2, D11, D21, gamma), gamma)
    if not sol.ok:
        extra = {"rho_XY": _rho(fi["X"], sol.Y) / gamma**2} if sol.reason == COUPLING_FAILS else {}
        return _fail(gamma, f"Z-Riccati equation: {sol.reason}", X=fi["X"], **extra)
    Z = sol.X
    if _min_eig(Z) < -PSD_TOL * max(1.0, np.linalg.norm(Z, 2)):
        return _fail(gamma, "Z∞ is not positive semidefinite (equivalently ρ(X∞Y∞) ≥ γ² or Y∞ ⋡ 0)", X=fi["X"])
    Re = sol.Delta
    Ryy, Rzy, Rzz = Re[:ny, :ny], Re[ny:, :ny], Re[ny:, ny:]
    if _min_eig(Ryy) <= tol * np.linalg.norm(Ryy, 2):
        return _fail(gamma, "J-factorization condition fails: D21D21ᵀ + C̃Z∞C̃ᵀ is not positive definite")
    schur = -(Rzz - Rzy @ np.linalg.solve(Ryy, Rzy.T))
    if _min_eig(schur) <= tol * max(np.linalg.norm(schur, 2), 1e-300):
        return _fail(gamma, "J-factorization condition of the filtering equation fails")
    Theta = np.linalg.solve(Ryy.T, Rzy.T).T
    G = np.linalg.solve(Ryy.T, (At @ Z @ Ct.T + Bt @ Dt.T).T).T
    Dk = np.linalg.solve(D22h, Theta)
    Ck = F2 - Dk @ Ct
    Ak = At + B2 @ Ck - G @ Ct
    Bk = G + B2 @ Dk
    certificates = {"X": fi["X"], "Z": Z, "F": np.vstack([F1, F2]),
                    "residuals": {"X": fi["residual_X"], "Z": sol.residual}}
    if sol.Y is not None:
        certificates["Y"] = sol.Y
        certificates["rho_XY"] = _rho(fi["X"], sol.Y) / gamma**2
    return CentralController(gamma, True, None, Ak, Bk, Ck, Dk, certificates)


def loop_shift(Ak, Bk, Ck, Dk, D22):
    """Controller for ``y = ỹ + D22 u`` from one designed for ``ỹ``: ``K = K̃ (I + D22 K̃)⁻¹``.

    ``u = K̃(y − D22 u)`` gives ``u = M(C_K x_K + D_K y)`` with ``M = (I + D_K D22)⁻¹``.
    """
    if not np.any(D22):
        return Ak, Bk, Ck, Dk
    M = np.linalg.inv(np.eye(Dk.shape[0]) + Dk @ D22)
    return Ak - Bk @ D22 @ M @ Ck, Bk - Bk @ D22 @ M @ Dk, M @ Ck, M @ Dk


@dataclass
class StateFeedback:
    """Outcome of the state-feedback formulas at one γ."""

    gamma: float
    ok: bool
    reason: str | None = None
    K: np.ndarray | None = None
    certificates: dict = field(default_factory=dict)


def state_feedback(A, B1, B2, C1, D11, D12, gamma: float, *, tol: float = _DEF_TOL) -> StateFeedback:
    r"""H∞ static state feedback ``u = K x`` at level ``gamma`` (thesis §3.2.1).

    With ``X``, ``F`` and ``Δ`` of the full-information equation (3.11), the
    stage cost ``|z|² − γ²|w|² + x⁺ᵀXx⁺ − xᵀXx`` is a quadratic in ``(w, u)``
    whose stationary point is ``(F1x, F2x)``.  When it is concave in ``w``
    (``Δ11 = D11ᵀD11 + B1ᵀXB1 − γ²I ≺ 0``) and convex in ``u`` (``Δ22 ≻ 0``), the
    point is a saddle, so ``u = F2 x`` - which does not need ``w_k`` - keeps the
    cost ≤ 0 for every ``w``: ``K = F2``.  The full-information central law
    (3.20) ``u = F2x − Δ22⁻¹Δ21(w − F1x)`` is returned in the certificates as
    ``K_full_information = [Kx, Kw]``.
    """
    nw = B1.shape[1]
    fi, reason = full_information(A, B1, B2, C1, D11, D12, gamma, tol)
    if fi is None:
        return StateFeedback(gamma, False, reason)
    D11h = fi["Delta"][:nw, :nw]
    if _min_eig(-D11h) <= tol * gamma**2:
        return StateFeedback(gamma, False, "γ²I − D11ᵀD11 − B1ᵀX∞B1 is not positive definite: the worst "
                                           "disturbance is unbounded for a controller that does not see w_k")
    F1, F2 = fi["F1"], fi["F2"]
    Kw = -np.linalg.solve(fi["D22"], fi["Delta"][nw:, :nw])
    certificates = {"X": fi["X"], "F": np.vstack([F1, F2]), "K_full_information": np.hstack([F2 - Kw @ F1, Kw]),
                    "residuals": {"X": fi["residual_X"]}}
    return StateFeedback(gamma, True, None, F2, certificates)


def parrott_lower_bound(gp) -> float:
    """``max(σ̄(U⊥ᵀD11), σ̄(D11V⊥))`` (``U⊥ ⟂ range D12``, ``V⊥`` spans ``ker D21``).

    A valid lower bound on the optimal γ in discrete time too: a stable closed
    loop is analytic outside the unit disc, so ``‖T‖∞ ≥ σ̄(T(∞)) = σ̄(D11 + D12 D_K D21)``.
    """
    import scipy.linalg as sla

    bounds = [0.0]
    Uperp = sla.null_space(gp.D12.T)
    if Uperp.size:
        bounds.append(float(np.linalg.norm(Uperp.T @ gp.D11, 2)))
    Vperp = sla.null_space(gp.D21)
    if Vperp.size:
        bounds.append(float(np.linalg.norm(gp.D11 @ Vperp, 2)))
    return max(bounds)


#: Prefix of an ``accept`` reason that is a numerical failure, not an infeasibility proof.
NUMERICAL = "numerical:"


def proven_infeasible_level(history, default: float = 0.0) -> float:
    """The highest level a γ-iteration's ``history`` (``(γ, accepted, reason)``) rejected because an existence
    condition failed — a certified lower bound of the optimum; a :data:`NUMERICAL` rejection proves nothing."""
    return float(max([g for g, ok, why in history if not ok and not str(why).startswith(NUMERICAL)], default=default))


@dataclass
class GammaIteration:
    """Outcome of the bisection: the best accepted level, its controller and the history."""

    gamma: float
    lower: float
    controller: object
    history: tuple


#: Reason given when ρ(X∞Y∞) ≥ γ² (the γ-iteration's secant keys on it).
COUPLING_FAILS = "ρ(X∞Y∞) ≥ γ² (the thesis's coupling condition)"
#: Most regula-falsi steps one γ-iteration takes (:func:`gamma_iteration`, ``indicator``).
SECANT_STEPS = 12


class Rejection(str):
    """A rejection reason that also carries the indicator's value (< 0) at the rejected level."""

    margin: float | None = None

    def __new__(cls, text, margin: float | None = None):
        obj = super().__new__(cls, text)
        obj.margin = margin
        return obj


class _Bracket:
    """[lo, hi] with the indicator's values at the ends, and the Illinois variant of regula falsi.

    With ``m(lo) < 0 < m(hi)`` the root of the chord is proposed; when the same end moves twice
    in a row, the other end's value is halved in the formula (Illinois), which keeps both ends
    converging superlinearly instead of one end sticking.
    """

    def __init__(self):
        self.m_lo = self.m_hi = None
        self.last = None
        self.weight = {"lo": 1.0, "hi": 1.0}

    def moved(self, end: str, margin):
        setattr(self, "m_" + end, margin if margin is not None and np.isfinite(margin) else None)
        other = "hi" if end == "lo" else "lo"
        self.weight[end] = 1.0
        self.weight[other] = 0.5 * self.weight[other] if self.last == end else 1.0
        self.last = end

    def root(self, lo, hi, rtol):
        """The chord's root, kept ``rtol/2`` inside the bracket so that the bracket keeps closing
        (a root that lands on an end would be proposed again and again)."""
        if self.m_lo is None or self.m_hi is None or not self.m_lo < 0 < self.m_hi:
            return None
        a, b = self.weight["lo"] * self.m_lo, self.weight["hi"] * self.m_hi
        root = lo - a * (hi - lo) / (b - a)
        return float(min(max(root, lo * (1 + rtol / 2)), hi * (1 - rtol / 2)))


def _bisection_steps(lo: float, hi: float, rtol: float) -> int:
    """Levels geometric-mean bisection still needs to bring ``hi/lo`` to ``1 + rtol`` (an upper estimate)."""
    return max(1, int(np.ceil(np.log2(max(np.log(hi / lo) / np.log1p(rtol), 1.0)))))


def gamma_iteration(accept, lower: float, *, rtol: float = 1e-6, max_iter: int = 200, upper_max: float = 1e12,
                    progress: bool | None = None, label: str = "γ-iteration", floor: float = 1e-12,
                    indicator=None) -> GammaIteration:
    """Bisection on γ (thesis §2.4.4) between a lower bound and a found upper bound, regula falsi where it can.

    Parameters
    ----------
    accept : callable
        ``accept(γ) -> (object or None, reason)``: the controller at γ, or None.
        The caller's ``accept`` must check the closed loop (stable, norm ≤ γ).
        A reason starting with :data:`NUMERICAL` (existence conditions held,
        closed loop failed) is not taken as a lower bound until it repeats
        three times in a row; the level moves towards the accepted one instead.
    lower : float
        A guaranteed lower bound (≥ 0).
    rtol : float
        Stop when ``upper/lower − 1 ≤ rtol``.
    max_iter : int
        Bound on the number of levels tried (raises ``IterationLimitError``).
    upper_max : float
        Give up (``InfeasibleError``) when no level up to this is feasible.
    progress : bool or None
        tqdm progress bar; ``None`` shows it only when run interactively
        (:mod:`lmirobust._progress`).  Its total is the count of levels still needed
        once a bracket exists (unknown before).
    floor : float
        Absolute resolution: stop when the accepted level is below it (problems
        whose optimal γ is 0) or when ``upper − lower ≤ floor``.
    indicator : callable, optional
        ``indicator(controller) -> float or None``: a continuous margin, > 0 at
        accepted levels, that crosses 0 where its condition fails (for H∞ output
        feedback ``1 − ρ(X∞Y∞)/γ²``); a rejection by that condition returns a
        :class:`Rejection` carrying the (negative) margin.  While both ends of the
        bracket have margins of opposite sign the next level is the Illinois
        regula-falsi point (at most :data:`SECANT_STEPS` of them), otherwise the
        geometric mean.  A rejection for another reason leaves the lower end
        without a margin, so bisection resumes: never worse than bisection plus
        the secant steps.

    The geometric mean is used, so the iteration count is ``log2(log(ub/lb)/rtol)``.
    """
    from ..exceptions import InfeasibleError, IterationLimitError

    history, best, hi, strikes = [], None, None, 0
    bracket, secant_steps = _Bracket(), SECANT_STEPS if indicator is not None else 0
    lo = max(lower, 0.0)
    level = max(10.0 * lo, floor * 1e7)
    bar = progress_bar(progress, total=None, desc=label, unit="level", leave=False)
    try:
        for _ in range(max_iter):
            controller, reason = accept(level)
            history.append((level, controller is not None, reason))
            bar.update(1)
            bar.set_postfix(gamma=f"{level:.8g}", ok=controller is not None)
            numerical = controller is None and str(reason).startswith(NUMERICAL)
            strikes = strikes + 1 if numerical else 0
            if controller is not None:
                best, hi = controller, level
                if hi <= lo:          # accepted below a rejected level: keep only the guaranteed bound
                    lo = max(lower, 0.0)
                    bracket.moved("lo", None)
                bracket.moved("hi", indicator(controller) if indicator is not None else None)
            elif numerical and hi is not None and strikes < 3:
                # The existence conditions held but the closed loop failed: a numerical accident near the
                # optimum, not a proof that the level is infeasible. Try closer to the accepted level.
                level = float(np.sqrt(level * hi))
                continue
            elif level >= lo:
                lo = level
                bracket.moved("lo", getattr(reason, "margin", None))
            if hi is None:
                if level >= upper_max:
                    raise InfeasibleError(f"no γ up to {upper_max:.1e} is achievable ({reason})", gamma=level,
                                          status=reason)
                level *= 10.0
            elif (lo > 0 and hi / lo - 1 <= rtol) or hi <= floor:
                bar.total = bar.n
                bar.refresh()
                return GammaIteration(hi, lo, best, tuple(history))
            elif lo == 0:
                level = hi / 10.0
            else:
                root = bracket.root(lo, hi, rtol) if secant_steps > 0 else None
                level = float(np.sqrt(hi * lo)) if root is None else root
                secant_steps -= root is not None
                bar.total = bar.n + _bisection_steps(lo, hi, rtol)   # the bar's total: what is left, not max_iter
                bar.refresh()
    finally:
        bar.close()
    raise IterationLimitError(f"{label} reached max_iter={max_iter} levels (bracket [{lo:.10g}, "
                              f"{np.inf if hi is None else hi:.10g}]); raise max_iter or rtol")

r"""The stability margin of the sampled-data loop itself: a ZOH-sampled parameter box, certified by cells.

:func:`~lmirobust.uncertain.robust.parametric_stability_margin` certifies a *discrete LFT* in the
parameters, which for a continuous parametric plant is its bilinear image.  The loop that runs holds
the controller's output with a zero-order hold; its plant is e^{A(δ)h}, ∫e^{A(δ)s}ds·B(δ), not
rational in δ, and the bilinear family is only a neighbour (it differs by about half a sample of
phase).  This module certifies the ZOH family directly, by covering the box with cells on each of
which the sampled plant is its value at the cell's centre plus a perturbation of certified size.

Derivation (written out because it is the whole certificate).

1. **The continuous plant on a cell.**  The system matrix S(δ) = [[A, B], [C, D]](δ) of the
   continuous model is the LFT S₀ + M₂₁Δ(I − M₁₁Δ)⁻¹M₁₂ (:mod:`lmirobust.uncertain.system`).  At a
   cell centre Δ_c, with Q = (I − M₁₁Δ_c)⁻¹ and Δ = Δ_c + E,

   .. math::
       S(Δ_c + E) − S(Δ_c) = U E (I − N E)^{-1} V,\qquad U = M_{21}(I + Δ_cQM_{11}),\ N = QM_{11},\ V = QM_{12}

   (from I − M₁₁Δ = (I − M₁₁Δ_c)(I − NE) and (Δ_c + E)(I − NE)⁻¹ − Δ_c = (I + Δ_cN)E(I − NE)⁻¹).
   The first-order part UEV = Σᵢ eᵢ U_{:,i}V_{i,:} (i: the channels of parameter i) is kept exactly;
   the rest, F₂ = UENE(I − NE)⁻¹V, is bounded row block by row block R (:func:`_second_order`): its
   second-order part UENEV pair by pair of parameters, Σᵢⱼ wᵢwⱼ‖RUᵢNᵢⱼVⱼ‖, and the remainder, with
   W = diag(wᵢI_{rᵢ}), E = W^{1/2}ÊW^{1/2}, ‖Ê‖ ≤ 1, N_w = W^{1/2}NW^{1/2} and a diagonal channel
   scaling Σ (it commutes with Ê), by ``‖RUW^{1/2}Σ⁻¹‖·‖ΣW^{1/2}V‖·‖(Σ|N_w|Σ⁻¹)²‖/(1 − ‖ΣN_wΣ⁻¹‖)``
   (push-through identity; entrywise ``|N_wÊN_wÊ| ≤ |N_w|²``).  Products of parameters make N
   nilpotent, so for them this last term vanishes.  R = the state rows gives ‖F₂^X‖ and
   β_X ≥ ‖X(δ) − X(δ_c)‖ for X = [[A, B], [0, 0]]; R = the output rows gives ‖F₂^Y‖ for [C, D].
2. **Through the hold.**  [A_d, B_d] are the first rows of e^{hX} (Van Loan).  With
   c ≥ max_{0≤s≤h}‖e^{sX_c}‖ and F = X − X_c, Gronwall's inequality on the variation-of-constants
   formula gives ‖e^{t(X_c + F)}‖ ≤ c·e^{c‖F‖t}, and from
   e^{hX} − e^{hX_c} = ∫₀ʰ e^{(h−s)X}F e^{sX_c} ds, with L(hX_c, hF) = ∫₀ʰ e^{(h−s)X_c}F e^{sX_c} ds
   the Fréchet derivative of the exponential,

   .. math::
       ‖e^{hX} − e^{hX_c} − L(hX_c, hF)‖ ≤ \tfrac{h^2}{2}\,c^3 e^{c β_X h} β_X^2 .

   c is bounded from a grid s_j = jh/J: ‖e^{sX_c}‖ ≤ max_j ‖e^{s_jX_c}‖ · e^{(h/J)‖X_c‖}.
3. **First order exactly, the rest as a bound.**  With F = Σᵢ eᵢ∂S/∂δᵢ + F₂ (eᵢ = δᵢ − δ_{c,i},
   ∂S/∂δᵢ = U_{:,i}V_{i,:}, F₂ the second-order part of item 1),

   .. math::
       Φ(δ) − Φ(δ_c) = \sum_i e_iΦ_i + R,\qquad Φ_i = \begin{bmatrix} L(hX_c, h\,∂X/∂δ_i)\\ ∂[C, D]/∂δ_i\end{bmatrix},
       \qquad ‖R‖ ≤ ρ = \Big\|\big(h c^2 ‖F_2^{X}‖ + \tfrac{h^2}{2}c^3e^{cβ_Xh}β_X^2,\ ‖F_2^{Y}‖\big)\Big\|_2 .

   Each Φᵢ = PᵢQᵢ by its SVD, scaled by √wᵢ on each side; then
   Φ(δ) − Φ(δ_c) = 𝒫 Δ̂ 𝒬 with 𝒫 = [P₁ … P_k  √ρ I], 𝒬 = [Q₁; …; Q_k; √ρ I] and
   Δ̂ = diag(ê₁I, …, ê_kI, R̂), ‖Δ̂‖ ≤ 1 (êᵢ = eᵢ/wᵢ real, R̂ = R/ρ).
4. **Small gain on the cell.**  The sampled plant is the centre's loop with the injection
   w = [w_x; w_y] = (Φ(δ) − Φ(δ_c))z, z = [x; u].  If the loop at δ_c is stable and
   ‖𝒬T_{zw}𝒫‖∞ < 1 (the certified upper end of the pencil bracket,
   :func:`lmirobust.riccati.norms.hinf_bracket`) — or ‖D_out𝒬T_{zw}𝒫D_in⁻¹‖∞ < 1 for constant diagonal
   scalings that commute with Δ̂ (a scalar per block; :func:`_block_scaling` balances the block norms at
   the peak frequency, measured 25 % fewer cells) — every loop in the cell is stable (and well posed):
   the parameters enter through their own channels, not as one full block on [x; u] → [x⁺; y],
   which on the IFAC PI loop needed 20 times the cells (5,673 against 279 at level 1).
5. **The box.**  A level α is certified when every cell of a subdivision of α·box passes; a cell
   that fails is split in two along the parameter with the largest first-order share wᵢ‖Φᵢ‖.  A
   cell whose centre is unstable is a destabilising point.

Coordinates: the certificate holds in any state coordinates and input/output scales; the ones used at
a level α minimise the value of a cell of 0.1·α around the nominal point (:func:`_tuned`, a bounded
Nelder–Mead search from the coordinates that balance X at the nominal point), chosen again at each
level tried (measured on the IFAC PI loop at level 1: certified 1.34 with coordinates per level, 1.26
with those of the first level only, at the same budget).

What is certified and what not: stability of the loop at every *frozen* parameter in the box
(the loop of :func:`lmirobust.sampled_data.closed_loop_at_samples` at each δ), with rounding in
expm and the eigenvalue test covered by a relative safety factor :data:`SAFETY`; time-varying
parameters are not covered.
"""

from __future__ import annotations

import dataclasses
import heapq
import itertools
from dataclasses import dataclass

import control
import numpy as np
import scipy.linalg

from .._frequency import frequency_response
from ..exceptions import AssumptionError, DimensionError, IterationLimitError, TimebaseError
from ..systems import spectral_radius
from .robust import VERIFY_TOL, RobustStabilityMargin
from .system import UncertainSystem

__all__ = ["sampled_stability_margin", "SAFETY"]

#: Relative safety on every bound (rounding in expm, norms and the pencil bracket).
SAFETY = 1e-6
#: Grid points per sample period of the bound on max ‖e^{sX_c}‖ (item 2 of the module notes).
HOLD_GRID = 16
#: Cells whose unscaled value is at most this get a second norm with a block scaling (:func:`_block_scaling`).
SCALING_RETRY = 4.0
#: Singular values of a first-order term below this fraction of its largest go to the remainder.
RANK_TOL = 1e-9
#: Evaluations of β·γ spent choosing the coordinates (:func:`_tuned`).
TUNING_EVALUATIONS = 300


@dataclass(frozen=True)
class _Loop:
    """The continuous LFT and the controller, in the balancing coordinates of the module notes."""

    S0: np.ndarray      # (n + p) × (n + m): [[A, B], [C, D]] at δ = 0
    M21: np.ndarray     # (n + p) × r
    M12: np.ndarray     # r × (n + m)
    M11: np.ndarray     # r × r
    reps: tuple         # channels per parameter
    n: int
    h: float
    K: tuple            # (Ak, Bk, Ck, Dk): u = K y, in the scaled input


def _split_loop(plant: UncertainSystem, controller, nmeas: int, ncon: int) -> _Loop:
    M, r = plant.M, plant.n_channels
    A, B, C, D = (np.asarray(X, dtype=float) for X in (M.A, M.B, M.C, M.D))
    n = A.shape[0]
    u = slice(B.shape[1] - ncon, B.shape[1])
    y = slice(C.shape[0] - nmeas, C.shape[0])
    S0 = np.block([[A, B[:, u]], [C[y], D[y, u]]])
    M21 = np.vstack([B[:, :r], D[y, :r]])
    M12 = np.hstack([C[:r], D[:r, u]])
    X0 = np.zeros((n + ncon, n + ncon))
    X0[:n] = S0[:n]
    _, (scale, _) = scipy.linalg.matrix_balance(X0, permute=False, separate=True)
    t = np.asarray(scale, dtype=float)                     # X̃ = T⁻¹XT, T = diag(t)
    rows = np.concatenate([1 / t[:n], np.ones(nmeas)])
    S0, M21, M12 = rows[:, None] * S0 * t[None, :], rows[:, None] * M21, M12 * t[None, :]
    Kd = control.ss(controller)
    Ak, Bk, Ck, Dk = (np.asarray(X, dtype=float) for X in (Kd.A, Kd.B, Kd.C, Kd.D))
    tu = t[n:]
    Ck, Dk = Ck / tu[:, None], Dk / tu[:, None]            # ũ = u/t_u
    return _Loop(S0, M21, M12, D[:r, :r], tuple(plant.repetitions.values()), n, float(Kd.dt),
                 (Ak, Bk, Ck, Dk))


def _rescaled(loop: _Loop, logs: np.ndarray) -> _Loop:
    """The loop in coordinates x = T_x x̃, u = t_u ũ, y = t_y ỹ (T = diag(e^logs)): the same loop, other norms."""
    n, m = loop.n, loop.S0.shape[1] - loop.n
    t = np.exp(logs)
    tx, tu, ty = t[:n], t[n:n + m], t[n + m:]
    cols, rows = np.concatenate([tx, tu]), np.concatenate([1 / tx, 1 / ty])
    Ak, Bk, Ck, Dk = loop.K
    return dataclasses.replace(loop, S0=rows[:, None] * loop.S0 * cols[None, :], M21=rows[:, None] * loop.M21,
                               M12=loop.M12 * cols[None, :],
                               K=(Ak, Bk * ty[None, :], Ck / tu[:, None], Dk * ty[None, :] / tu[:, None]))


def _tuned(loop: _Loop, level: float) -> _Loop:
    """The loop in the diagonal coordinates that minimise the value of a cell of half-width 0.1·level at 0.

    The certificate holds in any coordinates; these make the small-gain test of item 4 less
    conservative (measured on that cell: IFAC PI loop at level 1 0.32 → 0.17, LSDP at level 2 0.85 → 0.30).
    A bounded Nelder–Mead search (:data:`TUNING_EVALUATIONS`), from the balancing coordinates.
    """
    import scipy.optimize

    k = len(loop.reps)
    cell = _Cell(np.zeros(k), np.full(k, 0.1 * level))

    def cost(logs):
        trial = _rescaled(loop, np.clip(logs, -8, 8))
        value = _cell_value(trial, cell)[0]
        return np.log(value) if np.isfinite(value) and value > 0 else 50.0

    size = loop.S0.shape[0] + loop.S0.shape[1] - loop.n
    start = np.zeros(size)
    at_start = cost(start)
    if at_start >= 50:
        return loop
    simplex = np.vstack([start, start + 0.5 * np.eye(size)])   # the default simplex around 0 is 1e-4 wide
    best = scipy.optimize.minimize(cost, start, method="Nelder-Mead",
                                   options={"maxfev": TUNING_EVALUATIONS, "xatol": 1e-2, "fatol": 1e-3,
                                            "initial_simplex": simplex})
    return _rescaled(loop, np.clip(best.x, -8, 8)) if best.fun < at_start else loop


def _channel_delta(loop: _Loop, values) -> np.ndarray:
    return np.repeat(np.asarray(values, dtype=float), loop.reps)


def _sampled_at(loop: _Loop, delta_c: np.ndarray):
    """``(Φ_c, X_c, U, N, V)`` at a centre (normalised δ per parameter): Φ_c = [[A_d, B_d], [C, D]]."""
    d = _channel_delta(loop, delta_c)
    r = d.size
    E = np.eye(r) - loop.M11 * d[None, :]
    if np.linalg.cond(E) > 1e12:
        raise DimensionError(f"I − M₁₁Δ is singular at the normalised parameters {np.round(delta_c, 6).tolist()}: "
                             "the uncertain model is not well posed there (a parameter in a denominator reaches 0?)")
    Q = np.linalg.inv(E)
    U = loop.M21 @ (np.eye(r) + d[:, None] * (Q @ loop.M11))
    N, V = Q @ loop.M11, Q @ loop.M12
    S = loop.S0 + (loop.M21 * d[None, :]) @ Q @ loop.M12
    n, nu = loop.n, S.shape[1] - loop.n
    X = np.zeros((n + nu, n + nu))
    X[:n] = S[:n]
    Phi = np.vstack([scipy.linalg.expm(loop.h * X)[:n], S[n:]])
    return Phi, X, U, N, V


def _closed_loop(loop: _Loop, Phi: np.ndarray):
    """``(A_cl, B_w, C_z, D_zw)`` of the sampled loop with injections w = [w_x; w_y] and z = [x; u]."""
    n = loop.n
    Ad, Bd, C, D = Phi[:n, :n], Phi[:n, n:], Phi[n:, :n], Phi[n:, n:]
    Ak, Bk, Ck, Dk = loop.K
    p, m = C.shape[0], Bd.shape[1]
    L = np.linalg.inv(np.eye(m) - Dk @ D)                  # u = L(Ck xk + Dk (C x + w_y))
    Ux, Uk, Uw = L @ Dk @ C, L @ Ck, L @ Dk                # u = Ux x + Uk xk + Uw w_y
    Y = (C + D @ Ux, D @ Uk, np.eye(p) + D @ Uw)           # y in x, xk, w_y
    Acl = np.block([[Ad + Bd @ Ux, Bd @ Uk], [Bk @ Y[0], Ak + Bk @ Y[1]]])
    Bw = np.block([[np.eye(n), Bd @ Uw], [np.zeros((Ak.shape[0], n)), Bk @ Y[2]]])
    Cz = np.block([[np.eye(n), np.zeros((n, Ak.shape[0]))], [Ux, Uk]])
    Dzw = np.block([[np.zeros((n, n)), np.zeros((n, p))], [np.zeros((m, n)), Uw]])
    return Acl, Bw, Cz, Dzw


def _hold_constant(X: np.ndarray, h: float) -> float:
    """c ≥ max over s ∈ [0, h] of ‖e^{sX}‖ (item 2 of the module notes)."""
    step = scipy.linalg.expm(h / HOLD_GRID * X)
    powers = [step]
    for _ in range(HOLD_GRID - 1):
        powers.append(powers[-1] @ step)
    peak = max(1.0, float(_norms(powers).max()))
    return peak * np.exp(h / HOLD_GRID * _norms([X])[0]) * (1 + SAFETY)


def _norms(matrices) -> np.ndarray:
    """Spectral norms of equally shaped matrices in one batched SVD."""
    stack = np.asarray(matrices, dtype=float)
    if stack.size == 0:
        return np.zeros(len(stack))
    return np.linalg.svd(stack, compute_uv=False)[..., 0]


def _second_order(U, N, V, root_w, rows, edges, half) -> float:
    """Bound of the rows R of UE(I − NE)⁻¹V − UEV over the cell (item 1 of the notes).

    UE(I − NE)⁻¹V − UEV = UENEV + UENENE(I − NE)⁻¹V.  The second-order part is bounded parameter
    pair by parameter pair, Σᵢⱼ wᵢwⱼ‖RUᵢNᵢⱼVⱼ‖ (N is sparse: only products of parameters couple
    channels); the rest, UW^{1/2}Ê(N_wÊ)²(I − N_wÊ)⁻¹W^{1/2}V with N_w = W^{1/2}NW^{1/2}, by
    ‖RUW^{1/2}Σ⁻¹‖·‖ΣW^{1/2}V‖·‖(Σ|N_w|Σ⁻¹)²‖/(1 − ν), ν = ‖ΣN_wΣ⁻¹‖ < 1 (entrywise
    |N_wÊN_wÊ| ≤ |N_w|²; for the products of parameters that make N nilpotent this term vanishes),
    for the best of three diagonal channel scalings Σ (I, and the powers 1/2 and 1 of the scaling
    that balances ‖U_{:,j}‖ against ‖V_{j,:}‖); inf when ν ≥ 1 for all three.
    """
    blocks = list(zip(edges[:-1], edges[1:]))
    pairs = sum(half[i] * half[j] * np.linalg.norm(U[rows, a:b] @ N[a:b, c:d] @ V[c:d], 2)
                for i, (a, b) in enumerate(blocks) for j, (c, d) in enumerate(blocks) if N[a:b, c:d].any())
    Uw, Vw = U[rows] * root_w[None, :], root_w[:, None] * V
    cols, lines = np.linalg.norm(U * root_w[None, :], axis=0), np.linalg.norm(Vw, axis=1)
    balance = np.sqrt(np.where((cols > 0) & (lines > 0), lines / np.where(cols > 0, cols, 1), 1.0))
    best = np.inf
    for sigma in (np.ones_like(balance), np.sqrt(balance), balance):
        Nw = (sigma * root_w)[:, None] * N * (root_w / sigma)[None, :]
        nu = np.linalg.norm(Nw, 2)
        if nu == 0:
            return pairs
        if nu < 1:
            best = min(best, np.linalg.norm(Uw / sigma[None, :], 2) * np.linalg.norm(sigma[:, None] * Vw, 2)
                       * np.linalg.norm(np.abs(Nw) @ np.abs(Nw), 2) / (1 - nu))
    return pairs + best


@dataclass
class _Cell:
    centre: np.ndarray
    half: np.ndarray

    def split(self, i: int):
        offset = np.zeros_like(self.half)
        offset[i] = self.half[i] / 2
        half = self.half.copy()
        half[i] /= 2
        return _Cell(self.centre - offset, half), _Cell(self.centre + offset, half.copy())


@dataclass(frozen=True)
class _Cover:
    """Φ(δ) − Φ(δ_c) = Σᵢ eᵢΦᵢ + R on a cell: Φᵢ = PᵢQᵢ scaled by √wᵢ each side, ‖R‖ ≤ ``remainder``."""

    P: list
    Q: list
    remainder: float
    shares: np.ndarray      # wᵢ‖Φᵢ‖: which parameter to split


def _perturbation_cover(loop: _Loop, cell: _Cell, X, U, N, V) -> _Cover:
    """The first-order terms and the certified remainder of the sampled plant on a cell (items 1–3 of the notes)."""
    n, h = loop.n, loop.h
    root_w = np.sqrt(_channel_delta(loop, cell.half))
    edges = np.cumsum((0,) + loop.reps)
    P, Q, shares, first_x, truncated = [], [], [], 0.0, 0.0
    for w, a, b in zip(cell.half, edges[:-1], edges[1:]):
        D = U[:, a:b] @ V[a:b]                                  # ∂S/∂δᵢ at the centre
        Xi = np.zeros_like(X)
        Xi[:n] = D[:n]
        L = scipy.linalg.expm_frechet(h * X, h * Xi, compute_expm=False)[:n]
        left, sv, right = np.linalg.svd(np.vstack([L, D[n:]]))  # ∂Φ/∂δᵢ at the centre
        q = int(np.sum(sv > RANK_TOL * sv[0])) if sv.size and sv[0] > 0 else 0
        truncated += w * (sv[q] if q < sv.size else 0.0)
        P.append(left[:, :q] * np.sqrt(w * sv[:q])[None, :])
        Q.append(np.sqrt(w * sv[:q])[:, None] * right[:q])
        shares.append(w * (sv[0] if sv.size else 0.0))
        first_x += w * _norms([D[:n]])[0]
    second_x = _second_order(U, N, V, root_w, slice(0, n), edges, cell.half)
    second_y = _second_order(U, N, V, root_w, slice(n, None), edges, cell.half)
    beta_x = first_x + second_x
    c = _hold_constant(X, h) if np.isfinite(beta_x) else np.inf
    if not np.isfinite(beta_x) or c * beta_x * h > 50:         # the Gronwall factor alone is beyond any use
        return _Cover(P, Q, np.inf, np.asarray(shares))
    hold = h * c * c * second_x + 0.5 * h * h * c**3 * np.exp(c * beta_x * h) * beta_x**2
    remainder = (np.hypot(hold, second_y) + truncated) * (1 + SAFETY)
    return _Cover(P, Q, float(remainder), np.asarray(shares))


def _cell_value(loop: _Loop, cell: _Cell):
    """``(‖𝒬T𝒫‖∞ upper bound, cover)`` of a cell: < 1 certifies it (item 4); ``(inf, None)``: unstable centre."""
    from ..riccati.norms import hinf_bracket

    Phi, X, U, N, V = _sampled_at(loop, cell.centre)
    Acl, Bw, Cz, Dzw = _closed_loop(loop, Phi)
    if spectral_radius(Acl) >= 1 - SAFETY:
        return np.inf, None
    cover = _perturbation_cover(loop, cell, X, U, N, V)
    if not np.isfinite(cover.remainder):
        return np.inf, cover
    root = np.sqrt(cover.remainder)
    left = np.hstack(cover.P + [root * np.eye(Phi.shape[0])])
    right = np.vstack(cover.Q + [root * np.eye(Phi.shape[1])])
    Dm = right @ Dzw @ left
    if _norms([Dm])[0] >= 1:
        return np.inf, cover
    Bm, Cm = Bw @ left, right @ Cz
    value, theta, upper = hinf_bracket(Acl, Bm, Cm, Dm, tol=1e-3)[:3]
    if 1 <= upper <= SCALING_RETRY:                        # a constant block scaling at the peak (item 4)
        sizes = [q.shape[0] for q in cover.Q]
        d_in, d_out = _block_scaling(frequency_response(Acl, Bm, Cm, Dm, theta), sizes, Phi.shape)
        upper = min(upper, hinf_bracket(Acl, Bm / d_in[None, :], d_out[:, None] * Cm,
                                        d_out[:, None] * Dm / d_in[None, :], tol=1e-3)[2])
    return upper * (1 + SAFETY), cover


def _block_scaling(M: np.ndarray, sizes, shape, sweeps: int = 20):
    """Diagonal scalings (d_in, d_out) commuting with diag(êᵢI, R̂): Osborne balancing of M's block norms at one
    frequency (any positive choice is valid; this one makes σ̄(D_out M D_in⁻¹) small there)."""
    rows = np.cumsum([0] + list(sizes) + [shape[1]])           # outputs of M: Σqᵢ + (n + m)
    cols = np.cumsum([0] + list(sizes) + [shape[0]])           # inputs of M: Σqᵢ + (n + p)
    k = len(sizes) + 1
    norms = np.array([[np.linalg.norm(M[rows[i]:rows[i + 1], cols[j]:cols[j + 1]], 2) for j in range(k)]
                      for i in range(k)])
    d = np.ones(k)
    for _ in range(sweeps):
        for i in range(k):
            out = sum(norms[i, j] * d[i] / d[j] for j in range(k) if j != i)
            into = sum(norms[j, i] * d[j] / d[i] for j in range(k) if j != i)
            if out > 0 and into > 0:
                d[i] *= np.sqrt(into / out)
    d /= d[-1]
    return np.repeat(d, np.diff(cols)), np.repeat(d, np.diff(rows))


def _cell_test(loop: _Loop, cell: _Cell):
    """``("pass", value)``, ``("split", parameter index)`` or ``("unstable", None)`` of one cell (module notes)."""
    value, cover = _cell_value(loop, cell)
    if cover is None:
        return "unstable", None
    if value < 1:
        return "pass", value
    return "split", int(np.argmax(cover.shares))


def _certify_level(loop: _Loop, level: float, max_cells: int):
    """``(status, detail)``: ``("certified", cells)``, ``("unstable", δ)`` or ``("undecided", cells)``."""
    k = len(loop.reps)
    order = itertools.count(1)
    heap, tested = [(0.0, 0, _Cell(np.zeros(k), np.full(k, float(level))))], 0
    while heap:
        _, _, cell = heapq.heappop(heap)
        tested += 1
        if tested > max_cells:
            return "undecided", tested - 1
        status, detail = _cell_test(loop, cell)
        if status == "unstable":
            return "unstable", cell.centre
        if status == "split":
            for child in cell.split(detail):
                heapq.heappush(heap, (-float(np.prod(child.half)), next(order), child))
    return "certified", tested


def _radius(loop: _Loop, delta) -> float:
    """Spectral radius of the sampled loop frozen at normalised parameters δ (inf where ill posed)."""
    try:
        return spectral_radius(_closed_loop(loop, _sampled_at(loop, np.asarray(delta, dtype=float))[0])[0])
    except (np.linalg.LinAlgError, DimensionError):
        return np.inf


def _ray_crossing(loop: _Loop, direction: np.ndarray, limit: float, tol: float = 1e-9) -> float:
    """Smallest scale s ≤ ``limit`` with the loop at s·direction unstable, by a scan and bisection (inf if none)."""
    scales = np.linspace(0, limit, 41)[1:]
    previous = 0.0
    for s in scales:
        if _radius(loop, s * direction) >= 1:
            lo, hi = previous, s
            while hi - lo > tol * hi:
                mid = 0.5 * (lo + hi)
                lo, hi = (lo, mid) if _radius(loop, mid * direction) >= 1 else (mid, hi)
            return hi
        previous = s
    return np.inf


def _destabilising_search(loop: _Loop, limit: float):
    """``(scale, direction)``: the smallest crossing over the rays to the box's corners."""
    k = len(loop.reps)
    best, where = np.inf, np.zeros(k)
    for signs in itertools.product((-1.0, 1.0), repeat=k):
        d = np.array(signs)
        s = _ray_crossing(loop, d, min(limit, best))
        if s < best:
            best, where = s, d
    return best, where


def _check_inputs(plant, controller, nmeas, ncon):
    if not isinstance(plant, UncertainSystem):
        raise DimensionError(f"plant must be an UncertainSystem (lmirobust.uss), got {type(plant).__name__}")
    if plant.dt not in (0, None):
        raise TimebaseError("the plant must be the continuous uncertain model (dt = 0): this function samples it "
                            "with a zero-order hold at the controller's sample time; for a discrete LFT use "
                            "parametric_stability_margin")
    K = control.ss(controller)
    if not K.isdtime(strict=True):
        raise TimebaseError("the controller must be discrete (its sample time is the hold's period)")
    if K.ninputs != nmeas or K.noutputs != ncon:
        raise DimensionError(f"the controller is {K.noutputs}×{K.ninputs}; expected ncon×nmeas = {ncon}×{nmeas}")
    return K


def _destabilising_pole(loop: _Loop, delta: np.ndarray):
    """The pole nearest the circle at δ* and whether the loop crosses there (stable just inside, not beyond)."""
    Phi = _sampled_at(loop, delta)[0]
    poles = np.linalg.eigvals(_closed_loop(loop, Phi)[0])
    pole = complex(poles[np.argmin(np.abs(np.abs(poles) - 1))])
    verified = _radius(loop, (1 - VERIFY_TOL) * delta) < 1 <= _radius(loop, (1 + VERIFY_TOL) * delta)
    return pole, bool(verified)


def sampled_stability_margin(plant: UncertainSystem, controller, *, nmeas: int = 1, ncon: int = 1,
                             level: float | None = None, tol: float = 2e-2, max_level: float = 4.0,
                             max_cells: int = 20000, max_levels: int = 12) -> RobustStabilityMargin:
    """The robust-stability margin of the sampled-data loop over a parameter box (module notes).

    The loop is the continuous uncertain plant held by a zero-order hold at the controller's sample
    time and closed by the discrete controller, u = K y (positive feedback, as
    :meth:`UncertainSystem.lft`; a negative-feedback controller carries its sign).  Stability is
    certified at every frozen parameter of ``margin``·box by a cover of cells, each passing a small-gain
    test on the exact sampled loop at its centre; destabilising parameters are found on the rays to
    the box's corners and verified by the crossing of the spectral radius.

    Parameters
    ----------
    plant : UncertainSystem
        Continuous (``dt = 0``), e.g. from :func:`lmirobust.uss`; measurements are its last ``nmeas``
        outputs and controls its last ``ncon`` inputs (other inputs and outputs are ignored).
    controller : system
        Discrete, ``ncon × nmeas``; its sample time is the hold's period.
    nmeas, ncon : int
    level : float, optional
        Certify this level only (``margin`` is ``level`` if it is certified, else 0; ``margin_upper``
        is still searched up to ``max_level``).
    tol : float
        Relative width of the bracket sought: the search ends when ``margin_upper/margin ≤ 1 + tol``.
    max_level : float
        Largest scaling of the box searched for destabilising parameters.
    max_cells : int
        Cells tested at one level before the level is called undecided (and lowered).
    max_levels : int
        Levels tried (``IterationLimitError`` if none is certified).

    Returns
    -------
    RobustStabilityMargin
        ``certificate = {"cover": "zoh-cells", "levels": [(level, status, cells)], "sample_time": h}``.

    Raises
    ------
    TimebaseError
        A discrete plant or a continuous controller.
    AssumptionError
        The nominal sampled loop is unstable.
    IterationLimitError
        No level certified within ``max_levels`` tries.

    Examples
    --------
    >>> import control, lmirobust as lr
    >>> a = lr.ureal("a", 1.0, percent=20)
    >>> G = lr.uss(-a, 1.0, 1.0, 0.0)                  # ẋ = −a x + u, y = x
    >>> K = control.ss([], [], [], [[-2.0]], 0.1)      # u = −2 y
    >>> m = lr.sampled_stability_margin(G, K)
    >>> 1 < m.margin <= m.margin_upper
    True
    """
    K = _check_inputs(plant, controller, nmeas, ncon)
    loop = _split_loop(plant, K, nmeas, ncon)
    k = len(loop.reps)
    if _radius(loop, np.zeros(k)) >= 1:
        raise AssumptionError(f"the nominal sampled loop is unstable (spectral radius "
                              f"{_radius(loop, np.zeros(k)):.6g}): the margin measures how far the parameters can "
                              "go before stability is lost")
    rho, direction = _destabilising_search(loop, max_level)
    worst = rho * direction if np.isfinite(rho) else direction
    tries, lo, hi = [], 0.0, rho
    a = level if level is not None else (min(rho / (1 + tol), max_level) if np.isfinite(rho) else max_level)
    while len(tries) < max_levels:                         # coordinates tuned for each level (module notes)
        status, detail = _certify_level(_tuned(loop, a), a, max_cells)
        tries.append((float(a), status, int(detail) if status != "unstable" else None))
        if status == "unstable":                           # a cell centre: refine along its ray
            d = np.asarray(detail) / np.max(np.abs(detail))
            s = _ray_crossing(loop, d, np.max(np.abs(detail)) * (1 + 1e-9))
            if s < rho:
                rho, worst = s, s * d
        if status == "certified":
            lo = a
        else:
            hi = min(a, rho) if status == "undecided" else rho
        if level is not None or (lo > 0 and min(hi, max_level) <= lo * (1 + tol)):
            break
        a = hi / (1 + tol) if lo == 0 and status == "unstable" else (hi / 2 if lo == 0 else np.sqrt(lo * hi))
    if level is None and lo == 0:
        raise IterationLimitError(f"no level certified in {max_levels} tries ({tries}); raise max_cells")
    return _margin_result(plant, loop, lo, rho, worst, tries)


def _margin_result(plant, loop, lo, rho, worst, tries) -> RobustStabilityMargin:
    names = [p.name for p in plant.parameters]
    if np.isfinite(rho):
        pole, verified = _destabilising_pole(loop, worst)
        worst_norm = {name: float(v) for name, v in zip(names, worst)}
        worst_values = {p.name: p.nominal + p.half_width * worst_norm[p.name] for p in plant.parameters}
        frequency = abs(np.angle(pole)) / loop.h
    else:
        pole, verified, worst_norm, worst_values, frequency = complex(np.nan), False, {}, {}, np.nan
    return RobustStabilityMargin(margin=float(lo), margin_upper=float(rho), frequency=float(frequency),
                                 worst_parameters=worst_values, worst_normalized=worst_norm, pole=pole,
                                 verified=verified, certificate={"cover": "zoh-cells", "levels": tries,
                                                                 "sample_time": loop.h})

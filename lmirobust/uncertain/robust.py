r"""Robust stability of a discrete loop over a box of real parameters: the margin with certified bounds.

The loop G(δ) = F_u(M, Δ), Δ = diag(δᵢI_{rᵢ}), δᵢ ∈ [−1, 1] the normalized parameters, is
nominally stable.  Its *stability margin* is the largest α such that G(δ) is stable for every
δ in the scaled box α·[−1, 1]^k (MATLAB's ``robstab`` margin; > 1 means the whole box is safe).
A pole crosses the unit circle at z = e^{jθ} exactly when det(I − M₁₁(e^{jθ})·αD) = 0, so
α = 1/μ_peak with μ the mixed μ of M₁₁ over the real structure.

Upper bound (destabilising parameters, exact along each direction)
    For a direction d (‖d‖∞ = 1, D_d = diag(dᵢI)), det(I − ρM₁₁(e^{jθ})D_d) = 0 with ρ > 0 means
    that 1/ρ is a real positive eigenvalue of M₁₁(e^{jθ})D_d.  The eigenvalues are tracked over
    a θ grid on [0, π] (θ = 0 and π included: there M₁₁ is real and crossings through z = ±1
    happen), a sign change of an imaginary part is bisected in θ, and ρ(d) is the smallest such
    crossing.  The directions are the vertices of the box (all of them for k ≤ 10), then each
    coordinate of the best vertices is swept over [−1, 1].  The smallest ρ found is an upper bound
    of the margin, and the parameters ρ·d are *verified* by closing the loop there: a pole on the
    unit circle, or stable just inside ρ·d and unstable just beyond (:attr:`RobustStabilityMargin.verified`).

Lower bound (certified over every frequency, not a grid)
    An arc θ ∈ [θ₀ − h, θ₀ + h] is one more real uncertainty: with t = tan((θ − θ₀)/2) ∈ [−τ, τ],
    τ = tan(h/2), e^{−jθ} = c(1 − jt)/(1 + jt) (c = e^{−jθ₀}) is the LFT F_u([[−jτ, 1], [−2jτc, c]], s)
    of s = t/τ ∈ [−1, 1], and M(z) = F_u([[A, B], [C, D]], z⁻¹I_n).  Eliminating the signals
    (E = (I − cA)⁻¹) gives M over the arc as F_u(R, sI_n) with

    .. math::
        R = \begin{bmatrix} −jτI − 2jτc\,EA & EB\\ −2jτc\,CE & D + c\,CEB\end{bmatrix},

    so the loop is stable on the arc for every δ in α·box if the mixed μ of R·diag(I_n, αI) over
    diag(sI_n, Δ) (all real) is < 1: one D-G upper bound (:mod:`lmirobust.mu.mixed`, the fast
    route) per arc.  Arcs that fail are halved; if an arc narrower than ``min_arc`` still fails,
    the level α is lowered.  The arcs cover [0, π] (a real system is conjugate-symmetric), so the
    certified α holds on the whole circle.  This is the frequency-interval idea of the MATLAB
    Robust Control Toolbox's ``robstab``, written for the unit circle.

    The frequency block has the loop's n states, so each test optimises an n×n scaling.  Loops
    with more than :data:`LFT_COVER_MAX_STATES` states cover an arc instead by its centre plus a
    bounded complex perturbation (:mod:`lmirobust.uncertain.perturbation_cover`), whose μ test
    has twice the Δ channels whatever n is.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field

import numpy as np

from .._frequency import frequency_response
from ..exceptions import AssumptionError, IterationLimitError
from ..blocks import as_structure
from ..mu.mixed import bisect_real_crossing, track_eigenvalues
from ..mu.sweep import robust_stability as mu_robust_stability
from ..riccati.mixed_mu import mixed_fast_upper_bound
from ..results import _ReprMixin
from ..systems import spectral_radius
from .system import UncertainSystem

__all__ = ["robust_stability", "RobustStabilityMargin", "parametric_stability_margin", "WorstCaseGain", "worst_case_gain",
           "LFT_COVER_MAX_STATES"]

#: Loops with more states certify arcs by :mod:`~lmirobust.uncertain.perturbation_cover` under ``cover="auto"``
#: (the LFT cover optimises an n×n scaling per arc).
LFT_COVER_MAX_STATES = 16


@dataclass(frozen=True, repr=False)
class RobustStabilityMargin(_ReprMixin):
    """The stability margin of a loop over a box of real parameters (module notes).

    Attributes
    ----------
    margin : float
        Certified: stable for every parameter in ``margin``·box (the lower bound).
    margin_upper : float
        A destabilising scaling found: some parameters in ``margin_upper``·box put a pole on the circle.
    frequency : float
        rad/s of the destabilising pole (θ/T).
    worst_parameters : dict
        name → value at the destabilising point.
    worst_normalized : dict
        name → δ at that point (``|δ| ≤ margin_upper``).
    pole : complex
        The closed-loop pole of the sampled system nearest the unit circle there.
    verified : bool
        The sampled system at ``worst_parameters`` has that pole on the circle (to 1e-6), or is stable
        just inside that point and unstable just beyond it (relative steps of 1e-6 along the ray: two
        real poles meeting at z = ±1 move like a square root there).
    certificate : dict
        ``arcs`` (the certified frequency arcs ``(a, b, μ, level)``), ``levels`` tried, ``directions`` searched,
        ``cover`` (``"lft"`` or ``"perturbation"``; the latter adds ``order`` and ``truncation_error`` of M₁₁).
    """

    margin: float
    margin_upper: float
    frequency: float
    worst_parameters: dict
    worst_normalized: dict
    pole: complex
    verified: bool
    certificate: dict = field(default_factory=dict)

    def summary(self) -> str:
        """One line: the bracket, the frequency and the worst parameters.

        Returns
        -------
        str
        """
        if not self.worst_parameters:
            return (f"robust stability margin ≥ {self.margin:.6g} of the parameter box (certified); the search "
                    "found no destabilising parameters")
        worst = ", ".join(f"{k} = {v:.6g}" for k, v in self.worst_parameters.items())
        check = "verified" if self.verified else "NOT verified"
        return (f"robust stability margin in [{self.margin:.6g}, {self.margin_upper:.6g}] of the parameter box; "
                f"destabilised at {self.frequency:.6g} rad/s by {worst} ({check}: pole {self.pole:.6g})")


def _m11(loop: UncertainSystem):
    M, n = loop.M, loop.n_channels
    A, B, C, D = (np.asarray(X, dtype=float) for X in (M.A, M.B, M.C, M.D))
    return A, B[:, :n], C[:n], D[:n, :n]


def _direction_matrix(loop: UncertainSystem, d: np.ndarray) -> np.ndarray:
    reps = list(loop.repetitions.values())
    return np.diag(np.repeat(d, reps))


def _crossing_scale(A, B, C, D, Dd, thetas, responses, cutoff: float = np.inf) -> tuple[float, float]:
    """Smallest ρ > 0 with det(I − ρM₁₁(e^{jθ})D_d) = 0 on the circle, and its θ (module notes).

    Crossings whose interpolated ρ cannot come within 5 % of ``cutoff`` (the best of other
    directions) are not refined: the direction then reports ``inf`` or a larger ρ.
    """
    best, where = np.inf, np.nan
    tracks = track_eigenvalues(np.linalg.eigvals(responses @ Dd))     # one batched eigvals over the θ grid
    for edge in (0, len(thetas) - 1):                 # z = 1 and z = −1: M₁₁ is real there
        for lam in tracks[edge]:
            if abs(lam.imag) <= 1e-9 * max(abs(lam), 1e-300) and lam.real > 0 and 1 / lam.real < best:
                best, where = 1 / lam.real, thetas[edge]
    floor = 1e-9 * max(float(np.max(np.abs(tracks))), 1e-300)
    candidates = []
    for j in range(tracks.shape[1]):
        track = tracks[:, j]
        im = track.imag
        # only crossings of the positive real axis matter (ρ = 1/λ > 0); eigenvalues at 0 carry none
        for k in np.flatnonzero((im[:-1] * im[1:] < 0) & (track.real[:-1] > 0) & (np.abs(track[:-1]) > floor)):
            w = im[k] / (im[k] - im[k + 1])                  # linear interpolation to Im λ = 0
            estimate = (1 - w) * track.real[k] + w * track.real[k + 1]
            if estimate > 0:
                candidates.append((1 / estimate, k, j))
    # refine the most dangerous crossings first; stop when no estimate can beat the refined best by 5 %
    for estimate, k, j in sorted(candidates):
        if estimate * 0.95 >= min(best, cutoff):
            break
        theta, lam = bisect_real_crossing(lambda t: np.linalg.eigvals(frequency_response(A, B, C, D, t) @ Dd),
                                          thetas[k], thetas[k + 1], tracks[k, j], steps=36)
        if lam.real > 0 and 1 / lam.real < best:
            best, where = 1 / lam.real, theta
    return best, where


def _directions(k: int, rng) -> list[np.ndarray]:
    if k <= 10:
        return [np.array(v, dtype=float) for v in itertools.product((-1.0, 1.0), repeat=k)]
    return [rng.choice([-1.0, 1.0], k) for _ in range(1024)]


def _ray_search(loop: UncertainSystem, n_theta: int, rng):
    A, B, C, D = _m11(loop)
    thetas = np.linspace(0.0, np.pi, n_theta)
    responses = np.array([frequency_response(A, B, C, D, t) for t in thetas])
    k = len(loop.parameters)
    scored = []
    for d in _directions(k, rng):
        rho, theta = _crossing_scale(A, B, C, D, _direction_matrix(loop, d), thetas, responses)
        scored.append((rho, theta, d))     # every vertex refined: the best three seed the sweeps below
    scored.sort(key=lambda item: item[0])
    best = scored[0]
    for rho, theta, d in scored[:3]:                  # sweep each coordinate of the best vertices
        for i in range(k):
            for value in np.linspace(-1.0, 1.0, 21):
                e = d.copy()
                e[i] = value
                if not np.any(e):
                    continue
                e = e / np.max(np.abs(e))
                r, t = _crossing_scale(A, B, C, D, _direction_matrix(loop, e), thetas, responses, best[0])
                if r < best[0]:
                    best = (r, t, e)
    return best, len(scored)


def _arc_matrix(A, B, C, D, theta0: float, half: float) -> np.ndarray:
    """R of the module notes for the arc θ₀ ± half (frequency block first)."""
    n = A.shape[0]
    tau, c = np.tan(half / 2), np.exp(-1j * theta0)
    E = np.linalg.inv(np.eye(n) - c * A)
    R11 = -1j * tau * np.eye(n) - 2j * tau * c * E @ A
    return np.block([[R11, E @ B], [-2j * tau * c * C @ E, D + c * C @ E @ B]])


def _certified_level(make_test, level: float, step: float, arcs: int, min_arc: float, max_tests: int,
                     max_levels: int, what: str, level_tests: int | None = None):
    """The first of ``level, level·step, level·step², …`` at which ``make_test(level)(a, b) < 1`` on arcs covering [0, π].

    Arcs that fail are halved down to ``min_arc``; below that, or after ``level_tests`` tests at
    one level (None: no limit), the level moves.  An arc certified at one level stays certified
    at the next (a smaller box, or a larger gain bound, only relaxes the test), so each move
    re-tests only the arcs not yet passed, contiguous ones merged back up to the initial width.

    Returns
    -------
    level, passed, tries
        ``level`` is None when ``max_levels`` moves did not certify; ``passed`` lists ``(a, b, μ, level)``;
        ``tries`` lists ``(level, certified, μ tests so far)``.
    """
    edges = np.linspace(0.0, np.pi, arcs + 1)
    pending = [(a, b) for a, b in zip(edges[:-1], edges[1:])]
    passed, tries, tests = [], [], 0
    for _ in range(max_levels):
        arc_test, at_level = make_test(level), 0
        while pending:
            if level_tests is not None and at_level >= level_tests:
                break
            a, b = pending.pop()
            tests += 1
            at_level += 1
            if tests > max_tests:
                raise IterationLimitError(f"the {what} certification used {max_tests} μ tests without covering "
                                          "[0, π]")
            mu = arc_test(a, b)
            if mu < 1:
                passed.append((a, b, mu, level))
            elif b - a > min_arc:
                mid = 0.5 * (a + b)
                pending += [(a, mid), (mid, b)]
            else:
                pending.append((a, b))
                break
        tries.append((level, not pending, tests))
        if not pending:
            return level, passed, tries
        pending = _merged(pending, np.pi / arcs)
        level *= step
    return None, passed, tries


def _merged(pending: list, widest: float) -> list:
    """Contiguous arcs joined into arcs no wider than ``widest`` (in the order they are popped: last first)."""
    out = []
    for a, b in sorted(pending):
        if out and out[-1][1] == a and b - out[-1][0] <= widest * (1 + 1e-12):
            out[-1] = (out[-1][0], b)
        else:
            out.append((a, b))
    return out[::-1]


def _stability_test(loop: UncertainSystem):
    """``make_test(level)``: the arc test of the module notes with Δ scaled by ``level``."""
    A, B, C, D = _m11(loop)
    n = A.shape[0]
    structure = as_structure([[-n, 0]] + loop.blocks.tolist() if n else loop.blocks.tolist())

    def make_test(level):
        scale = np.concatenate([np.ones(n), level * np.ones(loop.n_channels)])

        def arc_test(a, b):            # a feasibility test: the D-G search stops below 1
            R = _arc_matrix(A, B, C, D, 0.5 * (a + b), 0.5 * (b - a)) * scale[None, :]
            return mixed_fast_upper_bound(R, structure, target=1.0)[0]

        return arc_test

    return make_test


#: How close to the unit circle the destabilising pole must be, and the relative step of the crossing test.
VERIFY_TOL = 1e-6


def _destabilising_pole(loop: UncertainSystem, worst_norm: dict) -> tuple[complex, bool]:
    """The pole nearest the unit circle at the destabilising parameters δ*, and whether δ* is verified.

    Verified: that pole is within :data:`VERIFY_TOL` of the circle, or the loop *crosses* there —
    stable at (1 − VERIFY_TOL)·δ* and unstable at (1 + VERIFY_TOL)·δ*.  The crossing test is needed
    where two real poles meet on the circle (at z = ±1): they split like the square root of the
    distance from δ*, so a δ* accurate to 1e-12 can leave them 1e-6 off the circle (measured on the
    glass-tube 1-2 loop: poles 1 + 1.24e-6 and 1 − 1.31e-6 at δ*, radius 1 − 5.8e-8 at (1 − 1e-6)·δ*,
    1 + 1.4e-5 at (1 + 1e-6)·δ*).
    """
    def poles(factor):
        sampled = loop.sample(normalized={name: factor * value for name, value in worst_norm.items()})
        return np.linalg.eigvals(np.asarray(sampled.A, dtype=float))

    at = poles(1.0)
    pole = complex(at[np.argmin(np.abs(np.abs(at) - 1))])
    if abs(abs(pole) - 1) < VERIFY_TOL:
        return pole, True
    inside, beyond = poles(1 - VERIFY_TOL), poles(1 + VERIFY_TOL)
    return pole, bool(np.max(np.abs(inside)) < 1 <= np.max(np.abs(beyond)))


def robust_stability(M, blocks=None, omega=None, **kwargs):
    """Robust stability of a loop: over a box of real parameters, or of M–Δ for a block structure.

    One route, verified independently: certified by one D-G upper bound of mixed μ per frequency arc (the
    arcs cover the whole circle) and the worst parameters verified by a pole on the circle or a stability
    crossing.

    For an :class:`~lmirobust.UncertainSystem` (a loop whose uncertainty is a box of real
    parameters) the margin over the box is returned, with certified bounds over all frequencies
    and the worst parameters verified: :func:`parametric_stability_margin` (``blocks`` and
    ``omega`` are not used; ``kwargs`` go there).  For a stable system ``M`` and a structure
    ``blocks``: :func:`lmirobust.mu.robust_stability`, the μ sweep of M–Δ (stable for every
    structured ‖Δ‖∞ < 1/peak μ).

    Parameters
    ----------
    M : stable discrete system or UncertainSystem
        The map the uncertainty sees (N11 of the N–Δ form), ``Σc × Σr`` of the structure; or
        an uncertain closed loop.
    blocks : array_like
        The structure of Δ (MATLAB ``mussv`` convention: ``[r, c]`` full, ``[r, 0]`` repeated
        complex scalar).
    omega : array_like, optional
        Frequencies in rad/s; default a grid refined near lightly damped poles.
    **kwargs
        Passed to :func:`parametric_stability_margin` or :func:`lmirobust.mu_sweep`.

    Returns
    -------
    RobustAnalysis or RobustStabilityMargin
        ``robust_stability`` (the μ sweep with its bounds) and ``stability_margin`` =
        1/peak upper bound; for an ``UncertainSystem`` a :class:`RobustStabilityMargin`.

    Raises
    ------
    AssumptionError
        ``M`` is unstable (μ analysis assumes a nominally stable loop).
    """
    if isinstance(M, UncertainSystem):
        return parametric_stability_margin(M, **kwargs)
    return mu_robust_stability(M, blocks, omega, **kwargs)


def parametric_stability_margin(loop: UncertainSystem, *, n_theta: int = 400, arcs: int = 8, tol: float = 2e-2,
                                min_arc: float | None = None, max_tests: int = 2000, seed: int = 0,
                                cover: str = "auto", level_tests: int | None = None) -> RobustStabilityMargin:
    """The robust-stability margin of a discrete loop over its parameter box, bracketed (module notes).

    Parameters
    ----------
    loop : UncertainSystem
        The closed loop (any inputs and outputs; the Δ channels are what matters), discrete,
        nominally stable.
    n_theta : int
        θ grid of the destabilising search on [0, π] (crossings are bisected between points).
    arcs : int
        Initial number of arcs of the certification (halved where needed).
    tol : float
        The certified margin is sought at ``margin_upper/(1 + tol)``, lowered by that factor until
        it is certified.
    min_arc : float, optional
        The narrowest arc (rad) before the level is lowered; default 1e-3 for the LFT cover and
        1e-8 for the perturbation cover (whose arcs near a pole at distance d must be shorter than
        d, but where the Neumann bound fails no μ test is spent).
    max_tests : int
        Bound on the μ tests of one certification (``IterationLimitError`` beyond).
    seed : int
        Seed for the direction search when there are more than 10 parameters.
    cover : {"auto", "lft", "perturbation"}
        How an arc is certified: ``"lft"`` the frequency as a real parameter repeated n times
        (module notes), ``"perturbation"`` the arc's centre plus a bounded complex perturbation
        (:mod:`lmirobust.uncertain.perturbation_cover`, for loops with many states); ``"auto"``
        takes ``"lft"`` up to :data:`LFT_COVER_MAX_STATES` states.
    level_tests : int, optional
        μ tests spent at one level before it is lowered; default no limit for the LFT cover and 200
        for the perturbation cover, whose arcs become very short where the level is within a few
        per mille of the bound (measured on the glass-tube loop: 600 arcs of 10⁻⁵ rad at 0.02 rad).

    Returns
    -------
    RobustStabilityMargin
    """
    if loop.dt in (0, None, False):
        raise AssumptionError("the margin is computed on the unit circle: discretise the uncertain loop first "
                              "(UncertainSystem.c2d(dt), bilinear)")
    A = np.asarray(loop.M.A, dtype=float)
    if A.size and spectral_radius(A) >= 1:
        raise AssumptionError(f"the nominal loop is unstable (spectral radius {spectral_radius(A):.6g}): the "
                              "margin measures how far the parameters can go before stability is lost")
    rng = np.random.default_rng(seed)
    (rho, theta, d), n_dirs = _ray_search(loop, n_theta, rng)
    names = [p.name for p in loop.parameters]
    if not np.isfinite(rho):
        rho, theta, d = np.inf, np.nan, np.zeros(len(names))
    start = rho / (1 + tol) if np.isfinite(rho) else 1e3
    make_test, cover_info = _cover(loop, cover)
    lft = cover_info["cover"] == "lft"
    min_arc = (1e-3 if lft else 1e-8) if min_arc is None else min_arc
    level_tests = (None if lft else 200) if level_tests is None else level_tests
    level, passed, tries = _certified_level(make_test, start, 1 / (1 + tol), arcs, min_arc, max_tests, 40, "stability",
                                            level_tests)
    level = 0.0 if level is None else level
    worst_norm = {name: float(rho * di) for name, di in zip(names, d)} if np.isfinite(rho) else {}
    worst = {p.name: p.nominal + p.half_width * worst_norm[p.name] for p in loop.parameters} if worst_norm else {}
    pole, verified = _destabilising_pole(loop, worst_norm) if worst_norm else (complex(np.nan), False)
    T = 1.0 if loop.dt is True else float(loop.dt)
    return RobustStabilityMargin(margin=float(level), margin_upper=float(rho), frequency=float(theta / T),
                                 worst_parameters=worst, worst_normalized=worst_norm, pole=pole, verified=verified,
                                 certificate={"arcs": passed, "levels": tries, "directions": n_dirs, **cover_info})


def _cover(loop: UncertainSystem, cover: str):
    """``(make_test, info)`` of the chosen arc certificate; ``info`` names it (and its truncation)."""
    from .._validation import choice
    from .perturbation_cover import perturbation_cover

    choice(cover, "cover", ("auto", "lft", "perturbation"))
    if cover == "auto":
        cover = "lft" if loop.M.nstates <= LFT_COVER_MAX_STATES else "perturbation"
    if cover == "lft":
        return _stability_test(loop), {"cover": "lft"}
    make_test, info = perturbation_cover(*_m11(loop), loop.dt, loop.blocks)
    return make_test, {"cover": "perturbation", **info}


@dataclass(frozen=True, repr=False)
class WorstCaseGain(_ReprMixin):
    """The peak H∞ gain of an uncertain system over its parameter box, bracketed.

    Attributes
    ----------
    lower : float
        ‖G(δ*)‖∞ at the worst parameters found (attained: ``verified`` recomputes it).
    upper : float
        Certified: ‖G(δ)‖∞ ≤ ``upper`` for every δ in the box, on every frequency.
    frequency : float
        rad/s of the peak at δ*.
    worst_parameters, worst_normalized : dict
        name → value and name → δ at δ*.
    verified : bool
        The sampled system at δ* has H∞ norm ``lower`` (to 1e-9 relative) by the pencil.
    certificate : dict
        ``arcs`` certified ``(a, b, μ, level ≤ upper)``, ``levels`` tried, ``evaluations`` of the search.
    """

    lower: float
    upper: float
    frequency: float
    worst_parameters: dict
    worst_normalized: dict
    verified: bool
    certificate: dict = field(default_factory=dict)

    def __float__(self) -> float:
        return float(self.upper)

    def summary(self) -> str:
        """One line: the bracket and the worst parameters.

        Returns
        -------
        str
        """
        worst = ", ".join(f"{k} = {v:.6g}" for k, v in self.worst_parameters.items())
        return (f"worst-case gain in [{self.lower:.6g}, {self.upper:.6g}] over the parameter box; peak at "
                f"{self.frequency:.6g} rad/s for {worst}")


def _gain_search(loop: UncertainSystem, rng):
    from ..riccati.norms import hinf_norm_pencil

    names = [p.name for p in loop.parameters]
    k = len(names)

    def gain(d):
        try:
            r = hinf_norm_pencil(loop.sample(normalized=dict(zip(names, d))))
        except Exception:    # an ill-posed corner (I − D_ΔΔ·Δ singular) counts as an infinite gain
            return np.inf, np.nan
        return r.value, r.frequency

    scored = sorted(((*gain(d), d) for d in _directions(k, rng)), key=lambda item: -item[0])
    best, evaluations = scored[0], len(scored)
    for _, _, d in scored[:3]:
        for i in range(k):
            for value in np.linspace(-1.0, 1.0, 21):
                e = d.copy()
                e[i] = value
                g, w = gain(e)
                evaluations += 1
                if g > best[0]:
                    best = (g, w, e)
    return best, evaluations


def _gain_test(loop: UncertainSystem):
    """``make_test(level)``: μ of [[M_ΔΔ, M_Δw], [M_zΔ/level, M_zw/level]] on an arc over diag(sI, Δ, Δ_perf)."""
    M, nc = loop.M, loop.n_channels
    A, B, C, D = (np.asarray(X, dtype=float) for X in (M.A, M.B, M.C, M.D))
    n, p, m = A.shape[0], loop.noutputs, loop.ninputs
    structure = as_structure(([[-n, 0]] if n else []) + loop.blocks.tolist() + [[m, p]])

    def make_test(level):
        rows = np.concatenate([np.ones(n + nc), np.ones(p) / level])

        def arc_test(a, b):
            R = rows[:, None] * _arc_matrix(A, B, C, D, 0.5 * (a + b), 0.5 * (b - a))
            return mixed_fast_upper_bound(R, structure, target=1.0)[0]

        return arc_test

    return make_test


def worst_case_gain(loop: UncertainSystem, *, tol: float = 2e-2, arcs: int = 8, min_arc: float = 1e-3,
                    max_tests: int = 2000, seed: int = 0) -> WorstCaseGain:
    """The largest H∞ gain of a discrete uncertain system over its parameter box, bracketed.

    One route, verified independently: bracketed by a mixed-μ upper bound and a verified worst
    parameter point.

    The lower bound is the gain of the worst parameters a vertex-and-coordinate search finds
    (each a pencil H∞ norm of the sampled system).  The upper bound is certified on every
    frequency by the main-loop theorem on arcs (module notes): ‖F_u(M, Δ)‖∞ < β for all Δ
    in the box if the mixed μ of the arc matrix with the performance rows divided by β is < 1
    over diag(sI_n, Δ, Δ_perf), Δ_perf a full complex block; β starts at lower·(1 + tol) and
    grows by that factor until it is certified.

    Parameters
    ----------
    loop : UncertainSystem
        Discrete, nominally stable.
    tol, arcs, min_arc, max_tests, seed
        As in :func:`parametric_stability_margin`.

    Returns
    -------
    WorstCaseGain
    """
    from ..riccati.norms import hinf_norm_pencil

    if loop.dt in (0, None, False):
        raise AssumptionError("discretise the uncertain system first (UncertainSystem.c2d(dt), bilinear)")
    rng = np.random.default_rng(seed)
    (gain, omega, d), evaluations = _gain_search(loop, rng)
    names = [p.name for p in loop.parameters]
    if not np.isfinite(gain):
        raise AssumptionError("the uncertain system is unstable or ill posed somewhere in its box: its worst-case "
                              "gain is infinite (see parametric_stability_margin for the margin)")
    level, passed, tries = _certified_level(_gain_test(loop), gain * (1 + tol), 1 + tol, arcs, min_arc, max_tests,
                                            60, "gain")
    if level is None:
        raise IterationLimitError(f"no level up to {tries[-1][0]:.6g} could be certified; the gain may be unbounded")
    worst_norm = {name: float(x) for name, x in zip(names, d)}
    worst = {p.name: p.nominal + p.half_width * worst_norm[p.name] for p in loop.parameters}
    again = hinf_norm_pencil(loop.sample(normalized=worst_norm)).value
    return WorstCaseGain(lower=float(gain), upper=float(level), frequency=float(omega) if omega is not None else 0.0,
                         worst_parameters=worst, worst_normalized=worst_norm,
                         verified=bool(abs(again - gain) <= 1e-9 * max(gain, 1e-300)),
                         certificate={"arcs": passed, "levels": tries, "evaluations": evaluations})

r"""The gap and the ν-gap between two discrete plants: :func:`gapmetric` (as MATLAB's ``gapmetric``).

Both are built on the normalized right graph symbols ``Gᵢ = [Nᵢ; Mᵢ]`` (``Pᵢ = NᵢMᵢ⁻¹``,
``Gᵢ~Gᵢ = I``; :func:`lmirobust.ncf`) and the left one ``G̃₂ = [−M̃₂, Ñ₂]`` of ``P₂``.

**ν-gap** (Vinnicombe 2001, Def. 3.1 and Thm 3.8): ``δν(P₁, P₂) = ‖G̃₂G₁‖∞`` when
``det G₂~G₁`` has no zero on the unit circle and winding number 0 around it, and ``1`` otherwise.
``‖G̃₂G₁(e^{jθ})‖`` is the chordal distance ``κ(P₁(e^{jθ}), P₂(e^{jθ}))`` (for SISO
``|p₁ − p₂|/√((1 + |p₁|²)(1 + |p₂|²))``); its peak is found by the pencil (:func:`lmirobust.hinf_norm`),
so the value comes with the frequency where it is reached.

*The winding number is counted, not sampled.*  ``det Φ(z)``, ``Φ = G₂~G₁`` with ``G₂~(z) = G₂(1/z)ᵀ``,
is the ratio of ``det S(z)`` — the Rosenbrock pencil of a descriptor realization of ``Φ`` — and of
``det(zI − A₁)·det(zA₂ᵀ − I)``.  The realization of ``G₂~`` needs no inverse of ``A₂`` (``A₂`` may be
singular): with ``v`` its input, ``(zA₂ᵀ − I)ξ = C₂ᵀv``, ``η = zξ`` and output ``D₂ᵀv − B₂ᵀη`` (then
``B₂ᵀz(I − zA₂ᵀ)⁻¹C₂ᵀ = B₂ᵀ(z⁻¹I − A₂ᵀ)⁻¹C₂ᵀ``).  By the argument principle the winding number of
``det Φ`` around the circle is the number of finite generalized eigenvalues of ``S`` inside the disc minus
the number of roots of the denominator inside, which are the ``n₁`` eigenvalues of the stable ``A₁`` (those
of ``zA₂ᵀ − I`` are ``1/λ(A₂)``, outside).  A zero within :data:`CIRCLE_TOL` of the circle counts as on it
(the condition fails: ``δν = 1``).

**Gap** (Georgiou 1988): ``δ(P₁, P₂) = max(δ⃗(P₁, P₂), δ⃗(P₂, P₁))`` with the directed gap
``δ⃗(P₁, P₂) = min_{Q ∈ H∞} ‖G₁ − G₂Q‖∞``, a model-matching H∞ problem: the generalized plant
``z = G₁w − G₂u``, ``y = w`` with ``u = Qy`` (internally stable iff ``Q`` is stable), solved by
:func:`lmirobust.hinf_syn`; the level its controller reaches (recomputed on the closed loop) is the upper
end, the highest level its γ-iteration proved infeasible the lower end.  Always ``δν ≤ δ ≤ 1``.

References
----------
G. Vinnicombe, *Uncertainty and Feedback: H∞ Loop-Shaping and the ν-Gap Metric*, Imperial College Press
(2001).  T. T. Georgiou, "On the computation of the gap metric", Systems & Control Letters 11 (1988) 253–257.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np
import scipy.linalg as sla

from . import _validation as checks
from .exceptions import AssumptionError, DimensionError, InfeasibleError, TimebaseError
from .results import _ReprMixin

__all__ = ["gapmetric", "GapMetric", "nugap_winding_number", "CIRCLE_TOL"]

#: A zero of ``det G₂~G₁`` closer than this to the unit circle counts as on it.
CIRCLE_TOL = 1e-9


@dataclass(frozen=True, repr=False)
class GapMetric(_ReprMixin):
    """The gap and the ν-gap of two plants; unpacks as ``gap, nugap = gapmetric(P1, P2)`` (MATLAB's order).

    Attributes
    ----------
    gap, nugap : float
        The certified upper ends: ``gap_bracket[1]`` and ``nugap_bracket[1]`` (``gap`` is ``None`` when not
        asked for).
    gap_bracket, nugap_bracket : (float, float)
        ``[lower, upper]``: the ν-gap's lower end is ``κ`` at ``frequency`` (attained), its upper end the
        pencil's certified level; the gap's from the model-matching H∞ problems (module docstring).
    frequency : float or None
        Where the chordal distance reaches the ν-gap (rad/s); ``None`` when the winding condition fails.
    winding_number : int or None
        ``wno det G₂~G₁`` (``None`` when ``det`` vanishes on the circle).
    directed : (float, float)
        ``δ⃗(P₁, P₂)``, ``δ⃗(P₂, P₁)`` (upper ends).
    """

    gap: float
    nugap: float
    gap_bracket: tuple
    nugap_bracket: tuple
    frequency: float | None
    winding_number: int | None
    directed: tuple

    def __iter__(self):
        return iter((self.gap, self.nugap))

    @property
    def winding_condition(self) -> bool:
        """Whether Vinnicombe's winding-number condition holds (otherwise ``nugap = 1``)."""
        return self.winding_number == 0

    def summary(self) -> str:
        """One line: both metrics and where the ν-gap is reached.

        Returns
        -------
        str
        """
        where = (f"at ω = {self.frequency:.4g} rad/s" if self.frequency is not None else
                 f"winding condition fails (wno = {self.winding_number})")
        head = "" if self.gap is None else f"gap {self.gap:.6g}, "
        return f"{head}ν-gap {self.nugap:.6g} ({where})"


def gapmetric(P1, P2, *, gap: bool = True) -> GapMetric:
    """The gap and the ν-gap between two discrete plants of the same size.

    Parameters
    ----------
    P1, P2 : StateSpace or TransferFunction
        Discrete, ``p × m``, the same sample time; unstable plants are allowed.
    gap : bool
        Also compute the gap (two H∞ model-matching syntheses); ``False``: the ν-gap only (``gap`` and its
        bracket are then ``None``).

    Returns
    -------
    GapMetric
        ``gap, nugap = gapmetric(P1, P2)`` as in MATLAB; the object also carries the brackets, the
        frequency of the ν-gap and the winding number.

    Raises
    ------
    DimensionError
        The plants have different sizes.
    TimebaseError
        A plant is continuous, or the sample times differ.

    Examples
    --------
    >>> import control, lmirobust as lr
    >>> P1 = control.tf([1.0], [1, -0.9], 1.0); P2 = control.tf([1.0], [1, -1.1], 1.0)
    >>> gap, nugap = lr.gapmetric(0.01 * P1, 0.01 * P2)   # low gain, one stable, one unstable: far apart
    >>> round(nugap, 6), round(gap, 6)
    (1.0, 1.0)
    >>> round(lr.gapmetric(10 * P1, 10 * P2).nugap, 6)    # high gain: feedback hardly tells them apart
    0.019998
    """
    from .ncf import ncf
    S1, S2 = _plants(P1, P2)
    f1, f2 = ncf(S1), ncf(S2)
    G1, G2 = _right_graph(f1, S1.dt), _right_graph(f2, S2.dt)
    nugap, nu_bracket, frequency, wno = _nugap(S1, G1, G2, _left_graph(f2, S2.dt))
    if not gap:
        return GapMetric(None, nugap, None, nu_bracket, frequency, wno, (None, None))
    d12, d21 = _directed_gap(G1, G2), _directed_gap(G2, G1)
    lower = max(d12[0], d21[0], nu_bracket[0])
    upper = min(1.0, max(d12[1], d21[1]))
    upper = max(upper, nugap)               # δν ≤ δ: a gap bound below the ν-gap would be a numerical artefact
    return GapMetric(upper, nugap, (min(lower, upper), upper), nu_bracket, frequency, wno, (d12[1], d21[1]))


def _plants(P1, P2):
    S1, S2 = checks.discrete_system(P1, "P1"), checks.discrete_system(P2, "P2")
    if (S1.noutputs, S1.ninputs) != (S2.noutputs, S2.ninputs):
        raise DimensionError(f"P1 is {S1.noutputs}x{S1.ninputs} and P2 {S2.noutputs}x{S2.ninputs}: the gap compares "
                             "plants of one size")
    if S1.dt != S2.dt:
        raise TimebaseError(f"P1 has sample time {S1.dt} and P2 {S2.dt}: resample one of them (lmirobust.c2d of the "
                            "continuous model at the other's sample time)")
    return S1, S2


def _right_graph(f, dt) -> control.StateSpace:
    """``[N; M]`` of the normalized right coprime factors ``f`` (stable, ``G~G = I``)."""
    N, M = f.N_right, f.M_right
    return control.StateSpace(N.A, N.B, np.vstack([N.C, M.C]), np.vstack([N.D, M.D]), dt)


def _left_graph(f, dt) -> control.StateSpace:
    """``[−M̃, Ñ]`` of the normalized left coprime factors ``f``."""
    N, M = f.N, f.M
    return control.StateSpace(N.A, np.hstack([-M.B, N.B]), N.C, np.hstack([-M.D, N.D]), dt)


def nugap_winding_number(G1, G2) -> int | None:
    """``wno det G₂~G₁`` around the unit circle, counted from generalized eigenvalues (module docstring).

    Parameters
    ----------
    G1, G2 : StateSpace
        Stable, the same size (graph symbols).

    Returns
    -------
    int or None
        ``None`` when ``det G₂~G₁`` has a zero within :data:`CIRCLE_TOL` of the circle.
    """
    A1, B1, C1, D1 = (np.asarray(x, float) for x in (G1.A, G1.B, G1.C, G1.D))
    A2, B2, C2, D2 = (np.asarray(x, float) for x in (G2.A, G2.B, G2.C, G2.D))
    n1, n2, m = A1.shape[0], A2.shape[0], B1.shape[1]
    Z, I1, I2 = np.zeros, np.eye(n1), np.eye(n2)
    E = sla.block_diag(I1, I2, Z((n2, n2)), Z((m, m)))
    A = np.block([[A1, Z((n1, n2)), Z((n1, n2)), B1],
                  [Z((n2, n1)), Z((n2, n2)), I2, Z((n2, m))],
                  [C2.T @ C1, I2, -A2.T, C2.T @ D1],
                  [-D2.T @ C1, Z((m, n2)), B2.T, -D2.T @ D1]])
    eigs = sla.eigvals(A, E)
    finite = eigs[np.isfinite(eigs)]
    radius = np.abs(finite)
    if np.any(np.abs(radius - 1.0) <= CIRCLE_TOL * np.maximum(1.0, radius)):
        return None
    return int(np.sum(radius < 1.0)) - n1


def _nugap(S1, G1, G2, left2):
    """``(δν, bracket, frequency, winding number)`` from the right graphs and ``P₂``'s left graph."""
    from .analysis import hinf_norm
    wno = nugap_winding_number(G1, G2)
    if wno != 0:
        return 1.0, (1.0, 1.0), None, wno
    psi = control.series(G1, left2)                       # G̃₂G₁
    norm = hinf_norm(psi)
    dt = 1.0 if S1.dt is True else float(S1.dt)
    theta = (norm.frequency or 0.0) * dt
    attained = float(np.linalg.norm(np.atleast_2d(psi(np.exp(1j * theta))), 2))
    upper = min(1.0, float(norm.value) * (1 + 2e-9))
    return upper, (min(attained, upper), upper), norm.frequency, wno


def _directed_gap(G1, G2) -> tuple:
    """``[lower, upper]`` of ``min_{Q ∈ H∞} ‖G₁ − G₂Q‖∞`` (model matching by the Riccati H∞ synthesis)."""
    from .riccati.hinf import proven_infeasible_level
    from .synthesis import hinf_syn
    from .systems import GeneralizedPlant
    A1, B1, C1, D1 = (np.asarray(x, float) for x in (G1.A, G1.B, G1.C, G1.D))
    A2, B2, C2, D2 = (np.asarray(x, float) for x in (G2.A, G2.B, G2.C, G2.D))
    n1, n2, m = A1.shape[0], A2.shape[0], B1.shape[1]
    if n1 + n2 == 0:                # constant graphs: the least-squares Q = G₂ᵀG₁ is optimal pointwise (G₂ᵀG₂ = I)
        value = float(np.linalg.norm(D1 - D2 @ (D2.T @ D1), 2))
        return value, value
    plant = GeneralizedPlant.from_blocks(
        sla.block_diag(A1, A2), np.vstack([B1, np.zeros((n2, m))]), np.vstack([np.zeros((n1, m)), B2]),
        np.hstack([C1, -C2]), np.zeros((m, n1 + n2)), D1, -D2, np.eye(m), np.zeros((m, m)), G1.dt)
    try:
        res = hinf_syn(plant, method="riccati", check=False)
    except (AssumptionError, InfeasibleError):         # never expected: both graph symbols are stable and inner
        return 0.0, 1.0
    achieved = float(res.verification.achieved)
    return min(proven_infeasible_level(res.history), achieved), min(1.0, achieved)

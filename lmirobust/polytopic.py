r"""Multi-model (polytopic) state feedback (LMI only): :func:`polytopic_state_feedback`.

One static gain ``u = Kx`` for a set of plants — the vertices of a parameter box, a bank of identified
models — with a certified worst-case H∞ or H2 level that holds on every vertex *and on their convex
hull* (the LMIs are affine in the plant data, :mod:`lmirobust.lmi.polytopic`).  Two Lyapunov
structures: one common matrix (quadratic stability, the classical form) and the extended
parameter-dependent conditions of de Oliveira, Bernussou & Geromel, never more conservative.

Verified before it is returned: every vertex's closed loop recomputed (pencil or Gramian) and ``≤``
the certified level, and the same on random points of the convex hull; bracketed below by the worst
vertex's own Riccati optimum (no gain does better on that vertex, so none does better on the set).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import control
import numpy as np

from .exceptions import DimensionError, InvalidOptionError, TimebaseError, VerificationError
from .lmi.layer import LmiCertificate
from .lmi.polytopic import polytopic_state_feedback_lmi
from .results import SolverInfo, _ReprMixin
from .riccati.norms import h2_norm_gramian, hinf_norm_pencil
from .systems import spectral_radius

__all__ = ["polytopic_state_feedback", "PolytopicResult", "VertexCheck"]

#: Relative tolerance of "achieved ≤ certified".
BOUND_TOL = 1e-6
#: Random points of the convex hull checked besides the vertices.
HULL_SAMPLES = 32


@dataclass(frozen=True, repr=False)
class VertexCheck(_ReprMixin):
    """One plant of the set: its certified level, the level its closed loop reaches, its own optimum."""

    bound: float
    achieved: float
    spectral_radius: float
    optimum: float | None


@dataclass(frozen=True, repr=False)
class PolytopicResult(_ReprMixin):
    """A verified gain for a set of plants (:func:`polytopic_state_feedback`).

    Attributes
    ----------
    gain : ndarray (nu, nx)
        ``u = K x``.
    controller : StateSpace
        The static gain as a system (no states), as :func:`lmirobust.hinf_state_feedback` returns it.
    objective, lyapunov : str
    bound : float
        The certified worst-case level over the convex hull of the plants.
    vertices : tuple of VertexCheck
    hull_worst : float
        The largest level found on :data:`HULL_SAMPLES` random points of the hull (≤ ``bound``).
    bracket : (float, float)
        ``(max_i optimum_i, max_i achieved_i)``: the best worst-vertex level any gain can reach lies inside.
    certificate : LmiCertificate
    """

    gain: np.ndarray
    controller: Any
    objective: str
    lyapunov: str
    bound: float
    vertices: tuple
    hull_worst: float
    bracket: tuple
    certificate: LmiCertificate
    solver: SolverInfo | None = None
    certificates: dict | None = None

    def summary(self) -> str:
        """A few lines: the certified and achieved levels.

        Returns
        -------
        str
        """
        name = "H∞" if self.objective == "hinf" else "H2"
        lines = [f"PolytopicResult: {name} ≤ {self.bound:.6g} on all {len(self.vertices)} plants and their convex hull "
                 f"({self.lyapunov} Lyapunov); worst vertex achieves {self.bracket[1]:.6g}, no gain below "
                 f"{self.bracket[0]:.6g}"]
        lines += [f"  plant {i}: achieved {v.achieved:.6g} ≤ {v.bound:.6g}"
                  + ("" if v.optimum is None else f" (its own optimum {v.optimum:.6g})")
                  for i, v in enumerate(self.vertices)]
        return "\n".join(lines)


def polytopic_state_feedback(plants, ncon: int, *, objective: str = "hinf", lyapunov: str = "extended",
                             solver: str | None = None, seed: int = 0) -> PolytopicResult:
    r"""One state-feedback gain for a set of discrete plants, H∞ or H2 worst case certified on their hull.

    Parameters
    ----------
    plants : sequence of StateSpace
        Each ``[w; u] → z`` (states measured), the same sizes and sample time; the last ``ncon`` inputs
        are the controls.
    ncon : int
    objective : {"hinf", "h2"}
        Minimise the worst plant's closed-loop H∞ norm, or its H2 norm.
    lyapunov : {"extended", "common"}
        Parameter-dependent Lyapunov matrices with a common slack (de Oliveira et al.), or one common
        Lyapunov matrix (quadratic stability).
    solver : str, optional
    seed : int
        The random hull points of the final check.

    Returns
    -------
    PolytopicResult

    Raises
    ------
    InfeasibleError
        No gain with this Lyapunov structure stabilises every plant.
    VerificationError
        A vertex or hull point exceeds the certified level (a check; never expected).

    References
    ----------
    M. C. de Oliveira, J. Bernussou, J. C. Geromel, "A new discrete-time robust stability condition",
    Systems & Control Letters 37 (1999) 261–265; M. C. de Oliveira, J. C. Geromel, J. Bernussou,
    "Extended H2 and H∞ norm characterizations and controller parametrizations for discrete-time
    systems", IJC 75 (2002) 666–679.

    Examples
    --------
    >>> import control, numpy as np, lmirobust as lr
    >>> def plant(a):                     # x⁺ = [[a, 1], [0, 0.5]]x + w + u, z = (x₁, u)
    ...     return control.ss([[a, 1.0], [0.0, 0.5]], [[1.0, 0.0], [0.0, 1.0]], [[1.0, 0.0], [0.0, 0.0]],
    ...                       [[0.0, 0.0], [0.0, 1.0]], 1.0)
    >>> res = lr.polytopic_state_feedback([plant(0.8), plant(1.2)], 1)
    >>> all(v.achieved <= res.bound for v in res.vertices)
    True
    """
    if objective not in ("hinf", "h2"):
        raise InvalidOptionError(f"objective={objective!r}: 'hinf' or 'h2'")
    if lyapunov not in ("extended", "common"):
        raise InvalidOptionError(f"lyapunov={lyapunov!r}: 'extended' or 'common'")
    systems, vertices = _vertices(plants, ncon)
    optima = [_vertex_optimum(P, ncon, objective) for P in systems]
    unit = max([o for o in optima if o is not None and o > 0] or [1.0])
    t, su = _common_scaling(vertices)
    scaled = [(A * t[None, :] / t[:, None], B1 / t[:, None], B2 * su[None, :] / t[:, None], C1 * t[None, :] / unit,
               D11 / unit, D12 * su[None, :] / unit) for A, B1, B2, C1, D11, D12 in vertices]
    K, bound, per_vertex, certificates, prob = polytopic_state_feedback_lmi(scaled, objective, lyapunov,
                                                                             solver=solver)
    K = su[:, None] * K / t[None, :]                  # u = S_u ũ, x = diag(t) x̃: K = S_u K̃ diag(t)⁻¹
    bound, per_vertex = bound * unit, [b * unit for b in per_vertex]
    checks = [VertexCheck(b, *_closed_loop_level(v, K, objective, systems[0].dt), o)
              for v, b, o in zip(vertices, per_vertex, optima)]
    hull_worst = _hull_worst(vertices, K, objective, systems[0].dt, seed)
    certificate = prob.certify()
    failures = [f"plant {i}: closed-loop level {c.achieved:.10g} exceeds its certified {c.bound:.10g}"
                for i, c in enumerate(checks) if not c.achieved <= c.bound * (1 + BOUND_TOL)]
    if not hull_worst <= bound * (1 + BOUND_TOL):
        failures.append(f"a point of the convex hull reaches {hull_worst:.10g} above the certified {bound:.10g}")
    if not certificate.passed:
        failures.append(f"the SDP's point fails {certificate.worst.name}")
    if failures:
        raise VerificationError("polytopic_state_feedback: " + "; ".join(failures))
    lower = max([o for o in optima if o is not None] or [0.0])
    upper = max(c.achieved for c in checks)
    controller = control.StateSpace(np.zeros((0, 0)), np.zeros((0, K.shape[1])), np.zeros((K.shape[0], 0)), K,
                                    systems[0].dt)
    return PolytopicResult(K, controller, objective, lyapunov, bound, tuple(checks), hull_worst,
                           (min(lower, upper), upper), certificate, prob.info, certificates)


def _vertices(plants, ncon):
    from .synthesis import _sf_blocks
    plants = list(plants)
    if not plants:
        raise InvalidOptionError("plants: give at least one plant")
    out, systems = [], []
    for P in plants:
        ss, A, B1, B2, C1, D11, D12 = _sf_blocks(P, ncon)
        systems.append(ss)
        out.append((A, B1, B2, C1, D11, D12))
    first = out[0]
    for i, v in enumerate(out[1:], 1):
        if any(a.shape != b.shape for a, b in zip(v, first)):
            raise DimensionError(f"plant {i} has other sizes than plant 0 (states, w, u or z): a polytope needs one "
                                 "size for all")
        if systems[i].dt != systems[0].dt:
            raise TimebaseError(f"plant {i} has sample time {systems[i].dt}, plant 0 {systems[0].dt}: resample them "
                                "to one sample time")
    return systems, out


def _common_scaling(vertices):
    """One diagonal state scaling ``x = diag(t) x̃`` (``scipy.linalg.matrix_balance`` of ``Σ|A_i|``, powers of 2)
    and unit-norm control columns ``u = S_u ũ`` (largest column norm of ``[B2; D12]`` over the plants) for all
    plants — the preconditioning of :func:`lmirobust._coordinates.preconditioning`, shared by the set (measured:
    with control gains scaled by 1e2 and states of condition 1e4 clarabel failed without it)."""
    import scipy.linalg as sla
    A = sum(np.abs(v[0]) for v in vertices)
    _, (t, _) = sla.matrix_balance(A, permute=False, separate=True)
    t = np.asarray(t, dtype=float)
    col = np.max([np.linalg.norm(np.vstack([v[2] / t[:, None], v[5]]), axis=0) for v in vertices], axis=0)
    return t, 1.0 / np.where(col > 0, col, 1.0)


def _vertex_optimum(P, ncon, objective) -> float | None:
    """The plant's own optimal state-feedback level (Riccati), a lower bound of the set's worst case."""
    from .exceptions import AssumptionError, InfeasibleError
    from .riccati.hinf import proven_infeasible_level
    from .synthesis import h2_state_feedback, hinf_state_feedback
    try:
        if objective == "hinf":
            res = hinf_state_feedback(P, ncon, method="riccati", check=False)
            level = proven_infeasible_level(res.history)
            return level if level > 0 else None
        return float(h2_state_feedback(P, ncon, method="riccati", check=False).gamma_opt) * (1 - 1e-9)
    except (AssumptionError, InfeasibleError):
        return None


def _closed_loop_level(vertex, K, objective, dt) -> tuple:
    A, B1, B2, C1, D11, D12 = vertex
    closed = control.StateSpace(A + B2 @ K, B1, C1 + D12 @ K, D11, dt)
    rho = spectral_radius(closed.A)
    if rho >= 1:
        return np.inf, rho
    value = (hinf_norm_pencil(closed) if objective == "hinf" else h2_norm_gramian(closed)).value
    return float(value), rho


def _hull_worst(vertices, K, objective, dt, seed) -> float:
    """The largest closed-loop level on random convex combinations of the vertices (Dirichlet weights)."""
    if len(vertices) < 2:
        return 0.0
    rng = np.random.default_rng(seed)
    worst = 0.0
    for alpha in rng.dirichlet(np.ones(len(vertices)), HULL_SAMPLES):
        mixed = tuple(sum(a * v[k] for a, v in zip(alpha, vertices)) for k in range(6))
        worst = max(worst, _closed_loop_level(mixed, K, objective, dt)[0])
    return worst

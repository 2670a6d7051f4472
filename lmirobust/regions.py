r"""Regions of the z-plane for closed-loop poles: LMI regions (Chilali & Gahinet 1996) in discrete time.

An LMI region is ``D = {z ∈ ℂ : f(z) = L + M z + Mᵀ z̄ ≺ 0}`` with ``L`` symmetric and ``M`` real (both
k × k).  Every eigenvalue of ``A`` lies in ``D`` iff there is ``P ≻ 0`` with

.. math::  L ⊗ P + M ⊗ (PA) + Mᵀ ⊗ (AᵀP) ≺ 0

(Chilali & Gahinet, Theorem 2.2, written for ``P = X⁻¹``: the congruence ``I ⊗ P`` turns their
``L ⊗ X + M ⊗ AX + Mᵀ ⊗ XAᵀ`` into this).  With the synthesis change of variables the products ``PA``
and ``P`` become the affine ``Π₂ᵀA_clΠ₁`` and ``[[X, I], [I, Y]]``, so a region is one more LMI in the
same variables (:mod:`lmirobust.lmi.multiobjective`).  Intersections are block-diagonal ``(L, M)``, and
share the one ``P``.

Regions here:

* :func:`disc` ``|z − c| < r``: ``L = [[−r, −c], [−c, −r]]``, ``M = [[0, 1], [0, 0]]`` (then ``f(z) ≺ 0``
  iff ``|z − c|² < r²``).  ``disc(0, ρ)`` is a decay rate: every mode shrinks at least as ρᵏ.
* :func:`damping`: damping ratio at least ζ.  The poles ``e^{sT}`` of ``s = −ζω_n ± jω_n√(1 − ζ²)``
  lie on the logarithmic spiral ``|z| = exp(−θ ζ/√(1 − ζ²))``, ``θ = arg z`` ∈ [−π, π].  The region
  inside it is convex (the spiral's curvature never changes sign and its two arcs meet at convex
  corners at ``z = 1`` and on the negative real axis) but not an LMI region; the convex inner
  approximation used is the polygon inscribed in it with vertices on the spiral at
  ``θ_k = kπ/m`` (mirrored), each pair of mirrored edges ``n_y|Im z| < b − n_x Re z`` an LMI region of
  size 2: ``L = −2b I``, ``M = [[n_x, n_y], [−n_y, n_x]]``.  Since the polygon lies inside the spiral,
  poles in it have damping ≥ ζ; the cost is the slack between chord and arc (``segments`` sets it).
* :func:`halfplane_pair` for such a pair of mirrored half-planes directly (e.g. ``Re z > a``).

References
----------
M. Chilali, P. Gahinet, "H∞ design with pole placement constraints: an LMI approach", IEEE TAC 41
(1996) 358–367.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .exceptions import DimensionError, InvalidOptionError
from .results import _ReprMixin

__all__ = ["LmiRegion", "disc", "damping", "halfplane_pair", "intersection"]


@dataclass(frozen=True, repr=False)
class LmiRegion(_ReprMixin):
    """``{z : L + M z + Mᵀ z̄ ≺ 0}`` (module docstring); ``name`` says what it is."""

    L: np.ndarray
    M: np.ndarray
    name: str

    def __post_init__(self):
        L, M = np.atleast_2d(np.asarray(self.L, float)), np.atleast_2d(np.asarray(self.M, float))
        if L.shape != M.shape or L.shape[0] != L.shape[1] or not np.allclose(L, L.T):
            raise DimensionError(f"an LMI region needs square L (symmetric) and M of one size; got {L.shape}, "
                                 f"{M.shape}")
        object.__setattr__(self, "L", L)
        object.__setattr__(self, "M", M)

    def characteristic(self, z: complex) -> np.ndarray:
        """The characteristic function ``f(z) = L + M z + Mᵀ z̄``.

        Parameters
        ----------
        z : complex

        Returns
        -------
        ndarray
            Hermitian ``k × k``; negative definite iff ``z`` is in the region.
        """
        return self.L + self.M * z + self.M.T * np.conj(z)

    def margin(self, z) -> np.ndarray:
        """How far inside the region each point is.

        Parameters
        ----------
        z : complex or array_like of complex

        Returns
        -------
        ndarray
            ``−λ_max(f(z))`` per point: positive inside the region, negative outside.
        """
        z = np.atleast_1d(np.asarray(z, dtype=complex))
        return np.array([-np.linalg.eigvalsh(self.characteristic(p))[-1] for p in z])

    def contains(self, z, tol: float = 0.0) -> bool:
        """Whether every point of ``z`` lies in the region.

        Parameters
        ----------
        z : complex or array_like of complex
        tol : float
            Accept points with ``margin > −tol``.

        Returns
        -------
        bool
        """
        return bool(np.all(self.margin(z) > -tol))

    def __and__(self, other: "LmiRegion") -> "LmiRegion":
        return intersection([self, other])


def intersection(regions) -> LmiRegion:
    """The intersection of LMI regions: block-diagonal ``L`` and ``M``."""
    regions = list(regions)
    if not regions:
        raise InvalidOptionError("intersection of no regions: pass at least one")
    k = sum(r.L.shape[0] for r in regions)
    L, M = np.zeros((k, k)), np.zeros((k, k))
    i = 0
    for r in regions:
        j = i + r.L.shape[0]
        L[i:j, i:j], M[i:j, i:j] = r.L, r.M
        i = j
    return LmiRegion(L, M, " ∩ ".join(r.name for r in regions))


def disc(center: float = 0.0, radius: float = 1.0) -> LmiRegion:
    """The disc ``|z − center| < radius`` (real centre: the region must be symmetric about the real axis).

    Parameters
    ----------
    center : float
    radius : float
        Positive.

    Returns
    -------
    LmiRegion

    Examples
    --------
    >>> from lmirobust.regions import disc
    >>> disc(0.0, 0.9).contains([0.5 + 0.5j, -0.8])
    True
    """
    c, r = float(center), float(radius)
    if not r > 0:
        raise InvalidOptionError(f"disc radius {radius!r}: must be positive")
    return LmiRegion(np.array([[-r, -c], [-c, -r]]), np.array([[0.0, 1.0], [0.0, 0.0]]),
                     f"disc |z − {c:g}| < {r:g}")


def halfplane_pair(nx: float, ny: float, b: float, name: str | None = None) -> LmiRegion:
    """``ny·|Im z| < b − nx·Re z`` (the half-plane ``nx Re z + ny Im z < b`` and its mirror image).

    ``ny = 0`` is a single half-plane ``nx Re z < b``, e.g. ``halfplane_pair(-1, 0, -0.2)`` is ``Re z > 0.2``.
    """
    nx, ny, b = float(nx), abs(float(ny)), float(b)
    return LmiRegion(-2 * b * np.eye(2), np.array([[nx, ny], [-ny, nx]]),
                     name or f"{ny:g}|Im z| < {b:g} − {nx:g} Re z")


def damping(zeta: float, segments: int = 8) -> LmiRegion:
    """Damping ratio at least ``zeta``: the polygon inscribed in the constant-ζ spiral (module docstring).

    Parameters
    ----------
    zeta : float
        In (0, 1).
    segments : int
        Edges of the polygon in the upper half plane (each with its mirror: one 2 × 2 block each).

    Returns
    -------
    LmiRegion

    Examples
    --------
    >>> import numpy as np
    >>> from lmirobust.regions import damping
    >>> region = damping(0.5)
    >>> s = 2.0 * np.exp(1j * (np.pi - np.arccos(0.6)))        # ζ = 0.6 at ω_n = 2 rad/s, T = 0.1 s
    >>> region.contains(np.exp(0.1 * s)), region.contains(np.exp(0.1 * 2.0j))   # ζ = 0: outside
    (True, False)
    """
    zeta = float(zeta)
    if not 0 < zeta < 1:
        raise InvalidOptionError(f"damping ratio {zeta!r}: must lie in (0, 1)")
    if int(segments) < 2:
        raise InvalidOptionError(f"segments={segments!r}: at least 2")
    k = zeta / np.sqrt(1 - zeta ** 2)
    theta = np.linspace(0.0, np.pi, int(segments) + 1)
    v = np.exp(-k * theta) * np.exp(1j * theta)
    pieces = []
    for a, c in zip(v[:-1], v[1:]):
        edge = c - a
        normal = np.array([edge.imag, -edge.real])          # outward for a counter-clockwise walk
        normal /= np.linalg.norm(normal)
        b = normal[0] * a.real + normal[1] * a.imag
        pieces.append(halfplane_pair(normal[0], normal[1], b))
    region = intersection(pieces)
    return LmiRegion(region.L, region.M, f"damping ζ ≥ {zeta:g} (inscribed {int(segments)}-edge polygon)")

"""Pure time delays of discrete systems, and the diagonal delay factorization of MIMO plants (thesis 8.2–8.4).

A delay of θ seconds at sample time T is z^{−θ/T}, which exists only when θ/T is
an integer; :func:`delay_samples` refuses anything else rather than round.

Delay factorization (thesis §8.2.2, after the thesis's ref. [46]): split
G = G₊ G₋ with G₊ = diag(z^{−τ₁}, …, z^{−τ_p}) holding the delays that no
controller can remove, so that G₋⁻¹ = G⁻¹ G₊ is proper (realizable). Column j
of G⁻¹ is multiplied by z^{−τ_j}; writing (G⁻¹)ᵢⱼ = z^{rᵢⱼ} g'ᵢⱼ(z) with g'ᵢⱼ
semi-proper, properness needs τ_j ≥ rᵢⱼ for every i:

    τ_j = max_i max(0, rᵢⱼ)   (8.4),   rᵢⱼ = reldeg(det G) − reldeg(cofactor_ji).

The relative degrees are computed exactly from polynomial coefficients (python-
control transfer-function arithmetic, Laplace expansion for the cofactors), not
from a numerical inverse, whose entries span z^{±25} and lose all accuracy.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import control
import numpy as np

from . import _validation as V
from .exceptions import DimensionError, InvalidOptionError

__all__ = ["delay_samples", "delay_system", "add_delays", "delay_factorization", "DelayFactorization"]


def delay_samples(theta: float, dt: float) -> int:
    """θ/T as an integer number of samples, or :class:`InvalidOptionError` when it is not one."""
    theta = V.positive_float(theta, "delay", allow_zero=True)
    dt = V.positive_float(dt, "dt")
    k = theta / dt
    if abs(k - round(k)) > 1e-9 * max(1.0, k):
        raise InvalidOptionError(f"the delay {theta:g} is not an integer multiple of the sample time {dt:g} "
                                 f"({k:.6g} samples): resample, or split it into an integer delay and a "
                                 "fractional part modelled by a Padé or Thiran approximation")
    return int(round(k))


def delay_system(samples: int, dt, size: int = 1) -> control.StateSpace:
    """z^{−k}·I_size as a shift register (k·size states)."""
    if not isinstance(samples, (int, np.integer)) or samples < 0:
        raise InvalidOptionError(f"a delay must be a non-negative integer number of samples, got {samples!r}")
    k = int(samples)
    if k == 0:
        return control.ss(np.zeros((0, 0)), np.zeros((0, size)), np.zeros((size, 0)), np.eye(size), dt)
    n = k * size
    A = np.zeros((n, n))
    A[size:, :-size] = np.eye(n - size)
    B = np.zeros((n, size))
    B[:size] = np.eye(size)
    C = np.zeros((size, n))
    C[:, -size:] = np.eye(size)
    return control.ss(A, B, C, np.zeros((size, size)), dt)


def add_delays(G, input_delays=None, output_delays=None) -> control.StateSpace:
    """diag(z^{−k_out}) · G · diag(z^{−k_in}) with integer sample delays per channel.

    Parameters
    ----------
    G : system
        Discrete system, ``p × m``.
    input_delays : sequence of int, optional
        ``m`` delays (samples) on the inputs.
    output_delays : sequence of int, optional
        ``p`` delays (samples) on the outputs.

    Returns
    -------
    StateSpace
        The delayed system (each delay adds its samples as states).
    """
    ss = V.discrete_system(G, "G")
    out = ss
    if input_delays is not None:
        ks = list(input_delays)
        if len(ks) != ss.ninputs:
            raise DimensionError(f"{len(ks)} input delays for {ss.ninputs} inputs")
        out = out * control.append(*[delay_system(k, ss.dt) for k in ks])
    if output_delays is not None:
        ks = list(output_delays)
        if len(ks) != ss.noutputs:
            raise DimensionError(f"{len(ks)} output delays for {ss.noutputs} outputs")
        out = control.append(*[delay_system(k, ss.dt) for k in ks]) * out
    return out


@dataclass(frozen=True)
class DelayFactorization:
    """G = G₊ G₋ with G₊ = diag(z^{−τ_j}).

    Attributes
    ----------
    delays : ndarray of int
        τ_j in samples (8.4).
    prediction : ndarray of int
        rᵢⱼ: (G⁻¹)ᵢⱼ = z^{rᵢⱼ}·(semi-proper).
    G_plus : control.StateSpace
        diag(z^{−τ_j}).
    inverse : control.TransferFunction
        G₋⁻¹ = G⁻¹ G₊ (proper): the ideal IMC controller before filtering/detuning, Q = G₋⁻¹.
    """

    delays: np.ndarray
    prediction: np.ndarray
    G_plus: control.StateSpace
    inverse: control.TransferFunction


def delay_factorization(G) -> DelayFactorization:
    """Diagonal delay factorization G = G₊G₋ of a square discrete plant (thesis 8.2–8.4).

    One route, verified independently: an exact construction from the cofactors of G and their relative
    degrees (no numerical solve to check); tested on the thesis's example (8.2–8.4).

    ``G₊ = diag(z^{−τ_j})`` with the smallest ``τ_j`` that make ``G₋⁻¹ = G⁻¹G₊`` proper:
    ``τ_j = max(0, maxᵢ rᵢⱼ)`` where ``z^{rᵢⱼ}`` is the prediction each entry of ``G⁻¹`` needs.

    Parameters
    ----------
    G : system
        Square discrete plant with delays (e.g. from :func:`add_delays`).

    Returns
    -------
    DelayFactorization
        ``delays`` (τ_j, samples), ``prediction`` (rᵢⱼ), ``G_plus`` and ``inverse`` (``G₋⁻¹``).

    Raises
    ------
    DimensionError
        Non-square G.
    AssumptionError
        G singular (det G ≡ 0).
    """
    ss = V.discrete_system(G, "G")
    if ss.noutputs != ss.ninputs:
        raise DimensionError(f"delay factorization needs a square plant; G is {ss.noutputs}x{ss.ninputs}")
    n, dt = ss.noutputs, ss.dt
    tf = control.tf(ss)
    scale = max(_gain_scale(tf, i, j) for i in range(n) for j in range(n))
    g = [[_siso(tf, i, j, scale) for j in range(n)] for i in range(n)]
    det = _determinant(g)
    if _relative_degree(det) is None or _gain_scale(det, 0, 0) <= 1e-12 * scale ** n:
        from .exceptions import AssumptionError

        raise AssumptionError("G is singular (det G ≡ 0, to round-off): it has no inverse to factor")
    cof = [[_cofactor(g, i, j) for j in range(n)] for i in range(n)]
    rel_det = _relative_degree(det)
    prediction = np.zeros((n, n), dtype=int)
    for i, j in itertools.product(range(n), range(n)):
        rel = _relative_degree(cof[j][i])
        prediction[i, j] = -10 ** 6 if rel is None else rel_det - rel
    delays = np.maximum(prediction, 0).max(axis=0)
    z_inv = control.tf([1.0], [1.0, 0.0], dt)
    entries = [[_simplify(cof[j][i] / det * _power(z_inv, delays[j], dt)) for j in range(n)] for i in range(n)]
    inverse = control.tf([[e.num[0][0] for e in row] for row in entries], [[e.den[0][0] for e in row] for row in entries],
                         dt)
    G_plus = control.append(*[delay_system(int(k), dt) for k in delays])
    return DelayFactorization(delays=delays.astype(int), prediction=prediction, G_plus=G_plus, inverse=inverse)


def _gain_scale(tf, i, j) -> float:
    """Largest numerator coefficient of entry ``(i, j)`` relative to its monic denominator."""
    den = _trim(tf.den[i][j])
    return float(np.max(np.abs(tf.num[i][j])) / abs(den[0])) if den.size else 0.0


def _siso(tf, i, j, scale: float) -> control.TransferFunction:
    """Entry ``(i, j)``, exactly 0 when it is round-off: python-control's MIMO state-space to transfer-function
    conversion leaves coefficients of 1e-17 in an entry that is structurally zero, which would otherwise count
    as a transfer function of high relative degree (and a spurious prediction in (8.4))."""
    if _gain_scale(tf, i, j) <= 1e-12 * scale:
        return control.tf([0.0], [1.0], tf.dt)
    return control.tf(tf.num[i][j], tf.den[i][j], tf.dt)


def _power(s, k, dt):
    out = control.tf([1.0], [1.0], dt)
    for _ in range(int(k)):
        out = out * s
    return out


def _determinant(g):
    n = len(g)
    if n == 1:
        return g[0][0]
    total = None
    for j in range(n):
        term = g[0][j] * _cofactor(g, 0, j)
        total = term if total is None else total + term
    return total


def _cofactor(g, i, j):
    n = len(g)
    if n == 1:
        return control.tf([1.0], [1.0], g[0][0].dt)
    minor = [[g[r][c] for c in range(n) if c != j] for r in range(n) if r != i]
    sub = _determinant(minor)
    return sub if (i + j) % 2 == 0 else -1 * sub


def _trim(poly) -> np.ndarray:
    poly = np.atleast_1d(np.asarray(poly, dtype=float))
    scale = np.max(np.abs(poly)) if poly.size else 0.0
    if scale == 0:
        return np.zeros(0)
    keep = np.nonzero(np.abs(poly) > 1e-10 * scale)[0]
    return poly[keep[0]:]


def _relative_degree(s) -> int | None:
    num, den = _trim(s.num[0][0]), _trim(s.den[0][0])
    if num.size == 0:
        return None
    return (den.size - 1) - (num.size - 1)


def _simplify(s):
    num, den = _trim(s.num[0][0]), _trim(s.den[0][0])
    return control.tf(num, den, s.dt)

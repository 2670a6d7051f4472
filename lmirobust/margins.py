"""Disk margins of a discrete feedback loop (MATLAB ``diskmargin``, python-control ``disk_margins``).

The loop is ``L`` in negative feedback, ``S = (I + L)⁻¹``, ``T = L(I + L)⁻¹``.  A multiplicative
perturbation of the loop by ``f = (1 + (1 − σ)δ/2)/(1 − (1 + σ)δ/2)`` with a complex ``|δ| < α`` (the
*disk* ``D(α, σ)``, skew σ) leaves it stable iff ``α < 1/‖S + (σ − 1)/2·I‖∞`` (Seiler, Packard &
Gahinet 2020, eq. 12) — the *disk margin*.  ``σ = 0`` is the balanced disk (``S − I/2 = (S − T)/2``),
``σ = 1`` bounds ``S`` alone, ``σ = −1`` ``T`` alone.  The disk meets the real axis at the gains

    g_min = (1 − α(1 − σ)/2) / (1 + α(1 + σ)/2),   g_max = (1 + α(1 − σ)/2) / (1 − α(1 + σ)/2)

(``g_max = ∞`` once ``α(1 + σ)/2 ≥ 1``), and the unit circle at the phases ``±φ`` with
``cos φ = (1 + c² − r²)/(2c)`` for its centre ``c = (g_min + g_max)/2`` and radius
``r = (g_max − g_min)/2`` (for a half-plane ``Re f > g_min``: ``cos φ = g_min``) — the disk-based gain
and phase margins, guaranteed for simultaneous gain and phase variations inside the disk.

Certified over all frequencies: the norm is the library's H∞ norm (the pencil with its certified
bracket, or the bounded-real LMI), not a grid.  For MIMO loops the loop-at-a-time margins are those of the
diagonal entries ``S_ii`` (channel ``i`` perturbed, the others closed), and the multiloop margin —
independent disks in every channel, ``Δ = diag(δ₁, …, δₘ)`` — is ``1/sup_ω μ_Δ(S + (σ − 1)/2·I)``:
bracketed by the constant scaling ``D`` of the μ upper bound at the sweep's peak (``‖D M D⁻¹‖∞`` bounds
``μ`` at *every* frequency, so ``1/‖D M D⁻¹‖∞`` is a certified lower bound on the margin) and the
peak μ lower bound (a destabilising ``Δ`` of that size exists).
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np

from . import _validation as V
from .analysis import hinf_norm
from .exceptions import InvalidOptionError
from .results import _ReprMixin

__all__ = ["diskmargin", "DiskMargin", "disk_gains", "disk_phase"]


@dataclass(frozen=True, repr=False)
class DiskMargin(_ReprMixin):
    """A disk margin and the gain and phase margins it guarantees.

    Attributes
    ----------
    alpha : float
        Disk margin (certified lower bound for the multiloop margin of a MIMO loop); 0 if the loop is
        unstable.
    gain_margin : tuple of float
        ``(g_min, g_max)`` (module docstring).
    phase_margin : float
        Degrees.
    frequency : float
        Where the margin is reached (rad/s).
    skew : float
    upper : float
        Upper bound of the margin (``alpha`` itself for SISO and loop-at-a-time margins; for the
        multiloop margin the size of a destabilising structured perturbation).
    loop_at_a_time : tuple of DiskMargin
        MIMO: one per channel (empty for SISO).
    method : str
        Route of the H∞ norms (``"pencil"`` or ``"lmi"``).
    """

    alpha: float
    gain_margin: tuple
    phase_margin: float
    frequency: float
    skew: float = 0.0
    upper: float = np.nan
    loop_at_a_time: tuple = ()
    method: str = "pencil"

    def summary(self) -> str:
        """One line: ``disk margin α = …: gain [lo, hi], phase ±…° at ω = …``.

        Returns
        -------
        str
        """
        lo, hi = self.gain_margin
        kind = "multiloop disk margin" if self.loop_at_a_time else "disk margin"
        bracket = f" (≤ {self.upper:.6g})" if self.loop_at_a_time else ""
        return (f"{kind} α = {self.alpha:.6g}{bracket}: gain [{lo:.6g}, {hi:.6g}], phase ±{self.phase_margin:.4g}° "
                f"at ω = {self.frequency:.6g} rad/s")


def disk_gains(alpha: float, skew: float = 0.0) -> tuple[float, float]:
    """``(g_min, g_max)`` where the disk ``D(α, σ)`` meets the real axis (module docstring)."""
    a, s = float(alpha), float(skew)
    low = (1 - a * (1 - s) / 2) / (1 + a * (1 + s) / 2)
    den = 1 - a * (1 + s) / 2
    return low, (np.inf if den <= 0 else (1 + a * (1 - s) / 2) / den)


def disk_phase(alpha: float, skew: float = 0.0) -> float:
    """The phase margin (degrees) the disk ``D(α, σ)`` guarantees (module docstring)."""
    low, high = disk_gains(alpha, skew)
    if not np.isfinite(high):
        cosine = low
    else:
        centre, radius = (low + high) / 2, (high - low) / 2
        cosine = (1 + centre**2 - radius**2) / (2 * centre) if centre > 0 else -1.0
    return float(np.degrees(np.arccos(np.clip(cosine, -1.0, 1.0))))


def diskmargin(L, C=None, skew: float = 0.0, *, sign: int = -1, method: str = "pencil"):
    """Disk margin of the negative-feedback loop of ``L`` (module docstring); with a plant and a controller,
    the margins at the plant's input and output (MATLAB ``[DMI, DMO] = diskmargin(P, C)``).

    One route per call for the H∞ norms (``method``); the other route is a ``method=`` away
    (``crosscheck`` compares them).  MIMO loops get the loop-at-a-time margins and the multiloop
    bracket of μ.

    Parameters
    ----------
    L : system
        Discrete loop transfer function, square (``m × m``), negative feedback ``u = −y``; or, with ``C``,
        the plant ``P``.
    C : system or float, optional
        Controller of ``P`` in the loop ``u = sign·C y``: the result is the pair ``(input, output)`` of
        the margins of ``−sign·C P`` (broken at the plant input) and ``−sign·P C`` (at its output).  A
        number here is the skew (``diskmargin(L, σ)``, as MATLAB).
    skew : float
        σ: 0 balanced (default, as MATLAB), 1 ``S``-based, −1 ``T``-based.
    sign : {-1, +1}
        With ``C``: ``-1`` (default, as MATLAB) negative feedback ``u = −C y``; ``+1`` the library's own
        loop ``u = C y`` (loop shaping, IMC).
    method : {"pencil", "lmi"}
        Route of the H∞ norms.

    Returns
    -------
    DiskMargin, or (DiskMargin, DiskMargin) with ``C``
        ``alpha = 0`` (and gains ``(1, 1)``, phase 0) when the closed loop is unstable.

    Examples
    --------
    >>> import control, lmirobust as lr
    >>> dm = lr.diskmargin(control.tf([0.5], [1, -0.5], 1.0))    # L = 0.5/(z − 0.5): S − 1/2 = (1 − 1/z)/2
    >>> print(dm)                                                 # |S − 1/2| peaks at z = −1
    disk margin α = 1: gain [0.333333, 3], phase ±53.13° at ω = 3.14159 rad/s
    """
    if isinstance(C, (int, float, np.floating, np.integer)):     # diskmargin(L, σ), as MATLAB
        C, skew = None, C
    if C is not None:
        return _input_output(L, C, skew, sign, method)
    Ls = V.discrete_system(L, "L")
    if Ls.ninputs != Ls.noutputs:
        raise InvalidOptionError(f"L must be square (a loop transfer function), got {Ls.noutputs}x{Ls.ninputs}")
    skew = float(skew)
    if not np.isfinite(skew):
        raise InvalidOptionError(f"skew must be a finite number, got {skew}")
    m = Ls.ninputs
    S = control.feedback(control.ss(np.zeros((0, 0)), np.zeros((0, m)), np.zeros((m, 0)), np.eye(m), Ls.dt), Ls)
    if S.nstates and np.max(np.abs(np.linalg.eigvals(S.A))) >= 1.0:
        return DiskMargin(0.0, (1.0, 1.0), 0.0, 0.0, skew, 0.0, (), method)
    M = S + control.ss(np.zeros((0, 0)), np.zeros((0, m)), np.zeros((m, 0)), (skew - 1) / 2 * np.eye(m), Ls.dt)
    if m == 1:
        return _from_norm(hinf_norm(M, method=method), skew, method)
    per_channel = tuple(_from_norm(hinf_norm(M[i, i], method=method), skew, method) for i in range(m))
    return _multiloop(M, skew, method, per_channel)


def _input_output(P, C, skew, sign, method):
    """``(margin at the plant input, margin at its output)`` of the loop ``u = sign·C y``."""
    if sign not in (-1, 1):
        raise InvalidOptionError(f"sign must be -1 (negative feedback, as MATLAB) or +1, got {sign!r}")
    Ps, Cs = V.discrete_system(P, "P"), V.discrete_system(C, "C")
    if (Cs.ninputs, Cs.noutputs) != (Ps.noutputs, Ps.ninputs):
        raise InvalidOptionError(f"C must be {Ps.ninputs}x{Ps.noutputs} for a {Ps.noutputs}x{Ps.ninputs} plant, got "
                                 f"{Cs.noutputs}x{Cs.ninputs}")
    gain = -float(sign)             # the negative-feedback loop transfer of u = sign·C y is −sign·C P
    return (diskmargin(gain * (Cs * Ps), skew=skew, method=method),
            diskmargin(gain * (Ps * Cs), skew=skew, method=method))


def _from_norm(norm, skew, method) -> DiskMargin:
    alpha = 1.0 / float(norm.value) if norm.value > 0 else np.inf
    return DiskMargin(alpha, disk_gains(alpha, skew), disk_phase(alpha, skew), float(norm.frequency or 0.0), skew,
                      alpha, (), method)


def _multiloop(M, skew, method, per_channel) -> DiskMargin:
    """The multiloop margin bracket: 1/‖D M D⁻¹‖∞ (constant D of the μ peak) ≤ α ≤ 1/μ_lower(peak)."""
    from .mu import mu_sweep

    m = M.ninputs
    blocks = [[1, 1]] * m
    sweep = mu_sweep(M, blocks, lower=True, check=False, progress=False)
    k = int(np.argmax(sweep.upper))
    # the scaling of scalar blocks is diagonal; its phases commute with it and drop out of σ̄(D M D⁻¹)
    D = np.diag(np.abs(np.diag(np.asarray(sweep.D[k]))))
    scaled = control.ss(M.A, M.B @ np.linalg.inv(D), D @ M.C, D @ M.D @ np.linalg.inv(D), M.dt)
    certified = hinf_norm(scaled, method=method)
    alpha = 1.0 / float(certified.value)
    upper = 1.0 / float(sweep.peak_lower) if sweep.peak_lower > 0 else np.inf
    return DiskMargin(alpha, disk_gains(alpha, skew), disk_phase(alpha, skew), float(sweep.omega[k]), skew,
                      max(upper, alpha), per_channel, method)

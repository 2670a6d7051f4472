r"""Limits on achievable diagnostic performance (thesis §9.4.2, drawback 2 after Theorem 9.4.1).

In the implementable form (Fig. 9.8), ``T_{ηn_s} = Q_{12}\tilde M`` and ``T_{ηn_a} = Q_{12}\tilde N``
with ``Q12`` stable.  Hence:

* an **unstable pole** ``p`` of ``G`` (``|p| ≥ 1``) is a zero of ``M̃``: with ``v`` its output
  direction (``M̃(p)v = 0``), ``T_{ηn_s}(p)v = 0`` for every stabilizing controller, so a sensor failure
  in direction ``v`` cannot be tracked near ``p``; by the maximum-modulus principle (stable = analytic in
  ``|z| > 1``), for a scalar weight ``W``, ``‖W (I − T_{ηn_s})‖∞ ≥ |W(p)|``;
* a **non-minimum-phase zero** ``z₀`` of ``G`` (``|z₀| ≥ 1``) is a zero of ``Ñ``: with ``v`` its input
  direction (``G(z₀)v = 0``), ``T_{ηn_a}(z₀)v = 0`` and ``‖W (I − T_{ηn_a})‖∞ ≥ |W(z₀)|``;
* on the unit circle these are exact obstructions: a pole at ``z = 1`` makes step sensor-failure
  tracking (``T_{ηn_s}(1) = I``) impossible, a transmission zero at ``z = 1`` makes step
  actuator-failure tracking (``T_{ηn_a}(1) = I``) impossible.

Poles and zeros come from python-control (``poles``, ``zeros``: the generalized eigenvalues of the
Rosenbrock pencil); directions from the SVD of ``A − pI`` and of the pencil.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np

from ... import _validation as checks
from ...exceptions import AssumptionError
from ...results import _ReprMixin

__all__ = ["DiagnosticLimits", "diagnostic_limits", "require_step_tracking"]

_UNIT = 1e-6


@dataclass(frozen=True, repr=False)
class DiagnosticLimits(_ReprMixin):
    """What the plant's poles and zeros forbid the diagnostic output (module docstring).

    Attributes
    ----------
    unstable_poles : ndarray
        Poles with ``|p| ≥ 1`` (limit sensor-failure diagnosis).
    pole_directions : list of ndarray
        Output direction ``v`` of each (``T_ηn_s(p) v = 0``).
    nmp_zeros : ndarray
        Transmission zeros with ``|z| ≥ 1`` (limit actuator-failure diagnosis).
    zero_directions : list of ndarray
        Input direction ``v`` of each (``G(z₀) v = 0``, ``T_ηn_a(z₀) v = 0``).
    step_sensor_tracking, step_actuator_tracking : bool
        No pole (zero) at ``z = 1``: ``T(1) = I`` is achievable.
    """

    unstable_poles: np.ndarray
    pole_directions: list
    nmp_zeros: np.ndarray
    zero_directions: list
    step_sensor_tracking: bool
    step_actuator_tracking: bool

    def sensor_bound(self, W) -> float:
        """Lower bound on ``‖W (I − T_ηn_s)‖∞`` over all stabilizing controllers.

        Parameters
        ----------
        W : scalar system or number
            Stable SISO weight.

        Returns
        -------
        float
            ``max |W(p)|`` over the unstable poles (0 without any).
        """
        return _bound(W, self.unstable_poles)

    def actuator_bound(self, W) -> float:
        """Lower bound on ``‖W (I − T_ηn_a)‖∞`` over all stabilizing controllers.

        Parameters
        ----------
        W : scalar system or number
            Stable SISO weight.

        Returns
        -------
        float
            ``max |W(z₀)|`` over the non-minimum-phase zeros (0 without any).
        """
        return _bound(W, self.nmp_zeros)

    def summary(self) -> str:
        """The limitations in one line.

        Returns
        -------
        str
        """
        poles = ", ".join(f"{p:.4g}" for p in self.unstable_poles) or "none"
        zeros = ", ".join(f"{z:.4g}" for z in self.nmp_zeros) or "none"
        return (f"unstable poles (limit sensor-failure diagnosis): {poles}; non-minimum-phase zeros (limit "
                f"actuator-failure diagnosis): {zeros}; step sensor tracking "
                f"{'possible' if self.step_sensor_tracking else 'impossible'}, step actuator tracking "
                f"{'possible' if self.step_actuator_tracking else 'impossible'}")


def _bound(W, points) -> float:
    if not len(points):
        return 0.0
    Ws = control.ss(W) if not np.isscalar(W) else None
    values = [abs(complex(np.squeeze(Ws(z)))) if Ws is not None else abs(W) for z in points]
    return float(max(values))


def _null_vector(M) -> np.ndarray:
    _, _, vh = np.linalg.svd(M)
    return vh[-1].conj()


def diagnostic_limits(G) -> DiagnosticLimits:
    """Report the limits the plant's unstable poles and non-minimum-phase zeros put on diagnosis.

    Parameters
    ----------
    G : system
        Discrete plant ``p × m``.

    Returns
    -------
    DiagnosticLimits

    Examples
    --------
    >>> import control, lmirobust as lr
    >>> G = control.tf([1, -1.5], [1, -0.5], 0.1)                 # zero at z = 1.5
    >>> lr.diagnostic_limits(G).nmp_zeros
    array([1.5+0.j])
    """
    Gs = checks.discrete_system(G, "G")
    A, B, C, D = (np.asarray(M, dtype=float) for M in (Gs.A, Gs.B, Gs.C, Gs.D))
    n = A.shape[0]
    poles = np.linalg.eigvals(A) if n else np.zeros(0)
    unstable = poles[np.abs(poles) >= 1 - _UNIT]
    pole_dirs = [C @ _null_vector(A - p * np.eye(n)) for p in unstable]
    zeros = np.atleast_1d(control.zeros(Gs)) if n else np.zeros(0)
    zeros = zeros[np.isfinite(zeros)]
    nmp = zeros[np.abs(zeros) >= 1 - _UNIT]
    zero_dirs = []
    for z in nmp:
        pencil = np.block([[A - z * np.eye(n), B], [C, D]])
        zero_dirs.append(_null_vector(pencil)[n:])
    at_one = lambda values: bool(np.any(np.abs(values - 1.0) < 1e-6))  # noqa: E731
    return DiagnosticLimits(unstable, pole_dirs, nmp, zero_dirs, not at_one(unstable), not at_one(nmp))


def require_step_tracking(G, name: str = "G") -> DiagnosticLimits:
    """Raise when step actuator failures cannot be tracked (a transmission zero at ``z = 1``).

    Raises
    ------
    AssumptionError
        Names the zero: ``T_ηn_a(1) = Q12(1) Ñ(1)`` is singular for every stabilizing controller.
    """
    limits = diagnostic_limits(G)
    if not limits.step_actuator_tracking:
        z = limits.nmp_zeros[np.argmin(np.abs(limits.nmp_zeros - 1))]
        raise AssumptionError(f"{name} has a transmission zero at z = {z.real:.6g} (s = 0): T_ηn_a(1) = Q12(1)Ñ(1) is "
                              "singular for every stabilizing controller, so no diagnostic output can track a step "
                              "actuator failure; remove the zero (a differentiating channel) or diagnose ramps only")
    return limits

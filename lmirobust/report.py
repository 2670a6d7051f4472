r"""The robustness report of any controller: :func:`robustness_report`.

For a discrete plant ``G`` and a controller ``K`` from anywhere (this library, python-control, matrices
exported from MATLAB), the numbers an engineer checks before trusting a loop, each certified the way the
library certifies it elsewhere:

* closed-loop stability (spectral radius of the loop);
* ``‖S‖∞``, ``‖T‖∞``, ``‖KS‖∞`` by the pencil *and* the bounded-real LMI, and the H2 norms of ``T`` and
  ``KS`` by the Gramian *and* the LMI, with each pair's relative gap (:func:`lmirobust.crosscheck`);
* disk margins at the plant input and output (:func:`lmirobust.diskmargin`; MIMO: loop-at-a-time and the
  multiloop bracket);
* the normalized-coprime-factor margin ``b(G, K)`` (:func:`lmirobust.ncf_margin`);
* for each plant of ``models``, the ν-gap ``δν(G, Gᵢ)`` (:func:`lmirobust.gapmetric`) and Vinnicombe's
  verdict: ``b(G, K) > δν`` *guarantees* that ``K`` stabilises ``Gᵢ``; the loop with ``Gᵢ`` is also closed
  and its stability reported (a guaranteed model found unstable would contradict the theorem and raises
  :class:`VerificationError`);
* with ``uncertainty`` (an uncertain plant of real parameters), the certified stability margin over its
  box (:func:`lmirobust.robust_stability`).

The loop is ``u = sign·K y``: ``sign=-1`` negative feedback (MATLAB, python-control), ``+1`` the thesis's
positive-feedback convention of ``ncfsyn`` and IMC.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Any

import control
import numpy as np

from .exceptions import DimensionError, InvalidOptionError, TimebaseError, VerificationError
from .results import _ReprMixin

__all__ = ["robustness_report", "RobustnessReport", "ModelVerdict"]


@dataclass(frozen=True, repr=False)
class ModelVerdict(_ReprMixin):
    """One plant of ``models``: its ν-gap from ``G``, whether ``b(G, K)`` covers it, whether the loop is stable."""

    name: str
    nugap: float
    guaranteed: bool
    stable: bool

    def summary(self) -> str:
        """One line.

        Returns
        -------
        str
        """
        verdict = "guaranteed stable (b > δν)" if self.guaranteed else "not covered by b(G, K)"
        return f"{self.name}: δν = {self.nugap:.4g}, {verdict}; loop {'stable' if self.stable else 'UNSTABLE'}"


@dataclass(frozen=True, repr=False)
class RobustnessReport(_ReprMixin):
    """The robustness of the loop of ``G`` and ``K`` (:func:`robustness_report`).

    Attributes
    ----------
    stable : bool
    spectral_radius : float
    norms : dict
        ``{"S"|"T"|"KS": {"hinf": CrossCheck, "h2": CrossCheck or None}}`` (both routes each; ``None`` entries
        for an unstable loop).
    input_margin, output_margin : DiskMargin or None
    ncf_margin : float
        ``b(G, K)``; 0 for an unstable loop.
    models : tuple of ModelVerdict
    box_margin : RobustStabilityMargin or None
    sign : int
    """

    stable: bool
    spectral_radius: float
    norms: dict
    input_margin: Any
    output_margin: Any
    ncf_margin: float
    models: tuple = ()
    box_margin: Any = None
    sign: int = -1
    messages: tuple = field(default_factory=tuple)

    def summary(self) -> str:
        """A few lines: stability, norms, margins, the models' verdicts.

        Returns
        -------
        str
        """
        if not self.stable:
            return f"RobustnessReport: the loop is UNSTABLE (spectral radius {self.spectral_radius:.6g})"
        norms = ", ".join(f"‖{name}‖∞ = {entry['hinf'].gamma_closed_form:.5g}" for name, entry in self.norms.items())
        lines = [f"RobustnessReport: stable (spectral radius {self.spectral_radius:.6f}); {norms} "
                 f"(pencil and LMI agree: {all(e['hinf'].agree for e in self.norms.values())})",
                 f"  b(G, K) = {self.ncf_margin:.4g}; input {self.input_margin.summary()}",
                 f"  output {self.output_margin.summary()}"]
        lines += [f"  {m.summary()}" for m in self.models]
        if self.box_margin is not None:
            lines.append(f"  parameter box: stable up to {self.box_margin.margin:.4g} × the box "
                         f"(destabilised at {self.box_margin.margin_upper:.4g})")
        return "\n".join(lines)

    def to_dict(self) -> dict:
        """The report as plain numbers (what :meth:`to_json` writes).

        Returns
        -------
        dict
        """
        def pair(cc):
            return None if cc is None else {"closed_form": float(cc.gamma_closed_form), "lmi": float(cc.gamma_lmi),
                                            "rel_gap": float(cc.rel_gap), "agree": bool(cc.agree)}

        def disk(dm):
            return None if dm is None else {"alpha": float(dm.alpha), "gain_margin": [float(g) for g in dm.gain_margin],
                                            "phase_margin": float(dm.phase_margin), "frequency": float(dm.frequency)}
        out = {"stable": bool(self.stable), "spectral_radius": float(self.spectral_radius), "sign": self.sign,
               "norms": {k: {"hinf": pair(v["hinf"]), "h2": pair(v["h2"])} for k, v in self.norms.items()},
               "input_disk_margin": disk(self.input_margin), "output_disk_margin": disk(self.output_margin),
               "ncf_margin": float(self.ncf_margin),
               "models": [{"name": m.name, "nugap": float(m.nugap), "guaranteed": bool(m.guaranteed),
                           "stable": bool(m.stable)} for m in self.models]}
        if self.box_margin is not None:
            out["box_margin"] = {"lower": float(self.box_margin.margin), "upper": float(self.box_margin.margin_upper),
                                 "worst_parameters": {k: float(v) for k, v in self.box_margin.worst_parameters.items()}}
        return out

    def to_json(self, indent: int | None = 1) -> str:
        """The report as JSON (:meth:`to_dict`; an infinite gain margin is written ``Infinity``).

        Parameters
        ----------
        indent : int or None

        Returns
        -------
        str
        """
        return json.dumps(self.to_dict(), indent=indent)


def robustness_report(G, K, *, sign: int = -1, models=None, uncertainty=None) -> RobustnessReport:
    """The robustness report of the loop ``u = sign·K y`` around the discrete plant ``G`` (module docstring).

    Parameters
    ----------
    G : StateSpace or TransferFunction
        Discrete plant, ``p × m``.
    K : StateSpace, TransferFunction or array_like
        Controller ``m × p`` with ``G``'s sample time (a matrix is a static gain).
    sign : {-1, +1}
        ``-1``: negative feedback ``u = −K y`` (MATLAB, python-control); ``+1``: ``u = K y``.
    models : sequence of systems or dict of name → system, optional
        Other plants (a model bank, identified models, corners of a box) to test by the ν-gap.
    uncertainty : UncertainSystem, optional
        The plant with real uncertain parameters (``p × m``, ``G``'s sample time): the certified stability
        margin of the loop over its box is added.

    Returns
    -------
    RobustnessReport

    Raises
    ------
    TimebaseError
        ``K`` (or a model) is continuous, or its sample time is not ``G``'s — e.g. python-control's
        ``hinfsyn`` returns a continuous controller (``dt = 0``) for a discrete plant.
    DimensionError
        ``K`` is not ``m × p``, or a model is not ``p × m``.
    InvalidOptionError
        ``sign`` is not ±1.
    VerificationError
        A model that ``b(G, K) > δν`` guarantees is found unstable (never expected).

    Examples
    --------
    >>> import control, lmirobust as lr
    >>> G = control.tf([0.1], [1, -0.9], 1.0)
    >>> rep = lr.robustness_report(G, control.tf([2.0], [1.0], 1.0), models=[control.tf([0.12], [1, -0.92], 1.0)])
    >>> rep.stable, rep.models[0].guaranteed
    (True, True)
    """
    from . import _validation as checks
    Gs = checks.discrete_system(G, "G")
    Ks = _controller(K, Gs)
    if sign not in (-1, 1):
        raise InvalidOptionError(f"sign must be -1 (negative feedback, as MATLAB) or +1 (positive), got {sign!r}")
    loop = _loop(Gs, Ks, sign)
    if not loop.stable:
        return RobustnessReport(False, loop.spectral_radius, {}, None, None, 0.0, sign=sign)
    norms = _norms(loop)
    from .margins import diskmargin
    from .robust_stabilization import ncf_margin
    dmi, dmo = diskmargin(Gs, Ks, sign=sign)
    b = float(ncf_margin(Gs, Ks, sign=sign))
    verdicts = tuple(_verdict(name, Gs, Ks, sign, Gi, b) for name, Gi in _named(models))
    box = _box_margin(uncertainty, Gs, Ks, sign)
    return RobustnessReport(True, loop.spectral_radius, norms, dmi, dmo, b, verdicts, box, sign)


def _controller(K, Gs) -> control.StateSpace:
    p, m = Gs.noutputs, Gs.ninputs
    if isinstance(K, (control.StateSpace, control.TransferFunction)):
        if K.dt is None or K.dt == 0:
            raise TimebaseError(f"K is a continuous-time controller (dt={K.dt}) but G is discrete (dt={Gs.dt}): "
                                f"design K for the discrete plant, or discretise it (lmirobust.c2d(K, {Gs.dt}, "
                                "method='bilinear')); python-control's hinfsyn returns dt=0 even for a discrete plant")
        if K.dt is not True and Gs.dt is not True and not np.isclose(float(K.dt), float(Gs.dt)):
            raise TimebaseError(f"K has sample time {K.dt} and G {Gs.dt}: they must run at one rate")
        Ks = control.ss(K)
        Ks = control.StateSpace(Ks.A, Ks.B, Ks.C, Ks.D, Gs.dt)
    else:
        D = np.atleast_2d(np.asarray(K, dtype=float))
        Ks = control.StateSpace(np.zeros((0, 0)), np.zeros((0, D.shape[1])), np.zeros((D.shape[0], 0)), D, Gs.dt)
    if (Ks.noutputs, Ks.ninputs) != (m, p):
        raise DimensionError(f"K is {Ks.noutputs}x{Ks.ninputs}; a controller of the {p}x{m} plant G must be {m}x{p}")
    return Ks


def _loop(Gs, Ks, sign):
    from .systems import feedback_loop
    return feedback_loop(Gs, Ks, sign=sign)


def _norms(loop) -> dict:
    """``‖·‖∞`` (pencil, LMI) and ``‖·‖₂`` (Gramian, LMI) of S, T, KS; H2 of S only where it has no direct term
    (``S`` has ``D = I``: its H2 norm counts it, and it is of no engineering use)."""
    from .analysis import h2_norm, hinf_norm
    from .verify import crosscheck
    out = {}
    for name in ("S", "T", "KS"):
        sys = getattr(loop, name)
        out[name] = {"hinf": crosscheck(hinf_norm, sys), "h2": None if name == "S" else crosscheck(h2_norm, sys)}
    return out


def _named(models):
    if models is None:
        return []
    if isinstance(models, dict):
        return list(models.items())
    return [(f"model {i}", Gi) for i, Gi in enumerate(models)]


def _verdict(name, Gs, Ks, sign, Gi, b) -> ModelVerdict:
    from . import _validation as checks
    from .gap import gapmetric
    Gi = checks.discrete_system(Gi, str(name))
    if (Gi.noutputs, Gi.ninputs) != (Gs.noutputs, Gs.ninputs):
        raise DimensionError(f"{name} is {Gi.noutputs}x{Gi.ninputs}, G is {Gs.noutputs}x{Gs.ninputs}")
    nu = gapmetric(Gs, Gi, gap=False).nugap
    stable = _loop(Gi, Ks, sign).stable
    guaranteed = b > nu
    if guaranteed and not stable:
        raise VerificationError(f"{name}: b(G, K) = {b:.6g} > δν = {nu:.6g} guarantees a stable loop, but it is "
                                "unstable: one of the two numbers is wrong")
    return ModelVerdict(str(name), float(nu), bool(guaranteed), bool(stable))


def _box_margin(uncertainty, Gs, Ks, sign):
    if uncertainty is None:
        return None
    from .uncertain import UncertainSystem
    from .uncertain.robust import parametric_stability_margin
    if not isinstance(uncertainty, UncertainSystem):
        raise InvalidOptionError("uncertainty: an UncertainSystem (lmirobust.uss of ureal parameters) of the plant")
    if (uncertainty.noutputs, uncertainty.ninputs) != (Gs.noutputs, Gs.ninputs):
        raise DimensionError(f"uncertainty is {uncertainty.noutputs}x{uncertainty.ninputs}, G is "
                             f"{Gs.noutputs}x{Gs.ninputs}")
    if uncertainty.dt != Gs.dt:
        raise TimebaseError(f"uncertainty has sample time {uncertainty.dt}, G {Gs.dt} (UncertainSystem.c2d "
                            "discretises it)")
    Kl = control.StateSpace(Ks.A, Ks.B, sign * Ks.C, sign * Ks.D, Ks.dt)     # u = sign·K y as a lower LFT
    return parametric_stability_margin(_with_input_disturbance(uncertainty).lft(Kl, Gs.noutputs, Gs.ninputs))


def _with_input_disturbance(uncertainty):
    """The uncertain plant with an input disturbance ``d`` (``u + d``) and ``y`` repeated, ``[w_Δ; d; u] →
    [z_Δ; y; y]``: closing ``u = K y`` on the last channels leaves the loop ``d → y`` (a loop with no external
    channel is not a system python-control builds)."""
    from .uncertain import UncertainSystem
    M, r = uncertainty.M, uncertainty.n_channels
    A, B, C, D = (np.asarray(X, dtype=float) for X in (M.A, M.B, M.C, M.D))
    Bu, Du, Cy, Dy = B[:, r:], D[:, r:], C[r:], D[r:]
    B2 = np.hstack([B[:, :r], Bu, Bu])
    D2 = np.vstack([np.hstack([D[:, :r], Du, Du]), np.hstack([Dy[:, :r], Dy[:, r:], Dy[:, r:]])])
    return UncertainSystem(control.StateSpace(A, B2, np.vstack([C, Cy]), D2, M.dt), uncertainty.channels)

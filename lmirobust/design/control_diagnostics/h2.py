r"""H2-optimal control and diagnostics, and their separation (thesis §9.5, eqs. 9.23–9.48).

The control plant ``P_c: [w; u] → [z_c; y]`` (9.23) and the diagnostic plant
``P_d: [w; η] → z_d`` (9.24–9.25; ``x_d`` driven by ``w`` and the diagnostic output ``η``, no
measurement) amalgamate into (9.26):

.. math::
    A = \operatorname{diag}(A_c, A_d),\; B_1 = \begin{bmatrix}B_{c1}\\ B_{d1}\end{bmatrix},\;
    B_2 = \begin{bmatrix}0 & B_{c2}\\ B_{d2} & 0\end{bmatrix},\;
    C_1 = \operatorname{diag}(C_{c1}, C_{d1}),\; D_{12} = \begin{bmatrix}0 & D_{c12}\\ D_{d12} & 0\end{bmatrix},\;
    C_2 = [C_{c2}\; 0],

controls ``[η; u]``, measurement ``y``.  Because ``A``, ``B2``, ``C1`` and ``D12`` are block
diagonal, the control Riccati solution (9.30) has ``X12 = 0`` (9.34) and ``X11``, ``X22`` solve the
control and diagnostic equations (9.39–9.40) on their own; the filter Riccati solution ``Y11`` (9.42)
does not involve the diagnostic data at all.  So the optimal 4-DOF H2 controller is the optimal control
module together with the optimal diagnostic module: designing them together equals designing them
independently (end of §9.5).

The independent route used here to *show* it numerically: the control module ``K_c = K22`` is
``h2_syn(P_c)`` alone; the diagnostic module ``K_d = K12`` is ``h2_syn`` of the diagnostic problem
``[w; η] → [z_d; y]`` on the plant closed by ``K_c``.  ``z_c`` depends on ``K22`` only, and ``u`` is a
known function of ``y``, so the best estimate of ``z_d`` from ``y`` does not depend on ``K22``: the
composite ``[K_d; K_c]`` reaches ``√(J_c² + J_d²)``, a lower bound for every 4-DOF controller, and by
uniqueness of the H2 optimum it is the joint controller.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import control
import numpy as np

from ... import _validation as checks
from ...exceptions import DimensionError, InvalidOptionError
from ...results import _ReprMixin
from ...riccati.norms import h2_norm_gramian
from ...systems import GeneralizedPlant, lft

__all__ = ["H2SeparationResult", "control_diagnostic_h2_plant", "h2_control_diagnostic"]


@dataclass(frozen=True, repr=False)
class H2SeparationResult(_ReprMixin):
    """Joint H2 design of the control and diagnostic modules against independent designs.

    Attributes
    ----------
    joint : SynthesisResult
        ``h2_syn`` of the amalgamated plant (9.26), controller ``y → [η; u]``.
    control, diagnostic : SynthesisResult
        The independent designs (module docstring).
    separated : StateSpace
        ``y → [K_d; K_c]``.
    joint_cost, separated_cost, module_cost : float
        H2 costs of the joint design, of the composite recomputed on the loop, and ``√(J_c² + J_d²)``
        from the two module designs.
    cost_gap : float
        ``|joint − separated| / separated``.
    block_gap : float
        Largest ``σ̄`` of ``K_joint(e^{jθ}) − K_separated(e^{jθ})`` over a grid, relative to the largest
        ``σ̄(K_joint)``.
    x12_norm : float or None
        ``‖X12‖`` of the joint control Riccati solution (9.34) when the route returns ``X``.
    plant : GeneralizedPlant
        The amalgamated plant (9.26).
    """

    joint: Any
    control: Any
    diagnostic: Any
    separated: Any
    joint_cost: float
    separated_cost: float
    module_cost: float
    cost_gap: float
    block_gap: float
    x12_norm: float | None
    plant: Any

    def summary(self) -> str:
        """A one-line account of the comparison.

        Returns
        -------
        str
        """
        return (f"H2 control + diagnostics: joint cost {self.joint_cost:.10g}, independent modules "
                f"{self.separated_cost:.10g} (gap {self.cost_gap:.2e}), controller blocks differ by "
                f"{self.block_gap:.2e}")


def _arrays(ss):
    return (np.asarray(M, dtype=float) for M in (ss.A, ss.B, ss.C, ss.D))


def _split_diagnostic(Pd, nw):
    Ad, Bd, Cd, Dd = _arrays(Pd)
    return Ad, Bd[:, :nw], Bd[:, nw:], Cd, Dd[:, :nw], Dd[:, nw:]


def control_diagnostic_h2_plant(Pc, Pd) -> GeneralizedPlant:
    """The amalgamated control–diagnostic plant (9.26): ``[w; η; u] → [z_c; z_d; y]``.

    Parameters
    ----------
    Pc : GeneralizedPlant
        Control plant ``[w; u] → [z_c; y]``.
    Pd : system
        Diagnostic plant ``[w; η] → z_d`` (same ``w``, same sample time).

    Returns
    -------
    GeneralizedPlant
        Measurements ``y``, controls ``[η; u]``.
    """
    if not isinstance(Pc, GeneralizedPlant):
        raise InvalidOptionError("Pc must be a GeneralizedPlant (it names the measurements and controls)")
    Pd = checks.discrete_system(Pd, "Pd")
    checks.same_timebase(("Pc", Pc.system), ("Pd", Pd))
    nw = Pc.nw
    if Pd.ninputs <= nw:
        raise DimensionError(f"Pd must take [w ({nw}); η] as inputs, got {Pd.ninputs} inputs")
    Ad, Bd1, Bd2, Cd, Dd11, Dd12 = _split_diagnostic(Pd, nw)
    nc, nd, r, nu = Pc.nx, Ad.shape[0], Bd2.shape[1], Pc.nu
    nzd = Cd.shape[0]
    Z = np.zeros
    A = np.block([[Pc.A, Z((nc, nd))], [Z((nd, nc)), Ad]])
    B1 = np.vstack([Pc.B1, Bd1])
    B2 = np.block([[Z((nc, r)), Pc.B2], [Bd2, Z((nd, nu))]])
    C1 = np.block([[Pc.C1, Z((Pc.nz, nd))], [Z((nzd, nc)), Cd]])
    D11 = np.vstack([Pc.D11, Dd11])
    D12 = np.block([[Z((Pc.nz, r)), Pc.D12], [Dd12, Z((nzd, nu))]])
    C2 = np.hstack([Pc.C2, Z((Pc.ny, nd))])
    D22 = np.hstack([Z((Pc.ny, r)), Pc.D22])
    return GeneralizedPlant.from_blocks(A, B1, B2, C1, C2, D11, D12, Pc.D21, D22, Pc.dt)


def _controlled_diagnostic_plant(Pc, Pd, Kc) -> GeneralizedPlant:
    """``[w; η] → [z_d; y]`` on the plant closed by the control module ``u = K_c y``."""
    nw, ny, nu = Pc.nw, Pc.ny, Pc.nu
    measured = control.StateSpace(Pc.A, np.hstack([Pc.B1, Pc.B2]), np.vstack([Pc.C2, Pc.C2]),
                                  np.block([[Pc.D21, Pc.D22], [Pc.D21, Pc.D22]]), Pc.dt)
    loop = lft(measured, Kc, ny, nu)                                     # w → y
    Al, Bl, Cl, Dl = _arrays(loop)
    Ad, Bd1, Bd2, Cd, Dd11, Dd12 = _split_diagnostic(Pd, nw)
    nl, nd, r = Al.shape[0], Ad.shape[0], Bd2.shape[1]
    Z = np.zeros
    A = np.block([[Al, Z((nl, nd))], [Z((nd, nl)), Ad]])
    return GeneralizedPlant.from_blocks(A, np.vstack([Bl, Bd1]), np.vstack([Z((nl, r)), Bd2]),
                                        np.hstack([Z((Cd.shape[0], nl)), Cd]), np.hstack([Cl, Z((ny, nd))]),
                                        Dd11, Dd12, Dl, Z((ny, r)), Pc.dt)


def _separated_controller(Kd, Kc):
    """``y → [K_d y; K_c y]``: ``diag(K_d, K_c)`` fed ``[y; y]``."""
    ny = Kc.ninputs
    fan_out = control.StateSpace(np.zeros((0, 0)), np.zeros((0, ny)), np.zeros((2 * ny, 0)),
                                 np.vstack([np.eye(ny), np.eye(ny)]), Kc.dt)
    return control.ss(control.append(Kd, Kc) * fan_out)


def _frequency_gap(K1, K2, points: int = 200) -> float:
    """Largest σ̄(K1 − K2) on the unit circle relative to the largest σ̄(K1)."""
    theta = np.linspace(1e-3, np.pi, points)
    worst, scale = 0.0, 0.0
    for th in theta:
        z = np.exp(1j * th)
        a, b = np.atleast_2d(K1(z)), np.atleast_2d(K2(z))
        worst = max(worst, np.linalg.norm(a - b, 2))
        scale = max(scale, np.linalg.norm(a, 2))
    return float(worst / max(scale, 1e-300))


def h2_control_diagnostic(Pc, Pd, method: str = "lmi", *, check=True, solver: str | None = None) -> H2SeparationResult:
    """H2-optimal 4-DOF design (9.26–9.48), jointly and as independent modules.

    Parameters
    ----------
    Pc : GeneralizedPlant
        Control plant ``[w; u] → [z_c; y]`` (9.23).
    Pd : system
        Diagnostic plant ``[w; η] → z_d`` (9.25).
    method : {"lmi", "riccati"}
        Route of the joint design (as :func:`lmirobust.h2_syn`, cross-checked by the other with
        ``check=True``); the independent modules use the same route.
    check, solver
        As in :func:`lmirobust.h2_syn`.

    Returns
    -------
    H2SeparationResult
    """
    from ...synthesis import h2_syn

    plant = control_diagnostic_h2_plant(Pc, Pd)
    joint = h2_syn(plant, method=method, check=check, solver=solver)
    ctrl = h2_syn(Pc, method=method, check=check, solver=solver)
    diag = h2_syn(_controlled_diagnostic_plant(Pc, Pd, ctrl.controller), method=method, check=check,
                  solver=solver)
    separated = _separated_controller(diag.controller, ctrl.controller)
    sep_cost = h2_norm_gramian(lft(plant, separated)).value
    module_cost = float(np.hypot(ctrl.gamma_opt or ctrl.gamma, diag.gamma_opt or diag.gamma))
    X = joint.certificates.get("X")
    x12 = None
    if X is not None and np.shape(X)[0] == plant.nx:
        x12 = float(np.linalg.norm(np.asarray(X)[:Pc.nx, Pc.nx:], 2)) if Pc.nx and plant.nx > Pc.nx else 0.0
    joint_cost = float(joint.gamma_opt or joint.gamma)
    return H2SeparationResult(joint, ctrl, diag, separated, joint_cost, float(sep_cost), module_cost,
                              abs(joint_cost - sep_cost) / sep_cost,
                              _frequency_gap(joint.controller, separated), x12, plant)


def _stable(sys) -> bool:
    from ...systems import spectral_radius

    return sys.nstates == 0 or spectral_radius(sys.A) < 1

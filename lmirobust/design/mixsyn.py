r"""Mixed-sensitivity H∞ design (thesis §2.4.3, eq. 2.57): the ``augw`` generalized plant.

With ``e = w − G u`` (the tracking error for reference ``w``), the plant maps
``[w; u]`` to ``[z1; z2; z3; y] = [W1 e; W2 u; W3 G u; e]``; closing ``u = K y``
gives ``z = [W1 S; W2 K S; W3 T] w`` with ``S = (I + GK)⁻¹`` and ``T = GKS``, so
``K`` is the usual negative-feedback controller ``u = K (r − y)``.  This is
the layout of MATLAB's ``augw`` and python-control's ``augw``.
"""

from __future__ import annotations

import control
import numpy as np
import scipy.linalg as sla

from .. import _validation as checks
from ..exceptions import DimensionError
from ..systems import GeneralizedPlant, discretize_weight

__all__ = ["mixsyn_plant", "mixsyn"]


def _weight(W, dt, size, name):
    if W is None:
        return None
    Wd = discretize_weight(W, dt, name=name)
    if Wd.ninputs != size:
        raise DimensionError(f"{name} has {Wd.ninputs} inputs but must take the {size} signals it weights")
    return Wd


def _matrices(sys):
    return (np.asarray(M, dtype=float) for M in (sys.A, sys.B, sys.C, sys.D))


def mixsyn_plant(G, W1=None, W2=None, W3=None) -> GeneralizedPlant:
    """The generalized plant of the S/KS/T problem (module docstring).

    Parameters
    ----------
    G : system
        Discrete plant, ``p`` outputs and ``m`` inputs.
    W1, W2, W3 : system, constant or None
        Weights on ``S`` (``p`` inputs), ``KS`` (``m`` inputs) and ``T``
        (``p`` inputs); continuous weights are discretised with the bilinear map at
        ``G``'s sample time (thesis §4.4.3).  ``None`` omits that output.

    Returns
    -------
    GeneralizedPlant
        ``nmeas = p``, ``ncon = m``.
    """
    Gs = checks.discrete_system(G, "G")
    p, m = Gs.noutputs, Gs.ninputs
    weights = [_weight(W1, Gs.dt, p, "W1"), _weight(W2, Gs.dt, m, "W2"), _weight(W3, Gs.dt, p, "W3")]
    if all(W is None for W in weights):
        raise DimensionError("mixsyn_plant needs at least one of W1, W2, W3")
    Ag, Bg, Cg, Dg = _matrices(Gs)
    # Signals as affine maps of [xG; w; u]: e = -Cg xG + w - Dg u, u, yG = Cg xG + Dg u.
    n = Ag.shape[0]
    signals = [
        (-Cg, np.eye(p), -Dg),
        (np.zeros((m, n)), np.zeros((m, p)), np.eye(m)),
        (Cg, np.zeros((p, p)), Dg),
    ]
    A_blocks, B_rows, C_rows = [Ag], [np.hstack([np.zeros((n, p)), Bg])], []
    cross = []           # coupling of each weight state to xG
    for W, (Sx, Sw, Su) in zip(weights, signals, strict=True):
        if W is None:
            continue
        Aw, Bw, Cw, Dw = _matrices(W)
        A_blocks.append(Aw)
        cross.append(Bw @ Sx)
        B_rows.append(np.hstack([Bw @ Sw, Bw @ Su]))
        C_rows.append((Dw @ Sx, Cw, np.hstack([Dw @ Sw, Dw @ Su])))
    A = sla.block_diag(*A_blocks)
    offsets = np.cumsum([0] + [b.shape[0] for b in A_blocks])
    for k, coupling in enumerate(cross, start=1):
        A[offsets[k]:offsets[k + 1], :n] = coupling
    B = np.vstack(B_rows)
    C = np.zeros((sum(c[1].shape[0] for c in C_rows) + p, A.shape[0]))
    D = np.zeros((C.shape[0], p + m))
    row = 0
    for k, (cx, cw, d) in enumerate(C_rows, start=1):
        rows = cw.shape[0]
        C[row:row + rows, :n] = cx
        C[row:row + rows, offsets[k]:offsets[k + 1]] = cw
        D[row:row + rows] = d
        row += rows
    C[row:, :n] = -Cg
    D[row:] = np.hstack([np.eye(p), -Dg])
    return GeneralizedPlant(control.StateSpace(A, B, C, D, Gs.dt), p, m)


def mixsyn(G, W1=None, W2=None, W3=None, method: str = "lmi", **options):
    """Mixed-sensitivity H∞ controller: minimise ``‖[W1 S; W2 K S; W3 T]‖∞`` (2.57).

    Parameters
    ----------
    G : system
        Discrete plant.
    W1, W2, W3
        Weights as in :func:`mixsyn_plant`.
    method : {"lmi", "riccati"}
    **options
        Passed to :func:`lmirobust.hinf_syn` (``gamma``, ``check``, ``rtol``, ...).

    Returns
    -------
    SynthesisResult
        ``controller`` is the negative-feedback controller ``u = K (r − y)``;
        ``closed_loop`` is ``w → [z1; z2; z3]``; ``certificates["plant"]`` is the
        generalized plant.
    """
    from ..synthesis import hinf_syn

    plant = mixsyn_plant(G, W1, W2, W3)
    result = hinf_syn(plant, plant.ny, plant.nu, method=method, **options)
    result.certificates["plant"] = plant
    return result



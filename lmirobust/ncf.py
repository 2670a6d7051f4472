r"""Normalized coprime factors and the optimal robust-stability margin (thesis §3.3, 3.28–3.35, 3.55).

Factorizations (3.28–3.35)
--------------------------
With ``P`` the stabilizing solution of the filter DARE
``P = APAᵀ + BBᵀ − (APCᵀ + BDᵀ)(R₂ + CPCᵀ)⁻¹(CPAᵀ + DBᵀ)``, ``R₂ = I + DDᵀ``, and
``Q`` that of the control DARE
``Q = AᵀQA + CᵀC − (AᵀQB + CᵀD)(R₁ + BᵀQB)⁻¹(BᵀQA + DᵀC)``, ``R₁ = I + DᵀD``:

* left: ``H = −(APCᵀ + BDᵀ)(R₂ + CPCᵀ)⁻¹``, ``Z₂ = (R₂ + CPCᵀ)^{-1/2}``,
  ``[N M] = (A + HC, [B + HD, H], Z₂C, [Z₂D, Z₂])``, ``G = M⁻¹N``;
* right: ``F = −(R₁ + BᵀQB)⁻¹(BᵀQA + DᵀC)``, ``Z₁ = (R₁ + BᵀQB)^{-1/2}``,
  ``[N; M] = (A + BF, BZ₁, [C + DF; F], [DZ₁; Z₁])``, ``G = NM⁻¹``.

Both are normalized: ``NN~ + MM~ = I`` (left) and ``N~N + M~M = I`` (right).

Optimal margin (3.55)
---------------------
For the positive-feedback loop ``u = K y``, the margin of ``K`` is
``b(G, K) = 1/‖[K; I](I − GK)⁻¹M⁻¹‖∞`` and ``γ_o = min_K ‖·‖∞ = √(1 + λmax(PQ))``
with the discrete ``P, Q`` above; equivalently ``γ_o = (1 − ‖[N M]‖_H²)^{-1/2}``
(Hankel norm of the left factors; both are computed and must agree).  The LMI
route solves the same 4-block H∞ problem as an SDP: the generalized plant
maps ``[w; u]`` to ``[u; y; y]`` with ``y = M⁻¹w + Gu``, and ``[M⁻¹ G]`` shares
``G``'s state: ``(A, [−HZ₂⁻¹, B], C, [Z₂⁻¹, D])``.
"""

from __future__ import annotations

import numpy as np

from . import _validation as checks
from .results import CoprimeFactors
from .riccati.ncf import _matrices, ncf, ncf_gamma_closed_form, normalized_lcf

__all__ = ["CoprimeFactors", "ncf", "normalized_lcf", "ncf_plant", "ncf_gamma_closed_form"]


def ncf_plant(G, factors: CoprimeFactors | None = None):
    """The 4-block generalized plant of the NCF problem: ``[w; u] → [u; y; y]``, ``y = M⁻¹w + Gu``.

    Closing ``u = K y`` gives ``[K; I](I − GK)⁻¹M⁻¹`` (positive feedback).  Pass the
    ``factors`` of ``G`` when they are at hand, so the filter DARE is not solved again.
    """
    from .systems import GeneralizedPlant

    ss = checks.discrete_system(G, "G")
    A, B, C, D = _matrices(ss)
    p, m, n = C.shape[0], B.shape[1], A.shape[0]
    if factors is None:
        _, _, _, _, H, Z2 = normalized_lcf(ss)
    else:
        H, Z2 = factors.H, factors.Z2
    Z2i = np.linalg.inv(Z2)
    return GeneralizedPlant.from_blocks(A, -H @ Z2i, B, np.vstack([np.zeros((m, n)), C]), C,
                                        np.vstack([np.zeros((m, p)), Z2i]), np.vstack([np.eye(m), D]), Z2i, D,
                                        ss.dt)

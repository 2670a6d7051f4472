r"""Single-step H∞ design of the 4-DOF controller under coprime-factor uncertainty (thesis §9.6).

The augmented plant (9.55–9.56)
-------------------------------
On the shaped plant ``G_s = G W = M̃_s⁻¹Ñ_s`` (normalized left coprime factors, 3.28), with the
perturbed plant ``(M̃_s + Δ_M)⁻¹(Ñ_s + Δ_N)``, exogenous inputs ``[w_c; φ; n_a]`` (command,
coprime-factor perturbation signal, actuator failure) and controls ``[η; u_s]``:

.. math::
    \begin{bmatrix} u_s + n_a\\ y\\ e\\ z_d\\ β\\ y\end{bmatrix} =
    \begin{bmatrix}
      0 & 0 & I & 0 & I\\
      0 & \tilde M_s^{-1} & G_s & 0 & G_s\\
      -ρ^2 M_o & ρ\tilde M_s^{-1} & ρG_s & 0 & ρG_s\\
      0 & 0 & -W_cW_d & W_c & 0\\
      ρI & 0 & 0 & 0 & 0\\
      0 & \tilde M_s^{-1} & G_s & 0 & G_s
    \end{bmatrix}
    \begin{bmatrix} w_c\\ φ\\ n_a\\ η\\ u_s\end{bmatrix},

the controller ``[η; u_s] = K∞ [β; y]`` (positive feedback).  Rows 1–3 and 5–6 are the 2-DOF
loop-shaping plant of (3.87–3.88) (:func:`lmirobust.lsdp_2dof_plant`) with the failure added to the
shaped input as in (9.55); the ``[φ; n_a] → [u_s + n_a; y]`` block is the 4-block NCF problem, so the
design is robust to the coprime-factor perturbation.  Row 4 is the diagnostic error: ``η`` should
follow the failure through the reference ``W_d`` (``T_ηn_a ≈ W_d ≈ I`` in its bandwidth) and reject the
command (``T_ηw_c ≈ 0``), both weighted by ``W_c``.

*Reading of (9.55), and one change.*  The OCR of (9.55) shows the diagnostic rows as ``η − W_d n_a``
and ``W_c η``.  A separate output ``W_c η`` adds ``W_c T_ηn_a ≈ W_c`` to the cost wherever failures are
tracked, so it fights the diagnostic objective itself (measured on the jet-engine surrogate: the raw
``T_ηn_a(1)`` fell to 0.005–0.07 and ``γ`` sat on ``|W_c|``).  Here ``W_c`` weights the diagnostic
error, ``z_d = W_c(η − W_d n_a)``, which still penalises the command leakage ``T_ηw_c`` by ``W_c`` —
the role the thesis gives ``W_c`` — without that conflict.

*Where the failure enters.*  ``n_a`` is added to the input of the shaped plant, as in (9.55): the
weight ``W`` is treated as part of the actuator channel.  (Put at the input of ``G`` instead, a step
failure is masked at ``z = 1`` by the coprime perturbation — ``M̃_s`` vanishes at the integrators of
``W`` — so ``γ`` is pinned to the diagnostic weight and ``T_ηn_a(1) = 0`` for the optimal
controller, measured.)

A lower bound on the cost from the same masking: the pair ``(φ, n_a) = (−Ñ_s v, v)`` leaves ``y``
unchanged, so nothing the controller does reacts to it, and ``γ`` is at least about
``σ(W_c W_d) / ‖[Ñ_s; I]‖`` (≈ 0.7–0.9 ``|W_c|`` at low frequency) — the price of diagnosis under
coprime-factor uncertainty (§9.6: model errors and failures look alike); measured on the jet-engine
surrogate, ``γ ≈ 0.92 |W_c|``.  With ``γ`` set by this bound the other channels are slack, and the
nominal ``T_ηn_a`` is not forced towards ``W_d`` by the cost: the scalings below fix its steady state.

Steady-state scaling (step 6 of §9.6.2)
---------------------------------------
After the synthesis, with ``K = [[K11, K12], [K21, K22]]`` on the shaped plant: ``K21 ← K21 S21`` with
``S21 = T_{y_pw_c}(1)⁻¹ M_o(1)`` (zero steady-state tracking error), the diagnostic row ``[K11 K12] ←
S12 [K11 K12]`` with ``S12 = T_{ηn_a}(1)⁻¹`` (a step failure is reproduced exactly), and finally ``K11 ←
K11 − T_{ηw_c}(1)`` (a static correction: a step command leaves no steady trace at ``η``).  The loop
``K22`` is not touched, so robust stability is that of the synthesis.  The implemented controller is
``[η; u] = [[K11, K12], [W K21, W K22]] [w_c; y]`` (one copy of ``W``, inside the loop).
"""

from __future__ import annotations

import control
import numpy as np

from ... import _validation as checks
from ...exceptions import AssumptionError, DimensionError, VerificationError
from ...ncf import normalized_lcf
from ...results import ControlDiagnosticResult
from ...systems import GeneralizedPlant, discretize_weight, feedback_loop
from ..loopshaping import _weight
from .interconnection import nominal_maps
from .limits import require_step_tracking

__all__ = ["control_diagnostic_plant", "control_diagnostic_syn", "shaped_series"]


def _arrays(ss):
    return (np.asarray(M, dtype=float) for M in (ss.A, ss.B, ss.C, ss.D))


def shaped_series(G, W) -> control.StateSpace:
    """``G_s = G W`` with the states of ``W`` first, then those of ``G``."""
    AW, BW, CW, DW = _arrays(W)
    AG, BG, CG, DG = _arrays(G)
    nW, nG = AW.shape[0], AG.shape[0]
    A = np.block([[AW, np.zeros((nW, nG))], [BG @ CW, AG]])
    return control.StateSpace(A, np.vstack([BW, BG @ DW]), np.hstack([DG @ CW, CG]), DG @ DW, G.dt)


def control_diagnostic_plant(Gs, Mo, Wd, Wc, rho: float) -> GeneralizedPlant:
    """The augmented plant (9.55–9.56) of the module docstring.

    Parameters
    ----------
    Gs : StateSpace
        Shaped plant ``p × m``.
    Mo : StateSpace
        Reference model ``p × p``.
    Wd, Wc : StateSpace
        Diagnostic reference (``m × m``) and diagnostic error weight (``m × m``).
    rho : float

    Returns
    -------
    GeneralizedPlant
        Inputs ``[w_c; φ; n_a; η; u_s]``, outputs ``[u_s + n_a; y; e; z_d; β; y]``; measurements
        ``[β; y]``, controls ``[η; u_s]``.
    """
    from scipy.linalg import block_diag

    As, Bs, Cs, Ds = _arrays(Gs)
    AM, BM, CM, DM = _arrays(Mo)
    Ad, Bd, Cd, Dd = _arrays(Wd)
    Ac, Bc, Cc, Dc = _arrays(Wc)
    p, m = Cs.shape[0], Bs.shape[1]
    _, _, _, _, H, Z2 = normalized_lcf(Gs)
    Zi = np.linalg.inv(Z2)
    ns, nM, nd, nc = As.shape[0], AM.shape[0], Ad.shape[0], Ac.shape[0]
    A = block_diag(As, AM, Ad, np.zeros((0, 0)))
    # W_c acts on (η − W_d n_a): its state is driven by η − C_d x_d − D_d n_a.
    A = np.block([[A, np.zeros((A.shape[0], nc))], [np.zeros((nc, ns + nM)), -Bc @ Cd, Ac]])
    N = ns + nM + nd + nc
    cols = np.cumsum([0, p, p, m, m, m])          # w_c, φ, n_a, η, u_s
    rows = np.cumsum([0, m, p, p, m, p, p])       # u_s + n_a, y, e, z_d, β, y
    B = np.zeros((N, cols[-1]))
    C = np.zeros((rows[-1], N))
    D = np.zeros((rows[-1], cols[-1]))
    xs, xM, xd, xc = (slice(0, ns), slice(ns, ns + nM), slice(ns + nM, ns + nM + nd), slice(ns + nM + nd, N))
    c = [slice(cols[i], cols[i + 1]) for i in range(5)]
    r = [slice(rows[i], rows[i + 1]) for i in range(6)]
    B[xs, c[1]], B[xs, c[2]], B[xs, c[4]] = -H @ Zi, Bs, Bs
    B[xM, c[0]] = BM
    B[xd, c[2]] = Bd
    B[xc, c[2]], B[xc, c[3]] = -Bc @ Dd, Bc
    D[r[0], c[2]], D[r[0], c[4]] = np.eye(m), np.eye(m)
    C[r[1], xs] = Cs
    D[r[1], c[1]], D[r[1], c[2]], D[r[1], c[4]] = Zi, Ds, Ds
    C[r[2]] = rho * C[r[1]]
    D[r[2]] = rho * D[r[1]]
    C[r[2], xM] = -rho**2 * CM
    D[r[2], c[0]] = -rho**2 * DM
    C[r[3], xd], C[r[3], xc] = -Dc @ Cd, Cc
    D[r[3], c[2]], D[r[3], c[3]] = -Dc @ Dd, Dc
    D[r[4], c[0]] = rho * np.eye(p)
    C[r[5]], D[r[5]] = C[r[1]], D[r[1]]
    return GeneralizedPlant(control.StateSpace(A, B, C, D, Gs.dt), 2 * p, 2 * m)


def _square_weight(Wx, size, dt, name, *, default=None):
    if Wx is None:
        Wx = default
    Wd = discretize_weight(Wx, dt, name=name)
    if (Wd.noutputs, Wd.ninputs) != (size, size):
        raise DimensionError(f"{name} must be {size}x{size}, got {Wd.noutputs}x{Wd.ninputs}")
    return Wd


def _with_rows(K, rows, columns):
    """``rows @ K @ columns`` for static matrices, states untouched."""
    return control.StateSpace(K.A, np.asarray(K.B) @ columns, rows @ np.asarray(K.C),
                              rows @ np.asarray(K.D) @ columns, K.dt)


def _steady(sys) -> np.ndarray:
    return np.atleast_2d(sys(1.0)).real


def _scaled_controller(Gs, K, Mo, p, m):
    """Step 6 of §9.6.2 (module docstring): the scaled shaped 4-DOF controller and the scalings.

    One loop gives every steady-state gain: scaling the ``w_c`` column by ``S21`` multiplies
    ``T_yp_wc`` and ``T_ηw_c`` by ``S21`` on the right, scaling the ``η`` row by ``S12`` multiplies
    ``T_ηn_a`` and ``T_ηw_c`` by ``S12`` on the left, so the leak left for the static ``K11``
    correction is ``S12 T_ηw_c(1) S21``.
    """
    maps = nominal_maps(Gs, K, p)
    if not maps["stable"]:
        raise VerificationError(f"the 4-DOF loop on the shaped plant is unstable (spectral radius "
                                f"{maps['spectral_radius']:.6g})")
    S21 = np.linalg.solve(_steady(maps["T_yp_wc"]), _steady(Mo))
    raw = _steady(maps["T_eta_na"])
    if np.linalg.cond(raw) > 1e10:
        raise AssumptionError(f"the designed diagnostic output does not see step failures (T_ηn_a(1) is singular, "
                              f"condition {np.linalg.cond(raw):.3g}): raise W_c at low frequency")
    S12 = np.linalg.inv(raw)
    leak = S12 @ _steady(maps["T_eta_wc"]) @ S21
    K = _with_rows(K, np.block([[S12, np.zeros((m, m))], [np.zeros((m, m)), np.eye(m)]]),
                   np.block([[S21, np.zeros((p, p))], [np.zeros((p, p)), np.eye(p)]]))
    D = np.asarray(K.D).copy()
    D[:m, :p] -= leak
    K = control.StateSpace(K.A, K.B, K.C, D, K.dt)
    return K, {"S21": S21, "S12": S12, "K11_correction": -leak, "raw_T_eta_na_dc": raw}


def _implemented(K, W, m, p):
    """``[η; u] = [[K11, K12], [W K21, W K22]] [w_c; y]`` with one copy of ``W``."""
    AK, BK, CK, DK = _arrays(K)
    AW, BW, CW, DW = _arrays(W)
    nK, nW = AK.shape[0], AW.shape[0]
    A = np.block([[AK, np.zeros((nK, nW))], [BW @ CK[m:], AW]])
    B = np.vstack([BK, BW @ DK[m:]])
    C = np.block([[CK[:m], np.zeros((m, nW))], [DW @ CK[m:], CW]])
    D = np.vstack([DK[:m], DW @ DK[m:]])
    return control.StateSpace(A, B, C, D, K.dt)


def _blocks(K, m, p):
    names = {"K11": (slice(0, m), slice(0, p)), "K12": (slice(0, m), slice(p, 2 * p)),
             "K21": (slice(m, None), slice(0, p)), "K22": (slice(m, None), slice(p, 2 * p))}
    return {k: control.StateSpace(K.A, np.asarray(K.B)[:, c], np.asarray(K.C)[r], np.asarray(K.D)[r, c], K.dt)
            for k, (r, c) in names.items()}


def control_diagnostic_syn(G, W, Mo, Wd=None, Wc=None, rho: float = 1.0, method: str = "lmi",
                           gamma: float | None = None, *, check=True, strict: bool = True,
                           solver: str | None = None) -> ControlDiagnosticResult:
    """Single-step H∞ design of the 4-DOF control/diagnostic controller (thesis §9.6, 9.49–9.56).

    Parameters
    ----------
    G : system
        Square discrete plant ``p × p`` (actuator failures on every input).
    W : system or constant
        Loop-shaping precompensator ``p × p`` (integral action allowed, minimum phase; continuous
        weights are discretised by the bilinear map): ``G_s = G W``.
    Mo : system
        Reference model for command following, ``p × p``.
    Wd : system, optional
        Reference for failure tracking (``T_ηn_a ≈ W_d``), ``p × p``, stable; default ``I``.
    Wc : system or constant, optional
        Weight on the diagnostic error ``η − W_d n_a`` (large where failures must be tracked and
        commands rejected at ``η``), ``p × p``, stable; default ``I``.
    rho : float
        Weight on model following (``ρ`` of 3.87).
    method : {"lmi", "riccati"}
        Route of the γ-iteration; with ``check=True`` the other route solves the same plant and the
        optimal γ must agree (as :func:`lmirobust.hinf_syn`).
    gamma : float, optional
        ``None``: near-optimal; a number: the central controller at that level.
    check, strict, solver
        As in :func:`lmirobust.hinf_syn`.

    Returns
    -------
    ControlDiagnosticResult
        ``controller``: ``[w_c; y] → [η; u]`` (positive feedback from ``y``); ``blocks`` (``K11``,
        ``K12``, ``K21``, ``K22`` of it); ``kinf`` (the synthesis controller ``[β; y] → [η; u_s]``);
        ``maps`` (``T_eta_na``, ``T_eta_wc``, ``T_yp_wc``, ``T_yp_d``, ``Ti`` — the input
        complementary sensitivity ``K22 G (I − K22 G)⁻¹`` — and the other maps of (9.5) on the shaped
        loop); ``scalings``; ``gamma``, ``gamma_opt``, ``verification`` of the synthesis.

    Raises
    ------
    DimensionError
        Non-square plant or weights of the wrong size.
    AssumptionError
        An unstable weight, a non-minimum-phase ``W``, or a plant with a transmission zero at
        ``z = 1`` (step actuator failures cannot be tracked: the message names the zero).
    InfeasibleError
        ``gamma`` below the optimum.
    """
    from ...synthesis import hinf_syn

    Gd = checks.discrete_system(G, "G")
    p = Gd.noutputs
    if Gd.ninputs != p:
        raise DimensionError(f"control_diagnostic_syn needs a square plant (one failure channel per actuator), got "
                             f"{p}x{Gd.ninputs}")
    rho = checks.positive_float(rho, "rho")
    W_shape = _weight(W, p, Gd.dt, "W")
    Mo_d = _square_weight(Mo, p, Gd.dt, "Mo")
    Wd_d = _square_weight(Wd, p, Gd.dt, "Wd", default=np.eye(p))
    Wc_d = _square_weight(Wc, p, Gd.dt, "Wc", default=np.eye(p))
    Gs = shaped_series(Gd, W_shape)
    require_step_tracking(Gs, "the shaped plant G W")
    plant = control_diagnostic_plant(Gs, Mo_d, Wd_d, Wc_d, rho)
    synthesis = hinf_syn(plant, method=method, gamma=gamma, check=check, strict=strict, solver=solver)
    K = _with_rows(synthesis.controller, np.eye(2 * p), np.block([[rho * np.eye(p), np.zeros((p, p))],
                                                                  [np.zeros((p, p)), np.eye(p)]]))
    shaped_K, scalings = _scaled_controller(Gs, K, Mo_d, p, p)
    controller = _implemented(shaped_K, W_shape, p, p)
    maps = nominal_maps(Gs, shaped_K, p)
    K22 = _blocks(controller, p, p)["K22"]
    loop = feedback_loop(Gd, K22, sign=1)
    Si = loop.Si
    maps["Ti"] = control.StateSpace(Si.A, Si.B, Si.C, np.asarray(Si.D) - np.eye(p), Si.dt)
    if not (maps["stable"] and loop.stable):
        raise VerificationError("the implemented 4-DOF loop is unstable after scaling (internal check)")
    return ControlDiagnosticResult(controller, synthesis.closed_loop, synthesis.gamma, synthesis.method,
                                   {**synthesis.certificates, "plant": plant}, synthesis.solver,
                                   synthesis.verification, "hinf", synthesis.gamma_opt, synthesis.history,
                                   blocks=_blocks(controller, p, p), kinf=synthesis.controller, shaped_plant=Gs,
                                   shaped_controller=shaped_K, weight=W_shape, maps=maps, scalings=scalings,
                                   synthesis=synthesis)

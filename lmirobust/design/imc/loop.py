"""The internal model control (IMC) scheme (thesis §5.2): K ↔ Q, loop maps with model error, type, detuning.

Loop conventions
----------------
The IMC controller Q acts on the estimated disturbance d̂ = y − G_m u (the plant
output minus the on-line model's), and a ``sign`` picks the feedback convention,
the same as :func:`lmirobust.feedback_loop`:

* ``sign = +1`` (default; the thesis's positive-feedback loop of §5.3 and
  DESIGN.md): u = Q d̂ ↔ u = K y, with  K = Q (I + G_m Q)⁻¹,  Q = K (I − G_m K)⁻¹,
  S = I + G_m Q.
* ``sign = −1`` (the classical IMC figure 5.1): u = Q (r − d̂) ↔ u = K (r − y), with
  K = Q (I − G_m Q)⁻¹ (5.3),  Q = K (I + G_m K)⁻¹ (5.4),  S = I − G_m Q (5.8).

In both, u = sign·Q d̂ on the feedback path, the nominal sensitivity is
S = I + sign·G_m Q and T = I − S = −sign·G_m Q (5.9), and 1-DOF reference
tracking uses u = sign·Q (d̂ − r). A 2-DOF IMC controller (Q₁, Q₂) uses
u = Q₁ r + sign·Q₂ d̂ (5.24): the nominal response is y = G_m Q₁ r + S d.

Both realizations are built by python-control's ``feedback``
(``feedback(K, G_m, sign)`` = K (I − sign·G_m K)⁻¹); they are not minimal
(Q has n_K + n_m states) — compare frequency responses, or reduce with
:func:`lmirobust.balred`.
"""

from __future__ import annotations

import control
import numpy as np

from ... import _validation as V
from ..._frequency import frequency_response, not_stable
from ...exceptions import AssumptionError, DimensionError, InvalidOptionError
from ...results import ImcLoop
from ...systems import lft, spectral_radius

__all__ = ["imc_from_feedback", "feedback_from_imc", "imc_loop", "static_gain", "type1_scaling",
           "system_type", "type2_correction", "detuning_filter", "imc_robust_stability", "stable_model",
           "simulate_imc"]


def feedback_sign(sign) -> int:
    if sign not in (-1, 1):
        raise InvalidOptionError(f"sign must be +1 (positive feedback, u = Q·d̂) or -1 (u = Q·(r − d̂)), "
                                 f"got {sign!r}")
    return int(sign)


def stable_model(Gm, name: str = "Gm") -> control.StateSpace:
    """Check that the IMC model is a stable discrete system (IMC needs it, thesis Theorem 5.2.1)."""
    ss = V.discrete_system(Gm, name)
    if ss.nstates and not_stable(ss.A):
        raise AssumptionError(
            f"{name} is not stable (spectral radius {spectral_radius(ss.A):.6g} >= 1): the IMC scheme runs the "
            "model in open loop and needs a stable plant (thesis Theorem 5.2.1); for an unstable plant design a "
            "feedback controller with lmirobust.ncfsyn (or hinf_syn) instead")
    return ss


def imc_from_feedback(K, Gm, sign: int = 1) -> control.StateSpace:
    """The IMC controller Q of a feedback controller K: Q = K (I − sign·G_m K)⁻¹ (thesis 5.4 for sign = −1).

    Parameters
    ----------
    K : system
        Feedback controller, ``m × p``, of the loop ``u = sign·K y``.
    Gm : system
        Stable model, ``p × m``, same sample time.
    sign : {+1, -1}
        Loop convention; ``+1`` (default) is the thesis's positive-feedback IMC loop.

    Returns
    -------
    StateSpace
        ``Q`` (stable when ``K`` stabilises ``G_m``), ``m × p``.

    Raises
    ------
    AssumptionError
        Unstable G_m, or a K that does not stabilise G_m (Q would be unstable).
    """
    sign = feedback_sign(sign)
    G = stable_model(Gm)
    K = _fitting(K, G, "K")
    Q = control.feedback(K, G, sign=sign)
    if Q.nstates and not_stable(Q.A):
        raise AssumptionError("K does not stabilise Gm in this loop convention, so its IMC controller Q is unstable "
                              f"(spectral radius {spectral_radius(Q.A):.6g}); check sign={sign}")
    return Q


def feedback_from_imc(Q, Gm, sign: int = 1) -> control.StateSpace:
    """The feedback controller K of an IMC controller Q: K = Q (I + sign·G_m Q)⁻¹ (thesis 5.3 for sign = −1).

    Parameters
    ----------
    Q : system
        IMC controller, ``m × p`` (stable for internal stability of the IMC loop).
    Gm : system
        Stable model, ``p × m``, same sample time.
    sign : {+1, -1}
        Loop convention of the returned ``K`` (``u = sign·K y``); ``+1`` by default.

    Returns
    -------
    StateSpace
        ``K``, the inverse map of :func:`imc_from_feedback`.
    """
    sign = feedback_sign(sign)
    G = stable_model(Gm)
    Q = _fitting(Q, G, "Q")
    return control.feedback(Q, G, sign=-sign)


def _fitting(K, G, name):
    ss = V.discrete_system(K, name)
    if (ss.noutputs, ss.ninputs) != (G.ninputs, G.noutputs):
        raise DimensionError(f"{name} is {ss.noutputs}x{ss.ninputs}, but Gm is {G.noutputs}x{G.ninputs}: {name} "
                             f"must be {G.ninputs}x{G.noutputs} (it maps outputs to inputs)")
    V.same_timebase(("Gm", G), (name, ss))
    return ss


def imc_loop(Q, Gm, Gp=None, Q1=None, sign: int = 1) -> ImcLoop:
    """All maps of the IMC loop with plant G_p and model G_m (thesis 5.5–5.9, 5.17–5.18, 5.24).

    The loop is y = G_p u + d, y_m = y + n (measured), d̂ = y_m − G_m u and
    u = Q₁ r + sign·Q d̂ (2-DOF), or Q₁ = −sign·Q (1-DOF, u = sign·Q (d̂ − r)).

    Parameters
    ----------
    Q : system
        The (feedback) IMC controller, m×p.
    Gm : system
        The model, stable, p×m.
    Gp : system, optional
        The real plant (default: G_m, the nominal loop).
    Q1 : system, optional
        Reference prefilter of a 2-DOF IMC controller.
    sign : {+1, -1}

    Returns
    -------
    ImcLoop
        Maps from ``r``, ``d``, ``n`` to ``y`` and ``u`` and the whole ``system`` (inputs
        [r; d; n], outputs [y; u; d̂]), with its stability.
    """
    sign = feedback_sign(sign)
    G = stable_model(Gm)
    Q = _fitting(Q, G, "Q")
    P = G if Gp is None else V.discrete_system(Gp, "Gp")
    if (P.noutputs, P.ninputs) != (G.noutputs, G.ninputs):
        raise DimensionError(f"Gp is {P.noutputs}x{P.ninputs} but Gm is {G.noutputs}x{G.ninputs}")
    V.same_timebase(("Gm", G), ("Gp", P))
    prefilter = (-sign) * Q if Q1 is None else _fitting(Q1, G, "Q1")
    p, m = G.noutputs, G.ninputs
    plant = _imc_plant(P, G)
    controller = _stack_controller(prefilter, Q, sign, p)
    closed = lft(plant, controller, nmeas=2 * p, ncon=m)
    pick = _picker(closed)
    rows_y, rows_u = slice(0, p), slice(p, p + m)
    cols = {"r": slice(0, p), "d": slice(p, 2 * p), "n": slice(2 * p, 3 * p)}
    rho = spectral_radius(closed.A)
    return ImcLoop(system=closed, reference_to_output=pick(rows_y, cols["r"]),
                   disturbance_to_output=pick(rows_y, cols["d"]), noise_to_output=pick(rows_y, cols["n"]),
                   reference_to_input=pick(rows_u, cols["r"]), disturbance_to_input=pick(rows_u, cols["d"]),
                   sign=sign, spectral_radius=rho, stable=rho < 1)


def _imc_plant(P, G) -> control.StateSpace:
    """Inputs [r; d; n; u], outputs [y; u; d̂ | r; d̂] with states [x_p; x_m] (d̂ also as a performance output)."""
    p, m = G.noutputs, G.ninputs
    Ap, Bp, Cp, Dp = (np.asarray(M, dtype=float) for M in (P.A, P.B, P.C, P.D))
    Am, Bm, Cm, Dm = (np.asarray(M, dtype=float) for M in (G.A, G.B, G.C, G.D))
    n_p, n_m = Ap.shape[0], Am.shape[0]
    Ip, Z = np.eye(p), np.zeros
    A = np.block([[Ap, Z((n_p, n_m))], [Z((n_m, n_p)), Am]])
    B = np.block([[Z((n_p, 3 * p)), Bp], [Z((n_m, 3 * p)), Bm]])
    C = np.block([[Cp, Z((p, n_m))], [Z((m, n_p)), Z((m, n_m))], [Cp, -Cm], [Z((p, n_p)), Z((p, n_m))],
                  [Cp, -Cm]])
    D = np.block([[Z((p, p)), Ip, Z((p, p)), Dp],
                  [Z((m, 3 * p)), np.eye(m)],
                  [Z((p, p)), Ip, Ip, Dp - Dm],
                  [Ip, Z((p, 2 * p)), Z((p, m))],
                  [Z((p, p)), Ip, Ip, Dp - Dm]])
    return control.StateSpace(A, B, C, D, G.dt)


def _stack_controller(Q1, Q, sign, p) -> control.StateSpace:
    """u = Q₁ r + sign·Q d̂ as one system with inputs [r; d̂]."""
    both = control.append(Q1, Q)
    m = Q.noutputs
    combine = np.hstack([np.eye(m), sign * np.eye(m)])
    return control.StateSpace(both.A, both.B, combine @ both.C, combine @ both.D, Q.dt)


def _picker(sys):
    def pick(rows, cols):
        return control.StateSpace(sys.A, sys.B[:, cols], sys.C[rows, :], sys.D[rows, cols], sys.dt)
    return pick


def static_gain(sys) -> np.ndarray:
    """G(1) = C (I − A)⁻¹ B + D, computed directly (control.dcgain refuses a realization with a pole at 1)."""
    ss = V.discrete_system(sys, "sys")
    return np.real(frequency_response(np.asarray(ss.A, float), np.asarray(ss.B, float), np.asarray(ss.C, float),
                                      np.asarray(ss.D, float), 0.0))


def type1_scaling(Q, Gm, sign: int = 1) -> np.ndarray:
    """The static matrix S₀ such that Q·S₀ meets the Type-1 condition (5.11): T(1) = −sign·G_m(1) Q(1) S₀ = I.

    For a 2-DOF prefilter pass ``sign=None``: then S₀ = (G_m(1) Q₁(1))⁻¹ and G_m(1) Q₁(1) S₀ = I.
    """
    G = stable_model(Gm)
    factor = 1.0 if sign is None else -feedback_sign(sign)
    loop = factor * static_gain(G) @ static_gain(Q)
    if loop.shape[0] != loop.shape[1] or np.linalg.cond(loop) > 1e12:
        raise AssumptionError("G_m(1)·Q(1) is not square and invertible: no static scaling gives zero steady-state "
                              "error (the plant needs at least as many inputs as outputs and no zero at z = 1)")
    return np.linalg.inv(loop)


def system_type(Q, Gm, sign: int = 1, *, Q1=None, tol: float = 1e-8) -> int:
    """0, 1 or 2: the asymptotic tracking type of the nominal IMC loop (thesis 5.10–5.12).

    Type 1: T(1) = I (zero steady-state error to steps); Type 2: also dT/dz(1) = 0 (ramps).
    T = −sign·G_m Q for 1-DOF and G_m Q₁ for 2-DOF.
    """
    G = stable_model(Gm)
    T = (-feedback_sign(sign)) * (G * V.discrete_system(Q, "Q")) if Q1 is None else G * V.discrete_system(Q1, "Q1")
    T = control.ss(T)
    A, B, C, D = (np.asarray(M, dtype=float) for M in (T.A, T.B, T.C, T.D))
    eye = np.eye(T.noutputs)
    if np.max(np.abs(frequency_response(A, B, C, D, 0.0) - eye)) > tol:
        return 0
    if A.size == 0:
        return 1
    resolvent = np.linalg.solve(np.eye(A.shape[0]) - A, B)
    derivative = -C @ np.linalg.solve(np.eye(A.shape[0]) - A, resolvent)
    return 2 if np.max(np.abs(derivative)) <= tol * max(1.0, np.max(np.abs(C)) * np.max(np.abs(B))) else 1


def type2_correction(Q, Gm, sign: int = 1, *, Q1=None, return_filter: bool = False) -> control.StateSpace:
    """``Q·C(z)`` with ``C(z) = K₀ + K₁z⁻¹`` chosen so the nominal IMC loop is Type 2 (thesis 5.12).

    With ``H = −sign·G_m Q`` (1-DOF; ``H = G_m Q₁`` for a prefilter ``Q1``, whose corrected
    version is then returned) the loop ``H·C`` must satisfy ``(HC)(1) = I`` and
    ``d(HC)/dz(1) = 0``.  Since ``C(1) = K₀ + K₁`` and ``C'(1) = −K₁``:

    ``H(1)C(1) = I`` gives ``C(1) = H(1)⁻¹``, and ``H'(1)C(1) + H(1)C'(1) = 0`` gives
    ``K₁ = H(1)⁻¹H'(1)H(1)⁻¹``, ``K₀ = H(1)⁻¹ − K₁``, with ``H'(1) = −C_H(I − A_H)⁻²B_H``.

    ``C`` is FIR, so ``Q·C`` stays stable, as IMC needs: this is exact Type 2 without the
    unstable double integrator that the shaped model of §8.4 cannot hold (the thesis uses stable
    approximations in ``W1`` plus an explicitly tuned integrator, Figure 8.19).  For the 1-DOF
    loop ``I − G_m Q C`` then has a double zero at ``z = 1``; with plant/model mismatch the error
    ``(I − G_mQC)(I + (G_p − G_m)QC)⁻¹r`` keeps it, so ramps are tracked with zero
    steady-state error for every plant the loop stabilizes.

    The correction is small only when ``H`` is nearly Type 2 already (``H(1) ≈ I``, ``H'(1) ≈ 0``);
    otherwise ``K₁`` is large and robustness suffers (measured on the delayed 2×2 process of
    notebook 06: b(G_m, K) 0.46 → 0.02 from a single near-integrator design, 0.32 → 0.14 from a
    design with a double near-integrator in W1).  Design for Type 2 first, then correct.

    ``return_filter=True`` returns C(z) itself instead of the corrected controller.

    Raises
    ------
    AssumptionError
        ``H(1)`` is not square and invertible.
    """
    G = stable_model(Gm)
    target = V.discrete_system(Q if Q1 is None else Q1, "Q" if Q1 is None else "Q1")
    H = control.ss((-feedback_sign(sign)) * (G * target) if Q1 is None else G * target)
    A, B, C, D = (np.asarray(M, dtype=float) for M in (H.A, H.B, H.C, H.D))
    H1 = frequency_response(A, B, C, D, 0.0).real
    if H1.shape[0] != H1.shape[1] or np.linalg.cond(H1) > 1e12:
        raise AssumptionError("G_m(1)·Q(1) is not square and invertible: no correction gives zero steady-state "
                              "error (the plant needs as many inputs as outputs and no zero at z = 1)")
    if A.size:
        resolvent = np.linalg.solve(np.eye(A.shape[0]) - A, B)
        dH = -C @ np.linalg.solve(np.eye(A.shape[0]) - A, resolvent)
    else:
        dH = np.zeros_like(H1)
    inv = np.linalg.inv(H1)
    K1 = inv @ dH @ inv
    m = H1.shape[0]
    correction = control.ss(np.zeros((m, m)), np.eye(m), K1, inv - K1, H.dt)
    return control.ss(target * correction) if not return_filter else correction


def detuning_filter(time_constant: float, dt, size: int = 1) -> control.StateSpace:
    """The first-order IMC filter F(z) = (1 − α) z/(z − α), α = e^{−T/τ_f} (thesis 5.13–5.14), unit DC gain.

    ``Q·F`` slows the IMC loop down to tolerate model error; τ_f is the tuning knob.
    """
    tau = V.positive_float(time_constant, "time_constant")
    T = 1.0 if dt is True else V.positive_float(dt, "dt")
    alpha = float(np.exp(-T / tau))
    f = control.ss(control.tf([1 - alpha, 0.0], [1.0, -alpha], dt))
    return f if size == 1 else control.append(*([f] * size))


def imc_robust_stability(Q, Gm, Gp=None, omega=None) -> dict:
    """Robust stability of the IMC loop under additive model error Δ_a = G_p − G_m (thesis 5.19–5.23).

    Returns a dict with ``additive_margin`` = 1/‖Q‖∞ (the loop is stable for every stable
    Δ_a with ‖Δ_a‖∞ < it, small gain 5.21), and, when ``Gp`` is given, ``frequency_test``
    (max over ω of σ̄(Q)·σ̄(Δ_a) < 1: the frequency-wise sufficient condition 5.22),
    ``spectral_radius_test`` (max ρ(Δ_a Q) — sufficient when < 1, 5.23) and ``stable`` (the
    actual closed loop with G_p).
    """
    from ...analysis import hinf_norm

    G = stable_model(Gm)
    Qs = _fitting(Q, G, "Q")
    norm_q = hinf_norm(Qs, method="pencil").value
    out = {"additive_margin": float("inf") if norm_q == 0 else 1.0 / norm_q, "q_norm": norm_q}
    if Gp is None:
        return out
    P = V.discrete_system(Gp, "Gp")
    dt = V.sample_time(G)
    grid = np.linspace(0, np.pi / dt, 400) if omega is None else np.asarray(omega, dtype=float)
    Delta = P - G
    products, radii = [], []
    for w in grid:
        z = np.exp(1j * w * dt)
        Dz, Qz = np.atleast_2d(Delta(z)), np.atleast_2d(Qs(z))
        products.append(np.linalg.norm(Qz, 2) * np.linalg.norm(Dz, 2))
        radii.append(np.max(np.abs(np.linalg.eigvals(Dz @ Qz))))
    loop = imc_loop(Qs, G, P)
    out.update(frequency_test=float(np.max(products)), spectral_radius_test=float(np.max(radii)),
               stable=loop.stable)
    return out


def simulate_imc(Q, Gm, steps: int, *, Gp=None, Q1=None, sign: int = 1, reference=None, disturbance=None,
                 noise=None) -> dict:
    """Time response of the IMC loop (plant/model mismatch, delays inside G_p or G_m, disturbance, noise).

    Parameters
    ----------
    Q, Gm, Gp, Q1, sign
        As in :func:`imc_loop` (put delays into the systems with :func:`lmirobust.delays.add_delays`).
    steps : int
        Number of samples.
    reference, disturbance, noise : array_like, optional
        Signals of shape (p, steps), or (p,) for a constant (a step from k = 0); default zero.

    Returns
    -------
    dict
        ``t`` (seconds), ``y``, ``u``, ``d_hat`` (arrays of shape (·, steps)) and the ``loop``.
    """
    loop = imc_loop(Q, Gm, Gp=Gp, Q1=Q1, sign=sign)
    p = loop.reference_to_output.noutputs
    m = loop.reference_to_input.noutputs
    if not isinstance(steps, (int, np.integer)) or steps < 1:
        raise InvalidOptionError(f"steps must be a positive integer, got {steps!r}")
    inputs = np.vstack([_signal(x, p, steps, name) for x, name in
                        ((reference, "reference"), (disturbance, "disturbance"), (noise, "noise"))])
    dt = 1.0 if loop.system.dt is True else float(loop.system.dt)
    t = np.arange(steps) * dt
    response = control.forced_response(loop.system, T=t, U=inputs)
    out = np.atleast_2d(response.outputs)
    return {"t": t, "y": out[:p], "u": out[p:p + m], "d_hat": out[p + m:], "loop": loop}


def _signal(x, p, steps, name) -> np.ndarray:
    if x is None:
        return np.zeros((p, steps))
    arr = np.asarray(x, dtype=float)
    if arr.ndim <= 1 and arr.size in (1, p):
        return np.repeat(np.broadcast_to(arr.reshape(-1), (p,))[:, None], steps, axis=1)
    arr = np.atleast_2d(arr)
    if arr.shape != (p, steps):
        raise DimensionError(f"{name} must have shape ({p}, {steps}) or ({p},), got {arr.shape}")
    return arr

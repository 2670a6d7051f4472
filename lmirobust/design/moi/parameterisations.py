"""Design parameterisations for the method of inequalities (thesis §4.4): parameters → controller.

Each parameterisation is a callable ``params → Design`` built on a discrete nominal SISO plant
(the thesis designs on the nominal model (4.1) and tests on the vertex plants).  It returns the
controller in the 2-input form ``[r; y] → u`` (a 1-DOF ``K`` gives ``K(r − y)``; prefilters are
inside) and the design-level numbers its inequalities bound (γ, γ_o, γ₁).  Continuous weights and
controllers are discretised by the bilinear map, as §4.4.3 does.  Inside the search the
closed-form (Riccati) route is used, one solve per trial; the synthesis step of a final design is
solved again by the LMI route and compared (:func:`design_crosscheck`).  Each class names its equations and
gives default bounds and a start point (``parameters``, ``p0``).
"""

from __future__ import annotations

import control
import numpy as np

from ...systems import c2d
from .cases import Design
from .inequalities import Parameter

__all__ = ["PI", "PID", "LQG", "MixedSensitivity", "LSDP", "LSDPPrefilter", "LSDP2DOF", "MuSynthesis",
           "PARAMETERISATIONS", "two_input", "design_crosscheck"]

_S = control.tf("s")


def two_input(K_error, prefilter=None) -> control.StateSpace:
    """``[r; y] → u = K (F r − y)`` from an error-feedback ``K`` and an optional prefilter ``F``.

    Parameters
    ----------
    K_error : system
        Discrete 1-DOF controller on ``r − y``.
    prefilter : system, optional
        Discrete prefilter on ``r``.

    Returns
    -------
    StateSpace
    """
    K = control.ss(K_error)
    if prefilter is None:
        B, D = np.asarray(K.B), np.asarray(K.D)
        return control.StateSpace(K.A, np.hstack([B, -B]), K.C, np.hstack([D, -D]), K.dt)
    return _with_prefilter(K, control.ss(prefilter))


def _with_prefilter(K, F):
    """``u = K (F r − y)``: inputs ``[r; y]``, one copy of K's states."""
    n, nf = K.nstates, F.nstates
    A = np.block([[np.asarray(F.A), np.zeros((nf, n))], [np.asarray(K.B) @ np.asarray(F.C), np.asarray(K.A)]])
    B = np.block([[np.asarray(F.B), np.zeros((nf, 1))], [np.asarray(K.B) @ np.asarray(F.D), -np.asarray(K.B)]])
    C = np.hstack([np.asarray(K.D) @ np.asarray(F.C), np.asarray(K.C)])
    D = np.hstack([np.asarray(K.D) @ np.asarray(F.D), -np.asarray(K.D)])
    return control.StateSpace(A, B, C, D, K.dt)


def _tustin(sys, dt):
    return c2d(control.ss(sys), dt, method="bilinear")


class _Parameterisation:
    """Common part: the plant, its sample time, default parameters."""

    name = ""
    equations = ""
    parameters: tuple = ()
    p0: dict = {}
    #: The attribute of the synthesis results that :func:`design_crosscheck` compares ("": the optimum γ).
    compared = ""

    def __init__(self, G, **defaults):
        self.G = control.ss(G)
        self.dt = float(self.G.dt)
        self.fixed = defaults

    def bounds(self) -> dict:
        """``{name: (lower, upper)}`` of the default parameters."""
        return {p.name: (p.lower, p.upper) for p in self.parameters}

    def log_scale(self) -> list:
        """Names of the parameters searched on a log scale."""
        return [p.name for p in self.parameters if p.log]

    def synthesis(self, p, method: str):
        """The synthesis step behind the design at ``p`` by ``method`` (``"lmi"`` or ``"riccati"``), at the
        library's default accuracy; ``None`` for a parameterisation without one (PI, PID)."""
        return None

    def __repr__(self):
        return f"{type(self).__name__}({self.equations})"


class PI(_Parameterisation):
    """PI controller ``K(s) = p₁ + p₂/s`` (4.14)."""

    name, equations = "pi", "4.14"
    parameters = (Parameter("kp", 0.05, 10.0, True), Parameter("ki", 0.01, 10.0, True))
    p0 = {"kp": 0.5, "ki": 0.2}

    def __call__(self, p):
        return Design(two_input(_tustin(p["kp"] + p["ki"] / _S, self.dt)))


class PID(_Parameterisation):
    """PID controller ``K(s) = p₁ + p₂/s + p₃ s/(1 + p₄ s)`` (4.15, derivative with a first-order filter)."""

    name, equations = "pid", "4.15"
    parameters = (Parameter("kp", 0.05, 10.0, True), Parameter("ki", 0.01, 10.0, True),
                  Parameter("kd", 0.001, 10.0, True), Parameter("tf", 0.02, 20.0, True))
    p0 = {"kp": 1.5, "ki": 0.4, "kd": 0.02, "tf": 0.2}

    def __call__(self, p):
        K = p["kp"] + p["ki"] / _S + p["kd"] * _S / (1 + p["tf"] * _S)
        return Design(two_input(_tustin(K, self.dt)))


def _integrator(dt):
    return control.ss(1.0, dt, 1.0, 0.0, dt)            # dt/(z − 1): strictly proper, keeps D = 0


class LQG(_Parameterisation):
    """LQG weights (4.21)–(4.23): ``Q = Cᵀq_c C``, ``R = ρ_c``, ``W = B q_f Bᵀ``, ``V = ρ_f``.

    Zero steady-state error needs integral action, which an LQG regulator of (4.1) does not have:
    the design plant is ``G_a = G·dt/(z − 1)`` (an integrator at the input, the usual LQG servo),
    ``Q``, ``W`` are built from ``G_a``'s matrices, and the LQG compensator ``K`` (``v = K y``)
    drives the integrator.  The set-point enters through the static gain ``N = −K(1)``:
    ``u = dt/(z − 1)·(K y + N r)``, so that at steady state ``K(1)(y − r) = 0``, i.e. ``y = r``.
    Feeding ``r − y`` through ``K`` instead (a 1-DOF loop) differentiates steps of r through the
    compensator's lead and, on the benchmark, doubles the overshoot.
    """

    name, equations = "lqg", "4.21–4.23"
    parameters = (Parameter("qc", 0.01, 1000.0, True), Parameter("rho_c", 0.01, 100.0, True),
                  Parameter("qf", 0.01, 100.0, True), Parameter("rho_f", 1e-6, 1.0, True))
    p0 = {"qc": 10.0, "rho_c": 1.0, "qf": 1.0, "rho_f": 1e-3}

    def synthesis(self, p, method: str):
        from ...synthesis import lqg
        Ga = control.ss(self.G * _integrator(self.dt))
        A, B, C = (np.asarray(M, float) for M in (Ga.A, Ga.B, Ga.C))
        return lqg(Ga, C.T @ C * p["qc"], [[p["rho_c"]]], B @ B.T * p["qf"], [[p["rho_f"]]], method=method,
                   check=False)

    def __call__(self, p):
        integrator = _integrator(self.dt)
        res = self.synthesis(p, "riccati")
        K = control.ss(res.controller)
        N = -float(np.real(np.squeeze(K(1.0))))
        Bk, Dk = np.asarray(K.B, float), np.asarray(K.D, float)
        with_reference = control.StateSpace(K.A, np.hstack([np.zeros((K.nstates, 1)), Bk]), K.C,
                                            np.hstack([[[N]], Dk]), self.dt)
        return Design(control.ss(integrator * with_reference), {"gamma": float(res.gamma)})


#: ε of the near-integrator ``1/(s + ε)`` in the IFAC mixed-sensitivity weight W₁, rad/s.  The loop then
#: tracks a step with a steady-state error of about ``γ w₃ ε/w₂`` (‖W₁S‖∞ ≤ γ at ω = 0): 2.0e-5–2.9e-5 at
#: the nominal plant with the stored designs of levels 1–3 (1.9e-3 with ε = 1e-3).  Both routes solve
#: it (dt = 0.1 s, the pole at z = 1 − 1e-6): the stored designs' LMI optima are within 1.1e-5–3.4e-5 of
#: the Riccati ones.  At the thesis's 0.53e-6 and at 1e-6 the LMI route stood up to 3.4e-4 above the
#: Riccati optimum at level 1 (the weight's mode, undetectable from the measurement, sits 5e-8 inside
#: the circle), so ε is not smaller.
NEAR_INTEGRATOR = 1e-5


class MixedSensitivity(_Parameterisation):
    """Mixed-sensitivity weights (4.24)–(4.27), in the form of the thesis's final weights (4.50)–(4.51).

    ``W₁(s) = (w₁ s + w₂)/((s + w₃)(s + ε))`` on S (``ε =`` :data:`NEAR_INTEGRATOR`: an approximate
    integrator; the thesis's 0.53·10⁻⁶ is, after discretisation, too close to the unit circle for the
    LMI route) and ``W₂(s) = (w₄ s + w₅)/(s + 400)`` on KS; γ of (2.58) is bounded by (4.26).
    """

    name, equations = "mixsyn", "4.24–4.27"
    parameters = (Parameter("w1", 1e-4, 1.0, True), Parameter("w2", 0.01, 10.0, True),
                  Parameter("w3", 0.01, 10.0, True), Parameter("w4", 0.1, 500.0, True),
                  Parameter("w5", 1.0, 2000.0, True))
    p0 = {"w1": 0.01, "w2": 0.2, "w3": 0.5, "w4": 20.0, "w5": 100.0}

    def _weights(self, p):
        W1 = _tustin((p["w1"] * _S + p["w2"]) / ((_S + p["w3"]) * (_S + NEAR_INTEGRATOR)), self.dt)
        return W1, _tustin((p["w4"] * _S + p["w5"]) / (_S + 400.0), self.dt)

    def synthesis(self, p, method: str, **options):
        from ..mixsyn import mixsyn
        return mixsyn(self.G, *self._weights(p), method=method, check=False, **options)

    def __call__(self, p):
        res = self.synthesis(p, "riccati", rtol=1e-3)      # the search needs γ to 1e-3 only
        return Design(two_input(res.controller), {"gamma": float(res.gamma)})


class LSDP(_Parameterisation):
    """1-DOF loop shaping (4.28)–(4.30) with ``W₁(s) = (w₁s + w₂)/(s(w₃s + 1))``, ``W₂ = 1``.

    ``w₃ → 0`` is the PI weight ``w₁ + w₂/s`` of (4.46); the roll-off pole keeps the controller's
    high-frequency gain — and with it the control effort of a step, (4.40) — bounded (measured on
    the benchmark at level 1: with the pure PI weight the search stops at a rise time (4.38) of
    5.1 s, with the roll-off it reaches 3.0 s).  W₁ is strictly proper, so it is discretised with a
    zero-order hold (the bilinear map would put a zero on the unit circle).  The controller is the
    optimal one of (3.81) (closed form); γ_o of (3.55) is bounded by (4.28).
    """

    name, equations = "lsdp", "4.28–4.30"
    parameters = (Parameter("w1", 0.1, 20.0, True), Parameter("w2", 0.01, 10.0, True),
                  Parameter("w3", 0.001, 2.0, True))
    p0 = {"w1": 2.0, "w2": 0.5, "w3": 0.02}

    def _weight(self, p):
        return c2d(control.ss((p["w1"] * _S + p["w2"]) / (_S * (p["w3"] * _S + 1))), self.dt, method="zoh")

    def synthesis(self, p, method: str):
        """γ_o (3.55) of the shaped plant: what the optimal controller of (3.81) is designed for."""
        from ...robust_stabilization import ncf_gamma_opt
        return ncf_gamma_opt(control.ss(self.G * self._weight(p)), method=method)

    def _feedback(self, p):
        from ..loopshaping import ncfsyn
        W1 = self._weight(p)
        res = ncfsyn(self.G, W1, method="riccati", factor=1.0, check=False)
        return -control.ss(res.controller), float(res.gamma_opt)      # u = K y (positive) → K(r − y)

    def __call__(self, p):
        K, gamma_o = self._feedback(p)
        return Design(two_input(K), {"gamma_o": gamma_o})


class LSDPPrefilter(LSDP):
    """LSDP with a prefilter ``K_p(s) = (p₁s² + p₂s + 1)/(p₃s² + p₄s + 1)`` on r (4.31)–(4.32), the form of (4.60).

    ``K_p(0) = 1``: with the integral action of W₁ the loop has unit steady-state gain, so the
    scaling the thesis asks for (unit closed-loop gain at steady state) holds.
    """

    name, equations = "lsdp-prefilter", "4.31–4.32"
    parameters = LSDP.parameters + (Parameter("p1", 0.001, 10.0, True), Parameter("p2", 0.01, 10.0, True),
                                    Parameter("p3", 0.001, 10.0, True), Parameter("p4", 0.01, 10.0, True))
    p0 = {**LSDP.p0, "p1": 0.1, "p2": 0.5, "p3": 0.1, "p4": 0.5}

    def __call__(self, p):
        K, gamma_o = self._feedback(p)
        F = _tustin((p["p1"] * _S**2 + p["p2"] * _S + 1) / (p["p3"] * _S**2 + p["p4"] * _S + 1), self.dt)
        return Design(two_input(K, F), {"gamma_o": gamma_o})


class LSDP2DOF(_Parameterisation):
    """2-DOF loop shaping (4.33)–(4.35): ``W₁(s) = w₁(s + w₂)/(s(w₃s + 1))`` (the form of (4.61)),
    ``ρ``, reference model ``M_o(s) = 1/(T_m s + 1)``; bounds on γ_o (3.55) and γ₁ (the H∞ level).
    W₁ is strictly proper, so it is discretised with a zero-order hold: the bilinear map would put a
    zero at z = −1, on the unit circle, which the loop-shaping weights must not have.
    """

    name, equations = "lsdp-2dof", "4.33–4.35"
    parameters = (Parameter("w1", 0.1, 50.0, True), Parameter("w2", 0.01, 5.0, True),
                  Parameter("w3", 0.01, 10.0, True), Parameter("rho", 1.0, 3.0, False),
                  Parameter("tm", 0.2, 5.0, True))
    p0 = {"w1": 1.0, "w2": 0.3, "w3": 0.1, "rho": 1.0, "tm": 1.0}

    def _weight(self, p):
        return c2d(control.ss(p["w1"] * (_S + p["w2"]) / (_S * (p["w3"] * _S + 1))), self.dt, method="zoh")

    def _solve(self, p, W1, method):
        from ..loopshaping import lsdp_2dof
        return lsdp_2dof(self.G, W1, 1 / (p["tm"] * _S + 1), rho=p["rho"], method=method, check=False)

    def synthesis(self, p, method: str):
        return self._solve(p, self._weight(p), method)

    def __call__(self, p):
        from ...robust_stabilization import ncf_gamma_opt
        W1 = self._weight(p)
        res = self._solve(p, W1, "riccati")
        gamma_o = float(ncf_gamma_opt(control.ss(self.G * W1), method="riccati"))
        return Design(res.controller, {"gamma_o": gamma_o, "gamma_1": float(res.gamma)})


class MuSynthesis(_Parameterisation):
    """μ synthesis by D-K iteration with MOI over its weights — what the thesis could not run (§4.5).

    Robust performance against multiplicative input uncertainty: ``Δ`` (1×1) with weight
    ``W_u(s) = r₀(τs + 1)/(τs/r_∞ + 1)`` on u, performance ``W_p(s) = (s/M + ω_b)/(s + ω_b A)`` on S
    (:func:`lmirobust.performance_weight`); the parameters are ``M``, ``ω_b``, ``r₀`` (the
    low-frequency relative uncertainty, e.g. the K interval), ``τ`` and ``r_∞`` (``rinf``: the
    high-frequency uncertainty is ``r₀r_∞``).  ``r_∞`` is the only weight on the controller's
    high-frequency gain, and with it the initial kick of u at a set-point step, which a
    non-minimum-phase plant turns into undershoot.  Fixed at 2 it left the benchmark's level-2
    design with ∣K(−1)∣ = 2.5 and max ∣y∣ = 1.475 (its undershoot) in the 15 time-varying runs; the
    same parameters with ``r_∞ = 8`` give ∣K(−1)∣ = 0.68 and max ∣y∣ = 1.255 for a rise time 0.12 s
    longer (measured).  Each
    trial runs :func:`lmirobust.musyn` by the Riccati route with constant D-scalings (the SISO
    structure's D is a scalar function; order 0 keeps one trial a few H∞ solves).
    """

    name, equations = "mu", "2.4.5 with (4.3)"
    compared = "mu_peak"
    parameters = (Parameter("M", 1.05, 4.0, True), Parameter("wb", 0.05, 3.0, True),
                  Parameter("r0", 0.01, 0.6, True), Parameter("tau", 0.01, 2.0, True),
                  Parameter("rinf", 1.5, 50.0, True))
    p0 = {"M": 2.0, "wb": 0.5, "r0": 0.1, "tau": 0.2, "rinf": 2.0}

    def synthesis(self, p, method: str):
        """The D-K iteration of the trial by ``method`` (both routes take the same steps; its K-steps differ)."""
        from ...systems import GeneralizedPlant
        from ..musyn import musyn
        from ..weights import performance_weight
        dt = self.dt
        Wp = performance_weight(M=p["M"], wb=p["wb"], A=1e-3, dt=dt)
        Wu = _tustin(p["r0"] * (p["tau"] * _S + 1) / (p["tau"] * _S / p["rinf"] + 1), dt)
        P = _robust_performance_plant(self.G, Wp, Wu)
        omega = np.logspace(-3, 0, 60) * np.pi / dt          # 60 points: one trial is a few seconds, not tens
        return musyn(GeneralizedPlant(P, 1, 1), None, None, [[1, 1], [1, 1]], omega, order=0, method=method,
                     check=False, max_iter=4, progress=False)

    def __call__(self, p):
        res = self.synthesis(p, "riccati")
        return Design(two_input(res.controller), {"mu_peak": float(res.mu_peak)})


def _robust_performance_plant(G, Wp, Wu):
    """Inputs ``[w_Δ; r; u]``, outputs ``[z_Δ; z_p; e]``: ``y = G(u + w_Δ)``, ``e = r − y``,
    ``z_Δ = W_u u``, ``z_p = W_p e`` (G strictly proper)."""
    G, Wp, Wu = control.ss(G), control.ss(Wp), control.ss(Wu)
    Ag, Bg, Cg = (np.asarray(M, float) for M in (G.A, G.B, G.C))
    Ap, Bp, Cp, Dp = (np.asarray(M, float) for M in (Wp.A, Wp.B, Wp.C, Wp.D))
    Au, Bu, Cu, Du = (np.asarray(M, float) for M in (Wu.A, Wu.B, Wu.C, Wu.D))
    ng, npf, nu = len(Ag), len(Ap), len(Au)
    Z = np.zeros
    A = np.block([[Ag, Z((ng, npf)), Z((ng, nu))], [-Bp @ Cg, Ap, Z((npf, nu))], [Z((nu, ng)), Z((nu, npf)), Au]])
    B = np.block([[Bg, Z((ng, 1)), Bg], [Z((npf, 1)), Bp, Z((npf, 1))], [Z((nu, 1)), Z((nu, 1)), Bu]])
    C = np.block([[Z((1, ng)), Z((1, npf)), Cu], [-Dp @ Cg, Cp, Z((1, nu))], [-Cg, Z((1, npf)), Z((1, nu))]])
    D = np.array([[0.0, 0.0, Du[0, 0]], [0.0, Dp[0, 0], 0.0], [0.0, 1.0, 0.0]])
    return control.StateSpace(A, B, C, D, G.dt)


PARAMETERISATIONS = {cls.name: cls for cls in (PI, PID, LQG, MixedSensitivity, LSDP, LSDPPrefilter, LSDP2DOF,
                                                MuSynthesis)}


def design_crosscheck(parameterisation, p) -> dict | None:
    """The synthesis step of the design at ``p`` by the LMI and the Riccati route, compared.

    Returns
    -------
    dict or None
        ``{"lmi_gamma", "riccati_gamma", "rel_gap", "seconds"}`` (``seconds``: the LMI route's time; γ is each
        route's optimum estimate, the H2 cost for LQG, γ_o for the 1-DOF loop shaping, the peak μ for μ
        synthesis); ``None`` when the design has no synthesis step (PI, PID).
    """
    import time

    from ...verify import SYNTHESIS_TOL, compare_routes

    riccati = parameterisation.synthesis(p, "riccati")
    if riccati is None:
        return None
    start = time.perf_counter()
    lmi = parameterisation.synthesis(p, "lmi")
    seconds = time.perf_counter() - start
    check = compare_routes(lmi, riccati, tol=SYNTHESIS_TOL, value=parameterisation.compared)
    return check.record(seconds)

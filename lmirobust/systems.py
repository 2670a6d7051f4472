"""Discrete-time systems: conversion, discretisation, generalized plants, interconnections.

Conventions (see ``DESIGN.md``): a generalized plant has its *last* ``nmeas``
outputs as measurements ``y`` and its *last* ``ncon`` inputs as controls
``u``; a controller closes the lower LFT ``u = K y`` with no sign change.
"""

from __future__ import annotations

import warnings

import control
import numpy as np

from . import _validation as V
from ._realization import minimal
from .exceptions import AssumptionError, DimensionError, InvalidOptionError, LmiRobustWarning, TimebaseError
from .results import LoopMaps

__all__ = ["as_discrete", "tf2ss", "minreal", "c2d", "discretize_weight", "GeneralizedPlant", "lft", "feedback_loop", "spectral_radius"]


def as_discrete(sys, name: str = "sys") -> control.StateSpace:
    """Return ``sys`` as a checked discrete-time ``control.StateSpace``.

    Parameters
    ----------
    sys : StateSpace, TransferFunction or tuple
        A discrete system (``dt > 0`` or ``dt=True``), or ``(A, B, C, D, dt)``.
    name : str
        Name used in error messages.

    Returns
    -------
    StateSpace

    Raises
    ------
    TimebaseError
        Continuous-time or ``dt=None`` input (the message says how to discretise).
    DimensionError
        Shapes that do not fit, non-square ``A``, no inputs or no outputs.
    AssumptionError
        NaN or Inf entries.
    InputTypeError
        Complex entries or an object that is not a system.

    Examples
    --------
    >>> import numpy as np, lmirobust as lr
    >>> G = lr.as_discrete((np.array([[0.5]]), np.array([[1.0]]), np.array([[1.0]]), np.array([[0.0]]), 0.1))
    >>> G.dt
    0.1
    """
    return V.discrete_system(sys, name)


def tf2ss(sys, name: str = "sys") -> control.StateSpace:
    """A minimal state-space realization of a proper transfer function, MIMO included, without slycot.

    python-control's ``control.ss(tf)`` needs slycot for a MIMO transfer function; this builds the
    realization entry by entry and removes what is uncontrollable or unobservable
    (:mod:`lmirobust._realization`).  The library's functions accept transfer functions and call it
    themselves.

    Parameters
    ----------
    sys : TransferFunction, StateSpace or tuple
        Proper system, any time base (a ``StateSpace`` is only made minimal).
    name : str
        Name used in error messages.

    Returns
    -------
    StateSpace
        Same transfer function and time base.

    Examples
    --------
    >>> import control, lmirobust as lr
    >>> G = control.tf([[[1.0], [2.0]], [[2.0], [4.0]]], [[[1, 1], [1, 1]], [[1, 1], [1, 1]]])
    >>> lr.tf2ss(G).nstates      # one pole at s = −1 with a residue [[1, 2], [2, 4]] of rank one
    1
    """
    ss = V.as_statespace(sys, name)
    if isinstance(sys, control.TransferFunction) and (sys.ninputs > 1 or sys.noutputs > 1):
        return ss                 # as_statespace realized it minimally already (lmirobust._realization)
    return minreal(ss)


def minreal(sys, tol: float | None = None) -> control.StateSpace:
    """The controllable and observable part of a system (same transfer function), without slycot.

    As python-control's ``minreal`` for state-space systems (which needs slycot's TB01PD): orthonormal
    bases of the controllable, then of the observable subspace (:mod:`lmirobust._realization`).

    Parameters
    ----------
    sys : StateSpace, TransferFunction or tuple
        The system, any time base.
    tol : float, optional
        A direction is kept when its singular value in a staircase step exceeds ``tol``; default
        ``1e3·n·eps·max(1, ‖A‖, ‖B‖, ‖C‖)``.

    Returns
    -------
    StateSpace
        Minimal realization in orthonormal coordinates of the states kept.

    Examples
    --------
    >>> import numpy as np, lmirobust as lr
    >>> G = lr.minreal((np.diag([0.5, 0.2]), np.array([[1.0], [0.0]]), np.array([[1.0, 1.0]]), np.zeros((1, 1)), 1.0))
    >>> G.nstates                # the second state is not driven by the input
    1
    """
    ss = V.as_statespace(sys)
    A, B, C = minimal(ss.A, ss.B, ss.C, tol)
    return control.StateSpace(A, B, C, ss.D, ss.dt)


def c2d(sys, dt: float, method: str = "zoh", prewarp_frequency: float | None = None) -> control.StateSpace:
    """Discretise a continuous-time system (default: zero-order hold, as MATLAB's ``c2d``).

    ``"zoh"`` (the default, as MATLAB's ``c2d`` and python-control's ``sample_system``)
    is the exact discretisation of a plant driven through a zero-order hold.  The
    bilinear (Tustin) map ``s = (2/T)(z − 1)/(z + 1)`` is the one the thesis uses to
    move weights designed in s to the z-domain (§4.4.3): :func:`discretize_weight`
    and the weight helpers use it.  With ``prewarp_frequency = ω_p`` the bilinear map
    is scaled so that the discrete response at ``ω_p`` equals the continuous one there.

    This wraps ``control.sample_system`` (itself ``scipy.signal.cont2discrete``)
    after checking the input.

    Parameters
    ----------
    sys : StateSpace or TransferFunction
        Continuous-time system (``dt=0``).
    dt : float
        Sample time in seconds, > 0.
    method : {"zoh", "bilinear"}
        ``"zoh"`` (default) for plants, ``"bilinear"`` for weights and filters designed in s.
    prewarp_frequency : float, optional
        rad/s, bilinear only, below the Nyquist frequency ``π/dt``.

    Returns
    -------
    StateSpace
        Discrete-time system with sample time ``dt``.

    Raises
    ------
    TimebaseError
        ``sys`` is already discrete or has ``dt=None``.
    """
    ss = V.as_statespace(sys, "sys")
    if ss.dt is None or ss.dt is True or (ss.dt is not False and ss.dt != 0):
        raise TimebaseError(
            f"c2d needs a continuous-time system (dt=0), got dt={ss.dt!r}; "
            "a discrete system is used as it is, so no c2d is needed"
        )
    dt = V.positive_float(dt, "dt")
    V.choice(method, "method", ("bilinear", "zoh"))
    if prewarp_frequency is not None:
        if method != "bilinear":
            raise InvalidOptionError("prewarp_frequency applies to method='bilinear' only")
        prewarp_frequency = V.positive_float(prewarp_frequency, "prewarp_frequency")
        if prewarp_frequency >= np.pi / dt:
            raise InvalidOptionError(
                f"prewarp_frequency={prewarp_frequency} rad/s is not below the Nyquist frequency π/dt={np.pi / dt:.6g}"
            )
    return control.ss(control.sample_system(ss, dt, method=method, prewarp_frequency=prewarp_frequency))


def discretize_weight(W, dt, method: str = "bilinear", prewarp_frequency: float | None = None,
                      name: str = "W", allow_integrators: bool = False) -> control.StateSpace:
    """Return a weight as a discrete-time system with sample time ``dt``.

    The thesis designs weights in s and maps them with the bilinear transform
    (§4.4.3); this helper accepts either a continuous weight (discretised by
    :func:`c2d`), a discrete one (its sample time must match), or a constant
    (scalar or matrix, made a static gain).  Weights must be stable (thesis
    §4.4.3 guideline 1); an unstable one raises ``AssumptionError``.

    Parameters
    ----------
    W : StateSpace, TransferFunction, float or array
    dt : float or True
        Sample time of the plant the weight goes with.
    method, prewarp_frequency
        As in :func:`c2d`, for a continuous ``W``.
    name : str
        Name used in messages.
    allow_integrators : bool
        Accept poles on the unit circle (integral action in a loop-shaping
        precompensator); poles outside are always refused.

    Returns
    -------
    StateSpace
        The discrete weight (a static gain for a constant ``W``), sample time ``dt``.

    Raises
    ------
    AssumptionError
        An unstable (or, without ``allow_integrators``, marginally stable) or improper weight.
    TimebaseError
        A discrete ``W`` with another sample time.
    """
    if np.isscalar(W) or isinstance(W, (list, np.ndarray)):
        gain = V.real_matrix(W, name)
        return control.StateSpace(np.zeros((0, 0)), np.zeros((0, gain.shape[1])),
                                  np.zeros((gain.shape[0], 0)), gain, dt)
    ss = V.as_statespace(W, name)
    if ss.dt is not None and ss.dt is not True and ss.dt is not False and ss.dt == 0:
        ss = c2d(ss, 1.0 if dt is True else dt, method=method, prewarp_frequency=prewarp_frequency)
    else:
        ss = V.discrete_system(ss, name)
        V.same_timebase((name, ss), ("the plant", control.StateSpace([], [], [], [[0.0]], dt)))
    limit = 1.0 + 1e-9 if allow_integrators else 1.0
    if ss.nstates and spectral_radius(ss.A) >= limit:
        raise AssumptionError(
            f"{name} is not stable (spectral radius {spectral_radius(ss.A):.6g} >= 1): weights must be stable, "
            "otherwise no controller can make the weighted closed loop stable; move the pole slightly inside, "
            "e.g. 1/(s + 1e-6) instead of 1/s"
        )
    return ss


def spectral_radius(A) -> float:
    """Largest eigenvalue modulus of ``A`` (0 for an empty matrix).

    Parameters
    ----------
    A : (n, n) array_like
        Square matrix (a discrete system's ``A``: stable iff the result is < 1).

    Returns
    -------
    float
        ``max |λᵢ(A)|``.
    """
    A = np.asarray(A, dtype=float)
    return float(np.max(np.abs(np.linalg.eigvals(A)))) if A.size else 0.0


def channel_normalizer(D) -> np.ndarray:
    """``S`` with ``D S`` of orthonormal columns (``R⁻¹`` of ``D = QR``); ``I`` unless ``D`` has full column rank
    with condition number below 1e8.

    Unique up to an orthogonal factor: ``D S`` is the same for ``D`` and ``D M`` (``M`` invertible) up to a
    rotation, which is what makes a normalised control or measurement channel independent of its units.
    """
    D = np.asarray(D, dtype=float)
    k = D.shape[1]
    if k == 0 or D.shape[0] < k:
        return np.eye(k)
    _, R = np.linalg.qr(D)
    d = np.abs(np.diag(R))
    if d.min() <= 1e-8 * d.max() or np.linalg.cond(R) > 1e8:
        return np.eye(k)
    return np.linalg.inv(R)


class GeneralizedPlant:
    """A discrete generalized plant split into its performance and control channels.

    ``P`` maps ``[w; u]`` to ``[z; y]``; the last ``nmeas`` outputs are ``y`` and
    the last ``ncon`` inputs are ``u`` (MATLAB / python-control convention)::

        x⁺ = A x + B1 w + B2 u
        z  = C1 x + D11 w + D12 u
        y  = C2 x + D21 w + D22 u

    Parameters
    ----------
    P : StateSpace, TransferFunction or GeneralizedPlant
        Discrete-time plant.
    nmeas, ncon : int, optional
        Number of measurements and of controls; required for a plain system, taken
        from ``P`` when it is a ``GeneralizedPlant`` (given, they re-split it).

    Attributes
    ----------
    A, B1, B2, C1, C2, D11, D12, D21, D22 : ndarray
        The blocks.
    nx, nw, nu, nz, ny : int
        States, disturbances, controls, performance outputs, measurements.
    nmeas, ncon : int
        Aliases of ``ny`` and ``nu`` (MATLAB's names): ``hinf_syn(P)`` and the other
        syntheses take the split from here.
    system : StateSpace
        The whole plant.
    dt : float or True
        Sample time.

    Examples
    --------
    >>> import control, lmirobust as lr
    >>> P = control.ss([[0.5]], [[1.0, 1.0]], [[1.0], [1.0]], [[0.0, 1.0], [1.0, 0.0]], 1.0)
    >>> gp = lr.GeneralizedPlant(P, nmeas=1, ncon=1)
    >>> gp.nmeas, gp.ncon, gp.nz, gp.nw
    (1, 1, 1, 1)
    """

    def __init__(self, P, nmeas: int | None = None, ncon: int | None = None):
        if isinstance(P, GeneralizedPlant):
            nmeas = P.ny if nmeas is None else nmeas
            ncon = P.nu if ncon is None else ncon
            P = P.system
        elif nmeas is None or ncon is None:
            raise DimensionError("nmeas and ncon are needed to split a plain system into [w; u] → [z; y]: pass "
                                 "both (the last nmeas outputs are measurements, the last ncon inputs controls)")
        ss = V.discrete_system(P, "P")
        nmeas, ncon = V.partition_sizes(ss.noutputs, ss.ninputs, nmeas, ncon, "P")
        self.system = ss
        self.dt = ss.dt
        self.nx = ss.nstates
        self.ny, self.nu = nmeas, ncon
        self.nz, self.nw = ss.noutputs - nmeas, ss.ninputs - ncon
        nz, nw = self.nz, self.nw
        A, B, C, D = (np.asarray(M, dtype=float) for M in (ss.A, ss.B, ss.C, ss.D))
        self.A = A
        self.B1, self.B2 = B[:, :nw], B[:, nw:]
        self.C1, self.C2 = C[:nz, :], C[nz:, :]
        self.D11, self.D12 = D[:nz, :nw], D[:nz, nw:]
        self.D21, self.D22 = D[nz:, :nw], D[nz:, nw:]

    @property
    def nmeas(self) -> int:
        """Number of measurements ``y`` (the last outputs); ``= ny``."""
        return self.ny

    @property
    def ncon(self) -> int:
        """Number of controls ``u`` (the last inputs); ``= nu``."""
        return self.nu

    @classmethod
    def from_blocks(cls, A, B1, B2, C1, C2, D11, D12, D21, D22, dt=True) -> "GeneralizedPlant":
        """Assemble a plant from its nine blocks (shapes are checked)."""
        A = V.real_matrix(A, "A", square=True)
        n = A.shape[0]
        B1 = V.real_matrix(B1, "B1", shape=(n, None))
        B2 = V.real_matrix(B2, "B2", shape=(n, None))
        C1 = V.real_matrix(C1, "C1", shape=(None, n))
        C2 = V.real_matrix(C2, "C2", shape=(None, n))
        nw, nu, nz, ny = B1.shape[1], B2.shape[1], C1.shape[0], C2.shape[0]
        D11 = V.real_matrix(D11, "D11", shape=(nz, nw))
        D12 = V.real_matrix(D12, "D12", shape=(nz, nu))
        D21 = V.real_matrix(D21, "D21", shape=(ny, nw))
        D22 = V.real_matrix(D22, "D22", shape=(ny, nu))
        ss = control.StateSpace(A, np.hstack([B1, B2]), np.vstack([C1, C2]),
                                np.block([[D11, D12], [D21, D22]]), dt)
        return cls(ss, ny, nu)

    def gamma_scale(self) -> float:
        """A size of the performance channel: max σ̄[P₁₁ P₁₂S_u] · max σ̄[P₁₁; S_yP₂₁] on ``|z| = r``.

        Used as the unit of an *absolute* floor on γ: problems whose optimal γ is
        0 (e.g. square ``D12`` and ``D21`` with full information) are compared and
        solved down to ``1e-7·gamma_scale`` rather than to a relative tolerance
        that has no meaning at 0. Transfer-function values on the circle of radius
        r = 2·max(1, ρ(A)) (8 points) make it independent of the state coordinates:
        the earlier ‖[C1 D11 D12]‖·‖[B1; D11; D21]‖ grew by 10¹¹ when the state balancing
        of the synthesis preconditioner met a delay chain (measured), and the floor with it.
        ``S_u`` and ``S_y`` (:func:`channel_normalizer`) make ``D12 S_u`` and ``S_y D21`` orthonormal, so
        the size does not depend on the units of the control and the measurement either, as γ does
        not: without them a control scaling of condition 128 raised it from 16 to 1.3·10⁶ and the
        cross-check's absolute floor 1e-6·gamma_scale to 1.3 on a problem with γ ≈ 2 (measured), which
        let any two estimates "agree".

        Returns
        -------
        float
            The size, at least 1e-300.
        """
        n = self.nx
        Su, Sy = channel_normalizer(self.D12), channel_normalizer(self.D21.T).T
        B2, D12, C2, D21 = self.B2 @ Su, self.D12 @ Su, Sy @ self.C2, Sy @ self.D21
        radius = 2.0 * max(1.0, float(np.max(np.abs(np.linalg.eigvals(self.A)))) if n else 1.0)
        left = right = 0.0
        for theta in np.linspace(0.0, np.pi, 8):
            z = radius * np.exp(1j * theta)
            resolvent = np.linalg.solve(z * np.eye(n) - self.A, np.hstack([self.B1, B2])) if n else \
                np.zeros((0, self.nw + self.nu))
            top = self.C1 @ resolvent + np.hstack([self.D11, D12])
            side = np.vstack([self.C1, C2]) @ resolvent[:, :self.nw] + np.vstack([self.D11, D21])
            left, right = max(left, np.linalg.norm(top, 2)), max(right, np.linalg.norm(side, 2))
        return float(max(left * right, 1e-300))

    def __repr__(self) -> str:
        return (f"GeneralizedPlant(nx={self.nx}, nw={self.nw}, nu={self.nu}, nz={self.nz}, "
                f"ny={self.ny}, dt={self.dt})")


def generalized_plant(P, nmeas: int | None, ncon: int | None, caller: str) -> GeneralizedPlant:
    """``P`` split for a synthesis: the split of a ``GeneralizedPlant`` unless ``nmeas``/``ncon`` change it.

    A ``GeneralizedPlant`` with another split than the one given is re-split, with an
    :class:`~lmirobust.exceptions.LmiRobustWarning` naming both, since the caller's numbers
    contradict the plant's own partition.
    """
    if isinstance(P, GeneralizedPlant) and ((nmeas is not None and nmeas != P.ny) or
                                            (ncon is not None and ncon != P.nu)):
        new = GeneralizedPlant(P, nmeas, ncon)
        warnings.warn(f"{caller}: P is a GeneralizedPlant split as nmeas={P.ny}, ncon={P.nu}; it is re-split as "
                      f"nmeas={new.ny}, ncon={new.nu} as asked (omit nmeas/ncon to keep the plant's split)",
                      LmiRobustWarning, stacklevel=3)
        return new
    return GeneralizedPlant(P, nmeas, ncon)


def _controller_for(K, ny: int, nu: int, dt) -> control.StateSpace:
    ss = V.discrete_system(K, "K")
    if ss.ninputs != ny or ss.noutputs != nu:
        raise DimensionError(
            f"K has {ss.noutputs} outputs and {ss.ninputs} inputs, but the plant has {nu} controls and "
            f"{ny} measurements: K must be {nu}x{ny} (it maps measurements to controls)"
        )
    V.same_timebase(("P", control.StateSpace([], [], [], [[0.0]], dt)), ("K", ss))
    return ss


def _check_well_posed(D22, DK) -> None:
    M = np.eye(D22.shape[0]) - D22 @ DK
    if np.linalg.cond(M) > 1e12:
        raise AssumptionError(
            "the interconnection is not well posed: I - D22·DK is singular (an algebraic loop with no "
            "solution); change the controller's feedthrough DK or make the plant strictly proper"
        )


def lft(P, K, nmeas: int | None = None, ncon: int | None = None) -> control.StateSpace:
    """Lower linear fractional transformation ``F_l(P, K)`` (``u = K y``, no sign).

    Parameters
    ----------
    P : GeneralizedPlant or system
        Plant; ``nmeas`` and ``ncon`` are required unless ``P`` is a ``GeneralizedPlant``.
    K : system
        Controller, ``ncon x nmeas``, same sample time.
    nmeas, ncon : int, optional
        Measurements (last outputs of ``P``) and controls (last inputs); required for a plain
        system, and must match a ``GeneralizedPlant``'s own split when given for one.

    Returns
    -------
    StateSpace
        Closed loop ``w → z`` with ``nx + nk`` states (computed by
        ``control.StateSpace.lft`` after the checks here).

    Raises
    ------
    DimensionError, TimebaseError
        K does not fit P.
    AssumptionError
        The loop is not well posed (``I − D22 DK`` singular).
    """
    if not isinstance(P, GeneralizedPlant):
        if nmeas is None or ncon is None:
            raise DimensionError("lft needs nmeas and ncon when P is not a GeneralizedPlant")
        P = GeneralizedPlant(P, nmeas, ncon)
    elif (nmeas is not None and nmeas != P.ny) or (ncon is not None and ncon != P.nu):
        raise DimensionError(f"nmeas/ncon ({nmeas}, {ncon}) contradict the GeneralizedPlant's ({P.ny}, {P.nu})")
    Kss = _controller_for(K, P.ny, P.nu, P.dt)
    _check_well_posed(P.D22, np.asarray(Kss.D, dtype=float))
    closed = P.system.lft(Kss, nu=P.nu, ny=P.ny)
    closed.dt = P.dt if P.dt is not True else Kss.dt
    return closed


def feedback_loop(G, K, sign: int = -1) -> LoopMaps:
    """Close the loop ``u = sign·K y`` around ``G`` and return every closed-loop map.

    ``sign=-1`` is the usual negative feedback, ``S = (I + G K)⁻¹``; ``sign=+1``
    is the thesis's positive-feedback loop ``S = (I − G K)⁻¹`` used by loop
    shaping (``ncfsyn``, ``lsdp_2dof``) and IMC.

    The loop is built once, as the lower LFT of the plant with inputs
    ``[d; d_i; v]`` and outputs ``[y; v; u + d_i; y]`` (``v = K y`` the
    controller output, ``u = sign·v``), and each map is a channel of it, so all
    maps share one minimal-size realization with ``n_G + n_K`` states.

    Parameters
    ----------
    G : system
        Discrete plant, ``p × m``.
    K : system
        Controller, ``m × p``, same sample time.
    sign : {-1, +1}
        ``-1`` (default): ``u = −K y``; ``+1``: ``u = K y``.

    Returns
    -------
    LoopMaps
        ``S``, ``T``, ``KS``, ``GS``, ``Si``, the whole ``system``, the
        closed-loop ``spectral_radius`` and ``stable``.
    """
    if sign not in (-1, 1):
        raise InvalidOptionError(f"sign must be -1 (negative feedback) or +1 (positive feedback), got {sign!r}")
    Gs = V.discrete_system(G, "G")
    Ks = _controller_for(K, Gs.noutputs, Gs.ninputs, Gs.dt)
    p, m, n = Gs.noutputs, Gs.ninputs, Gs.nstates
    A, B, C, D = (np.asarray(M, dtype=float) for M in (Gs.A, Gs.B, Gs.C, Gs.D))
    Ip, Im = np.eye(p), np.eye(m)
    zmp, zmm = np.zeros((m, p)), np.zeros((m, m))
    Bp = np.hstack([np.zeros((n, p)), B, sign * B])
    Cp = np.vstack([C, np.zeros((m, n)), np.zeros((m, n)), C])
    Dp = np.block([[Ip, D, sign * D], [zmp, zmm, Im], [zmp, Im, sign * Im], [Ip, D, sign * D]])
    plant = control.StateSpace(A, Bp, Cp, Dp, Gs.dt)
    closed = lft(plant, Ks, nmeas=p, ncon=m)
    sub = _channels(closed)
    S = sub(slice(0, p), slice(0, p))
    T = control.StateSpace(S.A, S.B, sign * S.C, sign * (S.D - Ip), S.dt)
    rho = spectral_radius(closed.A)
    return LoopMaps(sign=sign, S=S, T=T, KS=sub(slice(p, p + m), slice(0, p)), GS=sub(slice(0, p), slice(p, p + m)),
                    Si=sub(slice(p + m, p + 2 * m), slice(p, p + m)), system=closed, spectral_radius=rho,
                    stable=rho < 1)


def _channels(sys):
    def pick(rows: slice, cols: slice) -> control.StateSpace:
        return control.StateSpace(sys.A, sys.B[:, cols], sys.C[rows, :], sys.D[rows, cols], sys.dt)
    return pick

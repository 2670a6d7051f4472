r"""Uncertain state-space systems: G(δ) = F_u(M, Δ) with M a state-space system with extra channels.

From uncertain matrices A(δ), B(δ), C(δ), D(δ) (:mod:`lmirobust.uncertain.lft`), the system
matrix S(δ) = [[A, B], [C, D]] = S₀ + C_SΔ(I − A_SΔ)⁻¹B_S is one LFT.  With w = Δz,
z = A_S w + B_S[x; u] and [x⁺; y] = S₀[x; u] + C_S w, the system

.. math::
    M:\quad x^+ = A_0x + [C_{S,x}\ \ B_0]\begin{bmatrix} w\\ u\end{bmatrix},\qquad
    \begin{bmatrix} z\\ y\end{bmatrix} = \begin{bmatrix} B_{S,x}\\ C_0\end{bmatrix}x +
    \begin{bmatrix} A_S & B_{S,u}\\ C_{S,y} & D_0\end{bmatrix}\begin{bmatrix} w\\ u\end{bmatrix}

(the same equations with ẋ for a continuous model) gives G(δ) = F_u(M, Δ) exactly.

Discretisation: a continuous uncertain model is discretised by the bilinear map applied to M.
Since Δ is constant, F_u(M(s), Δ) at s = (2/T)(z − 1)/(z + 1) is F_u of M's bilinear image: the
discrete LFT is *exact* for the bilinear discretisation of every member of the family.  A
zero-order hold is not (e^{A(δ)T} is not rational in δ) and is refused.
"""

from __future__ import annotations

import control
import numpy as np

from .. import _validation as V
from ..exceptions import DimensionError, TimebaseError, UnsupportedError
from ..systems import c2d, lft
from .lft import _as_uncertain, block, delta_of, parameters_of, repetitions_of, ureal

__all__ = ["UncertainSystem", "uss"]


class UncertainSystem:
    """G(δ) = F_u(M, Δ): ``M`` a state-space system whose first ``Σr`` inputs/outputs are the Δ channels.

    Parameters
    ----------
    M : control.StateSpace
        Inputs [w_Δ; u], outputs [z_Δ; y].
    channels : sequence of ureal
        The parameter of each Δ channel, contiguous per parameter.
    """

    def __init__(self, M: control.StateSpace, channels):
        self.M = M
        self.channels = tuple(channels)
        n = len(self.channels)
        if M.ninputs < n or M.noutputs < n:
            raise DimensionError(f"M has {M.ninputs} inputs and {M.noutputs} outputs, fewer than the {n} Δ channels")

    @property
    def dt(self):
        return self.M.dt

    @property
    def n_channels(self) -> int:
        return len(self.channels)

    @property
    def parameters(self) -> tuple[ureal, ...]:
        """The parameters in the order of their blocks."""
        return parameters_of(self.channels)

    @property
    def repetitions(self) -> dict:
        """name → repetition rᵢ of δᵢ in Δ."""
        return repetitions_of(self.channels)

    @property
    def blocks(self) -> np.ndarray:
        """The Δ structure in ``mussv`` form: ``[-rᵢ, 0]`` per parameter."""
        return np.array([[-r, 0] for r in self.repetitions.values()], dtype=int)

    @property
    def ninputs(self) -> int:
        return self.M.ninputs - self.n_channels

    @property
    def noutputs(self) -> int:
        return self.M.noutputs - self.n_channels

    def delta(self, values: dict | None = None, normalized: dict | None = None) -> np.ndarray:
        """Δ for parameter values (name → value) or normalized values (name → δ ∈ [−1, 1]).

        Parameters
        ----------
        values : dict, optional
            name → parameter value (nominal for those not given).
        normalized : dict, optional
            name → δ (takes precedence).

        Returns
        -------
        ndarray
            The diagonal Δ of the channels.
        """
        return delta_of(self.channels, values, normalized)

    def sample(self, values: dict | None = None, normalized: dict | None = None) -> control.StateSpace:
        """The system at given parameter values (nominal for those not given).

        Parameters
        ----------
        values, normalized : dict, optional
            As in :meth:`delta`.

        Returns
        -------
        control.StateSpace
            F_u(M, Δ).
        """
        return close_delta(self.M, self.delta(values, normalized))

    @property
    def nominal(self) -> control.StateSpace:
        """The system at every parameter's nominal value."""
        return self.sample()

    def c2d(self, dt: float, method: str = "bilinear") -> "UncertainSystem":
        """The bilinear discretisation, exact for every parameter value (module notes).

        Parameters
        ----------
        dt : float
            Sample time.
        method : {"bilinear"}
            The only map that keeps the LFT exact; ``"zoh"`` raises ``UnsupportedError``.

        Returns
        -------
        UncertainSystem
        """
        if method != "bilinear":
            raise UnsupportedError(f"method={method!r}: only the bilinear map keeps the uncertain model an exact LFT "
                                   "(a zero-order hold makes e^(A(δ)T), not rational in δ); use method='bilinear'")
        if self.M.dt not in (0, None) and self.M.dt is not False:
            raise TimebaseError("this uncertain system is already discrete")
        return UncertainSystem(c2d(self.M, dt, method="bilinear"), self.channels)

    def lft(self, K, nmeas: int, ncon: int) -> "UncertainSystem":
        """Close u = K y on the last ``nmeas`` outputs and ``ncon`` inputs: F_l(G(δ), K), still an LFT in δ.

        Parameters
        ----------
        K : system
            Controller, ``ncon × nmeas``, same sample time.
        nmeas, ncon : int
            Measurements (last outputs) and controls (last inputs) of this system.

        Returns
        -------
        UncertainSystem
            The closed loop; its Δ channels unchanged.
        """
        return UncertainSystem(lft(self.M, K, nmeas, ncon), self.channels)

    def __repr__(self) -> str:
        reps = ", ".join(f"{k}×{v}" for k, v in self.repetitions.items())
        return (f"UncertainSystem({self.noutputs}x{self.ninputs}, {self.M.nstates} states, dt={self.dt}, "
                f"parameters: {reps})")


def close_delta(M: control.StateSpace, Delta: np.ndarray) -> control.StateSpace:
    """F_u(M, Δ) for a constant Δ on M's first channels (as python-control's upper LFT, checked)."""
    n = Delta.shape[0]
    A, B, C, D = (np.asarray(X, dtype=float) for X in (M.A, M.B, M.C, M.D))
    B1, B2, C1, C2 = B[:, :n], B[:, n:], C[:n], C[n:]
    D11, D12, D21, D22 = D[:n, :n], D[:n, n:], D[n:, :n], D[n:, n:]
    E = np.eye(n) - D11 @ Delta
    if np.linalg.cond(E) > 1e12:
        raise DimensionError("I − D_ΔΔ·Δ is singular at these parameter values: the uncertain system is not well "
                             "posed there")
    W = Delta @ np.linalg.solve(E, np.eye(n))
    return control.StateSpace(A + B1 @ W @ C1, B2 + B1 @ W @ D12, C2 + D21 @ W @ C1, D22 + D21 @ W @ D12, M.dt)


def uss(A, B, C, D, dt=0) -> UncertainSystem:
    """An uncertain state-space system from matrices that may depend on :class:`ureal` parameters.

    Parameters
    ----------
    A, B, C, D : array_like, UncertainMatrix or ureal
        The (uncertain) matrices; constants are accepted for any of them.
    dt : float
        Sample time; 0 (default) for a continuous model, to be discretised by
        :meth:`UncertainSystem.c2d` (bilinear, exact for the whole family).

    Returns
    -------
    UncertainSystem
        ``M`` of the module notes with one block per parameter (channels sorted).

    Examples
    --------
    >>> import lmirobust as lr
    >>> a = lr.ureal("a", -1.0, percent=20)
    >>> G = lr.uss(a, 1.0, 1.0, 0.0).c2d(0.1)
    >>> G.repetitions
    {'a': 1}
    """
    S = block([[A, B], [C, D]]).sorted()
    A0 = _as_uncertain(A).nominal
    n = A0.shape[0]
    m = _as_uncertain(B).shape[1]
    S0 = S.D
    A_, B_, C_, D_ = S0[:n, :n], S0[:n, n:], S0[n:, :n], S0[n:, n:]
    Bsx, Bsu = S.B[:, :n], S.B[:, n:n + m]
    Csx, Csy = S.C[:n], S.C[n:]
    Mk = control.StateSpace(A_, np.hstack([Csx, B_]), np.vstack([Bsx, C_]),
                            np.block([[S.A, Bsu], [Csy, D_]]), dt)
    if dt not in (0, None, False):
        V.discrete_system(Mk, "the uncertain system")
    return UncertainSystem(Mk, S.channels)

r"""Real uncertain parameters and matrices that depend on them rationally, as upper LFTs.

An :class:`UncertainMatrix` is

.. math::
    X(δ) = F_u\left(\begin{bmatrix} A & B \\ C & D \end{bmatrix}, Δ\right) = D + CΔ(I − AΔ)^{-1}B,
    \qquad Δ = \mathrm{diag}(δ_1 I_{r_1}, …, δ_k I_{r_k}),

with each δᵢ ∈ [−1, 1] the *normalized* value of a real parameter pᵢ = cᵢ + hᵢδᵢ
(:class:`ureal`: centre cᵢ = nominal, half-width hᵢ).  Sums, products, inverses and block
matrices of LFTs are LFTs (star products; Zhou, Doyle & Glover 1996, §10.2), formed here
channel by channel and then sorted so that each parameter's channels are contiguous.

Construction and minimality: an *affine* dependence X₀ + Σ δᵢXᵢ (:func:`affine`) is built
from the rank-revealing factorisation Xᵢ = UᵢSᵢVᵢᴴ (SVD, rank rᵢ), giving A = 0, B = [Vᵢᴴ],
C = [UᵢSᵢ]: each δᵢ repeated exactly rank Xᵢ times, the least any LFT can have for an
affine dependence.  Rational dependence built with the algebra is exact but not reduced
(the repetitions add up); :attr:`UncertainMatrix.repetitions` reports them.  A structured
(n-D) reduction would lower them and is not written.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..exceptions import DimensionError, InputTypeError, InvalidOptionError

__all__ = ["ureal", "UncertainMatrix", "affine"]


@dataclass(frozen=True)
class ureal:
    """A real uncertain parameter: ``nominal`` ± ``plusminus`` (or ± ``percent`` % of the nominal).

    Parameters
    ----------
    name : str
        Its name (parameters with the same name are the same parameter).
    nominal : float
        Nominal value, the centre of the interval.
    plusminus : float, optional
        Half-width of the interval (absolute), > 0.
    percent : float, optional
        Half-width in percent of ``|nominal|`` (give exactly one of the two).

    Examples
    --------
    >>> k = ureal("K", 1.0, percent=20)
    >>> k.range
    (0.8, 1.2)
    """

    name: str
    nominal: float
    plusminus: float | None = None
    percent: float | None = None

    #: numpy defers to the operators below (``array * p`` is an uncertain matrix, not an object array)
    __array_ufunc__ = None

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name:
            raise InputTypeError("ureal needs a non-empty name")
        if (self.plusminus is None) == (self.percent is None):
            raise InvalidOptionError(f"ureal {self.name!r}: give exactly one of plusminus= and percent=")
        width = self.half_width
        if not np.isfinite(width) or width <= 0 or not np.isfinite(self.nominal):
            raise InvalidOptionError(f"ureal {self.name!r}: the interval must be finite with a positive width "
                                     f"(nominal {self.nominal}, half-width {width})")

    @property
    def half_width(self) -> float:
        """h with p = nominal + h·δ, δ ∈ [−1, 1]."""
        return float(self.plusminus) if self.plusminus is not None else abs(self.nominal) * float(self.percent) / 100

    @property
    def range(self) -> tuple[float, float]:
        """The interval (low, high)."""
        return (self.nominal - self.half_width, self.nominal + self.half_width)

    def normalized(self, value: float) -> float:
        """δ of a parameter value: (value − nominal)/half_width.

        Parameters
        ----------
        value : float
            A value of the parameter.

        Returns
        -------
        float
            Its normalized δ (in [−1, 1] inside the interval).
        """
        return (float(value) - self.nominal) / self.half_width

    def as_matrix(self) -> "UncertainMatrix":
        """The 1×1 uncertain matrix p(δ) = nominal + h·δ.

        Returns
        -------
        UncertainMatrix
            One channel, A = 0, B = 1, C = h, D = nominal.
        """
        return UncertainMatrix(np.zeros((1, 1)), np.ones((1, 1)), np.array([[self.half_width]]),
                               np.array([[self.nominal]]), (self,))

    # arithmetic on parameters goes through their matrices
    def __add__(self, other):
        return self.as_matrix() + other

    __radd__ = __add__

    def __sub__(self, other):
        return self.as_matrix() - other

    def __rsub__(self, other):
        return _as_uncertain(other) - self.as_matrix()

    def __mul__(self, other):
        return self.as_matrix() * other

    __rmul__ = __mul__

    def __truediv__(self, other):
        return self.as_matrix() * _as_uncertain(other).inv()

    def __rtruediv__(self, other):
        return _as_uncertain(other) * self.as_matrix().inv()

    def __neg__(self):
        return -self.as_matrix()


def parameters_of(channels) -> tuple[ureal, ...]:
    """The distinct parameters of a channel list, in order of first appearance."""
    seen = {}
    for p in channels:
        seen.setdefault(p.name, p)
    return tuple(seen.values())


def repetitions_of(channels) -> dict:
    """name → how many channels belong to the parameter."""
    out = {}
    for p in channels:
        out[p.name] = out.get(p.name, 0) + 1
    return out


def delta_of(channels, values: dict | None = None, normalized: dict | None = None) -> np.ndarray:
    """Δ = diag(δ per channel) from parameter values (name → value) or normalized ones (name → δ); 0 if absent."""
    values, normalized = values or {}, normalized or {}
    return np.diag([float(normalized[p.name]) if p.name in normalized else
                    p.normalized(values[p.name]) if p.name in values else 0.0 for p in channels])


class UncertainMatrix:
    """X(δ) = D + CΔ(I − AΔ)⁻¹B with Δ = diag(δᵢ I_{rᵢ}) (module notes).

    Parameters
    ----------
    A, B, C, D : array_like
        The LFT data: A is (Σr × Σr), B (Σr × q), C (p × Σr), D (p × q).
    channels : sequence of ureal
        The parameter of each of the Σr channels, in order.
    """

    __array_ufunc__ = None      # ``ndarray @ X``, ``ndarray * X`` use X's reflected operators

    def __init__(self, A, B, C, D, channels):
        self.A, self.B, self.C, self.D = (np.atleast_2d(np.asarray(X, dtype=complex if np.iscomplexobj(X) else float))
                                          for X in (A, B, C, D))
        self.channels = tuple(channels)
        n = len(self.channels)
        if self.A.shape != (n, n) or self.B.shape[0] != n or self.C.shape[1] != n \
                or self.C.shape[0] != self.D.shape[0] or self.B.shape[1] != self.D.shape[1]:
            raise DimensionError(f"LFT data do not fit: A {self.A.shape}, B {self.B.shape}, C {self.C.shape}, "
                                 f"D {self.D.shape} for {n} channels")
        _check_names(self.channels)

    # -- structure ------------------------------------------------------------------------------
    @property
    def shape(self) -> tuple[int, int]:
        return self.D.shape

    @property
    def parameters(self) -> tuple[ureal, ...]:
        """The parameters, in order of first appearance."""
        return parameters_of(self.channels)

    @property
    def repetitions(self) -> dict:
        """name → how many times the parameter's δ is repeated in Δ."""
        return repetitions_of(self.channels)

    def sorted(self) -> "UncertainMatrix":
        """The same LFT with each parameter's channels contiguous (order of first appearance).

        Returns
        -------
        UncertainMatrix
            A permutation of the channels: the same X(δ).
        """
        order = []
        for p in self.parameters:
            order += [i for i, c in enumerate(self.channels) if c.name == p.name]
        order = np.array(order, dtype=int)
        return UncertainMatrix(self.A[np.ix_(order, order)], self.B[order], self.C[:, order], self.D,
                               [self.channels[i] for i in order])

    def delta(self, values: dict | None = None, normalized: dict | None = None) -> np.ndarray:
        """Δ for parameter values (``values``: name → value; ``normalized``: name → δ; missing → nominal).

        Parameters
        ----------
        values : dict, optional
            name → parameter value.
        normalized : dict, optional
            name → δ (takes precedence over ``values``).

        Returns
        -------
        ndarray
            The diagonal Δ, one entry per channel.
        """
        return delta_of(self.channels, values, normalized)

    def evaluate(self, values: dict | None = None, normalized: dict | None = None) -> np.ndarray:
        """X at the given parameter values (nominal for those not given).

        Parameters
        ----------
        values, normalized : dict, optional
            As in :meth:`delta`.

        Returns
        -------
        ndarray
            D + CΔ(I − AΔ)⁻¹B.
        """
        Delta = self.delta(values, normalized)
        n = len(self.channels)
        if n == 0:
            return self.D.copy()
        inner = np.linalg.solve(np.eye(n) - self.A @ Delta, self.B)
        return self.D + self.C @ Delta @ inner

    @property
    def nominal(self) -> np.ndarray:
        """X at every parameter's nominal value (δ = 0): D."""
        return self.D.copy()

    # -- algebra -------------------------------------------------------------------------------
    def __add__(self, other):
        other = _as_uncertain(other, self.shape)
        if other.shape != self.shape:
            raise DimensionError(f"cannot add uncertain matrices of shapes {self.shape} and {other.shape}")
        return UncertainMatrix(_blockdiag(self.A, other.A), np.vstack([self.B, other.B]),
                               np.hstack([self.C, other.C]), self.D + other.D, self.channels + other.channels)

    __radd__ = __add__

    def __neg__(self):
        return UncertainMatrix(self.A, self.B, -self.C, -self.D, self.channels)

    def __sub__(self, other):
        return self + (-_as_uncertain(other, self.shape))

    def __rsub__(self, other):
        return _as_uncertain(other, self.shape) - self

    def __matmul__(self, other):
        other = _as_uncertain(other)
        if self.shape[1] != other.shape[0]:
            raise DimensionError(f"cannot multiply uncertain matrices of shapes {self.shape} and {other.shape}")
        # X1 X2: channels of X1 then X2; u → X2 → X1
        A = np.block([[self.A, self.B @ other.C], [np.zeros((other.A.shape[0], self.A.shape[1])), other.A]])
        B = np.vstack([self.B @ other.D, other.B])
        C = np.hstack([self.C, self.D @ other.C])
        return UncertainMatrix(A, B, C, self.D @ other.D, self.channels + other.channels)

    def __rmatmul__(self, other):
        return _as_uncertain(other) @ self

    def __mul__(self, other):
        other_u = _as_uncertain(other)
        if other_u.shape == (1, 1) and self.shape != (1, 1):
            return _scaled(self, other_u) if not self.channels else self @ _scalar_identity(other_u, self.shape[1])
        if self.shape == (1, 1) and other_u.shape != (1, 1):
            return _scaled(other_u, self) if not other_u.channels else _scalar_identity(self, other_u.shape[0]) @ other_u
        return self @ other_u

    def __rmul__(self, other):
        return _as_uncertain(other) * self

    def __truediv__(self, other):
        return self * _as_uncertain(other).inv()

    def __rtruediv__(self, other):
        return _as_uncertain(other) * self.inv()

    def inv(self) -> "UncertainMatrix":
        """X(δ)⁻¹ as an LFT (needs D, the nominal value, invertible): same channels, the repetitions unchanged.

        Returns
        -------
        UncertainMatrix
            F_u([[A − BD⁻¹C, −BD⁻¹], [D⁻¹C, D⁻¹]], Δ).
        """
        if self.shape[0] != self.shape[1]:
            raise DimensionError(f"only a square uncertain matrix has an inverse, got {self.shape}")
        try:
            Di = np.linalg.inv(self.D)
        except np.linalg.LinAlgError as exc:
            raise DimensionError("the nominal value of the matrix is singular: its inverse is not an LFT about "
                                 "the nominal (choose a nominal where it is invertible)") from exc
        return UncertainMatrix(self.A - self.B @ Di @ self.C, -self.B @ Di, Di @ self.C, Di, self.channels)

    @property
    def T(self) -> "UncertainMatrix":
        """The transpose (Δ is diagonal, so Xᵀ = F_u(Mᵀ, Δ))."""
        return UncertainMatrix(self.A.T, self.C.T, self.B.T, self.D.T, self.channels)

    def __repr__(self) -> str:
        reps = ", ".join(f"{k}×{v}" for k, v in self.repetitions.items()) or "none"
        return f"UncertainMatrix({self.shape[0]}x{self.shape[1]}, parameters: {reps})"


def block(rows) -> UncertainMatrix:
    """An uncertain block matrix from a nested list of uncertain matrices, parameters and constants."""
    converted = [[_as_uncertain(x) for x in row] for row in rows]
    heights = [max(x.shape[0] for x in row) for row in converted]
    widths = [max(converted[i][j].shape[1] for i in range(len(converted))) for j in range(len(converted[0]))]
    placed = None
    for i, row in enumerate(converted):
        for j, x in enumerate(row):
            if x.shape != (heights[i], widths[j]):
                if x.shape == (1, 1) and not x.channels and float(np.abs(x.D).max()) == 0:
                    x = _as_uncertain(np.zeros((heights[i], widths[j])))
                else:
                    raise DimensionError(f"block ({i}, {j}) is {x.shape}, but its row needs height {heights[i]} "
                                         f"and its column width {widths[j]}")
            left = np.zeros((sum(heights), heights[i]))
            left[sum(heights[:i]):sum(heights[:i + 1]), :] = np.eye(heights[i])
            right = np.zeros((widths[j], sum(widths)))
            right[:, sum(widths[:j]):sum(widths[:j + 1])] = np.eye(widths[j])
            term = _as_uncertain(left) @ x @ _as_uncertain(right)
            placed = term if placed is None else placed + term
    return placed


def affine(X0, terms: dict) -> UncertainMatrix:
    """X₀ + Σ δᵢXᵢ with each δᵢ repeated rank(Xᵢ) times (the minimal LFT; module notes).

    Parameters
    ----------
    X0 : array_like
        The nominal matrix.
    terms : dict of ureal → array_like
        The change of the matrix per unit of the *parameter* (∂X/∂p), so that
        X(p) = X₀ + Σ (pᵢ − nominalᵢ)·Xᵢ.

    Returns
    -------
    UncertainMatrix
    """
    X0 = np.atleast_2d(np.asarray(X0, dtype=float))
    A_parts, B_rows, C_cols, channels = [], [], [], []
    for parameter, Xi in terms.items():
        Xi = np.atleast_2d(np.asarray(Xi, dtype=float)) * parameter.half_width
        if Xi.shape != X0.shape:
            raise DimensionError(f"the term of {parameter.name!r} is {Xi.shape}, X0 is {X0.shape}")
        U, s, Vh = np.linalg.svd(Xi)
        rank = int(np.sum(s > 1e-13 * max(s[0] if s.size else 0.0, 1e-300)))
        C_cols.append(U[:, :rank] * s[:rank])
        B_rows.append(Vh[:rank])
        channels += [parameter] * rank
    n = len(channels)
    if n == 0:
        return _as_uncertain(X0)
    return UncertainMatrix(np.zeros((n, n)), np.vstack(B_rows), np.hstack(C_cols), X0, channels)


def _scaled(constant: UncertainMatrix, x: UncertainMatrix) -> UncertainMatrix:
    """x·K for a constant matrix K and a scalar LFT x, through K = U S Vᴴ: x repeated rank K times, not max(p, q)."""
    K = constant.D
    U, s, Vh = np.linalg.svd(K)
    rank = int(np.sum(s > 1e-13 * max(s[0] if s.size else 0.0, 1e-300)))
    if rank == 0:
        return _as_uncertain(np.zeros(K.shape))
    return _as_uncertain(U[:, :rank] * s[:rank]) @ _scalar_identity(x, rank) @ _as_uncertain(Vh[:rank])


def _scalar_identity(x: UncertainMatrix, n: int) -> UncertainMatrix:
    """The scalar LFT x times I_n: every channel repeated n times (kron with the identity)."""
    return UncertainMatrix(np.kron(x.A, np.eye(n)), np.kron(x.B, np.eye(n)), np.kron(x.C, np.eye(n)),
                           np.kron(x.D, np.eye(n)), [c for c in x.channels for _ in range(n)])


def _as_uncertain(x, shape=None) -> UncertainMatrix:
    if isinstance(x, UncertainMatrix):
        return x
    if isinstance(x, ureal):
        return x.as_matrix()
    if isinstance(x, (list, tuple)) and _has_uncertain(x):
        rows = [list(r) if isinstance(r, (list, tuple)) else [r] for r in x]
        return block(rows)
    value = np.asarray(x)
    if value.dtype == object:
        raise InputTypeError(f"cannot use {type(x).__name__} in an uncertain matrix")
    value = np.atleast_2d(value.astype(float))
    if value.shape == (1, 1) and shape is not None and shape != (1, 1):
        value = value[0, 0] * np.ones(shape)
    return UncertainMatrix(np.zeros((0, 0)), np.zeros((0, value.shape[1])), np.zeros((value.shape[0], 0)), value, ())


def _has_uncertain(x) -> bool:
    if isinstance(x, (UncertainMatrix, ureal)):
        return True
    return isinstance(x, (list, tuple)) and any(_has_uncertain(e) for e in x)


def _blockdiag(A1, A2):
    out = np.zeros((A1.shape[0] + A2.shape[0], A1.shape[1] + A2.shape[1]), dtype=np.result_type(A1, A2))
    out[:A1.shape[0], :A1.shape[1]] = A1
    out[A1.shape[0]:, A1.shape[1]:] = A2
    return out


def _check_names(channels):
    seen = {}
    for p in channels:
        if not isinstance(p, ureal):
            raise InputTypeError(f"an LFT channel must belong to a ureal, got {type(p).__name__}")
        if p.name in seen and seen[p.name] != p:
            raise InvalidOptionError(f"two different parameters are named {p.name!r}: {seen[p.name]} and {p}")
        seen[p.name] = p

"""The one place where inputs are checked.

Every public function calls into this module before doing any numerics, so
that bad input always produces the same typed error with a message that names
the cause and the fix.
"""

from __future__ import annotations

import numbers

import control
import numpy as np

from ._realization import minimal, side_by_side
from .exceptions import AssumptionError, DimensionError, InputTypeError, InvalidOptionError, TimebaseError

__all__ = [
    "real_matrix",
    "complex_matrix",
    "as_statespace",
    "discrete_system",
    "same_timebase",
    "sample_time",
    "partition_sizes",
    "positive_float",
    "tolerance",
    "count",
    "seed",
    "choice",
]

_C2D_HINT = (
    "discretise it first: lmirobust.c2d(sys, dt) for a plant driven through a zero-order hold (the "
    "default, as MATLAB), or method='bilinear' for a weight or filter designed in s"
)


def real_matrix(value, name: str, *, shape: tuple | None = None, square: bool = False) -> np.ndarray:
    """Return ``value`` as a finite real 2-D float array, or raise.

    Raises
    ------
    InputTypeError
        Complex or non-numeric entries.
    DimensionError
        Not 2-D (after promoting scalars and vectors), not square when required,
        or a shape other than ``shape`` (``None`` entries in ``shape`` are free).
    AssumptionError
        NaN or Inf entries.
    """
    array = np.asarray(value)
    if array.dtype == object or not (np.issubdtype(array.dtype, np.number) or array.dtype == bool):
        raise InputTypeError(f"{name} must be a numeric array, got {type(value).__name__}")
    if np.iscomplexobj(array):
        if np.any(np.imag(array) != 0):
            raise InputTypeError(
                f"{name} has complex entries: lmirobust works with real systems; "
                "give the real realisation (e.g. pair complex-conjugate modes into 2x2 real blocks)"
            )
        array = np.real(array)
    array = np.atleast_2d(np.asarray(array, dtype=float))
    if array.ndim != 2:
        raise DimensionError(f"{name} must be a 2-D matrix, got an array of shape {array.shape}")
    if not np.all(np.isfinite(array)):
        raise AssumptionError(f"{name} has NaN or Inf entries: every matrix entry must be finite")
    if square and array.shape[0] != array.shape[1]:
        raise DimensionError(f"{name} must be square, got shape {array.shape}")
    if shape is not None:
        for axis, want in enumerate(shape):
            if want is not None and array.shape[axis] != want:
                raise DimensionError(
                    f"{name} has shape {array.shape}, but {'rows' if axis == 0 else 'columns'} "
                    f"must be {want} to fit the other matrices"
                )
    return array


def complex_matrix(value, name: str) -> np.ndarray:
    """Return ``value`` as a finite complex 2-D array (scalars and vectors promoted), or raise.

    Raises
    ------
    InputTypeError
        Non-numeric entries.
    DimensionError
        More than two dimensions or an empty matrix.
    AssumptionError
        NaN or Inf entries.
    """
    array = np.asarray(value)
    if array.dtype == object or not (np.issubdtype(array.dtype, np.number) or array.dtype == bool):
        raise InputTypeError(f"{name} must be a numeric array, got {type(value).__name__}")
    array = np.atleast_2d(np.asarray(array, dtype=complex))
    if array.ndim != 2:
        raise DimensionError(f"{name} must be a 2-D matrix, got an array of shape {array.shape}")
    if array.size == 0:
        raise DimensionError(f"{name} is empty (shape {array.shape}): give at least a 1x1 matrix")
    if not np.all(np.isfinite(array)):
        raise AssumptionError(f"{name} has NaN or Inf entries: every matrix entry must be finite")
    return array


#: Largest matrix entry accepted: Gramians, Riccati solutions and the H∞ pencil form products of two entries.
MAX_ENTRY = 1e150


def _from_matrices(parts, name: str) -> control.StateSpace:
    """Build a StateSpace from an ``(A, B, C, D[, dt])`` tuple, checking the shapes."""
    if len(parts) not in (4, 5):
        raise InputTypeError(f"{name} as a tuple must be (A, B, C, D) or (A, B, C, D, dt), got {len(parts)} items")
    A = np.asarray(parts[0])
    A = real_matrix(A, f"{name}.A", square=True) if A.size else np.zeros((0, 0))
    n = A.shape[0]
    D = real_matrix(parts[3], f"{name}.D")
    p, m = D.shape
    B = real_matrix(parts[1], f"{name}.B", shape=(n, m)) if n else np.zeros((0, m))
    C = real_matrix(parts[2], f"{name}.C", shape=(p, n)) if n else np.zeros((p, 0))
    dt = parts[4] if len(parts) == 5 else None
    if p == 0 or m == 0:
        raise DimensionError(f"{name} is empty ({p} outputs, {m} inputs): a system needs at least one input and "
                             "one output")
    if dt is not None and not isinstance(dt, bool):
        if not isinstance(dt, numbers.Real) or not (np.isfinite(dt) and dt >= 0):
            raise TimebaseError(f"{name} has an invalid sample time dt={dt!r}; use dt > 0 or dt=True")
    return control.StateSpace(A, B, C, D, dt)


def _check_proper(tf, name: str) -> None:
    """A transfer function with a numerator of higher degree than its denominator has no realization."""
    for i in range(tf.noutputs):
        for j in range(tf.ninputs):
            num, den = np.trim_zeros(np.atleast_1d(tf.num[i][j]), "f"), np.trim_zeros(np.atleast_1d(tf.den[i][j]), "f")
            if num.size > den.size:
                raise AssumptionError(
                    f"{name} is improper (entry ({i}, {j}) has numerator degree {num.size - 1} > denominator degree "
                    f"{den.size - 1}): it has no state-space realization. Make it proper with poles beyond the "
                    "bandwidth of interest, e.g. (s + 1) → (s + 1)/(0.01·s + 1) for a weight that rises at high "
                    "frequency (a discrete one: divide by a power of z)")


def _mimo_realization(tf: control.TransferFunction) -> control.StateSpace:
    """A minimal realization of a MIMO transfer function without slycot (:mod:`lmirobust._realization`)."""
    side = side_by_side(tf)
    A, B, C = minimal(side.A, side.B, side.C)
    return control.StateSpace(A, B, C, side.D, tf.dt)


def as_statespace(sys, name: str = "sys") -> control.StateSpace:
    """Return ``sys`` as a checked ``control.StateSpace`` (any timebase).

    Accepts a ``StateSpace``, a ``TransferFunction`` or an ``(A, B, C, D[, dt])``
    tuple.  Checks that the entries are real and finite and that the system has
    at least one input and one output.  A MIMO transfer function is realized
    minimally without slycot (:mod:`lmirobust._realization`).
    """
    if isinstance(sys, tuple):
        ss = _from_matrices(sys, name)
    elif isinstance(sys, control.TransferFunction):
        _check_proper(sys, name)
        ss = control.ss(sys) if sys.ninputs == sys.noutputs == 1 else _mimo_realization(sys)
    elif isinstance(sys, control.StateSpace):
        ss = sys
    else:
        raise InputTypeError(
            f"{name} must be a control.StateSpace, a control.TransferFunction or an (A, B, C, D, dt) "
            f"tuple, got {type(sys).__name__}"
        )
    for label, mat in (("A", ss.A), ("B", ss.B), ("C", ss.C), ("D", ss.D)):
        if np.size(mat):
            real_matrix(mat, f"{name}.{label}")
            if np.max(np.abs(mat)) > MAX_ENTRY:
                raise AssumptionError(f"{name}.{label} has entries up to {np.max(np.abs(mat)):.3g}, beyond "
                                      f"{MAX_ENTRY:.0e}: their squares overflow in double precision; rescale the "
                                      "inputs, outputs or states (e.g. B → B/k, C → C·k)")
    if ss.ninputs == 0 or ss.noutputs == 0:
        raise DimensionError(
            f"{name} is empty ({ss.noutputs} outputs, {ss.ninputs} inputs): "
            "a system needs at least one input and one output"
        )
    return ss


def discrete_system(sys, name: str = "sys") -> control.StateSpace:
    """Return ``sys`` as a checked *discrete-time* ``StateSpace``.

    Raises
    ------
    TimebaseError
        ``sys`` is continuous-time or has ``dt=None``; the message says how to
        discretise it.
    """
    ss = as_statespace(sys, name)
    if ss.dt is None:
        raise TimebaseError(
            f"{name} has dt=None (unspecified timebase); lmirobust needs a discrete-time system: "
            f"give dt=<sample time> or dt=True when building it, or {_C2D_HINT}"
        )
    if ss.dt is False or (not isinstance(ss.dt, bool) and ss.dt == 0):
        raise TimebaseError(f"{name} is continuous-time (dt=0); lmirobust needs a discrete-time system: {_C2D_HINT}")
    if not isinstance(ss.dt, bool) and not (np.isfinite(ss.dt) and ss.dt > 0):
        raise TimebaseError(f"{name} has an invalid sample time dt={ss.dt!r}; use dt > 0 or dt=True")
    return ss


def sample_time(sys) -> float:
    """The sample time in seconds (1.0 for ``dt=True``)."""
    return 1.0 if sys.dt is True else float(sys.dt)


def same_timebase(*named_systems) -> object:
    """Check that ``(name, sys)`` pairs share one sample time and return it.

    ``dt=True`` (unspecified sample time) is compatible with any ``dt > 0``;
    the specific sample time wins.
    """
    chosen = True
    chosen_name = None
    for name, sys in named_systems:
        if sys.dt is True:
            continue
        if chosen is True:
            chosen, chosen_name = sys.dt, name
        elif not np.isclose(sys.dt, chosen, rtol=1e-12, atol=0):
            raise TimebaseError(
                f"{name} has dt={sys.dt} but {chosen_name} has dt={chosen}: resample one of them "
                "(control.sample_system on its continuous original) so both share one sample time"
            )
    return chosen


def partition_sizes(noutputs: int, ninputs: int, nmeas, ncon, name: str = "P") -> tuple[int, int]:
    """Check ``nmeas``/``ncon`` against a plant with the given numbers of outputs and inputs."""
    for label, value, total, what in (("nmeas", nmeas, noutputs, "outputs"), ("ncon", ncon, ninputs, "inputs")):
        if isinstance(value, bool) or not isinstance(value, numbers.Integral):
            raise InputTypeError(f"{label} must be an integer, got {value!r}")
        if not 1 <= value < total:
            raise DimensionError(
                f"{label}={value} is out of range for {name}, which has {total} {what}: it must be between 1 "
                f"and {total - 1}, so that at least one {what[:-1]} is left for the "
                f"{'performance channel z' if what == 'outputs' else 'disturbance channel w'}"
            )
    return int(nmeas), int(ncon)


def positive_float(value, name: str, *, allow_zero: bool = False) -> float:
    """Return ``value`` as a finite positive float, or raise ``ValueError``-based errors."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise InputTypeError(f"{name} must be a real number, got {value!r}")
    value = float(value)
    if not np.isfinite(value) or value < 0 or (value == 0 and not allow_zero):
        kind = "non-negative" if allow_zero else "positive"
        raise InvalidOptionError(f"{name} must be a finite {kind} number, got {value}")
    return value


def tolerance(value, name: str, *, upper: float = 1e-2) -> float:
    """A relative tolerance: a real number with ``0 < value < upper``, or raise ``InvalidOptionError``."""
    value = positive_float(value, name)
    if not value < upper:
        raise InvalidOptionError(f"{name}={value} is not a relative tolerance: give a number between 0 and {upper} "
                                 "(e.g. 1e-9)")
    return value


def count(value, name: str, *, minimum: int = 1) -> int:
    """An integer ``≥ minimum`` (iteration bounds, numbers of restarts), or raise."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise InputTypeError(f"{name} must be an integer, got {value!r}")
    if value < minimum:
        raise InvalidOptionError(f"{name}={value} must be at least {minimum}")
    return int(value)


def seed(value, name: str = "seed"):
    """A random seed: ``None``, a non-negative integer or a ``numpy.random.Generator``, or raise."""
    if value is None or isinstance(value, np.random.Generator):
        return value
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < 0:
        raise InputTypeError(f"{name} must be None, a non-negative integer or a numpy.random.Generator, "
                             f"got {value!r}")
    return int(value)


def choice(value, name: str, choices) -> str:
    """Check that ``value`` is one of ``choices``."""
    if value not in choices:
        raise InvalidOptionError(f"{name}={value!r} is not one of {', '.join(repr(c) for c in choices)}")
    return value

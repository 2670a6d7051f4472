"""Error and warning hierarchy of lmirobust.

Every error subclasses :class:`LmiRobustError` *and* the builtin exception a
user would naturally catch (``ValueError`` for bad input, ``RuntimeError``
for a computation that could not deliver), so ``except ValueError`` keeps
working in scripts that do not know this library.
"""

from __future__ import annotations

__all__ = [
    "LmiRobustError",
    "DimensionError",
    "TimebaseError",
    "AssumptionError",
    "InputTypeError",
    "InvalidOptionError",
    "InfeasibleError",
    "SolverError",
    "VerificationError",
    "IterationLimitError",
    "UnsupportedError",
    "LmiRobustWarning",
    "InaccurateSolutionWarning",
    "VerificationWarning",
]


class LmiRobustError(Exception):
    """Base class of every error raised by lmirobust."""


class DimensionError(LmiRobustError, ValueError):
    """Shapes do not fit (non-square A, B with the wrong rows, nmeas out of range, ...)."""


class TimebaseError(LmiRobustError, ValueError):
    """A continuous-time or ``dt=None`` system where a discrete one is needed,
    or systems with different sample times combined."""


class AssumptionError(LmiRobustError, ValueError):
    """A standing assumption of the problem is violated (stabilisability,
    finiteness, well-posedness, ...).  The message names the assumption and what
    it means for the design."""


class InputTypeError(LmiRobustError, TypeError):
    """An argument of the wrong kind (not a system, complex entries, ...)."""


class InvalidOptionError(LmiRobustError, ValueError):
    """An option outside its allowed set (``method="foo"``, a negative tolerance, ...)."""


class InfeasibleError(LmiRobustError, RuntimeError):
    """The problem has no solution at the requested level.

    Attributes
    ----------
    gamma : float or None
        The performance level that was tried.
    status : str or None
        The solver status (or the failed existence condition).
    certificate : InfeasibilityCertificate or None
        For an LMI problem of :mod:`lmirobust.lmi`: the solver's dual point checked on the original data.
    """

    def __init__(self, message: str, *, gamma: float | None = None, status: str | None = None, certificate=None):
        super().__init__(message)
        self.gamma = gamma
        self.status = status
        self.certificate = certificate


class SolverError(LmiRobustError, RuntimeError):
    """The numerical solver failed (crash, unbounded, numerical breakdown)."""


class VerificationError(LmiRobustError, RuntimeError):
    """An independent check of a result failed: the result must not be used.

    Attributes
    ----------
    report : VerificationReport or None
        The report that failed.
    """

    def __init__(self, message: str, *, report=None):
        super().__init__(message)
        self.report = report


class IterationLimitError(LmiRobustError, RuntimeError):
    """An iteration reached its bound before meeting its tolerance."""


class UnsupportedError(LmiRobustError, NotImplementedError):
    """A well-formed request that this version does not handle yet (the message says what to do)."""


class LmiRobustWarning(UserWarning):
    """Base class of every warning issued by lmirobust."""


class InaccurateSolutionWarning(LmiRobustWarning):
    """The solver returned a solution it flags as inaccurate."""


class VerificationWarning(LmiRobustWarning):
    """An independent check failed and ``strict=False`` was asked for."""

"""Stable, minimum-phase rational fits of D-scaling magnitudes d(ω) for the D-K iteration.

Method, and why
---------------
The D-K iteration needs d(z) that is stable *and* minimum phase (d and 1/d both
scale the plant), real, and accurate in the *relative* sense over decades of
frequency. Linear fits of the power spectrum (Sanathanan–Koerner on cosine
polynomials) were tried first and rejected: on log-spaced grids reaching
10⁻⁴·π the cosine basis is numerically degenerate and the fits were off by
factors of 10 (measured). Instead this module fits log|d| directly by nonlinear
least squares (``scipy.optimize.least_squares``), with a parameterisation in
which every parameter vector *is* stable and minimum phase:

    d(z) = g · β(z)/α(z),   α, β monic of degree n,

where α and β are built by the Levinson step-up recursion from reflection
coefficients kᵢ = tanh(uᵢ) ∈ (−1, 1): a polynomial has all roots strictly inside
the unit circle exactly when its reflection coefficients are all inside (−1, 1)
(Schur–Cohn), so the search is unconstrained in u and never leaves the stable,
minimum-phase set. The residual is log|d(e^{jθ})| − log d_data(θ) at the data
frequencies. Starts: all roots at the origin, and the order-(n−1) fit extended,
so the fit error does not increase with the order.
"""

from __future__ import annotations

import control
import numpy as np
import scipy.optimize

__all__ = ["fit_magnitude", "step_up"]


def step_up(reflection: np.ndarray) -> np.ndarray:
    """Monic polynomial (powers of z⁻¹, i.e. highest power of z first) from reflection coefficients."""
    poly = np.array([1.0])
    for k in reflection:
        padded = np.concatenate([poly, [0.0]])
        poly = padded + k * padded[::-1]
    return poly


def _log_magnitude(params: np.ndarray, order: int, z: np.ndarray) -> np.ndarray:
    num = step_up(np.tanh(params[1:order + 1]))
    den = step_up(np.tanh(params[order + 1:]))
    return params[0] + np.log(np.abs(np.polyval(num, z))) - np.log(np.abs(np.polyval(den, z)))


def fit_magnitude(theta, magnitude, order: int, dt, *, max_nfev: int = 2000) -> control.StateSpace:
    """A stable, minimum-phase d(z) of degree ``order`` with ``|d(e^{jθ})|`` ≈ ``magnitude`` (log-LS).

    Parameters
    ----------
    theta : ndarray
        Frequencies in rad/sample, in [0, π].
    magnitude : ndarray
        Positive data d(θ).
    order : int
        Degree of numerator and denominator (0: the best constant in the log sense).
    dt : float or True
        Sample time of the returned system.

    Returns
    -------
    control.StateSpace
        d(z), with ``fit_error`` (``max |log fit − log data|``) attached as an attribute.
    """
    theta = np.asarray(theta, dtype=float)
    target = np.log(np.asarray(magnitude, dtype=float))
    z = np.exp(1j * theta)
    params = np.array([np.mean(target)])
    for n in range(1, order + 1):
        extended = np.concatenate([params[:1], params[1:n], [0.0], params[n:], [0.0]])
        candidates = [extended, np.concatenate([[np.mean(target)], np.zeros(2 * n)])]
        best = None
        for x0 in candidates:
            fit = scipy.optimize.least_squares(lambda p, n=n: _log_magnitude(p, n, z) - target, x0,
                                               max_nfev=max_nfev, x_scale="jac")
            if best is None or fit.cost < best.cost:
                best = fit
        params = best.x
    num = np.exp(params[0]) * step_up(np.tanh(params[1:order + 1]))
    den = step_up(np.tanh(params[order + 1:]))
    d = control.ss(control.tf(num, den, dt)) if order else control.ss([], [], [], [[float(np.exp(params[0]))]], dt)
    d.fit_error = float(np.max(np.abs(_log_magnitude(params, order, z) - target)))
    return d

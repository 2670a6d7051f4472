"""Performance functionals φᵢ of a closed loop for the method of inequalities (thesis (4.36)–(4.40)).

Time-domain functionals read a :class:`lmirobust.sampled_data.SampledResponse` to the step of the
reference from a steady −1 to +1 (§4.5.1), evaluated between the samples too.  Crossing times are
interpolated linearly between the points of the fine grid, so their error is below
``dt/oversample``.  Frequency-domain functionals read a discrete loop.  Every functional returns a
float; "never reaches the level" and "not settled within the response" are the response
length grown by the error left (a continuous penalty, see :func:`rise_time`, :func:`settling_time`).
"""

from __future__ import annotations

import numpy as np

from ...sampled_data import SampledResponse

__all__ = ["overshoot", "undershoot", "rise_time", "settling_time", "max_abs_input", "iae", "max_abs_output",
           "bandwidth", "peak_sensitivity", "peak_complementary_sensitivity"]


def _output(resp: SampledResponse, channel: int) -> np.ndarray:
    return resp.y[:, channel]


def overshoot(resp: SampledResponse, channel: int = 0) -> float:
    """φ₁ (4.36): ``max_t y(t)`` — the largest output after the step to +1 (the thesis's bound is 1.2).

    Parameters
    ----------
    resp : SampledResponse
        Step response from −1 to +1.
    channel : int
        Output channel.

    Returns
    -------
    float
    """
    return float(np.max(_output(resp, channel)))


def undershoot(resp: SampledResponse, channel: int = 0) -> float:
    """φ₂ (4.37): ``max_t (−y(t))`` — how far the output goes the wrong way, from −1 (bound 1.2).

    Parameters
    ----------
    resp : SampledResponse
        Step response from −1 to +1.
    channel : int
        Output channel.

    Returns
    -------
    float
    """
    return float(np.max(-_output(resp, channel)))


def max_abs_output(resp: SampledResponse, channel: int = 0) -> float:
    """``max_t |y(t)|`` (the benchmark's hard limit is 1.5).

    Parameters
    ----------
    resp : SampledResponse
    channel : int

    Returns
    -------
    float
    """
    return float(np.max(np.abs(_output(resp, channel))))


def _first_crossing(t, y, level) -> float:
    above = np.nonzero(y >= level)[0]
    if above.size == 0:
        return np.inf
    k = above[0]
    if k == 0:
        return float(t[0])
    return float(t[k - 1] + (level - y[k - 1]) / (y[k] - y[k - 1]) * (t[k] - t[k - 1]))


def rise_time(resp: SampledResponse, level: float = 0.8, channel: int = 0) -> float:
    """φ₃ (4.38): the first time ``y(t) = level`` (0.8), measured from the step.

    Parameters
    ----------
    resp : SampledResponse
    level : float
        Output level to reach.
    channel : int

    Returns
    -------
    float
        Seconds.  When the output never reaches ``level`` within the response, the response length
        times ``1 + (level − max y)``: larger than any crossing time and continuous in the response,
        so that a search sees progress before the level is reached.
    """
    y = _output(resp, channel)
    crossing = _first_crossing(resp.t, y, level)
    if np.isfinite(crossing):
        return crossing
    return float(resp.t[-1] * (1 + level - y.max()))


def settling_time(resp: SampledResponse, band: float = 0.05, final: float = 1.0, channel: int = 0) -> float:
    """φ₄ (4.39): the last time ``|y(t) − final| = band`` (0.05).

    Parameters
    ----------
    resp : SampledResponse
    band : float
        Half-width of the settling band.
    final : float
        Final value.
    channel : int

    Returns
    -------
    float
        Seconds; 0 if the output never leaves the band.  When the output is still outside the band at
        the end, the response length times ``1 + log(|e_end|/band)``: at least the true settling time's
        lower bound (the length), continuous in the response, growing with the error left — so a
        search sees progress before the response settles; lengthen the response for the true value.
    """
    t, e = resp.t, np.abs(_output(resp, channel) - final)
    outside = np.nonzero(e > band)[0]
    if outside.size == 0:
        return 0.0
    k = outside[-1]
    if k == len(t) - 1:
        return float(t[-1] * (1 + np.log(e[-1] / band)))
    return float(t[k] + (e[k] - band) / (e[k] - e[k + 1]) * (t[k + 1] - t[k]))


def max_abs_input(resp: SampledResponse, channel: int = 0) -> float:
    """φ₅ (4.40): ``max_t |u(t)|`` (the actuator saturates at ±5).

    Parameters
    ----------
    resp : SampledResponse
    channel : int
        Input channel.

    Returns
    -------
    float
    """
    return float(np.max(np.abs(resp.u[:, channel])))


def iae(resp: SampledResponse, final: float = 1.0, channel: int = 0) -> float:
    """Integral of the absolute error ``∫ |final − y(t)| dt`` over the response (trapezoidal rule).

    Parameters
    ----------
    resp : SampledResponse
    final : float
    channel : int

    Returns
    -------
    float
    """
    e = np.abs(final - _output(resp, channel))
    return float(np.sum((e[1:] + e[:-1]) * np.diff(resp.t)) / 2)


def _grid(dt, points=2000):
    return np.linspace(1e-4, np.pi / dt, points)


def bandwidth(T, level: float = 1 / np.sqrt(2), points: int = 2000) -> float:
    """First frequency (rad/s) at which ``|T(e^{jωdt})|`` falls below ``level`` times its DC value.

    Parameters
    ----------
    T : StateSpace
        Discrete SISO closed loop (``r → y``).
    level : float
        Fraction of the DC gain (``1/√2``: −3 dB).
    points : int
        Grid points up to the Nyquist frequency (refined by bisection at the crossing).

    Returns
    -------
    float
        ``inf`` if ``|T|`` stays above the level up to the Nyquist frequency.
    """
    dt = float(T.dt)
    w = _grid(dt, points)
    mag = np.abs(np.squeeze(T(np.exp(1j * w * dt))))
    target = level * abs(complex(np.squeeze(T(1.0))))
    below = np.nonzero(mag < target)[0]
    if below.size == 0:
        return np.inf
    k = below[0]
    lo, hi = (w[k - 1] if k else 0.0), w[k]
    for _ in range(50):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if abs(complex(np.squeeze(T(np.exp(1j * mid * dt))))) >= target else (lo, mid)
    return float(hi)


def peak_sensitivity(loop) -> float:
    """``‖S‖∞`` of a :class:`lmirobust.results.LoopMaps` (the exact norm, :func:`lmirobust.hinf_norm`).

    Parameters
    ----------
    loop : LoopMaps

    Returns
    -------
    float
    """
    from ...riccati.norms import hinf_norm_pencil
    return float(hinf_norm_pencil(loop.S).value) if loop.stable else np.inf


def peak_complementary_sensitivity(loop) -> float:
    """``‖T‖∞`` of a :class:`lmirobust.results.LoopMaps`.

    Parameters
    ----------
    loop : LoopMaps

    Returns
    -------
    float
    """
    from ...riccati.norms import hinf_norm_pencil
    return float(hinf_norm_pencil(loop.T).value) if loop.stable else np.inf

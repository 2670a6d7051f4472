"""The identification pipeline of chapter 7 on data from the surrogate's true process.

Experiments (§7.4.2), all seeded:

* **staircase** — each input in turn through stairs of several levels above and below nominal,
  each held 6 min (12 min for measure 3); the steady-state value of every stair against its input level, a first-order
  polynomial fit (Fig. 7.4): slope = static gain (Table 7.2), residual = departure from linearity;
* **free run** — no input, 45 min: output-noise standard deviations and autocorrelations;
* **white noise** — independent random binary sequences on both inputs (PRBNS; two shifts of one
  maximum-length sequence would be correlated at some lag), 1500 samples
  at T = 2 s: the first 700 for estimation, the rest for validation (§7.4).

The experiment amplitudes are :func:`amplitudes` (a large signal-to-noise ratio, which the dead
times need).  The raw records are simulated ten times faster (0.2 s, the thesis's oversampling 10) through the
continuous elements (ZOH at 0.2 s, delays in 0.2-s samples — exactly the 2-s model at the 2-s
instants since the inputs are held for 2 s), with the coloured process noise of
:func:`~lmirobust.casestudies.glasstube.plant.noise_model`, white sensor noise, occasional spikes and a slow drift, so that every
pre-processing step (§7.4.1) has something to do: **peak shaving** (isolated spikes that miss the
linear extrapolations from both sides, :func:`peak_shave`), **trend removal**
(``scipy.signal.detrend``), **decimation** (``scipy.signal.decimate``, 8th-order Butterworth, zero
phase; the dead times are read from the unfiltered subsampled record, see :func:`preprocess`),
**delay estimation** (the input–output cross-correlations, and the first significant input
coefficient of a long ARX model, by hand: no registry package estimates dead times;
:func:`estimate_delays`), **delay correction** (outputs advanced, inputs delayed) and **scaling** to unit
standard deviation.

Estimation: N4SID from ``sippy-unipi`` (the optional extra ``ident``).  Chosen over ``nfoursid``
because it also has MOESP/CVA, the ARX/ARMAX/BJ prediction-error family the thesis's integrated
approach combines with the subspace step (§7.3.4), and no pandas dependency; it is kept at arm's
length (imported inside functions) because it calls ``sys.exit`` on bad options.  The order comes
from the singular values of the block-Hankel projection (Fig. 7.8, sippy's ``SVD_weighted``): the
knee where they join the noise floor (:func:`select_order`).  The deterministic model keeps the
stable modes of N4SID's A (:func:`_stable_part`) and refits B by output-error least squares with
its static gain fixed to the staircase gains (:func:`_refit_input_matrix`) — as in §7.3.1, where
the minimal-polynomial step "fixes the static gains to the reference values"; the raw N4SID model
is reported too.

Validation: normalised one-step prediction errors (Kalman predictor of the identified innovation
model) on estimation and validation data (Table 7.4), residual autocorrelation and input
cross-correlation against the 99 % band ±2.58/√N (Figs 7.9, 7.11), and the model against the
spectral estimate S_{y u}/S_{u u} (Welch, ``scipy.signal.csd``; Fig. 7.12).
"""

from __future__ import annotations

import dataclasses

import control
import numpy as np
import scipy.linalg
import scipy.signal

from ...delays import add_delays
from ...exceptions import AssumptionError, InvalidOptionError
from . import plant

__all__ = ["experiments", "preprocess", "estimate_delays", "identify", "IdentificationResult", "staircase_gains",
           "hankel_singular_values", "validate", "select_order", "peak_shave", "amplitudes", "validation_figure"]

OVERSAMPLING = 10
#: Signal-to-noise of the experiments: DS moves OD by this many open-loop noise standard deviations.
SIGNAL_TO_NOISE = 250.0
HORIZON = 30                # N4SID past/future horizon (60 s, the settling of the slowest element)
ESTIMATION_SAMPLES = 700
PRBS_SAMPLES = 1500
PRBS_CLOCK = 5              # samples per bit (10 s): the excitation where the process responds (≈ 0.06 rad/s)
STAIR_MINUTES = {1: 6.0, 2: 6.0, 3: 12.0}   # each stair: about five slowest time constants
SENSOR_NOISE = 0.3          # white sensor noise, as a fraction of the §8.5 open-loop level
SPIKE_RATE = 2e-3           # spikes per fast sample
DRIFT = (0.01, 0.05)        # linear drift over a record, mm (WT, OD)


def _fast_process(measure: int) -> control.StateSpace:
    """The true process at T/OVERSAMPLING: the same continuous elements, the same delays in seconds."""
    p = plant.element_parameters(measure)
    dt = plant.SAMPLE_TIME / OVERSAMPLING
    elements = [[plant._element(*(p[k][i][j] for k in ("gain", "tau", "omega", "zeta", "beta")), dt)
                 for j in range(2)] for i in range(2)]
    G0 = plant._assemble(elements, dt)
    out = [OVERSAMPLING * int(k) for k in p["output_delay"]]
    return add_delays(G0, [OVERSAMPLING, 0], out)


def _record(measure: int, u_slow: np.ndarray, rng) -> np.ndarray:
    """Raw fast-rate outputs for slow-rate inputs (held over each 2-s interval), with every disturbance."""
    q = OVERSAMPLING
    Gf = _fast_process(measure)
    u = np.repeat(u_slow, q, axis=1)
    n = u.shape[1]
    t = np.arange(n) * Gf.dt
    y = control.forced_response(Gf, T=t, U=u).outputs
    H = plant.noise_model(measure)
    e = rng.standard_normal((H.ninputs, u_slow.shape[1] + 300))
    coloured = control.forced_response(H, T=np.arange(e.shape[1]) * H.dt, U=e).outputs[:, 300:]
    y = y + np.repeat(coloured, q, axis=1)
    y = y + SENSOR_NOISE * plant.OPEN_LOOP_NOISE[:, None] * rng.standard_normal(y.shape)
    y = y + np.array(DRIFT)[:, None] * np.linspace(0.0, 1.0, n)[None, :]
    spikes = rng.random(y.shape) < SPIKE_RATE
    y = y + spikes * rng.choice([-1.0, 1.0], y.shape) * 20 * plant.OPEN_LOOP_NOISE[:, None]
    return y


def amplitudes(measure: int) -> np.ndarray:
    """Experiment amplitudes (MP, DS), as an engineer sets them from the staircase gains.

    DS moves OD by :data:`SIGNAL_TO_NOISE` open-loop noise standard deviations (§8.5; DS ±0.195 on
    measure 1).  The first impulse coefficients of the smooth elements of measures 1–2 are tiny, so the
    dead times need a large signal-to-noise ratio (measured: at 10 or 20 noise standard deviations no
    coefficient of WT/MP is 5 standard errors from zero); the surrogate is linear, so the size of the
    move costs nothing here that it would cost on the real process.  MP is scaled so both inputs move each output about equally: the MP/DS ratio is
    the geometric mean over the outputs of ∣G_i,DS(1)∣/∣G_i,MP(1)∣.  With equal amplitudes, or with
    the thesis's data-scaling ratio (:func:`~lmirobust.casestudies.glasstube.plant.input_scaling`), the weak MP channel of measures
    2–3 explains under 1 % of the output variance and its dead time cannot be resolved (measured: no
    ARX coefficient above 2 standard errors for WT/MP on measure 2).
    """
    K = np.abs(plant.static_gain(plant.process(measure, delays=False)))
    ratio = float(np.sqrt(np.prod(K[:, 1] / K[:, 0])))
    ds = SIGNAL_TO_NOISE * plant.OPEN_LOOP_NOISE[1] / K[1, 1]
    return np.array([ds * ratio, ds])


def experiments(measure: int = 1, seed: int = 0) -> dict:
    """The three experiments' raw records (fast rate): ``staircase`` (one per input), ``free_run``, ``prbs``.

    Returns
    -------
    dict
        ``{"staircase": [(u, y, levels), (u, y, levels)], "free_run": (u, y), "prbs": (u, y)}``; ``u`` at
        the slow rate (held), ``y`` at the fast rate.
    """
    rng = np.random.default_rng(seed)
    amp = amplitudes(measure)
    hold = int(STAIR_MINUTES[measure] * 60 / plant.SAMPLE_TIME)
    levels = np.array([0.0, 1.0, 2.0, 1.0, -1.0, -2.0, -1.0, 0.0, 2.0, -2.0, 0.0])
    stairs = []
    for j in range(2):
        u = np.zeros((2, hold * len(levels)))
        u[j] = np.repeat(0.5 * amp[j] * levels, hold)
        stairs.append((u, _record(measure, u, rng), 0.5 * amp[j] * levels))
    u0 = np.zeros((2, int(45 * 60 / plant.SAMPLE_TIME)))
    free = (u0, _record(measure, u0, rng))
    bits = rng.integers(0, 2, (2, -(-PRBS_SAMPLES // PRBS_CLOCK))).astype(float)   # independent random binary
    prbs = np.repeat(bits, PRBS_CLOCK, axis=1)[:, :PRBS_SAMPLES]
    u = (2.0 * prbs - 1.0) * amp[:, None]
    return {"staircase": stairs, "free_run": free, "prbs": (u, _record(measure, u, rng))}


def peak_shave(y: np.ndarray, threshold: float = 5.0) -> np.ndarray:
    """Peak shaving: isolated spikes replaced by the mean of their neighbours.

    A sample is a spike when it misses *both* one-sided linear extrapolations, 2y[k−1] − y[k−2] from the
    left and 2y[k+1] − y[k+2] from the right, in the same direction and by more than ``threshold`` robust
    standard deviations of the second difference (1.4826·MAD, the noise's scale: the process is smooth at
    the fast rate, so its few kinks barely move the median).  A kink of the process — the slope of a
    relative-degree-one element changing at an input switch — is continued exactly by the extrapolation
    from one side, so it is kept.  A Hampel filter (running median ± scaled MAD, window 21) was tried
    first and rejected: it shaved those kinks too, moving the responses of measure 3 one sample earlier
    (measured: a spurious ARX coefficient, t = 7, one lag before the dead time).
    """
    out = np.array(y, dtype=float)
    for i in range(out.shape[0]):
        x = out[i]
        d2 = np.diff(x, 2)
        scale = 1.4826 * np.median(np.abs(d2 - np.median(d2)))
        k = np.arange(2, x.size - 2)
        left, right = x[k] - (2 * x[k - 1] - x[k - 2]), x[k] - (2 * x[k + 1] - x[k + 2])
        bad = k[(np.sign(left) == np.sign(right)) & (np.minimum(np.abs(left), np.abs(right)) > threshold * scale)]
        out[i, bad] = 0.5 * (x[bad - 1] + x[bad + 1])
    return out


def preprocess(y_fast: np.ndarray, antialias: bool = True) -> np.ndarray:
    """Peak shaving, trend removal and decimation to T = 2 s (8th-order Butterworth, zero phase).

    ``antialias=False`` keeps every tenth sample unfiltered: the record the delays are read from.  The
    zero-phase filter is not causal; its ringing ahead of the jump of a relative-degree-one element
    (measure 3) reads as 3–4 samples less dead time (measured: t = 5.4, 9.3, 28 at lags 22–24 before
    the true first coefficient at 25, t = 51).
    """
    y = scipy.signal.detrend(peak_shave(y_fast), axis=1)
    if not antialias:
        return y[:, ::OVERSAMPLING]
    lowpass = scipy.signal.dlti(*scipy.signal.butter(8, 0.8 / OVERSAMPLING))
    return scipy.signal.decimate(y, OVERSAMPLING, ftype=lowpass, axis=1, zero_phase=True)


def staircase_gains(stairs, discard: float = 0.5) -> dict:
    """Static gains from the staircase tests: the slope of a first-order fit of each stair's steady state.

    Returns
    -------
    dict
        ``gains`` (2×2), ``linearity`` (largest residual of the fit relative to the output range), and per
        pair the ``levels`` and ``steady`` values (the asterisks of Fig. 7.4).
    """
    gains, worst, points = np.zeros((2, 2)), 0.0, {}
    for j, (u, y_fast, levels) in enumerate(stairs):
        y = scipy.signal.decimate(peak_shave(y_fast), OVERSAMPLING, axis=1, zero_phase=True)
        hold = u.shape[1] // len(levels)
        start = int(discard * hold)
        steady = np.array([[np.mean(y[i, k * hold + start:(k + 1) * hold]) for k in range(len(levels))]
                           for i in range(2)])
        for i in range(2):
            # the drift is a regressor too: the steady states are read against time as well as level
            times = np.arange(len(levels)) / len(levels)
            X = np.column_stack([levels, np.ones_like(levels), times])
            coef, *_ = np.linalg.lstsq(X, steady[i], rcond=None)
            gains[i, j] = coef[0]
            resid = steady[i] - X @ coef
            worst = max(worst, float(np.max(np.abs(resid)) / np.ptp(steady[i])))
            points[(i, j)] = (levels, steady[i] - coef[2] * times)
    return {"gains": gains, "linearity": worst, "points": points}


def _cross_correlation(u, y, lags):
    u = (u - u.mean()) / u.std()
    y = (y - y.mean()) / y.std()
    N = len(u)
    return np.array([np.dot(y[k:], u[:N - k]) / N for k in lags])


def _arx(y, us, lags: int, na: int):
    """Least-squares ARX y(t) = −Σₖ aₖ y(t−k) + Σⱼ Σ_{l=0..lags} b_{j,l} u_j(t−l): (b, standard errors)."""
    start = max(na, lags)
    N = len(y) - start
    X = np.column_stack([-y[start - k:start - k + N] for k in range(1, na + 1)] +
                        [u[start - l:start - l + N] for u in us for l in range(lags + 1)])
    Y = y[start:start + N]
    coef, *_ = np.linalg.lstsq(X, Y, rcond=None)
    resid = Y - X @ coef
    sigma2 = resid @ resid / (N - X.shape[1])
    se = np.sqrt(sigma2 * np.diag(np.linalg.inv(X.T @ X)))
    b, sb = coef[na:].reshape(len(us), lags + 1), se[na:].reshape(len(us), lags + 1)
    return b, sb


def estimate_delays(u: np.ndarray, y: np.ndarray, max_lag: int = 40, na: int = 4, t_value: float = 5.0) -> dict:
    """Dead time of every input–output pair (samples): the first significant ARX input coefficient.

    Each output is regressed on its own past (``na`` terms, which whiten the coloured noise) and on
    lags 0…``max_lag`` of both inputs; the dead time is the first lag whose coefficient is more than
    ``t_value`` standard errors from zero (below the dead time the true coefficients vanish, so the
    estimates are zero-mean with those standard errors: 5 of them leave a false alarm probability of
    10⁻⁴ over the 164 coefficients; a rule asking for two consecutive significant lags fails on the
    relative-degree-one elements of measure 3, whose ARX coefficients alternate in size).  The
    cross-correlations are returned for the plot (Fig. 7.6): with two inputs acting at once they
    bracket the delays but cannot resolve a weak channel's onset.

    Returns
    -------
    dict
        ``samples`` (2×2), ``seconds`` (the Table 8.3 convention θ = (samples + 1)·T, see :mod:`~lmirobust.casestudies.glasstube.plant`),
        ``t_values`` (pair → ∣b∣/σ_b over lags), ``cross_correlation`` (pair → array), ``band`` (99 %).
    """
    lags = np.arange(max_lag + 1)
    xc = {(i, j): _cross_correlation(u[j], y[i], lags) for i in range(2) for j in range(2)}
    samples = np.zeros((2, 2), dtype=int)
    tv = {}
    for i in range(2):
        b, sb = _arx(y[i], list(u), max_lag, na)
        for j in range(2):
            t = np.abs(b[j]) / sb[j]
            tv[(i, j)] = t
            hits = np.nonzero(t > t_value)[0]
            if not hits.size:
                raise AssumptionError(f"no significant input coefficient for output {i}, input {j} within {max_lag} "
                                      f"lags (largest |t| {t.max():.1f} < {t_value}): excite that input more or "
                                      "use a longer record")
            samples[i, j] = int(hits[0])
    return {"samples": samples, "seconds": (samples + 1) * plant.SAMPLE_TIME, "t_values": tv,
            "cross_correlation": xc, "band": 2.58 / np.sqrt(u.shape[1])}


def hankel_singular_values(u, y, horizon: int | None = None) -> np.ndarray:
    """Singular values of the N4SID block-Hankel projection (sippy's ``SVD_weighted``; Fig. 7.8)."""
    from sippy_unipi.OLSims_methods import SVD_weighted

    horizon = HORIZON if horizon is None else horizon
    us = (u - u.mean(axis=1, keepdims=True)) / u.std(axis=1, keepdims=True)
    ys = (y - y.mean(axis=1, keepdims=True)) / y.std(axis=1, keepdims=True)
    return SVD_weighted(ys, us, horizon, y.shape[0], "N4SID")[1]


def select_order(sv: np.ndarray) -> int:
    """The order at the knee of the block-Hankel singular values (Fig. 7.8).

    The second half of the values is noise only; a straight line fitted to their logarithms is the
    noise floor continued to the left.  The order is the index where log σ lies furthest below that
    line: before it the values fall steeply (system modes), after it they follow the floor.  Measured
    on the surrogate: 12, 11, 12 for measures 1–3 (the delay-corrected processes have 12, 12 and 9
    states and the output noise adds two).  A threshold rule (σ more than 3× the median of the tail)
    gave 21–29 at the signal-to-noise ratio the dead times need.
    """
    logs = np.log10(np.asarray(sv, dtype=float))
    k = np.arange(logs.size)
    half = logs.size // 2
    floor = np.polyval(np.polyfit(k[half:], logs[half:], 1), k)
    return int(np.argmin((logs - floor)[1:half]) + 1)


@dataclasses.dataclass(frozen=True)
class IdentificationResult:
    """What the pipeline found for one measure.

    Attributes
    ----------
    measure : int
    model : StateSpace
        The identified process with its delays: N4SID's stable modes, B refitted by output error with
        the static gain fixed to the staircase gains.
    raw_model : StateSpace
        The N4SID model (its A, B, C) with its delays.
    innovation : tuple
        (A, B, C, D, K) of the identified innovation model on the delay-corrected, scaled data.
    order : int
    delays_s : ndarray
        Estimated delays (seconds, Table 8.3 convention).
    staircase : dict
        :func:`staircase_gains`.
    noise_std : ndarray
        Free-run output standard deviations (mm).
    singular_values : ndarray
    validation : dict
        :func:`validate`.
    """

    measure: int
    model: control.StateSpace
    raw_model: control.StateSpace
    innovation: tuple
    order: int
    delays_s: np.ndarray
    staircase: dict
    noise_std: np.ndarray
    singular_values: np.ndarray
    validation: dict

    def __repr__(self) -> str:
        v = self.validation["table_7_4"]
        return (f"IdentificationResult(order={self.order}, delays_s={self.delays_s.tolist()}, "
                f"sigma_e={np.round(v['estimation'], 4).tolist()}, sigma_v={np.round(v['validation'], 4).tolist()})")


def _shift(u, y, out_delay, in_delay):
    """Delay correction: y_i advanced by out_delay[i], u_j delayed by in_delay[j] (common length)."""
    N = y.shape[1] - max(out_delay) - max(in_delay)
    ys = np.vstack([y[i, out_delay[i] + max(in_delay):][:N] for i in range(2)])
    us = np.vstack([u[j, max(in_delay) - in_delay[j]:][:N] for j in range(2)])
    return us, ys


def identify(measure: int = 1, seed: int = 0, order: int | None = None) -> IdentificationResult:
    """Run the whole pipeline of chapter 7 for one measure.

    Parameters
    ----------
    measure : {1, 2, 3}
    seed : int
        Seeds every experiment (the pipeline is reproducible).
    order : int, optional
        Fix the model order instead of reading it from the singular values.

    Returns
    -------
    IdentificationResult
    """
    try:
        import sippy_unipi  # noqa: F401
    except ImportError as exc:  # pragma: no cover - the extra is installed in CI
        raise InvalidOptionError("identification needs the optional extra: pip install 'lmirobust[ident]' "
                                 "(sippy-unipi)") from exc
    data = experiments(measure, seed)
    stair = staircase_gains(data["staircase"])
    free = preprocess(data["free_run"][1])
    u, y_raw = data["prbs"]
    y = preprocess(y_raw)
    y_sub = preprocess(y_raw, antialias=False)
    delays = estimate_delays(u[:, :ESTIMATION_SAMPLES], y_sub[:, :ESTIMATION_SAMPLES])
    d = delays["samples"]
    out_delay = [int(d[i].min()) - 1 for i in range(2)]               # leave the ZOH sample in the model
    in_delay = [int(min(d[i, j] - 1 - out_delay[i] for i in range(2))) for j in range(2)]
    us, ys = _shift(u, y, out_delay, in_delay)
    est = slice(0, ESTIMATION_SAMPLES - max(out_delay) - max(in_delay))
    scale_u, scale_y = us[:, est].std(axis=1), ys[:, est].std(axis=1)
    sv = hankel_singular_values(us[:, est], ys[:, est])
    n = select_order(sv) if order is None else int(order)
    A, B, C, D, K = _n4sid(ys[:, est] / scale_y[:, None], us[:, est] / scale_u[:, None], n)
    raw = add_delays(control.ss(A, B / scale_u[None, :], C * scale_y[:, None], np.zeros((2, 2)), plant.SAMPLE_TIME),
                     in_delay, out_delay)
    As, Cs = _stable_part(A, C)
    scaled_gain = stair["gains"] * scale_u[None, :] / scale_y[:, None]
    B_oe = _refit_input_matrix(As, Cs, us[:, est] / scale_u[:, None], ys[:, est] / scale_y[:, None], scaled_gain)
    G = control.ss(As, B_oe / scale_u[None, :], Cs * scale_y[:, None], np.zeros((2, 2)), plant.SAMPLE_TIME)
    model = add_delays(G, in_delay, out_delay)
    innovation = (A, B, C, D, K, scale_u, scale_y)
    validation = validate(innovation, us, ys, est)
    return IdentificationResult(measure=measure, model=model, raw_model=raw, innovation=innovation, order=n,
                                delays_s=delays["seconds"], staircase=stair, noise_std=free.std(axis=1),
                                singular_values=sv, validation=validation)


def _stable_part(A, C):
    """(A₁₁, C Q₁): the modes of A inside the unit circle (ordered real Schur form, ``scipy.linalg.schur``).

    N4SID's innovation model needs only A − KC stable; at the knee order it can use a mode outside the
    circle to whiten the prediction error (measured: ∣λ∣ = 1.63 on measure 3).  The process is stable
    (the staircase settles), so its deterministic model keeps the stable modes; forcing a stable A inside
    N4SID instead (sippy's ``SS_A_stability``) multiplied the prediction errors by 10–30 (measured).
    """
    T, Z, k = scipy.linalg.schur(A, output="real", sort="iuc")
    return T[:k, :k], C @ Z[:, :k]


def _refit_input_matrix(A, C, u, y, gain=None):
    """B of the deterministic model by output-error least squares, with N4SID's A and C (and a free x₀).

    y(t) = C Aᵗ x₀ + Σ_k C A^{t−1−k} B u(k) is linear in (B, x₀), and so is the static gain
    C(I − A)⁻¹B: with ``gain`` the fit is constrained to it (the staircase gains, §7.3.1), solved in the
    null space of the constraint (``scipy.linalg.null_space``).  N4SID's innovation model shares its A
    between the process and the noise, and its B follows the one-step prediction error: the slow drift
    modes of the noise (poles 0.98–0.99) then carry part of the input response (measured on measure 1:
    WT/DS at 82 % of its gain after 400 s, the true process at 100 %).  The simulation error gives
    those modes only what the input response needs.  Correcting the gain afterwards by a constant input
    transformation instead mixes the MP and DS columns, whose dynamics differ (measured on measure 3:
    step responses 20–34 % off).  Written by hand: sippy re-estimates B only by the prediction error.
    """
    n, (m, N) = A.shape[0], u.shape
    p = C.shape[0]
    Z = np.zeros((m, n, n))                      # Z_j(t): the states' response to u_j through B = I
    F = np.eye(n)                                # Aᵗ
    rows = np.zeros((N, p, m * n + n))
    for t in range(N):
        rows[t, :, :m * n] = np.hstack([C @ Z[j] for j in range(m)])
        rows[t, :, m * n:] = C @ F
        Z = np.einsum("ab,jbc->jac", A, Z) + np.eye(n)[None] * u[:, t][:, None, None]
        F = A @ F
    Phi, target = rows.reshape(N * p, -1), y.T.reshape(-1)
    if gain is None:
        theta, *_ = np.linalg.lstsq(Phi, target, rcond=None)
    else:
        H = C @ np.linalg.inv(np.eye(n) - A)
        M = np.zeros((p * m, m * n + n))
        for i in range(p):
            for j in range(m):
                M[i * m + j, j * n:(j + 1) * n] = H[i]
        particular, *_ = np.linalg.lstsq(M, np.asarray(gain, dtype=float).reshape(-1), rcond=None)
        basis = scipy.linalg.null_space(M)
        z, *_ = np.linalg.lstsq(Phi @ basis, target - Phi @ particular, rcond=None)
        theta = particular + basis @ z
    return theta[:m * n].reshape(m, n).T


def _n4sid(y, u, n):
    from sippy_unipi import system_identification

    model = system_identification(y, u, "N4SID", SS_fixed_order=n, SS_f=HORIZON, SS_D_required=False,
                                  SS_A_stability=False, tsample=plant.SAMPLE_TIME)
    return (np.asarray(model.A), np.asarray(model.B), np.asarray(model.C), np.zeros((y.shape[0], u.shape[0])),
            np.asarray(model.K))


def _predict(innovation, u, y):
    """One-step predictions ŷ(t|t−1) of the innovation model x⁺ = Ax + Bu + K(y − Cx), on scaled data."""
    A, B, C, D, K, su, sy = innovation
    us, ys = u / su[:, None], y / sy[:, None]
    x = np.zeros(A.shape[0])
    out = np.zeros_like(ys)
    for t in range(ys.shape[1]):
        out[:, t] = C @ x
        x = A @ x + B @ us[:, t] + K @ (ys[:, t] - C @ x)
    return out * sy[:, None]


def validate(innovation, u, y, est: slice) -> dict:
    """Table 7.4 and the residual tests of Figs 7.9–7.12.

    Returns
    -------
    dict
        ``table_7_4`` (σ of the prediction errors over σ of the output: ``estimation``, ``validation``, per
        output), ``whiteness`` (share of the residual autocorrelation lags 1…25 inside the 99 % band, per output),
        ``independence`` (same for the residual–input cross-correlations), ``band`` (±2.58/√N), the
        correlations themselves (``autocorrelation`` 2 × 25, ``cross_correlation`` 2 × 2 × 26), ``spectral`` (model and Welch
        estimates of ∣G_ij∣ over frequency).
    """
    pred = _predict(innovation, u, y)
    err = y - pred
    val = slice(est.stop, y.shape[1])
    skip = 50
    table = {name: err[:, s][:, skip if name == "estimation" else 0:].std(axis=1) / y[:, s].std(axis=1)
             for name, s in (("estimation", est), ("validation", val))}
    e = err[:, val]
    band = 2.58 / np.sqrt(e.shape[1])
    lags = np.arange(1, 26)
    auto = np.array([_cross_correlation(e[i], e[i], lags) for i in range(2)])
    cross = np.array([[_cross_correlation(u[j, val], e[i], np.arange(26)) for j in range(2)] for i in range(2)])
    white = [float(np.mean(np.abs(a) <= band)) for a in auto]
    indep = [[float(np.mean(np.abs(c) <= band)) for c in row] for row in cross]
    return {"table_7_4": table, "whiteness": white, "independence": indep, "band": band,
            "autocorrelation": auto, "cross_correlation": cross, "spectral": _spectral(innovation, u, y)}


def _spectral(innovation, u, y, nperseg: int = 256) -> dict:
    A, B, C, D, K, su, sy = innovation
    G = control.ss(A, B / su[None, :], C * sy[:, None], np.zeros((2, 2)), plant.SAMPLE_TIME)
    f, _ = scipy.signal.welch(u[0], fs=1 / plant.SAMPLE_TIME, nperseg=nperseg)
    keep = f > 0
    f = f[keep]
    w = 2 * np.pi * f
    est, mod = np.zeros((2, 2, len(f))), np.zeros((2, 2, len(f)))
    for j in range(2):
        _, Suu = scipy.signal.welch(u[j], fs=1 / plant.SAMPLE_TIME, nperseg=nperseg)
        for i in range(2):
            _, Suy = scipy.signal.csd(u[j], y[i], fs=1 / plant.SAMPLE_TIME, nperseg=nperseg)
            est[i, j] = np.abs(Suy[keep] / Suu[keep])
    resp = control.frequency_response(G, w)
    mod[:] = np.abs(np.asarray(resp.frdata))
    return {"omega": w, "estimate": est, "model": mod}


def validation_figure(result: IdentificationResult):
    """Figs 7.8, 7.9, 7.11 and 7.12 of one identification: singular values, residual tests, spectra."""
    import matplotlib.pyplot as plt

    v = result.validation
    fig, axes = plt.subplots(2, 3, figsize=(13, 6.5))
    sv = result.singular_values
    axes[0, 0].semilogy(np.arange(1, sv.size + 1), sv, "o-", ms=3)
    axes[0, 0].axvline(result.order, color="C3", lw=0.8)
    axes[0, 0].set_title(f"block-Hankel singular values (order {result.order})")
    for i, name in enumerate(("WT", "OD")):
        ax = axes[0, 1 + i]
        ax.stem(np.arange(1, 26), v["autocorrelation"][i])
        ax.axhspan(-v["band"], v["band"], color="0.85")
        ax.set_title(f"{name} residual autocorrelation (99 % band)")
        ax = axes[1, i]
        for j, inp in enumerate(("MP", "DS")):
            ax.plot(np.arange(26), v["cross_correlation"][i, j], "o-", ms=3, label=inp)
        ax.axhspan(-v["band"], v["band"], color="0.85")
        ax.set_title(f"{name} residual–input cross-correlation")
        ax.legend(fontsize=8)
    sp = v["spectral"]
    for i in range(2):
        for j in range(2):
            axes[1, 2].loglog(sp["omega"], sp["estimate"][i, j], lw=0.6, color=f"C{2 * i + j}")
            axes[1, 2].loglog(sp["omega"], sp["model"][i, j], lw=1.5, color=f"C{2 * i + j}")
    axes[1, 2].set_title("|G_ij|: model (thick) vs spectral estimate")
    axes[1, 2].set_xlabel("ω (rad/s)")
    fig.tight_layout()
    return fig

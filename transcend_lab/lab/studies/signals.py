"""Seeded experiments behind notebooks 01 (derivative filters) and 02 (GLR on noisy steps).

Everything a notebook computes lives here as a pure function over numpy arrays,
so the tests reach it: test signals with known derivatives, Monte-Carlo checks
of estimator variance against the Cramer-Rao bound, the delay of the
minimum-variance slope filter, the accuracy band of a differentiator, GLR
examples on noisy steps, Monte-Carlo run lengths (false-alarm rate) and
detection delays of the GLR and of the oracle CUSUM.  Each random draw takes a
``seed`` (``numpy.random.default_rng(seed)``).  The detectors and filters
themselves are :mod:`transcend_lab.signals`; nothing here re-implements them.

Conventions: time in seconds, ``dt`` the sample time (0.02 s in the paper);
``snr`` is the jump in noise standard deviations, delta = nu / sigma; run
lengths and delays count samples, the alarm sample included (a detector that
alarms on the first changed sample has delay 1), the convention of Siegmund's
ARL formulas.

Examples
--------
>>> crlb_derivative(25)                     # 12 / (N (N^2 - 1)) for the slope
0.000769...
>>> float(delay_samples(25))                # (N - 1) / 2
12.0
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ...core.checks import as_int, as_real
from ...systems.cooling.constants import SAMPLE_TIME

__all__ = [
    "DemoSignal", "first_order_rise", "crlb_derivative", "slope_variance_mc",
    "delay_samples", "accuracy_band", "derivative_table", "design_length",
    "noisy_step", "StepExample", "glr_step_examples", "glr_run_lengths", "arl_mc",
    "detection_delays", "delay_vs_snr", "lorden_delay", "FALSE_ALARMS_PER_HOUR_50HZ",
    "median_arl_inflation",
]

#: Samples per hour at the paper's 0.02 s sample time: ARL0 of one false alarm per hour.
FALSE_ALARMS_PER_HOUR_50HZ = 3600 / SAMPLE_TIME


# =========================================================================== derivatives
@dataclass(frozen=True)
class DemoSignal:
    """A sampled test signal with its exact derivatives.

    Attributes
    ----------
    t : ndarray
        Sample times, s.
    x : ndarray
        Samples (clean signal plus noise, if any).
    clean : ndarray
        The signal without noise.
    slope : ndarray
        Exact first derivative of ``clean``, units per second.
    curvature : ndarray
        Exact second derivative of ``clean``, units per second squared.
    dt : float
        Sample time, s.
    noise : float
        Standard deviation of the added white Gaussian noise.
    """

    t: np.ndarray
    x: np.ndarray
    clean: np.ndarray
    slope: np.ndarray
    curvature: np.ndarray
    dt: float
    noise: float

    def derivative(self, order: int) -> np.ndarray:
        """The exact derivative of order 1 or 2."""
        if order == 1:
            return self.slope
        if order == 2:
            return self.curvature
        raise ValueError(f"order must be 1 or 2, got {order}")


def first_order_rise(duration: float = 6.0, dt: float = SAMPLE_TIME, onset: float = 1.0,
                     amplitude: float = 1.0, tau: float = 1.0, noise: float = 0.0,
                     seed: int = 0) -> DemoSignal:
    """The step response of a first-order lag: ``A (1 - exp(-(t - t0) / tau))`` after ``t0``.

    A thermal transient of the kind the testbed's temperatures show: the slope
    jumps from 0 to ``A / tau`` at the onset, then decays to 0, so it shows both
    the delay of a long filter (at the kink) and its noise suppression.

    Parameters
    ----------
    duration, dt, onset, tau : float
        Record length, sample time, onset time and time constant, s.
    amplitude : float
        Final value ``A`` (units of the signal).
    noise : float
        Standard deviation of added white Gaussian noise (>= 0).
    seed : int
        Seed of the noise.

    Examples
    --------
    >>> s = first_order_rise(duration=2.0, dt=0.5, onset=0.5, tau=1.0)
    >>> s.t.tolist(), [round(float(v), 3) for v in s.clean]
    ([0.0, 0.5, 1.0, 1.5], [0.0, 0.0, 0.393, 0.632])
    >>> [round(float(v), 3) for v in s.slope]
    [0.0, 1.0, 0.607, 0.368]
    """
    duration = as_real(duration, "duration", positive=True)
    dt = as_real(dt, "dt", positive=True)
    tau = as_real(tau, "tau", positive=True)
    noise = as_real(noise, "noise", nonnegative=True)
    n = int(round(duration / dt))
    if n < 2:
        raise ValueError(f"duration must cover at least 2 samples of dt={dt}, got {duration}")
    t = np.arange(n) * dt
    u = t - onset
    after = u >= 0
    e = np.where(after, np.exp(-np.clip(u, 0, None) / tau), 1.0)
    clean = np.where(after, amplitude * (1 - e), 0.0)
    slope = np.where(after, amplitude / tau * e, 0.0)
    curvature = np.where(after, -amplitude / tau**2 * e, 0.0)
    x = clean + (np.random.default_rng(seed).normal(0.0, noise, n) if noise > 0 else 0.0)
    return DemoSignal(t, x, clean, slope, curvature, float(dt), float(noise))


def crlb_derivative(length: int, order: int = 1, degree: int | None = None,
                    dt: float = 1.0, sigma: float = 1.0) -> float:
    """Cramer-Rao bound on the variance of an unbiased derivative estimate.

    Model: the last ``length`` samples are a polynomial of ``degree`` in time
    (unknown coefficients) plus white Gaussian noise of std ``sigma``; the
    estimand is its ``order``-th derivative at the newest sample.  With
    ``A[i, m] = (-i dt)**m`` the Fisher information is ``A^T A / sigma^2`` and
    the bound is ``(order!)**2 [(A^T A)^-1]_{order, order} sigma^2`` (Kay 1993,
    Sec. 3.7, line fitting for ``degree = order = 1``: ``12 sigma^2 /
    (N (N^2 - 1) dt^2)``).  Computed here from the Fisher matrix, independently
    of the filter design.

    Parameters
    ----------
    length : int
        Window length N (>= degree + 1).
    order : int
        Derivative order (>= 1).
    degree : int or None
        Polynomial degree of the signal model (default ``order``).
    dt : float
        Sample time, s.
    sigma : float
        Noise standard deviation.

    Examples
    --------
    >>> round(crlb_derivative(5) * 5 * 24, 10)       # 12 / (N (N^2 - 1)), N = 5
    12.0
    >>> round(crlb_derivative(5, order=1, degree=2) / crlb_derivative(5), 3)  # end-point slope
    12.429
    """
    length = as_int(length, "length", 2)
    order = as_int(order, "order", 1)
    degree = order if degree is None else as_int(degree, "degree", order)
    if length < degree + 1:
        raise ValueError(f"length must be >= degree + 1 = {degree + 1}, got {length}")
    dt, sigma = as_real(dt, "dt", positive=True), as_real(sigma, "sigma", positive=True)
    # centre and scale the time axis for conditioning, then map back
    t = -np.arange(length, dtype=float)
    c = t.mean()
    s = max(1.0, float(np.abs(t - c).max()))
    A = np.vander((t - c) / s, degree + 1, increasing=True)
    cov = np.linalg.inv(A.T @ A)
    # derivative of order q at t = 0, i.e. at u = (0 - c)/s in scaled units
    u0 = -c / s
    grad = np.array([math.perm(m, order) * u0 ** (m - order) if m >= order else 0.0
                     for m in range(degree + 1)]) / s**order
    return float(grad @ cov @ grad) * sigma**2 / dt ** (2 * order)


def slope_variance_mc(length: int, sigma: float = 1.0, dt: float = SAMPLE_TIME, reps: int = 20000,
                      order: int = 1, degree: int | None = None, seed: int = 0) -> dict:
    """Monte-Carlo variance of ``estimate_derivative`` on a noisy polynomial, over the CRLB.

    One long record ``x = 1 + 0.5 t (+ 0.1 t^2 for order 2) + noise`` is run
    through the causal estimator; estimates ``length`` samples apart use
    disjoint windows, so ``reps`` of them are independent.  Their variance
    about the exact derivative is compared with :func:`crlb_derivative`.

    Returns
    -------
    dict
        ``variance``, ``crlb``, ``ratio`` (variance / crlb; 1 for an efficient
        estimator, with standard error about ``sqrt(2 / reps)``), ``bias`` and
        ``reps``.
    """
    from ...signals.derivative import estimate_derivative

    length = as_int(length, "length", 2)
    reps = as_int(reps, "reps", 2)
    order = as_int(order, "order", 1)
    sigma, dt = as_real(sigma, "sigma", positive=True), as_real(dt, "dt", positive=True)
    n = reps * length
    t = np.arange(n) * dt
    coef = [1.0, 0.5, 0.1 if (degree or order) >= 2 else 0.0]
    clean = coef[0] + coef[1] * t + coef[2] * t**2
    exact = {1: coef[1] + 2 * coef[2] * t, 2: np.full(n, 2 * coef[2])}.get(order)
    if exact is None:
        raise ValueError(f"order must be 1 or 2, got {order}")
    x = clean + np.random.default_rng(seed).normal(0.0, sigma, n)
    kwargs = {} if degree is None else {"degree": degree}
    est = estimate_derivative(x, dt, length, order=order, **kwargs)
    idx = np.arange(length - 1, n, length)
    err = est[idx] - exact[idx]
    var = float(np.var(err, ddof=1))
    crlb = crlb_derivative(length, order, degree, dt, sigma)
    return {"variance": var, "crlb": crlb, "ratio": var / crlb, "bias": float(err.mean()),
            "reps": int(idx.size)}


def delay_samples(length: int, dt: float = 1.0) -> float:
    """Measured delay of the causal slope estimate, in samples.

    On a parabola ``x = t^2`` (true slope ``2t``) the causal minimum-variance
    slope estimate equals the slope ``d`` samples ago; ``d = (2 t - s_hat) /
    (2 dt)``, which theory puts at ``(N - 1) / 2`` (the filter's linear-phase
    group delay).

    Examples
    --------
    >>> [float(delay_samples(n)) for n in (2, 5, 25)]
    [0.5, 2.0, 12.0]
    """
    from ...signals.derivative import estimate_derivative

    length = as_int(length, "length", 2)
    dt = as_real(dt, "dt", positive=True)
    t = np.arange(3 * length) * dt
    est = estimate_derivative(t**2, dt, length, order=1)
    k = t.size - 1
    return round(float((2 * t[k] - est[k]) / (2 * dt)), 9)


def accuracy_band(h: np.ndarray, tol: float = 0.03, n_freq: int = 20000) -> float:
    """Largest omega (rad/sample) below which ``| |H(omega)| / omega - 1 | <= tol``.

    ``H`` comes from :func:`transcend_lab.signals.derivative.frequency_response`
    on ``n_freq`` frequencies over [0, pi).  For the length-N slope filter theory
    gives ``|H|/omega ~ 1 - omega^2 (3 N^2 - 7) / 120`` (docs/signals.md section 6), so the
    band is about ``sqrt(120 tol / (3 N^2 - 7))``.

    Returns
    -------
    float
        The band edge in rad/sample (the last grid frequency within ``tol``;
        ``pi`` if all are).

    Examples
    --------
    >>> round(accuracy_band([1.0, -1.0], tol=0.03), 2)   # first difference: sin(w/2)/(w/2)
    0.85
    """
    from ...signals.derivative import frequency_response

    tol = as_real(tol, "tol", positive=True)
    w, H = frequency_response(np.asarray(h, dtype=float), as_int(n_freq, "n_freq", 3))
    w, H = w[1:], np.abs(H[1:])
    bad = np.flatnonzero(np.abs(H / w - 1.0) > tol)
    return float(np.pi if bad.size == 0 else (w[bad[0] - 1] if bad[0] > 0 else 0.0))


def derivative_table(lengths: Sequence[int], order: int = 1, dt: float = SAMPLE_TIME,
                     degree: int | None = None) -> dict:
    """Noise gain, CRLB gain, delay and slope std of the minimum-variance filters.

    Returns
    -------
    dict of lists
        ``length``; ``noise_gain`` (sum h^2, from ``noise_gain``);
        ``crlb_gain`` (:func:`crlb_derivative` with ``dt = sigma = 1``);
        ``delay`` (theory ``(N - 1) / 2`` samples) and ``delay_s`` (seconds);
        ``std_per_sigma`` (``sqrt(gain) / dt**order``: estimate std for unit
        noise, per second).
    """
    from ...signals.derivative import derivative_filter, noise_gain

    out: dict[str, list] = {k: [] for k in ("length", "noise_gain", "crlb_gain", "delay",
                                            "delay_s", "std_per_sigma")}
    for n in lengths:
        g = float(noise_gain(derivative_filter(int(n), order=order, degree=degree)))
        out["length"].append(int(n))
        out["noise_gain"].append(g)
        out["crlb_gain"].append(crlb_derivative(int(n), order, degree))
        out["delay"].append((int(n) - 1) / 2)
        out["delay_s"].append((int(n) - 1) / 2 * dt)
        out["std_per_sigma"].append(math.sqrt(g) / dt**order)
    return out


def design_length(sigma: float, slope_threshold: float = 0.05, dt: float = SAMPLE_TIME,
                  z: float = 3.0, max_length: int = 10_000) -> int:
    """Shortest slope filter whose noise std is at most ``slope_threshold / z``.

    A slope of ``slope_threshold`` (the paper's '0' band is |slope| < 0.05 per
    second) is then ``z`` standard deviations from zero.  Uses the exact noise
    gain of :func:`~transcend_lab.signals.derivative.derivative_filter`; the
    closed form is ``N (N^2 - 1) >= 12 z^2 sigma^2 / (slope_threshold dt)^2``
    (docs/signals.md section 6).

    Examples
    --------
    >>> design_length(0.01)     # N (N^2 - 1) >= 10800: 22 * 483 < 10800 <= 23 * 528
    23
    """
    from ...signals.derivative import derivative_filter, noise_gain

    sigma = as_real(sigma, "sigma", positive=True)
    s_th = as_real(slope_threshold, "slope_threshold", positive=True)
    dt = as_real(dt, "dt", positive=True)
    z = as_real(z, "z", positive=True)
    limit = (s_th * dt / (z * sigma)) ** 2
    lo, hi = 2, 2
    while noise_gain(derivative_filter(hi)) > limit:
        lo, hi = hi, hi * 2
        if hi > max_length:
            raise ValueError(f"sigma: no filter up to {max_length} taps reaches the noise "
                             f"limit for sigma={sigma}")
    while lo < hi:  # the gain falls with N: bisect for the first N within the limit
        mid = (lo + hi) // 2
        if noise_gain(derivative_filter(mid)) > limit:
            lo = mid + 1
        else:
            hi = mid
    return int(lo)


# =========================================================================== GLR
def noisy_step(n: int, onset: int, snr: float, sigma: float = 1.0, mu0: float = 0.0,
               seed: int = 0) -> np.ndarray:
    """``n`` samples of ``mu0 + noise`` with the mean stepping by ``snr * sigma`` at ``onset``.

    ``onset`` is the index of the first changed sample (``onset >= n``: no change).

    Examples
    --------
    >>> x = noisy_step(6, 3, snr=2.0, sigma=1e-6)
    >>> (x / 1e-6).round(0).tolist()
    [0.0, -0.0, 1.0, 2.0, 1.0, 2.0]
    """
    n = as_int(n, "n", 1)
    if onset < 0:
        raise ValueError(f"onset must be >= 0, got {onset}")
    sigma = as_real(sigma, "sigma", positive=True)
    x = mu0 + np.random.default_rng(seed).normal(0.0, sigma, n)
    x[onset:] += snr * sigma
    return x


@dataclass(frozen=True)
class StepExample:
    """A noisy step and the GLR's verdict on it.

    Attributes
    ----------
    snr : float
        Jump in noise standard deviations.
    x : ndarray
        The signal (sigma = 1, mu0 = 0).
    onset : int
        True index of the first changed sample.
    result : GLRResult
        :func:`transcend_lab.signals.glr.glr` on ``x``.
    delay : int or None
        ``alarm - onset + 1`` samples (None: missed, or negative if the alarm
        came before the change, a false alarm).
    """

    snr: float
    x: np.ndarray
    onset: int
    result: object
    delay: int | None


def glr_step_examples(snrs: Sequence[float], threshold: float, window: int | None = None,
                      n: int = 500, onset: int = 200, seed: int = 0) -> list[StepExample]:
    """One seeded noisy step per SNR, all with the same noise draw, and the GLR on each.

    Using the same noise for every SNR isolates the effect of the SNR: the
    delay can only grow as the step shrinks (the paper's Fig. 2 statement).
    """
    from ...signals.glr import glr

    noise = noisy_step(n, n, 0.0, seed=seed)
    out = []
    for snr in snrs:
        x = noise.copy()
        x[onset:] += float(snr)
        res = glr(x, 0.0, 1.0, threshold, window=window)
        delay = None if res.alarm is None else int(res.alarm) - onset + 1
        out.append(StepExample(float(snr), x, onset, res, delay))
    return out


def _first_alarm(stream, threshold: float, window: int | None, chunk: int,
                 max_samples: int, detector) -> int | None:
    """Index of the first g_k >= threshold on a stream drawn chunk by chunk.

    With a finite window only the last ``window`` samples matter, so each new
    chunk is prefixed with them (statistics in the prefix are under-informed,
    never larger than the true ones, so they cannot cause a spurious alarm);
    with ``window=None`` the whole history is kept.
    """
    history = np.empty(0)
    offset = 0  # absolute index of history[0]
    while offset + history.size < max_samples:
        new = stream(min(chunk, max_samples - offset - history.size))
        x = np.concatenate((history, new))
        stat = detector(x)
        start = history.size
        hit = np.flatnonzero(stat[start:] >= threshold)
        if hit.size:
            return offset + start + int(hit[0])
        if window is None:
            history = x
        else:
            keep = min(window, x.size)
            offset += x.size - keep
            history = x[x.size - keep:]
    return None


def glr_run_lengths(threshold: float, window: int | None, reps: int, seed: int = 0,
                    chunk: int | None = None, max_samples: int = 10**7) -> np.ndarray:
    """Run lengths of the GLR on fault-free white noise (sigma = 1): samples to the first alarm.

    Returns
    -------
    ndarray of float, shape (reps,)
        First alarm index + 1 for each independent stream; ``inf`` when no
        alarm came within ``max_samples``.  The mean estimates ARL0 (compare
        ``glr_arl(threshold, window)``).
    """
    from ...signals.arl import glr_arl
    from ...signals.glr import glr

    reps = as_int(reps, "reps", 1)
    threshold = as_real(threshold, "threshold", positive=True)
    if chunk is None:
        chunk = int(min(max(1000, glr_arl(threshold, window)), 200_000))
    rng = np.random.default_rng(seed)
    out = np.empty(reps)

    def detector(x):
        return glr(x, 0.0, 1.0, threshold, window=window).statistic

    for i in range(reps):
        first = _first_alarm(lambda m: rng.normal(size=m), threshold, window, chunk,
                             max_samples, detector)
        out[i] = np.inf if first is None else first + 1
    return out


def arl_mc(thresholds: Sequence[float], window: int | None, reps: int, seed: int = 0) -> dict:
    """Monte-Carlo ARL0 at each threshold next to the theory ``glr_arl``.

    Returns
    -------
    dict of lists
        ``threshold``, ``arl_mc`` (mean run length), ``se`` (its standard
        error), ``arl_theory``, ``ratio`` (MC / theory), ``reps``, ``censored``
        (streams without an alarm within the cap, counted at the cap).
    """
    from ...signals.arl import glr_arl

    out: dict[str, list] = {k: [] for k in ("threshold", "arl_mc", "se", "arl_theory",
                                            "ratio", "reps", "censored")}
    for i, h in enumerate(thresholds):
        theory = float(glr_arl(float(h), window))
        cap = int(max(50 * theory, 10_000))
        rl = glr_run_lengths(float(h), window, reps, seed=seed + 1000 * i, max_samples=cap)
        censored = int(np.sum(~np.isfinite(rl)))
        rl = np.where(np.isfinite(rl), rl, cap)
        mean = float(rl.mean())
        out["threshold"].append(float(h))
        out["arl_mc"].append(mean)
        out["se"].append(float(rl.std(ddof=1) / math.sqrt(rl.size)))
        out["arl_theory"].append(theory)
        out["ratio"].append(mean / theory)
        out["reps"].append(int(reps))
        out["censored"].append(censored)
    return out


def median_arl_inflation(length: int, threshold: float = 9.4, window: int = 250,
                         samples: int = 10**6, seed: int = 0,
                         chunk: int = 500_000) -> dict[str, float]:
    """Monte-Carlo ``ARL_INFLATION``: false-alarm spacing after a median, over white-noise theory.

    White Gaussian noise is median-filtered (``length`` samples) and fed to the
    GLR (``window``, ``threshold`` h) with the exact long-run sigma of the
    filtered noise (from its autocovariances, which vanish beyond lag
    ``length - 1``).  An alarm starts a dead time of ``window`` samples (the
    GLR's memory, so one excursion counts once); the mean spacing of alarms
    estimates ARL0, divided by the white-noise design
    :func:`~transcend_lab.signals.arl.glr_arl` (docs/signals.md section 5).

    Parameters
    ----------
    length : int
        Odd median length (samples).
    threshold : float, default 9.4
        GLR threshold h.
    window : int, default 250
        GLR window (samples).
    samples : int
        Filtered samples in total, drawn in chunks of ``chunk``.
    seed : int
        Seed of ``numpy.random.default_rng``.

    Returns
    -------
    dict
        ``inflation`` (ARL0 measured / designed), ``se`` (its standard error,
        ``inflation / sqrt(alarms)``), ``alarms``, ``arl_mc``, ``arl_theory``,
        ``sigma`` (the long-run sigma used), ``samples``.

    Examples
    --------
    >>> r = median_arl_inflation(1, threshold=7.7, samples=400_000)
    >>> 0.6 < r["inflation"] < 1.6          # no filter: the white-noise theory holds
    True
    """
    from ...monitor.nominal import nominal_statistics
    from ...signals.arl import glr_arl
    from ...signals.glr import glr
    from ...signals.median import median_filter

    length = as_int(length, "length", 1)
    if length % 2 == 0:
        raise ValueError(f"length: expected an odd median length, got {length}")
    threshold = as_real(threshold, "threshold", positive=True)
    window = as_int(window, "window", 1)
    samples = as_int(samples, "samples", 1)
    chunk = as_int(chunk, "chunk", 10 * window)
    rng = np.random.default_rng(seed)
    # the monitor's own long-run sigma, exact at lags = length - 1 for a median of white noise
    _, sigma = nominal_statistics(median_filter(rng.normal(size=min(samples, 2_000_000)),
                                                length), lags=length - 1)
    alarms, total = 0, 0
    while total < samples:
        n = min(chunk, samples - total)
        x = median_filter(rng.normal(size=n), length)
        hits = np.flatnonzero(glr(x, 0.0, sigma, threshold, window=window).statistic
                              >= threshold)
        last = -window - 1
        for k in hits:
            if k - last > window:
                alarms += 1
                last = int(k)
        total += n
    theory = float(glr_arl(threshold, window))
    arl = total / alarms if alarms else math.inf
    infl = arl / theory
    return {"inflation": infl, "se": infl / math.sqrt(alarms) if alarms else math.inf,
            "alarms": alarms, "arl_mc": arl, "arl_theory": theory, "sigma": sigma,
            "samples": total}


def detection_delays(snr: float, threshold: float, reps: int, detector: str = "glr",
                     window: int | None = None, seed: int = 0,
                     max_samples: int = 10**6) -> np.ndarray:
    """Delays (samples, alarm included) of a detector on a change at the first sample.

    Zero-start: the mean is ``mu0 + snr`` from sample 0 on (sigma = 1), so the
    delay is the alarm index + 1 and there is no pre-change false alarm.

    Parameters
    ----------
    snr : float
        Jump in noise standard deviations (> 0).
    threshold : float
        Detector threshold.
    reps : int
        Independent runs.
    detector : {"glr", "cusum"}
        ``"glr"``: unknown jump (:func:`~transcend_lab.signals.glr.glr`);
        ``"cusum"``: the oracle two-sided CUSUM tuned to the true jump
        (:func:`~transcend_lab.signals.glr.cusum`).
    window : int or None
        GLR window (ignored by the CUSUM).

    Returns
    -------
    ndarray, shape (reps,)
        Delays; ``inf`` if no alarm within ``max_samples``.
    """
    from ...signals.glr import cusum, glr

    snr = as_real(snr, "snr", positive=True)
    threshold = as_real(threshold, "threshold", positive=True)
    reps = as_int(reps, "reps", 1)
    if detector == "glr":
        def stat(x):
            return glr(x, 0.0, 1.0, threshold, window=window).statistic
        win = window
    elif detector == "cusum":
        def stat(x):
            return cusum(x, 0.0, snr, 1.0, threshold).statistic
        win = None
    else:
        raise ValueError(f"detector must be 'glr' or 'cusum', got {detector!r}")
    rng = np.random.default_rng(seed)
    chunk = int(max(64, 4 * lorden_delay(snr, math.exp(threshold))))
    out = np.empty(reps)
    for i in range(reps):
        first = _first_alarm(lambda m: rng.normal(snr, 1.0, size=m), threshold,
                             win if detector == "glr" else None, chunk, max_samples, stat)
        out[i] = np.inf if first is None else first + 1
    return out


def lorden_delay(snr: float, arl0: float) -> float:
    """First-order lower bound on the delay at ARL0 ``arl0``: ``ln(arl0) / I``, I = snr^2 / 2.

    (Lorden 1971; Basseville & Nikiforov 1993, Sec. 5.2.)

    Examples
    --------
    >>> round(lorden_delay(1.0, 1e4), 2)
    18.42
    """
    snr, arl0 = as_real(snr, "snr", positive=True), as_real(arl0, "arl0", positive=True)
    return math.log(arl0) / (snr**2 / 2)


def delay_vs_snr(snrs: Sequence[float], arl0: float, window: int | None, reps: int,
                 seed: int = 0) -> dict:
    """Mean detection delay of the GLR and of the oracle CUSUM, both calibrated to ``arl0``.

    The GLR threshold is ``glr_threshold(arl0, window)``; the CUSUM threshold
    ``cusum_threshold(arl0, snr, 1.0)`` for the two-sided CUSUM that knows the
    jump, whose Siegmund delay ``cusum_arl(h, snr, 1.0, shift=snr)`` is listed
    as ``cusum_theory``.
    The oracle CUSUM is the optimal detector for a known jump (Moustakides
    1986), so its delay is the reference the GLR (which must estimate the jump)
    can approach but not beat on average.

    Returns
    -------
    dict of lists
        ``snr``, ``glr_threshold``, ``glr_delay`` (mean), ``glr_se``,
        ``cusum_threshold``, ``cusum_delay``, ``cusum_se``, ``cusum_theory``, ``lorden``
        (``ln(arl0) / I``), ``glr_over_cusum``.
    """
    from ...signals.arl import cusum_arl, cusum_threshold, glr_threshold

    h_glr = float(glr_threshold(arl0, window))
    out: dict[str, list] = {k: [] for k in ("snr", "glr_threshold", "glr_delay", "glr_se",
                                            "cusum_threshold", "cusum_delay", "cusum_se",
                                            "cusum_theory", "lorden", "glr_over_cusum")}
    for i, snr in enumerate(snrs):
        d_glr = detection_delays(snr, h_glr, reps, "glr", window, seed=seed + 2 * i)
        h_cu = float(cusum_threshold(arl0, snr, 1.0))
        d_cu = detection_delays(snr, h_cu, reps, "cusum", seed=seed + 2 * i + 1)
        out["snr"].append(float(snr))
        out["glr_threshold"].append(h_glr)
        out["glr_delay"].append(float(d_glr.mean()))
        out["glr_se"].append(float(d_glr.std(ddof=1) / math.sqrt(reps)))
        out["cusum_threshold"].append(h_cu)
        out["cusum_delay"].append(float(d_cu.mean()))
        out["cusum_se"].append(float(d_cu.std(ddof=1) / math.sqrt(reps)))
        out["cusum_theory"].append(float(cusum_arl(h_cu, snr, 1.0, shift=snr)))
        out["lorden"].append(lorden_delay(snr, arl0))
        out["glr_over_cusum"].append(float(d_glr.mean() / d_cu.mean()))
    return out

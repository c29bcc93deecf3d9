"""The least squares of one candidate: its residuals, the starting search, the fit.

:class:`_Problem` holds a candidate's residuals as a function of its size,
ramp, gauge and onset; :func:`candidate_fit` starts from a search over the
allowed sizes and ramps, then runs the trust-region fit
(docs/identification.md section 4).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.optimize import minimize_scalar

from ....diagnosis import identification as gid
from ..constants import PlantParams
from ..testbed.plant import outputs as _outputs
from .calibration import Calibration, _steady_near
from .fault_models import MIN_STUCK_OPENING, FaultModel
from .response import _response
from .settings import (
    _ONSET_GRID,
    _ONSET_LOCAL,
    _ONSET_WALL,
    _RAMP0,
    _WALL,
    BLOCK,
    CLOSING_BEFORE,
    CLOSING_FIT_SIMS,
    CLOSING_GAIN,
    CLOSING_GRID,
    CLOSING_MIN_OPEN,
    FIT_SIMS,
    FTOL,
    MODEL_UNCERTAINTY,
    PROFILE_ONSET_RANGE,
    SIGNALS,
    START_GAUGES,
    START_ITER,
    START_LEAK_RAMPS,
    START_RAMPS,
)
from .window import _Data

__all__ = ["CandidateFit", "CandidateStart", "candidate_fit", "candidate_start", "longer_ramps",
           "start_cost", "with_closing", "GAUGE_PRIOR"]


@dataclass(frozen=True)
class CandidateFit:
    """The fit of one candidate (what :func:`identify` reports, before ranking).

    Attributes
    ----------
    model : FaultModel
    fit : FitResult
        Parameters ``size`` (internal coordinate), ``ramp`` (if ramped) and
        ``onset``.
    size : float
        The estimate in ``model.size_unit``.
    ramp, onset : float
        [s].
    close : float or None
        A leak that closed again: seconds from its onset to the start of the
        closing (None: it stayed open through the window).
    prediction : ndarray
        (signals, samples) of the best fit.
    """

    model: FaultModel
    fit: gid.FitResult
    size: float
    ramp: float
    onset: float
    prediction: np.ndarray
    sims: int
    gauge: float = 0.0
    p_atm: float = math.nan
    dshift: float = 0.0          # d(size coordinate) / d(gauge) at the estimate
    theta: float = math.nan      # the size coordinate of ``size``
    close: float | None = None   # a leak closed again this long after its onset [s]
    problem: _Problem | None = field(default=None, repr=False, compare=False)

    @property
    def parameters(self) -> int:
        return len(self.fit.x)

    def fit_point(self, prob: _Problem) -> tuple[float, float, float, float, float | None]:
        """(size coordinate, ramp, onset, gauge, open time) of the fit, ``prob``'s coordinate."""
        return float(self.fit.x[0]), self.ramp, self.onset, self.gauge, self.close


#: Prior spread of the fitted atmospheric-pressure factor of a leak candidate (log):
#: +-20 % uniform has a standard deviation of 0.115.
GAUGE_PRIOR: float = 0.115


class _Problem:
    """Residuals of one candidate as a function of its fitted parameters.

    The vector is (size, [ramp], [gauge], [open], onset): ``ramp`` for faults
    that can ramp, ``gauge`` (the log factor on the atmospheric pressure, with
    a prior residual ``gauge / GAUGE_PRIOR``) for leaks, whose outflow and
    air-pocket compliance both depend on the gauge pressure
    (docs/identification.md section 4), ``open`` for a leak that may close
    again (``closing=True``: the seconds from its onset to the start of the
    closing, which takes the opening's ramp), and the onset relative to the
    start of its range.
    """

    def __init__(self, cal: Calibration, fm: FaultModel, data: _Data,
                 params: PlantParams | None = None, state: np.ndarray | None = None,
                 opening: float | None = None, closing: bool = False) -> None:
        self.cal, self.fm, self.data = cal, fm, data
        self.closing = bool(closing) and fm.kind == "leak"
        self.params = cal.params if params is None else params
        self.state = cal.state if state is None else state
        self.opening = cal.opening if opening is None else opening
        self.duration = data.window[1] - data.onset[0] + 2 * data.h
        self.gauge = fm.kind == "leak"
        self.cache: dict[tuple[float | None, ...], tuple[np.ndarray, np.ndarray]] = {}
        self.plants: dict[float, tuple[PlantParams, np.ndarray]] = {}
        self.budget: int | None = None      # simulations allowed before a fit must end
        # gauge pressure of the loop at the calibrated level [Pa]
        self.p_gauge = 0.5 * (cal.nominal["P1"] + cal.nominal["P2"]) * 1e3 - self.params.p_atm

    def shift(self, phi: float) -> float:
        """How far the gauge factor ``phi`` moves a leak's log area at a fixed drain rate.

        The air pocket drains at ``dP/dt = f / C`` with ``f ~ a sqrt(P - p_atm)`` and,
        at a fixed absolute level, ``C ~ p_atm / (P - p_atm)``: so
        ``log a + 1.5 log(P - p_atm) - log p_atm`` is what the first seconds fix.  The
        optimiser's size coordinate is that combination (equal to the log area at
        ``phi = 0``), which keeps size and gauge from trading off along a narrow
        curved valley.
        """
        if not self.gauge or phi == 0.0:
            return 0.0
        pg = self.p_gauge + self.params.p_atm * (1.0 - math.exp(phi))
        if pg <= 1e3 or self.p_gauge <= 1e3:
            return 0.0
        return phi - 1.5 * math.log(pg / self.p_gauge)

    def dshift(self, phi: float) -> float:
        """d shift / d phi (0 for faults without a gauge)."""
        if not self.gauge:
            return 0.0
        e = self.params.p_atm * math.exp(phi)
        pg = self.p_gauge + self.params.p_atm - e
        return 1.0 + 1.5 * e / pg if pg > 1e3 else 1.0

    def plant(self, phi: float) -> tuple[PlantParams, np.ndarray]:
        """The model with its atmospheric pressure times ``exp(phi)`` at the same levels.

        The cold air volume is re-solved so that the absolute top-tank pressure
        stays (Boyle: ``P V_air = p_atm V_air_cold``, with the same expansion
        volume ``V_air_cold - V_air``), then the steady state.
        """
        key = round(float(phi), 12)
        if key not in self.plants:
            if key == 0.0:
                self.plants[key] = (self.params, self.state)
            else:
                p = self.params
                o = _outputs(self.state, p)
                p_top = float(o["P_top"]) * 1e3
                v_air = float(o["V_air_L"]) * 1e-3
                p_atm = p.p_atm * math.exp(phi)
                if p_top - p_atm < 1e3:
                    raise RuntimeError("gauge: the top tank would be below atmospheric")
                v_cold = p_top * (p.V_air_cold - v_air) / (p_top - p_atm)
                q = replace(p, p_atm=p_atm, V_air_cold=v_cold)
                try:
                    y, _ = _steady_near(q, self.state)
                except ValueError as exc:
                    raise RuntimeError(str(exc)) from None
                self.plants[key] = (q, y)
        return self.plants[key]

    def response(self, theta: float, ramp: float, phi: float = 0.0,
                 close: float | None = None) -> tuple[np.ndarray, np.ndarray]:
        if close is not None and close >= self.duration:
            close = None                      # closes after the window: stays open
        key = (round(float(theta), 12), round(float(ramp), 12), round(float(phi), 12),
               None if close is None else round(float(max(close, ramp)), 12))
        if key not in self.cache:
            if self.budget is not None and len(self.cache) >= self.budget:
                raise gid.BudgetExceeded
            size = self.fm.from_internal(theta + self.shift(phi))
            p, y = self.plant(phi)
            self.cache[key] = _response(p, y, self.fm, size, ramp, self.duration,
                                        self.data.h, self.opening, close)
        return self.cache[key]

    def predict(self, theta: float, ramp: float, onset: float, phi: float = 0.0,
                close: float | None = None) -> np.ndarray:
        tau, dev = self.response(theta, ramp, phi, close)
        d = self.data
        rel = d.t - onset
        return np.array([d.mu[i] + np.interp(rel, tau, dev[i], left=0.0)
                         for i in range(len(SIGNALS))])

    def weighted(self, pred: np.ndarray) -> np.ndarray:
        return self.data.residuals(pred)

    def split(self, x: np.ndarray) -> tuple[float, float, float, float, float | None]:
        """(size coordinate, ramp, onset, gauge, open time) of an optimiser vector.

        The vector holds the size coordinate, ``log(ramp + 0.05 s)`` for a
        fault that can ramp, the gauge factor for a leak, the open time of a
        leak that may close again (else None), and the *middle* of
        the ramp relative to the start of the onset range: the data fix the
        middle of a ramp well and its length less, so this keeps the fit
        well conditioned (onset and length alone trade off along a diagonal
        valley).
        """
        x = [float(v) for v in x]
        theta = x.pop(0)
        ramp = max(math.exp(x.pop(0)) - _RAMP0, 0.0) if self.fm.ramped else 0.0
        phi = x.pop(0) if self.gauge else 0.0
        close = x.pop(0) if self.closing else None
        return theta, ramp, x[0] + self.data.onset[0] - 0.5 * ramp, phi, close

    def vector(self, theta: float, ramp: float, onset: float, phi: float,
               close: float | None = None) -> np.ndarray:
        """The optimiser vector of (size coordinate, ramp, onset, gauge, open time)."""
        ramp = ramp if self.fm.ramped else 0.0
        v = [theta] + ([math.log(ramp + _RAMP0)] if self.fm.ramped else []) + (
            [phi] if self.gauge else [])
        if self.closing:
            v.append(self.duration if close is None else float(close))
        return np.array(v + [onset + 0.5 * ramp - self.data.onset[0]], float)

    def residuals(self, x: np.ndarray) -> np.ndarray:
        """Data residuals, then the gauge prior (leaks) and the onset-range walls."""
        theta, ramp, onset, phi, close = self.split(x)
        lo, hi = self.data.onset
        extra = [phi / GAUGE_PRIOR] if self.gauge else []
        extra += [max(lo - onset, 0.0) / _ONSET_WALL, max(onset - hi, 0.0) / _ONSET_WALL]
        try:
            r = self.weighted(self.predict(theta, ramp, max(onset, lo - 1.0), phi, close))
        except RuntimeError:   # the plant cannot be integrated there: a wall for the fit
            r = np.full(self.data.ybar.size, _WALL)
        return np.concatenate([r, extra])

    def best_onset(self, theta: float, ramp: float, phi: float = 0.0,
                   near: float | None = None, close: float | None = None) -> float:
        """The best onset in its whole range, or within 0.1 s of ``near``."""
        d = self.data
        lo, hi = d.onset
        if near is not None:
            lo, hi = max(lo, near - _ONSET_LOCAL), min(hi, near + _ONSET_LOCAL)
        return gid.best_shift(
            lambda s: self.weighted(self.predict(theta, ramp, s, phi, close)),
            lo, hi, _ONSET_GRID if near is None else _ONSET_GRID / 4,
            grid_cost=lambda g: self.onset_costs(theta, ramp, g, phi, close))

    def onset_costs(self, theta: float, ramp: float, onsets: np.ndarray, phi: float = 0.0,
                    close: float | None = None) -> np.ndarray:
        """Sum of squared data residuals at each of ``onsets``: :meth:`predict` for all at once."""
        d = self.data
        on = np.asarray(onsets, float)
        m = _interleave(d.t, on)
        if m > 1:   # onsets a sample time / m apart: m interleaved series, each a sample apart
            out = np.empty(on.size)
            for c in range(m):
                out[c::m] = self.onset_costs(theta, ramp, on[c::m], phi, close)
            return out
        tau, dev = self.response(theta, ramp, phi, close)
        lagged = _lags(d.t, on, d.starts)
        rel = None
        out = np.zeros(on.size)
        for i in range(len(SIGNALS)):
            if lagged is not None:
                # onsets one sample apart: every onset's prediction is the same series
                # moved by whole samples, so one interpolation and its running sum give
                # every block sum, less the few samples left out as spikes (the same
                # numbers as below, to rounding)
                q = np.interp(lagged[0], tau, dev[i], left=0.0)
                c = np.concatenate([[0.0], np.cumsum(q)])
                s = c[lagged[2]] - c[lagged[1]]
                drop = np.flatnonzero(~d.keep[i])
                if drop.size:
                    k = np.arange(on.size)[:, None]
                    blk = np.searchsorted(d.starts, drop, side="right") - 1
                    np.add.at(s, (k, blk[None, :]), -q[drop[None, :] + (on.size - 1) - k])
                r = (d.ybar[i] - d.mu[i] - s / np.maximum(d.count[i], 1)) * d.weight[i]
            else:
                if rel is None:
                    rel = d.t[None, :] - on[:, None]
                pred = d.mu[i] + np.interp(rel, tau, dev[i], left=0.0)
                s = np.add.reduceat(np.where(d.keep[i], pred, 0.0), d.starts, axis=1)
                r = (d.ybar[i] - s / np.maximum(d.count[i], 1)) * d.weight[i]
            out += np.sum(r * r, axis=1)
        return out

    def parameters(self, theta0: float, ramp0: float, onset0: float, phi0: float = 0.0,
                   close0: float | None = None) -> list[gid.Parameter]:
        fm = self.fm
        lo, hi = sorted((fm.to_internal(fm.lower), fm.to_internal(fm.upper)))
        span = hi - lo
        logc = fm.kind in ("leak", "factor") or fm.field == "x_stuck"
        par = [gid.Parameter("size", lo, hi, theta0, 0.5 if logc else 0.1 * span)]
        if fm.ramped:
            rmax = max(self.data.window[1] - self.data.onset[0], 0.1)
            par.append(gid.Parameter("ramp", math.log(_RAMP0), math.log(rmax + _RAMP0),
                                     math.log(min(ramp0, rmax) + _RAMP0), 0.5))
        else:
            rmax = 0.0
        if self.gauge:   # within the +-20 % tolerance of the atmospheric pressure
            lo_g, hi_g = math.log(1.0 - MODEL_UNCERTAINTY), math.log(1.0 + MODEL_UNCERTAINTY)
            par.append(gid.Parameter("gauge", lo_g, hi_g, min(max(phi0, lo_g), hi_g),
                                     GAUGE_PRIOR))
        if self.closing:   # from the end of the fastest opening to past the window
            c0 = self.duration if close0 is None else float(close0)
            par.append(gid.Parameter("open", _RAMP0, self.duration,
                                     min(max(c0, _RAMP0), self.duration), 0.1))
        o0, o1 = self.data.onset
        mid = onset0 + 0.5 * (ramp0 if fm.ramped else 0.0) - o0
        par.append(gid.Parameter("middle", 0.0, o1 - o0 + 0.5 * rmax + 1e-9,
                                 min(max(mid, 0.0), o1 - o0 + 0.5 * rmax), 0.05))
        return par


def _even_step(x: np.ndarray) -> float | None:
    """The step of evenly spaced, increasing ``x`` (within 1e-9 of it), else None."""
    if x.size < 2:
        return None
    step = (x[-1] - x[0]) / (x.size - 1)
    if not step > 0 or np.abs(x - (x[0] + step * np.arange(x.size))).max() > 1e-9 * step:
        return None
    return float(step)


def _interleave(t: np.ndarray, onsets: np.ndarray) -> int:
    """``m`` (2 to 8) when the onsets are evenly spaced by the sample time of ``t`` / m
    and every one of the m interleaved series has at least two onsets, else 1."""
    dt, step = _even_step(t), _even_step(onsets)
    if dt is None or step is None:
        return 1
    m = int(round(dt / step))
    return m if 2 <= m <= 8 and onsets.size >= 2 * m and abs(m * step - dt) <= 1e-9 * dt else 1


def _lags(t: np.ndarray, onsets: np.ndarray, starts: np.ndarray
          ) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """For onsets spaced by the sample time of ``t`` (both uniform): the times since the
    first onset of the merged series, and the running-sum indices of each onset's blocks.

    ``t[j] - onsets[k]`` is then ``t[0] - onsets[0] + (j - k) dt``: a function of
    ``j - k`` alone.  Returns None when the spacing differs (then every onset is
    interpolated on its own).
    """
    n, k = t.size, onsets.size
    dt, step = _even_step(t), _even_step(onsets)
    if dt is None or step is None or abs(step - dt) > 1e-9 * dt:
        return None
    rel = (t[0] - onsets[0]) + dt * np.arange(-(k - 1), n)
    shift = (k - 1) - np.arange(k)[:, None]
    ends = np.append(starts[1:], n)
    return rel, starts[None, :] + shift, ends[None, :] + shift


def _start_sizes(fm: FaultModel) -> list[float]:
    """Sizes spread over the allowed range (log-spaced where the coordinate is a log)."""
    if fm.kind == "leak":
        return [0.7, 2.0, 5.0, 12.0]
    if fm.kind == "factor":
        return [1.3, 2.5, 8.0, 30.0] if fm.upper > 1 else [0.8, 0.5, 0.2, 0.05]
    lo, hi = fm.lower, fm.upper
    far, near = (lo, hi) if fm.nominal >= hi - 1e-12 else (hi, lo)
    if fm.field == "x_stuck":   # geometric towards the far end
        if far < near:   # stuck closed: towards the bleed hole, then the range's end
            hole = max(far, (1.0 - MODEL_UNCERTAINTY) * far / MIN_STUCK_OPENING)
            scan = [near * (hole / near) ** q for q in (0.15, 0.35, 0.6, 1.0)]
            return scan + [far] if hole > far else scan
        return [near * (far / near) ** q for q in (0.15, 0.35, 0.6, 1.0)]
    return [near + (far - near) * q for q in (0.15, 0.35, 0.6, 1.0)]


def _start(prob: _Problem) -> tuple[float, float, float, float]:
    """Starting size coordinate, ramp, onset and gauge of a fit.

    1. a scan of sizes over the allowed range, the ramp at 0.5 s, and for a
       fault that ramps a bounded 1-D search of the size at that ramp;
    2. at that size, the ramps of :data:`START_RAMPS` (a fast valve, a
       clog building up, a fan spinning down);
    3. a bounded 1-D search of the size at the best ramp (if it is another);
    4. for a leak, the gauge factors of :data:`START_GAUGES` at that size, and
       if one is better, the size search again there (size and gauge trade
       off: a lower atmospheric pressure needs a smaller hole);
    5. the onset over its whole range at the new size: if it lies in another
       basin of the water-hammer oscillation and fits better, steps 3 and 4
       once more from there (the scan's coarse sizes can pick the wrong basin,
       and the result then depended on where the window started);
    6. for a leak, the opening times of :data:`START_LEAK_RAMPS` once more at
       the refined size and gauge, and if one is better, the size search again
       there: compared at the scan's coarse size a step could win over the
       valve's 0.5 s travel, and from a step the fit cannot leave the flat of
       ramps shorter than a block (so a step is not chosen here).

    :func:`candidate_start` then tries ramps longer than the longest of
    step 2 if that one won (:func:`longer_ramps`).

    The onset of every trial is found by a grid search (it needs no
    simulation): over its whole range in the scan and, where that range is at
    most :data:`~.settings.PROFILE_ONSET_RANGE` long, in the size searches too
    (size and onset trade off: a leak scanned a third too large starts late,
    and a size search held near that onset walked back 0.4 s per pass and
    ended at chi2 6800 for a start of 350 on 380 residuals); near the scan's
    best onset otherwise.

    Size and ramp trade off along a narrow valley (a smaller change over a
    longer ramp): at a scan size a few per cent off, the longest ramp fits
    best and the fit then stays in that valley, so the size is refined before
    the ramps are compared (docs/identification.md section 4: a jammed
    thermostat on its exact plant ended at chi2 3104 instead of about 1400).
    """
    fm = prob.fm
    seen: dict[tuple[float, float, float], float] = {}

    def cost(th: float, ramp: float, near: float | None = None, phi: float = 0.0) -> float:
        on = prob.best_onset(th, ramp, phi, near=near)
        seen[(th, ramp, phi)] = on
        r = prob.residuals(prob.vector(th, ramp, on, phi))
        return float(r[:prob.data.ybar.size] @ r[:prob.data.ybar.size])

    leak = fm.kind == "leak"
    ramp0 = 0.0 if leak or not fm.ramped else 0.5
    grid = [fm.to_internal(min(max(s, fm.lower), fm.upper)) for s in _start_sizes(fm)]
    costs = [cost(th, ramp0) for th in grid]
    i = int(np.argmin(costs))
    th0, c_best = grid[i], costs[i]
    lo_b, hi_b = sorted((fm.to_internal(fm.lower), fm.to_internal(fm.upper)))
    # the neighbours of the best scan size, or the range's ends; the scan runs from the
    # nominal size outwards, so downwards for a fault that lowers its parameter
    edge_before, edge_after = (lo_b, hi_b) if grid[-1] >= grid[0] else (hi_b, lo_b)
    a, b = sorted((grid[i - 1] if i > 0 else edge_before,
                   grid[i + 1] if i + 1 < len(grid) else edge_after))
    ramp, near = ramp0, seen[(th0, ramp0, 0.0)]

    # size and onset trade off (a larger leak a little later): the size search takes each
    # trial's best onset over the whole range where that is short, else near the scan's
    lo_on, hi_on = prob.data.onset
    whole = hi_on - lo_on <= PROFILE_ONSET_RANGE

    def size_search(phi: float, th: float, c0: float) -> tuple[float, float]:
        res = minimize_scalar(lambda t: cost(t, ramp, None if whole else near, phi),
                              bounds=(a, b),
                              method="bounded",
                              options={"xatol": 0.01 * (b - a), "maxiter": START_ITER})
        return (float(res.x), float(res.fun)) if res.fun < c0 else (th, c0)

    searched = False
    if fm.ramped:
        if not leak and b > a:   # 1. the size at the scan's ramp first (the valley)
            th0, c_best = size_search(0.0, th0, c_best)
            near, searched = seen.get((th0, ramp, 0.0), near), True
        rmax = prob.data.window[1] - prob.data.onset[0]
        for rp in (START_LEAK_RAMPS if leak else START_RAMPS):
            if rp < rmax:
                c = cost(th0, rp)
                if c < c_best:
                    c_best, ramp = c, rp
        if ramp != ramp0:
            near, searched = seen[(th0, ramp, 0.0)], False
    phi0 = 0.0
    for k in range(2):   # 5. once more if the size moved the best onset to another basin
        if b > a and not (k == 0 and searched):
            th0, c_best = size_search(phi0, th0, c_best)
        if prob.gauge:
            phi1 = phi0
            for g in START_GAUGES:
                c = cost(th0, ramp, near, g)
                if c < c_best:
                    phi1, c_best = g, c
            if phi1 != phi0:
                phi0 = phi1
                if b > a:
                    th0, c_best = size_search(phi0, th0, c_best)
        on = prob.best_onset(th0, ramp, phi0)
        if abs(on - seen.get((th0, ramp, phi0), near)) <= _ONSET_LOCAL:
            break
        c = cost(th0, ramp, on, phi0)
        if not c < c_best:
            break
        near, c_best = on, c
    if leak and fm.ramped:   # 6. a leak's opening times again, at the refined size, gauge
        ramp1 = ramp
        for rp in START_LEAK_RAMPS:   # not back to a step: its fit cannot leave it
            if rp != ramp and rp < rmax:
                c = cost(th0, rp, None if whole else near, phi0)
                if c < c_best:
                    c_best, ramp1 = c, rp
        if ramp1 != ramp:
            ramp = ramp1
            near = seen[(th0, ramp, phi0)]
            if b > a:
                th0, c_best = size_search(phi0, th0, c_best)
    return th0, ramp, seen.get((th0, ramp, phi0), near), phi0


@dataclass(frozen=True)
class CandidateStart:
    """A candidate's starting point (:func:`candidate_start`), ready for :func:`candidate_fit`.

    ``problem`` keeps the simulations of the starting search, so the fit that
    follows reuses them; ``cost`` is the sum of squared data residuals there.
    """

    problem: _Problem
    start: tuple[float, float, float, float]
    cost: float


def candidate_start(cal: Calibration, fm: FaultModel, data: _Data, *,
                    longer: bool = True) -> CandidateStart:
    """The starting search of :func:`candidate_fit`, and its cost, done once.

    ``longer=False`` leaves out :func:`longer_ramps`, which :func:`identify`
    applies only to the candidates not hopeless next to the best start.
    """
    prob = _Problem(cal, fm, data)
    th0, rp0, on0, ph0 = _start(prob)
    r = prob.residuals(prob.vector(th0, rp0, on0, ph0))[:data.ybar.size]
    start = CandidateStart(prob, (th0, rp0, on0, ph0), float(r @ r))
    return longer_ramps(start) if longer else start


def longer_ramps(start: CandidateStart) -> CandidateStart:
    """``start`` with ramps longer than :data:`START_RAMPS`, if the longest of those won.

    A fault still building up when the window ends needs a ramp as long as the
    window, and from the longest starting ramp the trust region would walk the
    curved valley of size and ramp a few per cent per simulation.  A best
    ramp at the end of those tried says their bracket is too short: so ramps
    twice as long, up to the window's length, each with a bounded search of
    the size between the last one and the end of its range (a longer ramp
    reaches a given size later), for as long as the cost falls
    (docs/identification.md section 4, "A fault still building up").  A leak,
    a step fault or another winning ramp leave ``start`` as it is.
    """
    prob = start.problem
    fm, d = prob.fm, prob.data
    th0, ramp, on0, phi0 = start.start
    rmax = d.window[1] - d.onset[0]
    tried = [rp for rp in START_RAMPS if rp < rmax]
    if fm.kind == "leak" or not fm.ramped or not tried or ramp != tried[-1]:
        return start
    # the end of the allowed range away from the nominal size (as in the scan)
    edge = fm.to_internal(fm.lower if fm.nominal >= fm.upper - 1e-12 else fm.upper)
    n = d.ybar.size

    def cost(th: float, rp: float, near: float | None) -> tuple[float, float]:
        on = prob.best_onset(th, rp, near=near)
        r = prob.residuals(prob.vector(th, rp, on, 0.0))[:n]
        return float(r @ r), on

    best, c_best, moved = (th0, ramp, on0), start.cost, False
    while ramp < rmax:
        rp = min(2.0 * ramp, rmax)
        lo_s, hi_s = sorted((th0, edge))
        if not hi_s > lo_s:
            break
        near = prob.best_onset(th0, rp)      # over the whole range once, then near it
        res = minimize_scalar(lambda t, rp=rp, near=near: cost(t, rp, near)[0],
                              bounds=(lo_s, hi_s), method="bounded",
                              options={"xatol": 0.01 * (hi_s - lo_s), "maxiter": START_ITER})
        if not res.fun < c_best:
            break
        th0, ramp = float(res.x), rp
        c_best, on = cost(th0, ramp, near)
        best, moved = (th0, ramp, on), True
    if not moved:
        return start
    th0, ramp, on = best
    c_all, on_all = cost(th0, ramp, None)    # the onset's other basins, at the new point
    if c_all < c_best:
        c_best, on = c_all, on_all
    return CandidateStart(prob, (th0, ramp, on, phi0), c_best)


def start_under(cal: Calibration, fm: FaultModel, data: _Data, start: CandidateStart
                ) -> CandidateStart:
    """``start``'s point under another model ``cal`` (one simulation), as a start there."""
    prob = _Problem(cal, fm, data)
    r = prob.residuals(prob.vector(*start.start))[:data.ybar.size]
    return CandidateStart(prob, start.start, float(r @ r))


def candidate_fit(cal: Calibration, fm: FaultModel, data: _Data, *, sims: int | None = FIT_SIMS,
                  max_nfev: int = 60, start: CandidateStart | None = None,
                  closing: bool = True) -> CandidateFit:
    """Least squares of one candidate: a starting search, then a trust-region fit.

    Parameters
    ----------
    cal, fm, data
        The calibrated model, the candidate and the fitted window.
    sims : int or None
        Plant simulations the trust-region fit may run after the start (its
        Jacobians included; a change of onset needs none; default
        :data:`~.settings.FIT_SIMS`, what :func:`identify` uses); 0 keeps the
        start, with its Jacobian; None: no limit.

    start : CandidateStart, optional
        The starting search already done (:func:`candidate_start`, same
        ``cal``, ``fm`` and ``data``); without it, it is done here.
    closing : bool
        For a leak, also try it as closing again inside the window
        (:func:`with_closing`); :func:`identify` does that after every open
        fit, for the leaks not hopeless next to the best of them.

    After the fit the onset is searched once more, since the water-hammer
    oscillation gives the cost one basin per period.
    """
    if start is None:
        start = candidate_start(cal, fm, data)
    prob = start.problem
    th0, rp0, on0, ph0 = start.start
    cf = _trust_region(prob, (th0, rp0, on0, ph0, None), sims, max_nfev)
    if closing and sims != 0:
        cf = with_closing(cal, data, cf, sims=sims, max_nfev=max_nfev)
    return cf


def with_closing(cal: Calibration, data: _Data, cf: CandidateFit, *, sims: int | None = FIT_SIMS,
                 max_nfev: int = 60) -> CandidateFit:
    """``cf``, or the same leak fitted as closing again, whichever has the lower AIC.

    The closing (:func:`_closing_fit`) adds the open time as a parameter, so
    it must lower chi2 by more than 2 to be kept.  Faults other than leaks,
    and fits without their problem, come back unchanged.
    """
    if cf.model.kind != "leak" or cf.problem is None:
        return cf
    closed = _closing_fit(cal, cf.model, data, cf.problem, cf, sims, max_nfev)
    if closed is not None and (gid.aic(closed.fit.chi2, closed.parameters)
                               < gid.aic(cf.fit.chi2, cf.parameters)):
        return closed
    return cf


def _trust_region(prob: _Problem, x: tuple[float, float, float, float, float | None],
                  sims: int | None, max_nfev: int) -> CandidateFit:
    """The trust-region fit of ``prob`` from ``x`` (``sims=0``: ``x`` with its Jacobian)."""
    fm = prob.fm
    par = prob.parameters(*x)
    x0 = prob.vector(*x)
    if sims == 0:
        r0 = prob.residuals(x0)
        stub = gid.FitResult(tuple(p.name for p in par), x0, r0, np.zeros((r0.size, x0.size)),
                             float(r0 @ r0), 1, False, "start only", (),
                             np.array([p.lower for p in par]), np.array([p.upper for p in par]))
        fit = gid.jacobian_at(prob.residuals, stub, x0, scale=[p.scale for p in par])
    else:
        prob.budget = None if sims is None else len(prob.cache) + sims
        fit = gid.fit_least_squares(prob.residuals, par, max_nfev=max_nfev, xtol=1e-6,
                                    ftol=FTOL)
        prob.budget = None
    theta, ramp, onset, phi, close = prob.split(fit.x)
    if sims != 0:
        on2 = prob.best_onset(theta, ramp, phi, close=close)
        if abs(on2 - onset) > 1e-4:
            moved = gid.jacobian_at(prob.residuals, fit,
                                    prob.vector(theta, ramp, on2, phi, close),
                                    scale=[p.scale for p in par])
            if moved.chi2 < fit.chi2:
                fit = moved
                theta, ramp, onset, phi, close = prob.split(fit.x)
    pred = prob.predict(theta, ramp, onset, phi, close)
    if close is not None and close >= prob.duration - 1e-9:
        close = None
    return CandidateFit(fm, fit, fm.from_internal(theta + prob.shift(phi)), ramp, onset, pred,
                        len(prob.cache), phi, prob.plant(phi)[0].p_atm, prob.dshift(phi),
                        theta + prob.shift(phi), close, prob)


def _closing_fit(cal: Calibration, fm: FaultModel, data: _Data, prob: _Problem,
                 cf: CandidateFit, sims: int | None, max_nfev: int) -> CandidateFit | None:
    """The leak fitted once more as a valve that closed again inside the window.

    The open time is hard to start: a misplaced closing leaves a level offset
    for the rest of the window, so the cost has a narrow valley in it, and an
    open leak fitted to one that closed is no guide to its size.  Two kinds
    of trial points, then the best of them:

    1. open times spaced geometrically over :data:`CLOSING_GRID` points
       between the end of a valve's opening and the end of the window, each
       with the size that fits best there: the drain is nearly proportional
       to the hole's area, so the area's least-squares factor comes in closed
       form (variable projection), once and after a secant step (three
       simulations per point; the onset needs none);
    2. where the open leak's residuals bend (:func:`_hinge`), the open leak
       fitted again on the window up to the bend, where it was open
       (:data:`CLOSING_FIT_SIMS` simulations), and open times from
       :data:`CLOSING_BEFORE` seconds before the bend to one block after it.

    If the best trial lowers chi2 by more than :data:`CLOSING_GAIN`, a
    trust-region fit with the open time as a fifth parameter follows from it,
    with twice the simulations of the open leak's fit (docs/identification.md
    section 4).  None when the window leaves no room,
    the open leak already fits to the noise (chi2 at most twice the
    residuals' count) or nothing is gained.
    """
    if sims == 0 or cf.fit.chi2 <= 2.0 * data.ybar.size:
        return None
    theta0, ramp0, onset0, phi0, _ = cf.fit_point(prob)
    first = min(ramp0, START_LEAK_RAMPS[0]) + CLOSING_MIN_OPEN
    last = data.window[1] - onset0 - CLOSING_MIN_OPEN
    if last <= first:
        return None
    closing = _Problem(cal, fm, data, closing=True)
    closing.plants = prob.plants
    lo_t, hi_t = sorted((fm.to_internal(fm.lower), fm.to_internal(fm.upper)))
    n = data.ybar.size
    trials: list[tuple[float, float, float, float, float, float]] = []

    def trial(th: float, ramp: float, phi: float, c: float, near: float | None = None
              ) -> None:
        on = closing.best_onset(th, ramp, phi, near=near, close=c)
        r = closing.residuals(closing.vector(th, ramp, on, phi, c))[:n]
        trials.append((float(r @ r), th, ramp, on, phi, c))

    # 1. the grid, from a valve's opening at the calibrated gauge (an open leak fitted to
    # one that closed spreads its opening and moves the gauge to mimic the stop)
    theta, ramp = theta0 + prob.shift(phi0), min(ramp0, START_LEAK_RAMPS[0])

    def log_factor(th: float, c: float) -> float:
        on = closing.best_onset(th, ramp, 0.0, close=c)
        d = data.block_means(closing.predict(th, ramp, on, 0.0, c)) - data.mu[:, None]
        w2 = data.weight ** 2
        den = float(np.sum(w2 * d * d))
        k = float(np.sum(w2 * d * (data.ybar - data.mu[:, None]))) / den if den > 0 else 1.0
        return math.log(min(max(k, 0.04), 25.0))

    for c in np.geomspace(first, last, CLOSING_GRID):
        g0 = log_factor(theta, float(c))
        th1 = min(max(theta + g0, lo_t), hi_t)
        g1 = log_factor(th1, float(c))
        if abs(g1) > 1e-3 and abs(g0 - g1) > 1e-9:   # the secant step
            th1 = min(max(th1 - g1 * (th1 - theta) / (g1 - g0), lo_t), hi_t)
        trial(th1, ramp, 0.0, float(c))
    # 2. the bend of the open leak's residuals
    bend = _hinge(data, cf.prediction)
    if bend is not None and onset0 + first < bend < data.window[1] - BLOCK:
        early = _Problem(cal, fm, data.until(bend))
        early.plants = prob.plants
        x = early.split(_trust_region(early, (theta0, ramp0, onset0, phi0, None),
                                      CLOSING_FIT_SIMS, max_nfev).fit.x)
        for c in np.linspace(bend - CLOSING_BEFORE, bend + BLOCK, CLOSING_GRID) - x[2]:
            if c > x[1]:
                trial(x[0], x[1], x[3], float(c), near=x[2])
    chi2, th, ramp, on, phi, close = min(trials)
    if not chi2 < cf.fit.chi2 - CLOSING_GAIN:
        return None
    # the valley is narrow and curved: the fit needs more steps than the open leak's
    return _trust_region(closing, (th, ramp, on, phi, close),
                         None if sims is None else 2 * sims, max_nfev)


def _hinge(data: _Data, prediction: np.ndarray) -> float | None:
    """Where the residuals of a fit bend: the break of a hinge fitted to each signal.

    Every signal's weighted block residuals against ``prediction`` are fitted
    by ``a + b max(t - t_b, 0)`` (least squares, ``t_b`` on the block grid,
    one ``t_b`` for all signals); returns the best ``t_b`` [s], or None for a
    window too short.  A leak fitted as open that in fact closed leaves such a
    bend where the pressures stop falling.
    """
    r = (data.ybar - data.block_means(prediction)) * data.weight
    t = data.t[data.starts]
    if t.size < 6:
        return None
    best = (math.inf, None)
    for j in range(2, t.size - 2):
        a = np.column_stack([np.ones_like(t), np.maximum(t - t[j], 0.0)])
        coef, *_ = np.linalg.lstsq(a, r.T, rcond=None)
        sse = float(np.sum((r.T - a @ coef) ** 2))
        if sse < best[0]:
            best = (sse, float(t[j]))
    return best[1]


def start_cost(cal: Calibration, fm: FaultModel, data: _Data) -> float:
    """Sum of squared data residuals at the starting point of :func:`candidate_fit`."""
    return candidate_start(cal, fm, data).cost

"""The goal estimate refined during the movement.

The paper estimates the goal once, from a window that ends `latency` before the motion onset.
The movement that follows says more about the goal: a throw to 3 m accelerates harder than one
to 1 m. A refined estimator keeps estimating after the onset. Every `every_ms` (10 ms by
default), up to `horizon_ms` after the onset, model ``j`` (due ``tau_j = (j + 1) every_ms``
after the onset) maps the onset's features ``psi_0`` and the features of the latest window
``psi_t`` (the `window_ms` ending `REFINE_LAG_MS` = 20 ms before that tick: EMG reaches a live
loop after its robot sample, and read 20 ms old it has been filled in) to

    ``y_j = c0_j' psi_0 + ct_j' psi_t + d_j``,

an affine map of 24 features. It is fitted like the paper's onset estimator (PLS on one
direction, `GoalEstimator`) on the training throws' features at the same tick. The Rust
controller evaluates the maps online (`AssistController`'s ``refinement``). It moves the blend
weights toward each new estimate, no faster than ``max_weight_rate`` bank positions per second
(`DEFAULT_MAX_WEIGHT_RATE` = 5: a full swing between two policies in 200 ms, longer than the
PAM's 80 ms rise lag). After the last model the estimate stays.

Why it stops at `horizon_ms` (200 ms by default): a weight change acts on the arm only through
the PAM's pressure lag (80 ms rising) and the rate cap. So an estimate made later than about
half-way through a 400 ms throw can barely change the release.

The online estimates equal `Refinement.predict` on the recorded trial (tested to 1e-9). A
trial that ends (release) before model ``j`` falls due never gets estimate ``j``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import _validation as v
from ._core import DEFAULT_LATENCY_MS, DEFAULT_MAX_WEIGHT_RATE, DEFAULT_REFINE_EVERY_MS, DEFAULT_WINDOW_MS, REFINE_LAG_MS
from .emg import ONSET_THRESHOLD
from .estimator import GoalEstimator
from .features import N_FEATURES, _features, feature_window
from .trials import Trial

#: How long after the onset the estimate keeps refining (ms), by default.
DEFAULT_HORIZON_MS = 200.0


def refinement_times(every_ms: float = DEFAULT_REFINE_EVERY_MS, horizon_ms: float = DEFAULT_HORIZON_MS) -> np.ndarray:
    """The times after the onset (ms) at which the models fall due: ``every, 2 every, ...,
    <= horizon``."""
    every, horizon = v.positive(every_ms, "every_ms"), v.positive(horizon_ms, "horizon_ms")
    return every * np.arange(1, math.floor(horizon / every + 1e-9) + 1)


def movement_features(trial: Trial, tau_ms: float, latency_ms: float = DEFAULT_LATENCY_MS, window_ms: float = DEFAULT_WINDOW_MS,
                      threshold: float = ONSET_THRESHOLD) -> np.ndarray:
    """``(psi_0, psi_t)`` of one trial at `tau_ms` after its onset, shape (24,): the onset
    features (`onset_features`'s window) and the mean of the `window_ms` ending
    `REFINE_LAG_MS` before that tick. ``ValueError`` if the trial ends before the tick."""
    if not isinstance(trial, Trial):
        raise v.ArgumentTypeError(f"trial must be a Trial, got {type(trial).__name__}")
    latency, window, tau = v.real(latency_ms, "latency_ms") * 1e-3, v.positive(window_ms, "window_ms") * 1e-3, v.real(tau_ms, "tau_ms") * 1e-3
    if feature_window(trial, latency_ms, window_ms, threshold).onset + round(tau * trial.rate) >= len(trial.time):
        raise ValueError(f"trial: it ends before {tau_ms:g} ms after its onset")
    return np.concatenate([_features(trial, latency, window, threshold, "trial"), _features(trial, -tau + REFINE_LAG_MS * 1e-3, window, threshold, "trial")])


def _path(trial: Trial, times_ms, latency_ms: float, window_ms: float) -> list:
    """`movement_features` at each of `times_ms` until the trial ends (empty without an onset
    window), the onset's window read once."""
    try:
        onset = _features(trial, latency_ms * 1e-3, window_ms * 1e-3, ONSET_THRESHOLD, "trial")
    except ValueError:
        return []
    last = len(trial.time) - 1 - feature_window(trial, latency_ms, window_ms).onset  # ticks after the onset
    out = []
    for tau in times_ms:
        if round(tau * 1e-3 * trial.rate) > last:  # the controller never sees that tick
            break
        try:
            out.append(np.concatenate([onset, _features(trial, -(tau - REFINE_LAG_MS) * 1e-3, window_ms * 1e-3, ONSET_THRESHOLD, "trial")]))
        except ValueError:
            break
    return out


@dataclass(frozen=True)
class Refinement:
    """A fitted refined estimator: one affine map per update.

    Attributes
    ----------
    coef : ndarray, shape (J, 24)
        Row ``j``: the coefficients on the onset features, then on the latest window's.
    intercept : ndarray, shape (J,)
        m.
    every_ms : float
        Time between updates; model ``j`` falls due ``(j + 1) every_ms`` after the onset.
    max_weight_rate : float
        The weights' speed cap (bank positions per second).
    halfwidth : ndarray, shape (J,)
        Each model's 90 % interval half-width (m; split conformal on its CV residuals,
        `GoalEstimator.interval_halfwidth_`).
    """

    coef: np.ndarray
    intercept: np.ndarray
    every_ms: float = DEFAULT_REFINE_EVERY_MS
    max_weight_rate: float = DEFAULT_MAX_WEIGHT_RATE
    halfwidth: np.ndarray | None = None

    @property
    def times_ms(self) -> np.ndarray:
        """When each model falls due (ms after the onset)."""
        return self.every_ms * np.arange(1, len(self.intercept) + 1)

    def controller_argument(self) -> tuple:
        """`AssistController`'s ``refinement`` argument."""
        return (np.ascontiguousarray(self.coef, dtype=np.float64), np.ascontiguousarray(self.intercept, dtype=np.float64), float(self.every_ms), float(self.max_weight_rate))

    def predict(self, trial: Trial, latency_ms: float, window_ms: float) -> np.ndarray:
        """The refined estimates of `trial` at `times_ms`, shape (J,); NaN where the trial
        has ended (or has no onset window)."""
        latency_ms, window_ms = v.real(latency_ms, "latency_ms"), v.positive(window_ms, "window_ms")
        out = np.full(len(self.intercept), np.nan)
        for j, f in enumerate(_path(trial, self.times_ms, latency_ms, window_ms)):
            out[j] = f @ self.coef[j] + self.intercept[j]
        return out

    @staticmethod
    def last(estimates, onset_estimate: float) -> float:
        """The last estimate the controller makes on a trial whose refined `estimates` are
        `predict`'s: the newest one, or the onset's when the trial ended before the first update."""
        made = np.flatnonzero(np.isfinite(estimates))
        return float(estimates[made[-1]]) if made.size else float(onset_estimate)

    def to_dict(self) -> dict:
        """As JSON-able lists (an estimator file's context)."""
        return {"coef": self.coef.tolist(), "intercept": self.intercept.tolist(), "every_ms": self.every_ms, "max_weight_rate": self.max_weight_rate}

    @classmethod
    def from_dict(cls, d: dict) -> Refinement:
        return cls(np.asarray(d["coef"], dtype=np.float64).reshape(-1, 2 * N_FEATURES), np.asarray(d["intercept"], dtype=np.float64),
                   float(d["every_ms"]), float(d["max_weight_rate"]))


def fit_refinement(trials, latency_ms: float = DEFAULT_LATENCY_MS, window_ms: float = DEFAULT_WINDOW_MS, every_ms: float = DEFAULT_REFINE_EVERY_MS,
                   horizon_ms: float = DEFAULT_HORIZON_MS, max_weight_rate: float = DEFAULT_MAX_WEIGHT_RATE) -> Refinement:
    """Fit one `GoalEstimator` (PLS, one component) per update time on the labelled `trials`.

    A model is fitted on the trials that last until its time. The models stop at the first
    time where fewer than two goals or four trials remain (a short training throw ends the
    refinement early, never silently fits on one goal).

    Raises
    ------
    ValueError
        If not even the first update can be fitted.
    """
    trials = v.sequence(trials, "trials", "Trial")
    v.positive(max_weight_rate, "max_weight_rate")
    coef, intercept, halfwidth = [], [], []
    latency_ms, window_ms = v.real(latency_ms, "latency_ms"), v.positive(window_ms, "window_ms")
    paths = [_path(t, refinement_times(every_ms, horizon_ms), latency_ms, window_ms) for t in trials]
    for j in range(max(map(len, paths), default=0)):
        rows = [p[j] for p in paths if len(p) > j]
        goals = [t.goal for t, p in zip(trials, paths) if len(p) > j]
        if len(rows) < 4 or len(set(goals)) < 2:
            break
        est = GoalEstimator(n_components=1).fit(np.array(rows), np.array(goals))
        c, d = est.to_linear()
        coef.append(c)
        intercept.append(d)
        halfwidth.append(est.interval_halfwidth_)
    if not coef:
        raise ValueError(f"trials: too few throws last {every_ms:g} ms past their onset at two goals to fit a refinement")
    return Refinement(np.array(coef), np.array(intercept), float(every_ms), float(max_weight_rate), np.array(halfwidth))


__all__ = ["DEFAULT_HORIZON_MS", "Refinement", "fit_refinement", "movement_features", "refinement_times"]

"""Onset features psi for motor-goal estimation, and latency selection by grouped CV.

``psi`` (12) = the window average of the 8 EMG envelopes (fraction of MVC) and of
``q1, q2, qd1, qd2``, over the `window_ms` that end `latency_ms` before the motion onset
(first sample with shoulder velocity above 0.2 rad/s). Only data up to the window end is
read, so the features are what the online 1 kHz loop has when it detects the onset: the
envelope comes from the causal filter of `goalassist.emg`, and it is sampled at the
kinematic ticks (the latest EMG sample at or before each tick, as the control tick sees it).

Missing data is never filled in: a NaN that reaches the window (for raw EMG: any NaN
before the window end, which the causal filter would carry forward), a channel count other
than 8, a window that starts before the recording or a trial without an onset raise
``ValueError`` naming the trial and the problem.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from sklearn.base import clone
from sklearn.model_selection import GroupKFold, cross_val_score

from . import _validation as v
from ._core import DEFAULT_LATENCY_MS, DEFAULT_WINDOW_MS
from .emg import ONSET_THRESHOLD, envelope, motion_onset, percent_mvc
from .estimator import GoalEstimator
from .trials import Trial

N_EMG_CHANNELS = 8
#: Names of the 12 features, in order: EMG channels 1-8, then the joint state.
FEATURE_NAMES = tuple(f"emg{i + 1}" for i in range(N_EMG_CHANNELS)) + ("q1", "q2", "qd1", "qd2")
N_FEATURES = len(FEATURE_NAMES)
#: The latency grid of `select_latency` (ms): EMG leads movement by 60-100 ms (paper, after Kawato).
LATENCIES_MS = (60.0, 70.0, 80.0, 90.0, 100.0)


@dataclass(frozen=True)
class FeatureWindow:
    """Where the features of one trial are read.

    Attributes
    ----------
    onset : int
        Kinematic sample index of the motion onset.
    onset_time : float
        s.
    start, stop : int
        Kinematic samples ``start .. stop-1`` are averaged; ``time[stop-1]`` is the last
        sample at or before ``onset_time - latency``.
    emg_index : ndarray of int, shape (stop - start,)
        The EMG sample read at each of those ticks (the latest at or before it).
    """

    onset: int
    onset_time: float
    start: int
    stop: int
    emg_index: np.ndarray


def _seconds(value, name: str) -> float:
    s = v.real(value, name) * 1e-3
    if s < 0:
        raise ValueError(f"{name} must be >= 0 ms, got {value}")
    return s


def _window(trial: Trial, latency: float, window: float, threshold: float, label: str) -> FeatureWindow:
    if not isinstance(trial, Trial):
        raise v.ArgumentTypeError(f"{label} must be a Trial, got {type(trial).__name__}")
    try:
        onset = motion_onset(trial.qd[:, 0], threshold)
    except ValueError as e:
        raise ValueError(f"{label}: {e}") from None
    t0 = trial.time[0]
    onset_time = float(trial.time[onset])
    n = max(1, round(window * trial.rate))
    # Last sample at or before onset - latency; the tiny slack absorbs float rounding of
    # times that sit exactly on the boundary.
    last = math.floor((onset_time - latency - t0) * trial.rate + 1e-6)
    start = last - n + 1
    if last >= len(trial.time):
        raise ValueError(f"{label}: the feature window ({window * 1e3:g} ms ending {-latency * 1e3:g} ms after the onset) ends after the recording")
    if start < 0:
        raise ValueError(
            f"{label}: the feature window ({window * 1e3:g} ms ending {latency * 1e3:g} ms before the onset at "
            f"{onset_time - t0:.3f} s) starts before the recording"
        )
    ticks = trial.time[start : last + 1] - t0
    emg_index = np.floor(ticks * trial.emg_rate + 1e-6).astype(np.int64)
    return FeatureWindow(onset=onset, onset_time=onset_time, start=start, stop=last + 1, emg_index=emg_index)


def feature_window(trial: Trial, latency_ms: float = DEFAULT_LATENCY_MS, window_ms: float = DEFAULT_WINDOW_MS, threshold: float = ONSET_THRESHOLD) -> FeatureWindow:
    """The onset and the samples the features of `trial` read.

    Parameters
    ----------
    trial : Trial
    latency_ms : float
        Window end before the onset (ms).
    window_ms : float
        Window length (ms); at least one sample.
    threshold : float
        Onset threshold on the shoulder velocity (rad/s).
    """
    latency, window = _seconds(latency_ms, "latency_ms"), _seconds(window_ms, "window_ms")
    return _window(trial, latency, window, threshold, "trial")


def _envelope_window(trial: Trial, w: FeatureWindow, label: str) -> np.ndarray:
    last = int(w.emg_index[-1])
    if trial.envelope is not None:
        env = trial.envelope
        if env.shape[0] <= last:
            raise ValueError(f"{label}: the EMG ends at sample {env.shape[0] - 1}, before the feature window (sample {last})")
        values = env[w.emg_index]
        if np.isnan(values).any():
            ch = int(np.flatnonzero(np.isnan(values).any(axis=0))[0])
            raise ValueError(f"{label}: EMG envelope channel {ch + 1} has NaN in the feature window")
        return values
    if trial.emg is None:
        raise ValueError(f"{label} has no EMG (neither emg nor envelope)")
    if trial.emg_max is None:
        raise ValueError(f"{label} has raw emg but no emg_max (the MVC calibration needed for %MVC)")
    raw = trial.emg
    if raw.shape[0] <= last:
        raise ValueError(f"{label}: the EMG ends at sample {raw.shape[0] - 1}, before the feature window (sample {last})")
    raw = raw[: last + 1]  # causal: nothing after the window end is read
    bad = np.isnan(raw) | np.isinf(raw)
    if bad.any():
        j, ch = np.argwhere(bad)[0]
        raise ValueError(
            f"{label}: raw EMG channel {ch + 1} is not finite at sample {j}, before the window end; "
            "the causal filter would carry it into the features"
        )
    env = percent_mvc(envelope(raw, trial.emg_rate), trial.emg_max)
    return env[w.emg_index]


def trial_features(trial: Trial, latency_ms: float = DEFAULT_LATENCY_MS, window_ms: float = DEFAULT_WINDOW_MS, threshold: float = ONSET_THRESHOLD) -> np.ndarray:
    """``psi`` of one trial.

    Returns
    -------
    ndarray, shape (12,)
        Mean envelope of EMG channels 1-8 (fraction of MVC), mean ``q1, q2`` (rad) and
        ``qd1, qd2`` (rad/s) over the window.
    """
    latency, window = _seconds(latency_ms, "latency_ms"), _seconds(window_ms, "window_ms")
    return _features(trial, latency, window, threshold, "trial")


def _features(trial: Trial, latency: float, window: float, threshold: float, label: str) -> np.ndarray:
    w = _window(trial, latency, window, threshold, label)
    n_channels = None
    for a in (trial.envelope, trial.emg):
        if a is not None:
            n_channels = a.shape[1]
            break
    if n_channels is not None and n_channels != N_EMG_CHANNELS:
        raise ValueError(f"{label} has {n_channels} EMG channels; the features need {N_EMG_CHANNELS}")
    env = _envelope_window(trial, w, label)
    kin = np.hstack([trial.q[w.start : w.stop], trial.qd[w.start : w.stop]])
    if np.isnan(kin).any():
        col = int(np.flatnonzero(np.isnan(kin).any(axis=0))[0])
        raise ValueError(f"{label}: {FEATURE_NAMES[N_EMG_CHANNELS + col]} has NaN in the feature window")
    return np.concatenate([env.mean(axis=0), kin.mean(axis=0)])


def onset_features(trials: Iterable[Trial], latency_ms: float = DEFAULT_LATENCY_MS, window_ms: float = DEFAULT_WINDOW_MS, threshold: float = ONSET_THRESHOLD) -> tuple[np.ndarray, np.ndarray]:
    """Features and goal labels of labelled trials.

    Parameters
    ----------
    trials : iterable of Trial
        Each with a goal, 8 EMG channels (a %MVC `envelope`, or raw `emg` with
        `emg_max`) and the joint kinematics.
    latency_ms : float
        Window end before the onset (ms).
    window_ms : float
        Window length (ms).
    threshold : float
        Onset threshold on the shoulder velocity (rad/s).

    Returns
    -------
    X : ndarray, shape (n, 12)
        ``psi`` per trial (`FEATURE_NAMES`).
    y : ndarray, shape (n,)
        Goal distances (m).
    """
    latency, window = _seconds(latency_ms, "latency_ms"), _seconds(window_ms, "window_ms")
    trials = v.sequence(trials, "trials", "Trial")
    if not trials:
        raise ValueError("trials must not be empty")
    X = np.empty((len(trials), N_FEATURES))
    y = np.empty(len(trials))
    for i, t in enumerate(trials):
        label = f"trials[{i}]"
        if not isinstance(t, Trial):
            raise v.ArgumentTypeError(f"{label} must be a Trial, got {type(t).__name__}")
        if math.isnan(t.goal):
            raise ValueError(f"{label} has no goal label")
        X[i] = _features(t, latency, window, threshold, label)
        y[i] = t.goal
    return X, y


# --- latency selection ------------------------------------------------------------------


def trial_groups(trials: Sequence[Trial], by: str = "block") -> np.ndarray:
    """Group labels for grouped cross-validation.

    Parameters
    ----------
    trials : sequence of Trial
    by : {"block", "subject"}
        ``"block"``: the k-th trial of each goal of a subject (in the given order) forms
        block k, so a test fold holds whole blocks and every goal stays in training.
        ``"subject"``: one group per subject (leave-subjects-out).

    Returns
    -------
    ndarray of int, shape (n,)
    """
    if by not in ("block", "subject"):
        raise ValueError(f"by must be 'block' or 'subject', got {by!r}")
    trials = v.sequence(trials, "trials", "Trial")
    for i, t in enumerate(trials):
        if not isinstance(t, Trial):
            raise v.ArgumentTypeError(f"trials[{i}] must be a Trial, got {type(t).__name__}")
    ids: dict = {}
    counts: dict = {}
    out = np.empty(len(trials), dtype=np.int64)
    for i, t in enumerate(trials):
        if by == "subject":
            key = t.subject
        else:
            k = (t.subject, t.condition, t.goal)
            rep = counts.get(k, 0)
            counts[k] = rep + 1
            key = (t.subject, rep)
        out[i] = ids.setdefault(key, len(ids))
    return out


class CVRow(NamedTuple):
    """Cross-validated RMSE (m) of one (latency, window) pair."""

    latency_ms: float
    window_ms: float
    rmse: float
    rmse_std: float
    fold_rmse: tuple[float, ...]


@dataclass(frozen=True)
class LatencySelection:
    """The latency and window with the lowest grouped-CV RMSE, and the whole table.

    Attributes
    ----------
    latency_ms, window_ms : float
    table : tuple of CVRow
        One row per grid point, in grid order.
    n_splits : int
    """

    latency_ms: float
    window_ms: float
    table: tuple[CVRow, ...]
    n_splits: int

    def __str__(self) -> str:
        lines = [f"grouped {self.n_splits}-fold CV of the goal estimate (RMSE, m)", "latency_ms  window_ms  rmse    sd"]
        for r in self.table:
            mark = "  <- chosen" if (r.latency_ms, r.window_ms) == (self.latency_ms, self.window_ms) else ""
            lines.append(f"{r.latency_ms:10.0f}  {r.window_ms:9.0f}  {r.rmse:.4f}  {r.rmse_std:.4f}{mark}")
        return "\n".join(lines)


def select_latency(
    trials: Sequence[Trial],
    latencies_ms: Sequence[float] = LATENCIES_MS,
    windows_ms: Sequence[float] = (DEFAULT_WINDOW_MS,),
    groups="block",
    n_splits: int = 5,
    estimator=None,
    threshold: float = ONSET_THRESHOLD,
) -> LatencySelection:
    """Choose the feature latency (and window) by grouped K-fold cross-validation.

    For each grid point, ``cross_val_score(estimator, X, y, groups=groups,
    cv=GroupKFold(n_splits), scoring="neg_root_mean_squared_error")`` on the training
    trials; the lowest mean RMSE wins (ties: the earlier grid point).

    Parameters
    ----------
    trials : sequence of Trial
        Labelled training trials (e.g. the 1 m and 3 m throws).
    latencies_ms, windows_ms : sequence of float
        The grid (ms).
    groups : {"block", "subject"} or array_like of shape (n,)
        See `trial_groups`; trials of one group are never split between training and test.
    n_splits : int
        Folds, at most the number of groups.
    estimator : regressor or None
        Cloned per fold; ``None`` gives ``GoalEstimator()``.

    Returns
    -------
    LatencySelection
    """
    trials = v.sequence(trials, "trials", "Trial")
    if not trials:
        raise ValueError("trials must not be empty")
    latencies = [v.real(x, "latencies_ms") for x in v.sequence(latencies_ms, "latencies_ms", "float")]
    windows = [v.real(x, "windows_ms") for x in v.sequence(windows_ms, "windows_ms", "float")]
    if not latencies:
        raise ValueError("latencies_ms must not be empty")
    if not windows:
        raise ValueError("windows_ms must not be empty")
    n_splits = v.positive_int(n_splits, "n_splits")
    if n_splits < 2:
        raise ValueError(f"n_splits must be >= 2, got {n_splits}")
    if isinstance(groups, str):
        g = trial_groups(trials, groups)
    else:
        g = np.asarray(groups)
        if g.shape != (len(trials),):
            raise ValueError(f"groups must have shape ({len(trials)},), got {g.shape}")
    n_groups = np.unique(g).size
    if n_groups < n_splits:
        raise ValueError(f"n_splits = {n_splits} needs at least as many groups, got {n_groups}")
    estimator = GoalEstimator() if estimator is None else estimator
    cv = GroupKFold(n_splits=n_splits)
    rows = []
    for window in windows:
        for latency in latencies:
            X, y = onset_features(trials, latency, window, threshold)
            with warnings.catch_warnings():
                # A held-out group may lie outside its fold's calibrated range; the CV error
                # measures what that costs, so the estimator's warning would only repeat it.
                warnings.simplefilter("ignore", v.OutOfRangeWarning)
                scores = cross_val_score(clone(estimator), X, y, groups=g, cv=cv, scoring="neg_root_mean_squared_error")
            rmse = -scores
            rows.append(CVRow(latency, window, float(rmse.mean()), float(rmse.std()), tuple(float(s) for s in rmse)))
    best = min(range(len(rows)), key=lambda i: (rows[i].rmse, i))
    return LatencySelection(latency_ms=rows[best].latency_ms, window_ms=rows[best].window_ms, table=tuple(rows), n_splits=n_splits)

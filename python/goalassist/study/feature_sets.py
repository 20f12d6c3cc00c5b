"""Features beyond the paper's, each tested against the paper's set on the same wearers.

The paper's estimator reads one window: the 12 features ``psi`` (8 EMG envelopes, ``q``,
``qd``) averaged over the `window` ms that end `latency` ms before the motion onset. The sets
tried here add what a lab would try next, all read before the onset (so that the estimate
is still made at the onset):

- ``paper``: ``psi(L)``, 12 features;
- ``windows``: three consecutive windows, ``psi(L), psi(L + W), psi(L + 2 W)``, 36 features
  (the build-up of the EMG over 90 ms instead of its last 30 ms);
- ``slopes``: ``psi(L)`` and the EMG envelopes' slopes between the last two windows,
  ``(e(L) - e(L + W)) / W`` per second, 20 features (a rising agonist may say more than its
  level);
- ``onset-time``: ``psi(L)`` and the time of the onset after the trial's start (s), 13 features
  (a wearer who prepares longer for a far throw would show it).

Each set is fitted like the paper's estimator (PLS on one direction, `GoalEstimator`) and
scored on the same throws: by grouped K-fold CV on the training throws (blocks of throws as
groups, as the latency choice) and, fitted on all of them, by its RMSE on the A test throws.
Only throws whose every window exists enter the comparison, so each set sees the same ones.
"""

from __future__ import annotations

import warnings

import numpy as np
from sklearn.model_selection import GroupKFold, cross_val_score

from .._validation import OutOfRangeWarning
from ..estimator import GoalEstimator
from ..features import feature_window, trial_features, trial_groups

#: The feature sets, in report order (the paper's first).
FEATURE_SETS = ("paper", "windows", "slopes", "onset-time")


def _all_sets(trial, latency_ms: float, window_ms: float) -> dict:
    """Every feature set of one trial, each window read once; ``ValueError`` when one is missing."""
    psi, before, earlier = (trial_features(trial, latency_ms + k * window_ms, window_ms) for k in (0, 1, 2))
    return {
        "paper": psi,
        "windows": np.concatenate([psi, before, earlier]),
        "slopes": np.concatenate([psi, (psi[:8] - before[:8]) / (window_ms * 1e-3)]),
        "onset-time": np.append(psi, feature_window(trial, latency_ms, window_ms).onset_time - trial.time[0]),
    }


def set_features(trial, name: str, latency_ms: float, window_ms: float) -> np.ndarray:
    """Feature set `name` of one trial; ``ValueError`` when a window is missing."""
    if name not in FEATURE_SETS:
        raise ValueError(f"feature set must be one of {FEATURE_SETS}, got {name!r}")
    return _all_sets(trial, latency_ms, window_ms)[name]


#: Features per set (12 per window, 8 slopes, one onset time).
_WIDTH = {"paper": 12, "windows": 36, "slopes": 20, "onset-time": 13}


def _matrices(trials, latency_ms, window_ms) -> dict:
    """Every set's rows; NaN rows where a trial lacks a window of any set (so that every set
    sees the same throws)."""
    rows = []
    for t in trials:
        try:
            rows.append(_all_sets(t, latency_ms, window_ms))
        except ValueError:
            rows.append(None)
    return {name: np.array([np.full(w, np.nan) if r is None else r[name] for r in rows]).reshape(len(rows), w) for name, w in _WIDTH.items()}


def fit_feature_sets(train, latency_ms: float, window_ms: float, n_splits: int) -> dict:
    """Each set's grouped-CV RMSE on the `train` throws (m) and its estimator fitted on all of
    them: ``{set: {"cv_rmse": float, "n_train": int, "estimator": GoalEstimator or None}}``;
    NaN and None where too few throws have every window (fewer than two goals, or fewer
    groups than `n_splits`)."""
    y = np.array([t.goal for t in train], float)
    groups = trial_groups(train) if train else np.zeros(0, int)
    out = {}
    matrices = _matrices(train, latency_ms, window_ms)
    for name in FEATURE_SETS:
        X = matrices[name]
        ok = np.isfinite(X).all(axis=1)
        entry = {"cv_rmse": float("nan"), "n_train": int(ok.sum()), "estimator": None}
        if np.unique(y[ok]).size >= 2 and np.unique(groups[ok]).size >= n_splits >= 2:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", OutOfRangeWarning)
                scores = cross_val_score(GoalEstimator(n_components=1), X[ok], y[ok], groups=groups[ok], cv=GroupKFold(n_splits), scoring="neg_root_mean_squared_error")
            entry["cv_rmse"] = float(-scores.mean())
            entry["estimator"] = GoalEstimator(n_components=1).fit(X[ok], y[ok])
        out[name] = entry
    return out


def score_feature_sets(fitted: dict, tests, latency_ms: float, window_ms: float) -> dict:
    """Each fitted set's RMSE (m) on the throws of each row of `tests` (A test throws per
    distance): ``{set: [per distance]}``, NaN where it was not fitted or no throw has its
    windows."""
    matrices = [_matrices(row, latency_ms, window_ms) for row in tests]
    out = {}
    for name, entry in fitted.items():
        rmse = [float("nan")] * len(tests)
        est = entry["estimator"]
        for j, row in enumerate(tests if est is not None else ()):
            X = matrices[j][name]
            fine = np.isfinite(X).all(axis=1)
            if fine.any():
                goal = np.array([t.goal for t in row], float)[fine]
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", OutOfRangeWarning)
                    rmse[j] = float(np.sqrt(np.mean((est.predict(X[fine]) - goal) ** 2)))
        out[name] = rmse
    return out


__all__ = ["FEATURE_SETS", "fit_feature_sets", "set_features", "score_feature_sets"]

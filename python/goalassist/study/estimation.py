"""Goal-estimator variants, fitted on the assisted goal-known throws, and the checks of how
the features relate to the goal.

Variants (`goalassist.assist.ESTIMATORS`)
-----------------------------------------
All start from the paper's estimator: the 12 onset features ``psi`` (8 EMG envelopes,
``q``, ``qd``, averaged over a window that ends `latency` before the motion onset),
projected on one PLS direction, ``mu = w' (psi - m) / s``, and regressed on the goal:
``y_lin = c mu + e``, an affine map of ``psi`` that the Rust controller evaluates online.

- ``paper``: fitted on the 1 m and 3 m throws (the paper's training data). Bank A's weight of
  the far policy is the paper's sigmoid ``w = 1 / (1 + exp(-(a y_lin + b)))``, its ``a, b``
  fitted on the training throws only, by logistic regression of "the goal was the far one"
  on ``y_lin`` with an L2 penalty (sklearn's default ``C = 1``) that keeps ``a`` finite when
  the two goals separate. Bank A5 maps ``y_lin`` through its calibrated weight map.
- ``train123``: fitted on 1, 2 and 3 m; ``y_lin`` taken at face value (calibrated weights).
- ``monotone``: the ``train123`` PLS, then an isotonic (monotone, piecewise-linear) map
  ``g(y_lin)`` fitted to the goals of the training throws; the online controller gets the
  composition of ``g`` and the calibrated weight map as one monotone table, so the
  estimate need not be linear in the features, only ordered.
- ``refined``: the ``paper`` estimator at the onset, then refined during the movement
  (`goalassist.refinement`: every 10 ms up to 200 ms after the onset a new PLS estimate from the
  onset's features and the latest window's, fitted on the same training throws at the
  ``paper`` latency); the weights follow each new estimate at a capped speed. A training set
  too short for even the first update leaves it the ``paper`` estimator (``refinement``
  None).
- ``cautious``: the ``paper`` estimator (the same fit, the same estimates), whose blend
  weights are those of the lower end of its interval, ``y_lin - h``: the shortest goal the
  estimate does not rule out at one-sided 95 %. The nearer goal's policy is the safer one to
  lean to: the 1 m policy of the default subject commands at most 0.21/0.56 MPa (shoulder,
  elbow) against the 3 m policy's 0.56/0.69 MPa, and a robot that under-assists leaves the
  wearer to finish a throw it planned, while one that over-assists drives the arm further
  than the wearer aims. The interval's width is the same for every throw (split-conformal
  from the CV residuals), so the lean is a constant shift of the weight map,
  ``w(y_lin - h)``; an unbounded interval (too few residuals) gives the nearest goal's
  weights.

Each variant's estimate comes with a 90 % interval, ``estimate +/- h``, ``h`` the
split-conformal half-width of its linear PLS estimate from that estimator's own K-fold CV on
its training throws (`goalassist.GoalEstimator.predict_interval`); the study checks how often
the intervals of the A test throws hold the goal, at the trained goals and at the others.

The latency is chosen per variant by grouped CV of the linear estimate on its own training
throws (blocks of throws as groups), over `StudyConfig.latencies_ms`, unless
`StudyConfig.latency_ms` fixes it.
"""

from __future__ import annotations

import warnings

import numpy as np

from .._validation import OutOfRangeWarning
from ..assist import variant_maps
from ..estimator import GoalEstimator
from ..features import onset_features, select_latency
from ..refinement import fit_refinement
from .config import StudyConfig


def cv_folds(known: dict, goals, cfg: StudyConfig) -> int:
    """Folds of the latency CV: 5, or fewer when false starts leave fewer blocks (block k
    holds the k-th usable throw of each goal)."""
    return min(5, cfg.throws, max(len(known[g]) for g in goals))


def training_refusal(name: str, known: dict, cfg: StudyConfig) -> str | None:
    """Why variant `name` cannot be trained on ``known = {goal: [usable Trial, ...]}``, or
    None: it needs a usable throw (one with pre-onset features) at each of its training
    goals and, for the latency CV, at least two blocks of them."""
    goals = variant_goals(name, cfg)
    empty = [g for g in goals if not known[g]]
    if empty:
        return (f"no training throw at {', '.join(f'{g:g}' for g in empty)} m has a motion onset at least "
                f"{max(cfg.latencies_ms) + cfg.window_ms:g} ms into the trial (false starts or no onset)")
    if cfg.latency_ms is None and cv_folds(known, goals, cfg) < 2:
        return "one usable training throw per goal: too few for the latency cross-validation"
    return None


def variant_goals(name: str, cfg: StudyConfig) -> tuple:
    """The goals (m) whose throws variant `name` is trained on."""
    return tuple(cfg.train_goals) if name in ("paper", "cautious", "refined") else tuple(cfg.known_goal_goals)


def _fit_linear(trials, cfg: StudyConfig, latency: float | None, folds: int):
    if latency is None:
        sel = select_latency(trials, cfg.latencies_ms, (cfg.window_ms,), groups="block", n_splits=folds)
        latency = sel.latency_ms
        table = sel.table
    else:
        table = ()
    X, y = onset_features(trials, latency, cfg.window_ms)
    est = GoalEstimator(n_components=1).fit(X, y)
    return est, latency, table, X, y


def fit_variant(name: str, known: dict, cfg: StudyConfig) -> dict:
    """Fit variant `name` on ``known = {goal: [Trial, ...]}``; returns the `VariantFit`
    fields that do not depend on test throws, plus the fitted ``estimator``. Call it only
    when `training_refusal` is None; `unfitted` stands in otherwise."""
    goals = variant_goals(name, cfg)
    trials = [t for g in goals for t in known[g]]
    est, latency, table, X, y = _fit_linear(trials, cfg, cfg.latency_ms, cv_folds(known, goals, cfg))
    coef, intercept = est.to_linear()
    mu = est.project(X)[:, 0]
    y_lin = est.predict(X)
    slope, offset = np.polyfit(mu, y_lin, 1)
    maps = variant_maps(name, y_lin, y)
    refinement = None
    if name == "refined":
        try:
            refinement = fit_refinement(trials, latency, cfg.window_ms)
        except ValueError:  # no training throw lasts to the first update: the onset estimate alone
            refinement = None
    # The refined variant's interval is its last model's (the estimate it ends at).
    halfwidth = est.interval_halfwidth_ if refinement is None else float(refinement.halfwidth[-1])
    return {
        "refinement": refinement,
        "name": name,
        "train_goals": goals,
        "latency_ms": float(latency),
        "window_ms": cfg.window_ms,
        "cv_latencies_ms": np.array([r.latency_ms for r in table]),
        "cv_rmse": np.array([r.rmse for r in table]),
        "cv_rmse_sd": np.array([r.rmse_std for r in table]),
        "coef": coef,
        "intercept": intercept,
        "score_slope": float(slope),
        "score_offset": float(offset),
        **maps,
        "interval_halfwidth": halfwidth,
        "estimator": est,
    }


def unfitted(name: str, cfg: StudyConfig, reason: str) -> dict:
    """The `fit_variant` fields of a variant that could not be trained: NaN throughout, and
    the reason (``estimator`` None: no controller can use it)."""
    nan = float("nan")
    empty = np.zeros(0)
    return {
        "name": name, "train_goals": variant_goals(name, cfg), "latency_ms": nan, "window_ms": cfg.window_ms,
        "cv_latencies_ms": empty, "cv_rmse": empty, "cv_rmse_sd": empty, "coef": np.full(12, nan), "intercept": nan,
        "score_slope": nan, "score_offset": nan, "map_x": empty, "map_y": empty, "sigmoid_a": None, "sigmoid_b": None,
        "interval_halfwidth": nan, "estimator": None, "refinement": None, "refusal": reason,
    }


def variant_goal(fit: dict, y_lin) -> np.ndarray:
    y = np.asarray(y_lin, float)
    return np.interp(y, fit["map_x"], fit["map_y"]) if fit["map_x"].size else y


def has_feature_window(trial, latency: float, window: float) -> bool:
    """Whether `trial` has a motion onset late enough for a window ending `latency` ms before it."""
    try:
        onset_features([trial], latency, window)
    except ValueError:
        return False
    return True


def features(trials_by_goal, latency: float, window: float) -> np.ndarray:
    """Onset features, shape (G, n, 12), NaN rows where a trial has no onset."""
    out = []
    for row in trials_by_goal:
        r = []
        for t in row:
            try:
                r.append(onset_features([t], latency, window)[0][0])
            except ValueError:
                r.append(np.full(12, np.nan))
        out.append(r)
    return np.array(out)


def holdout(known: dict, goals, latency: float, window: float):
    """Hold-one-goal-out: linear PLS on the other goals, estimate on the held-out goal's
    throws; mean (m) and RMSE (m) per held-out goal. Holding out the nearest or the farthest
    goal extrapolates by design, so the estimator's `OutOfRangeWarning` is not shown here.
    NaN throughout when a goal has no usable throw."""
    means, rmse = [], []
    if any(not known[g] for g in goals):
        return np.full(len(goals), np.nan), np.full(len(goals), np.nan)
    for g in goals:
        train = [t for h in goals if h != g for t in known[h]]
        X, y = onset_features(train, latency, window)
        est = GoalEstimator(n_components=1).fit(X, y)
        Xg, yg = onset_features(known[g], latency, window)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", OutOfRangeWarning)
            p = est.predict(Xg)
        means.append(float(p.mean()))
        rmse.append(float(np.sqrt(np.mean((p - yg) ** 2))))
    return np.array(means), np.array(rmse)

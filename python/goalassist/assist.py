"""From a policy bank and a goal estimate to the online controller: the assist modes, the goal
estimator's variants and the blend weights each gives, and `assist_controller`, the one
builder that the study, ``goalassist run`` and ``goalassist animate`` use.

Estimator variants and their blend weights
------------------------------------------
Every variant estimates the goal linearly from the 12 onset features ``psi`` (8 EMG envelopes,
``q``, ``qd`` averaged before the motion onset), ``y = c' psi + d`` (PLS on one direction), and
differs in how ``y`` becomes the blend weights ``w`` of the bank's policies:

- ``paper``: on a two-policy bank the weight of the far policy is the paper's sigmoid
  ``w = 1 / (1 + exp(-(a y + b)))``, ``a, b`` fitted on the training throws by a logistic
  regression of "the goal was the far one" on ``y``;
- ``train123``: ``y`` at face value through the bank's calibrated weight map;
- ``monotone``: an isotonic map ``g(y)`` fitted to the training goals, composed with the
  calibrated map into one monotone table;
- ``cautious``: the ``paper`` map read at ``y - h``, ``h`` the half-width of the estimate's
  90 % interval: a wide interval leans to the nearer goal's policy, the one that commands less
  pressure (an unbounded one gives the nearest goal's weights);
- ``refined``: the ``paper`` estimate and map at the onset, then refined during the movement
  (`goalassist.refinement`): every 10 ms a new estimate from the onset's features and the
  latest window's, the weights following it at a capped speed.
"""

from __future__ import annotations

import numpy as np

from ._core import ASSIST_MODES, DEFAULT_LATENCY_MS, DEFAULT_MODE, DEFAULT_WINDOW_MS, AssistController, WeightMap
from .blend import bank_goals, calibrate_weights

#: The controller's assist modes, `ASSIST_MODES` (the core's; `AssistController`'s ``mode``):
#: the paper's blend by the clock since the onset (`DEFAULT_MODE`), the same blend at the
#: movement phase estimated online, gravity and inertia compensation of the robot's own
#: links, and proportional myoelectric control (each PAM follows its agonists' EMG).
#: The goal estimator's variants (module docstring).
ESTIMATORS = ("paper", "train123", "monotone", "cautious", "refined")


def variant_maps(name: str, y_lin, y) -> dict:
    """What variant `name` adds to its linear estimate ``y_lin`` of the training goals `y`:
    ``map_x, map_y`` (the ``monotone`` variant's isotonic map, empty otherwise) and
    ``sigmoid_a, sigmoid_b`` (the ``paper``, ``cautious`` and ``refined`` variants' sigmoid for a
    two-policy bank, from a logistic regression of "the goal was the farthest" on ``y_lin``;
    None otherwise)."""
    y_lin, y = np.asarray(y_lin, float), np.asarray(y, float)
    map_x = map_y = np.zeros(0)
    a = b = None
    if name == "monotone":
        from sklearn.isotonic import IsotonicRegression

        iso = IsotonicRegression(increasing=True, out_of_bounds="clip").fit(y_lin, y)
        map_x, map_y = np.asarray(iso.X_thresholds_, float), np.asarray(iso.y_thresholds_, float)
    if name in ("paper", "cautious", "refined"):
        from sklearn.linear_model import LogisticRegression

        far = (y == y.max()).astype(int)
        lr = LogisticRegression(C=1.0).fit(y_lin[:, None], far)
        a, b = float(lr.coef_[0, 0]), float(lr.intercept_[0])
    return {"map_x": map_x, "map_y": map_y, "sigmoid_a": a, "sigmoid_b": b}


def estimator_variant(est) -> dict:
    """The variant fields `weight_map` reads, from a loaded `GoalEstimator`: its file's
    context (files from before variants were stored are ``train123``: every goal, calibrated
    weights), its interval's half-width and its ``refinement`` (`Refinement` or None)."""
    from .refinement import Refinement

    context = getattr(est, "context_", {})
    return {
        "refinement": Refinement.from_dict(context["refinement"]) if context.get("refinement") else None,
        "interval_halfwidth": est.interval_halfwidth_,
        "name": context.get("variant", "train123"),
        "sigmoid_a": context.get("sigmoid_a"),
        "sigmoid_b": context.get("sigmoid_b"),
        "map_x": np.asarray(context.get("map_x", []), dtype=np.float64),
        "map_y": np.asarray(context.get("map_y", []), dtype=np.float64),
    }


def weight_map(fit: dict, calibrated: WeightMap) -> WeightMap:
    """The weight map the online controller uses with variant `fit` on a bank whose
    calibrated map is `calibrated`: the ``paper`` variant's sigmoid on a two-policy bank (the
    paper's), the ``monotone`` variant's isotonic map composed with `calibrated`, the
    ``cautious`` variant's ``paper`` map read at ``y - h`` (``h = fit["interval_halfwidth"]``),
    else `calibrated` itself."""
    name = fit["name"]
    sigmoid = calibrated.n_policies == 2 and fit["sigmoid_a"] is not None and fit["sigmoid_a"] > 0
    if name in ("paper", "refined") and sigmoid:
        return WeightMap.sigmoid(fit["sigmoid_a"], fit["sigmoid_b"])
    if name == "monotone" and fit["map_x"].size >= 2:
        positions = np.maximum.accumulate([calibrated.position(float(y)) for y in fit["map_y"]])
        return WeightMap.monotone(fit["map_x"], positions, calibrated.n_policies)
    if name == "cautious":
        return _leaning(fit, calibrated, sigmoid)
    return calibrated


def _leaning(fit: dict, calibrated: WeightMap, sigmoid: bool) -> WeightMap:
    """`cautious`'s map: ``w(y - h)``, or the nearest goal's weights (policy 0, the bank being
    sorted by goal) when ``h`` is infinite."""
    h = float(fit["interval_halfwidth"])
    if not np.isfinite(h):
        span = (calibrated.goals[0], calibrated.goals[-1]) if calibrated.kind == "monotone" else (0.0, 10.0)
        return WeightMap.monotone(span, [0.0, 0.0], calibrated.n_policies)
    if sigmoid:
        a, b = fit["sigmoid_a"], fit["sigmoid_b"]
        return WeightMap.sigmoid(a, b - a * h)
    if calibrated.kind == "sigmoid":
        return WeightMap.sigmoid(calibrated.a, calibrated.b - calibrated.a * h)
    return WeightMap.monotone(np.asarray(calibrated.goals, float) + h, np.asarray(calibrated.positions, float), calibrated.n_policies)


def assist_controller(bank, goal_model, variant: dict | None = None, *, calibrated: WeightMap | None = None, mode: str = DEFAULT_MODE,
                      latency_ms: float = DEFAULT_LATENCY_MS, window_ms: float = DEFAULT_WINDOW_MS, emg_gain: float | None = None,
                      refinement=None) -> AssistController:
    """The online controller of `bank` for a wearer whose goal is ``goal_model = (coef, intercept)``
    (a `GoalEstimator`'s ``to_linear()``, or ``(zeros, goal)`` for a goal given in advance).

    Parameters
    ----------
    bank : BlendedPolicy
    goal_model : (array_like of 12, float)
    variant : dict, optional
        The estimator variant whose blend weights the controller uses (`estimator_variant`
        of a loaded estimator, or the study's fit); the bank's calibrated map when None.
    calibrated : WeightMap, optional
        The bank's calibrated weight map; calibrated here over the bank's goals when None.
    mode : str
        One of `ASSIST_MODES` (the controller refuses others, and settings a mode does not
        take); ``"transparent"`` carries the exoskeleton links of the bank's subject.
    latency_ms, window_ms : float
        The onset features' latency and window.
    emg_gain : float, optional
        ``"emg-proportional"`` only: full pressure at this fraction of the MVC.
    refinement : Refinement, optional
        The goal estimate refined during the movement (`goalassist.refinement`; the blending
        modes only); the onset's estimate throughout when None.
    """
    subject = bank.policies[0].subject
    if calibrated is None:
        goals = bank_goals(bank)
        calibrated = calibrate_weights(bank, subject, goal_range=(goals[0], goals[-1]))
    weights = calibrated if variant is None else weight_map(variant, calibrated)
    exo = subject.exoskeleton_arm() if mode == "transparent" else None
    extra = {} if emg_gain is None else {"emg_gain": emg_gain}
    if refinement is not None:
        extra["refinement"] = refinement.controller_argument()
    return AssistController(bank, goal_model=goal_model, weights=weights, latency_ms=latency_ms, window_ms=window_ms, mode=mode, exoskeleton=exo, **extra)


__all__ = ["ASSIST_MODES", "ESTIMATORS", "assist_controller", "estimator_variant", "variant_maps", "weight_map"]

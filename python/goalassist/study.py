"""The simulated assist study (SPEC 9): the paper's experiment, run on SIMULATED subjects.

No recordings of people come with the project: every number this module produces comes
from `SimulatedSubject` wearers and says so wherever it is reported.

What one subject goes through (`run_study` runs the subjects in parallel)
------------------------------------------------------------------------
1. *Policies.* The optimal PAM throws (`plan_throw`) for the subject's own combined arm
   (human + exoskeleton links + ball) to every goal of the two banks and every test
   distance: the paper's bank "A" (1 m and 3 m) and a five-policy bank "A5" (1, 1.5, 2,
   2.5, 3 m). Each bank's weight map is calibrated (`calibrate_weights`, monotone) so that
   its noise-free blended throw lands at the goal it is asked for.
2. *Noise-free release errors* of the optimal 1, 2 and 3 m policies against their release
   targets, and of the blended 2 m policy (the paper's ``w = (0.5, 0.5)``, the calibrated
   weights, and the five-policy bank's calibrated weights) against the 2 m target; plus
   the blends at goals between the bank's policies (`StudyConfig.blend_goals`), which show
   how the error falls as the bank grows.
3. *Adaptation.* The wearer learns what the robot will do. With ``expectation="adapted"``
   (default) a noise-free twin of the subject (same body, strength and delays; no motor or
   planning noise) throws with the robot told the true goal, `adaptation_rounds` times per
   distance; after each round the wearer expects the PAM torque the robot actually
   produced along the plan's steps (motor adaptation to a repeatable force field,
   Shadmehr & Mussa-Ivaldi 1994; the twin stands for the average over many practice
   throws). The fixed point is the torque the robot gives when the wearer counts on it.
   ``expectation="rollout"`` uses the PAM torque along the blend's own noise-free rollout
   from rest (``model.pam_torques(x)`` along ``blend.rollout(x0, wmap(d))``) instead: that
   profile assumes the robot starts with the wearer's plan, but the controller starts at
   the detected onset (7-20 ms later) and its PAMs lag, so the wearer under-pushes early:
   with the default study and the goal given, the assisted throws then fall on average
   0.06, 0.32 and 0.69 m short at 1, 2 and 3 m (3 % scored at 3 m; measured while
   building this module), which is why it is not the default.
4. *Training session* (paper: "the sensor values were acquired as the training data when
   the exoskeleton robot assisted the motion ... assuming that the goal is known"): `throws`
   assisted throws at each training goal (1 and 3 m) with an `AssistController` whose goal
   model is the constant true distance (``coef = 0``, ``intercept = d``), the wearer
   expecting the adapted assist. The feature latency is chosen by grouped CV
   (`select_latency`, blocks of throws), the PLS `GoalEstimator` fitted on all training
   throws, and its `to_linear` map handed to the online controller. Done per bank.
5. *Test session*, `throws` throws per distance in each condition: ``NA`` (robot worn, no
   assist), ``A`` (the online controller with the 1 m + 3 m bank, estimated goal, calibrated
   weights) and ``A5`` (the same pipeline with the five-policy bank). Under A/A5 the wearer
   expects the adapted assist of its intended distance. NA and A/A5 share the test
   session's noise draws (paired throws), the training session has its own.

Per trial the study keeps: scored, miss, the controller's online goal estimate (and the
offline estimate and PLS score of the same trial, a consistency check), %MVC per muscle
(mean of the causal %MVC envelope from the motion onset to the release), the wearer's mean
absolute joint torque over the same span, the peak PAM pressure and the release state.

Randomness: subject ``i`` is seeded from ``np.random.SeedSequence(seed).spawn(n)[i]``, so a
subject's results depend only on ``(seed, i)`` and the configuration, never on `jobs` or on
the order in which joblib finishes the work. `StudyResult.to_json` holds numbers only (no
timestamps, no timings, not `jobs`): two runs with the same configuration give
byte-identical files.
"""

from __future__ import annotations

import dataclasses
import json
import math
import warnings
from dataclasses import dataclass

import numpy as np
from scipy import stats

from . import _validation as v
from ._core import ArmPam, AssistController, BlendedPolicy
from .blend import calibrate_weights
from .emg import motion_onset
from .estimator import GoalEstimator
from .features import LATENCIES_MS, onset_features, select_latency, trial_features
from .planning import plan_throw
from .simulated_subject import CHANNELS, MUSCLES, SimulatedSubject
from .subject import Subject
from .throw import ThrowTask, ball_flight

#: Test conditions, in report order: no assist, assist with the paper's two-policy bank,
#: assist with the five-policy bank.
CONDITIONS = ("NA", "A", "A5")
#: The assisted conditions and their banks.
BANKS = ("A", "A5")
#: Reference conditions: the same banks with the controller told the true goal (no
#: estimation error), which separates the robot's part from the estimator's.
KNOWN_GOAL = ("A-known", "A5-known")
ALL_CONDITIONS = CONDITIONS + KNOWN_GOAL
#: Noise sessions of `SimulatedSubject.throw` (fresh draws per session).
TRAIN_SESSION, TEST_SESSION, ADAPT_SESSION = 1, 2, 3
#: Columns of the stored state trajectories: q1, q2 (rad), qd1, qd2 (rad/s), P1, P2 (MPa).
TRAJECTORY_COLUMNS = ("q1", "q2", "qd1", "qd2", "P1", "P2")
EXPECTATIONS = ("adapted", "rollout")


def _goals(value, name: str) -> tuple[float, ...]:
    if isinstance(value, (int, float)):
        value = (value,)
    g = tuple(v.positive(x, name) for x in value)
    if not g:
        raise ValueError(f"{name} must not be empty")
    return g


def _increasing(g: tuple[float, ...], name: str, at_least: int) -> None:
    if len(g) < at_least or any(b <= a for a, b in zip(g, g[1:])):
        raise ValueError(f"{name} must be at least {at_least} strictly increasing distances (m), got {g}")


@dataclass(frozen=True)
class StudyConfig:
    """Settings of the simulated study.

    Parameters
    ----------
    n_subjects : int
        Simulated subjects (the paper had 3).
    throws : int
        Throws per distance and condition (the paper: 10), also per training goal; >= 2.
    distances : tuple of float
        Test distances (m).
    seed : int
        Root seed; subject ``i`` uses ``SeedSequence(seed).spawn(n_subjects)[i]``.
    jobs : int or None
        Parallel worker processes (joblib); None = all cores. An execution setting: it never
        changes a result and is not written to ``results.json``.
    bank_goals : tuple of float
        Goals (m) of the paper's bank, condition A.
    bank5_goals : tuple of float
        Goals (m) of the larger bank, condition A5.
    train_goals : tuple of float
        Goals (m) of the estimator's training throws (the paper: 1 and 3 m).
    latencies_ms : tuple of float
        Candidate feature latencies (ms) for grouped CV.
    window_ms : float
        Feature window (ms).
    temperature : float or None
        LBC temperature of both banks; None = the core's default.
    expectation : {"adapted", "rollout"}
        The assist the wearer expects (see the module docstring).
    adaptation_rounds : int
        Most practice rounds of the ``"adapted"`` expectation; it stops early once a round
        changes the expected torque by less than `adaptation_tol`.
    adaptation_tol : float
        N m (RMS over the plan).
    blend_goals : tuple of float
        Goals (m) at which both banks' noise-free blends are compared with the optimum.
    """

    n_subjects: int = 3
    throws: int = 10
    distances: tuple[float, ...] = (1.0, 2.0, 3.0)
    seed: int = 0
    jobs: int | None = 2
    bank_goals: tuple[float, ...] = (1.0, 3.0)
    bank5_goals: tuple[float, ...] = (1.0, 1.5, 2.0, 2.5, 3.0)
    train_goals: tuple[float, ...] = (1.0, 3.0)
    latencies_ms: tuple[float, ...] = LATENCIES_MS
    window_ms: float = 30.0
    temperature: float | None = None
    expectation: str = "adapted"
    adaptation_rounds: int = 10
    adaptation_tol: float = 1e-3
    blend_goals: tuple[float, ...] = (1.25, 1.75, 2.0, 2.25, 2.75)

    def __post_init__(self):
        put = lambda name, value: object.__setattr__(self, name, value)  # noqa: E731 (frozen dataclass)
        put("n_subjects", v.positive_int(self.n_subjects, "n_subjects"))
        put("throws", v.positive_int(self.throws, "throws"))
        if self.throws < 2:
            raise ValueError(f"throws must be >= 2 (the CV and the t-tests need two per group), got {self.throws}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, (int, np.integer)) or self.seed < 0:
            raise ValueError(f"seed must be a non-negative integer, got {self.seed!r}")
        put("seed", int(self.seed))
        if self.jobs is not None:
            if isinstance(self.jobs, bool) or not isinstance(self.jobs, (int, np.integer)) or self.jobs == 0 or self.jobs < -1:
                raise ValueError(f"jobs must be a positive integer, -1 or None (all cores), got {self.jobs!r}")
            put("jobs", int(self.jobs))
        for name, at_least in (("distances", 1), ("bank_goals", 2), ("bank5_goals", 2), ("train_goals", 2), ("latencies_ms", 1), ("blend_goals", 1)):
            g = _goals(getattr(self, name), name) if name != "latencies_ms" else tuple(float(v.real(x, name)) for x in self.latencies_ms)
            if name == "latencies_ms":
                if not g or min(g) < 0:
                    raise ValueError(f"latencies_ms must be non-empty and >= 0 ms, got {g}")
            else:
                _increasing(g, name, at_least)
            put(name, g)
        put("window_ms", v.positive(self.window_ms, "window_ms"))
        if self.temperature is not None:
            put("temperature", v.positive(self.temperature, "temperature"))
        if self.expectation not in EXPECTATIONS:
            raise ValueError(f"expectation must be one of {EXPECTATIONS}, got {self.expectation!r}")
        put("adaptation_rounds", v.positive_int(self.adaptation_rounds, "adaptation_rounds"))
        put("adaptation_tol", v.positive(self.adaptation_tol, "adaptation_tol"))
        for bank in ("bank_goals", "bank5_goals"):
            g = getattr(self, bank)
            for name in ("distances", "train_goals", "blend_goals"):
                outside = [d for d in getattr(self, name) if not g[0] <= d <= g[-1]]
                if outside:
                    raise ValueError(f"{name} {outside} lie outside {bank} ({g[0]:g}-{g[-1]:g} m): a blend cannot reach them")

    def bank(self, name: str) -> tuple[float, ...]:
        """Goals (m) of bank ``"A"`` or ``"A5"``."""
        if name not in BANKS:
            raise ValueError(f"bank must be one of {BANKS}, got {name!r}")
        return self.bank_goals if name == "A" else self.bank5_goals

    def to_dict(self) -> dict:
        """The settings that define the results (everything but `jobs`)."""
        d = dataclasses.asdict(self)
        del d["jobs"]
        return d

    @classmethod
    def from_dict(cls, d: dict, jobs: int | None = 1) -> StudyConfig:
        """The inverse of `to_dict` (e.g. from ``results.json``), with `jobs` given."""
        names = {f.name for f in dataclasses.fields(cls)} - {"jobs"}
        unknown = sorted(set(d) - names)
        if unknown:
            raise ValueError(f"unknown StudyConfig settings {unknown}")
        return cls(**{k: tuple(x) if isinstance(x, list) else x for k, x in d.items()}, jobs=jobs)

    def n_trials(self) -> int:
        """Throws simulated per subject (adaptation at most, training and test)."""
        return sum(_part_trials(self, part) for part in PARTS)


# --- results --------------------------------------------------------------------------------


@dataclass(frozen=True)
class ConditionTrials:
    """Per-trial outcomes of one condition of one subject; arrays indexed ``[distance, throw]``.

    Attributes
    ----------
    condition : str
        ``"NA"``, ``"A"``, ``"A5"`` (test) or ``"train-A"``, ``"train-A5"`` (training).
    distances : tuple of float
        Goal (m) of each row.
    scored : ndarray of bool, shape (D, n)
    miss : ndarray, shape (D, n)
        Signed horizontal miss at the hoop plane (m, + = long).
    goal_estimate : ndarray, shape (D, n)
        The online controller's estimate at the onset (m); NaN under NA and in training
        (the goal was given).
    goal_estimate_offline : ndarray, shape (D, n)
        The fitted estimator on the trial's recorded features (m); NaN under NA.
    pls_score : ndarray, shape (D, n)
        The PLS feature ``mu`` of the trial (first component); NaN under NA.
    mvc : ndarray, shape (D, n, 8)
        Mean %MVC per muscle (`CHANNELS` order) from the motion onset to the release.
    torque : ndarray, shape (D, n, 2)
        The wearer's mean absolute joint torque (N m) over the same span.
    peak_pressure : ndarray, shape (D, n, 2)
        Largest PAM pressure (MPa).
    release : ndarray, shape (D, n, 4)
        Release state ``q1, q2`` (rad), ``qd1, qd2`` (rad/s).
    """

    condition: str
    distances: tuple[float, ...]
    scored: np.ndarray
    miss: np.ndarray
    goal_estimate: np.ndarray
    goal_estimate_offline: np.ndarray
    pls_score: np.ndarray
    mvc: np.ndarray
    torque: np.ndarray
    peak_pressure: np.ndarray
    release: np.ndarray

    @property
    def shoot_rate(self) -> np.ndarray:
        """Fraction of throws scored per distance, shape (D,)."""
        return self.scored.mean(axis=1)


@dataclass(frozen=True)
class GoalModelFit:
    """The goal estimator of one bank's training session.

    Attributes
    ----------
    latency_ms, window_ms : float
        Chosen by grouped CV.
    cv_latencies_ms, cv_rmse, cv_rmse_sd : ndarray, shape (L,)
        The CV table (RMSE in m).
    cv_splits : int
    coef : ndarray, shape (12,)
    intercept : float
        ``y_hat = coef @ psi + intercept`` (m).
    score_slope, score_offset : float
        ``y_hat = score_slope * mu + score_offset`` with ``mu`` the PLS score.
    training : ConditionTrials
        The training throws (rows = training goals); ``goal_estimate_offline`` holds the
        in-sample estimates and ``pls_score`` the PLS feature.
    """

    latency_ms: float
    window_ms: float
    cv_latencies_ms: np.ndarray
    cv_rmse: np.ndarray
    cv_rmse_sd: np.ndarray
    cv_splits: int
    coef: np.ndarray
    intercept: float
    score_slope: float
    score_offset: float
    training: ConditionTrials


@dataclass(frozen=True)
class BankResult:
    """One assisted condition of one subject.

    Attributes
    ----------
    name : str
        ``"A"`` or ``"A5"``.
    goals : tuple of float
        Goals (m) of the bank's policies.
    weights : ndarray, shape (D, n_policies)
        Calibrated blend weights at each test distance.
    adaptation_change : ndarray, shape (D,)
        RMS change (N m) of the expected torque in the last adaptation round (0 under
        ``expectation="rollout"``): how close the wearer's expectation is to its fixed point.
    expected_torque : ndarray, shape (D, 2)
        Mean expected PAM torque (N m) over the movement, per test distance.
    adaptation_rounds : ndarray of int, shape (D,)
        Practice rounds used per test distance.
    goal_model : GoalModelFit
    trials : ConditionTrials
        The test throws.
    known_goal : ConditionTrials
        The same test throws (same noise) with the controller told the true goal.
    """

    name: str
    goals: tuple[float, ...]
    weights: np.ndarray
    adaptation_change: np.ndarray
    adaptation_rounds: np.ndarray
    expected_torque: np.ndarray
    goal_model: GoalModelFit
    trials: ConditionTrials
    known_goal: ConditionTrials


@dataclass(frozen=True)
class ReleaseError:
    """Noise-free release of one policy against a release target.

    Attributes
    ----------
    label : str
        E.g. ``"optimal 2 m"``, ``"A blend 2 m, w = (0.5, 0.5)"``.
    kind : str
        ``"optimal"`` or ``"blend"``.
    bank : str
        ``""`` for an optimal policy, else ``"A"`` or ``"A5"``.
    goal : float
        Goal (m) whose target the release is compared with.
    weights : tuple of float
        Blend weights (empty for an optimal policy).
    error : ndarray, shape (4,)
        ``|release - target|``: q1, q2 (rad), qd1, qd2 (rad/s).
    landing : float
        Where the ball descends through the hoop plane (m from the shoulder).
    scored : bool
    """

    label: str
    kind: str
    bank: str
    goal: float
    weights: tuple[float, ...]
    error: np.ndarray
    landing: float
    scored: bool


@dataclass(frozen=True)
class SubjectResult:
    """Everything measured on one simulated subject.

    Attributes
    ----------
    subject : str
        ``"S1"``, ``"S2"``, ...
    seed : int
        The `SimulatedSubject` seed (from the study's SeedSequence).
    body_mass, height : float
        kg, m.
    strength : ndarray, shape (2,)
        N m.
    motor_noise, emd_ms : float
    policy_status : dict of str to str
        iLQR status of each planned policy (key: goal in m, as text).
    release_errors : tuple of ReleaseError
        The paper's comparisons (optimal 1/2/3 m, blended 2 m) first, then the
        `StudyConfig.blend_goals` comparisons.
    time : ndarray, shape (N+1,)
        s from the movement start.
    trajectories : dict of str to ndarray of shape (N+1, 6)
        Noise-free state trajectories (`TRAJECTORY_COLUMNS`): ``"optimal <d> m"`` for the
        test distances and the ends of bank A, and the three `blend_labels` (blends for
        the middle test distance, 2 m by default).
    targets : dict of str to ndarray of shape (4,)
        Release target of each of those distances (key as in `policy_status`).
    na : ConditionTrials
    banks : dict of str to BankResult
    """

    subject: str
    seed: int
    body_mass: float
    height: float
    strength: np.ndarray
    motor_noise: float
    emd_ms: float
    policy_status: dict
    release_errors: tuple
    time: np.ndarray
    trajectories: dict
    targets: dict
    na: ConditionTrials
    banks: dict

    def condition(self, name: str) -> ConditionTrials:
        """The test trials of a condition in `ALL_CONDITIONS`."""
        if name == "NA":
            return self.na
        if name in self.banks:
            return self.banks[name].trials
        if name.endswith("-known") and name[: -len("-known")] in self.banks:
            return self.banks[name[: -len("-known")]].known_goal
        raise ValueError(f"condition must be one of {ALL_CONDITIONS}, got {name!r}")


@dataclass(frozen=True)
class MvcTest:
    """Welch's t-test of one muscle's %MVC, NA against an assisted condition.

    ``subject`` is ``"all"`` for the test pooled over subjects. ``t`` and ``p`` are NaN when
    both samples are constant.
    """

    subject: str
    distance: float
    muscle: str
    condition: str
    n: int
    mean_na: float
    sd_na: float
    mean: float
    sd: float
    t: float
    p: float

    @property
    def lower(self) -> bool:
        return self.mean < self.mean_na

    @property
    def significant(self) -> bool:
        return bool(self.p < 0.05) if not math.isnan(self.p) else False


def _welch(a: np.ndarray, b: np.ndarray) -> tuple[float, float]:
    if np.ptp(a) == 0 and np.ptp(b) == 0:
        return math.nan, math.nan
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        r = stats.ttest_ind(a, b, equal_var=False)
    return float(r.statistic), float(r.pvalue)


@dataclass(frozen=True)
class StudyResult:
    """The study's results; the statistics are computed from them on demand.

    Attributes
    ----------
    config : StudyConfig
    subjects : tuple of SubjectResult
    """

    config: StudyConfig
    subjects: tuple

    @property
    def subject_ids(self) -> tuple[str, ...]:
        return tuple(s.subject for s in self.subjects)

    def shoot_rate(self, condition: str) -> np.ndarray:
        """Goal-shoot rate (fraction) per subject and distance, shape (S, D)."""
        return np.array([s.condition(condition).shoot_rate for s in self.subjects])

    def mvc_tests(self, condition: str = "A", pooled: bool = False) -> tuple[MvcTest, ...]:
        """Welch's t-tests of %MVC, NA vs `condition`, per subject (or pooled over subjects),
        distance and muscle; in (subject, distance, muscle) order."""
        if condition not in BANKS:
            raise ValueError(f"condition must be one of {BANKS}, got {condition!r}")
        groups = [("all", self.subjects)] if pooled else [(s.subject, (s,)) for s in self.subjects]
        rows = []
        for sid, subs in groups:
            na = np.concatenate([s.na.mvc for s in subs], axis=1)
            x = np.concatenate([s.condition(condition).mvc for s in subs], axis=1)
            for i, d in enumerate(self.config.distances):
                for m, name in enumerate(CHANNELS):
                    a, b = na[i, :, m], x[i, :, m]
                    t, p = _welch(b, a)
                    rows.append(MvcTest(sid, d, name, condition, a.size, float(a.mean()), float(a.std(ddof=1)), float(b.mean()), float(b.std(ddof=1)), t, p))
        return tuple(rows)

    def shoot_rate_tests(self, condition: str = "A") -> tuple[dict, ...]:
        """Pooled over subjects, per distance: throws scored under NA and `condition`, and
        Fisher's exact test (two-sided) of the 2 x 2 table; one dict per distance with
        ``distance, scored_na, scored, n, p``."""
        if condition not in ALL_CONDITIONS or condition == "NA":
            raise ValueError(f"condition must be one of {ALL_CONDITIONS[1:]}, got {condition!r}")
        na = np.array([s.na.scored for s in self.subjects])  # (S, D, n)
        x = np.array([s.condition(condition).scored for s in self.subjects])
        rows = []
        for i, d in enumerate(self.config.distances):
            a, b, n = int(na[:, i].sum()), int(x[:, i].sum()), int(na[:, i].size)
            p = float(stats.fisher_exact([[a, n - a], [b, n - b]]).pvalue)
            rows.append({"distance": d, "scored_na": a, "scored": b, "n": n, "p": min(p, 1.0)})
        return tuple(rows)

    def release_errors(self) -> dict:
        """Per release-error label, over subjects: mean and max of each error component and
        the landing distances (m); ``{label: {"goal", "kind", "bank", "mean" (4,), "max"
        (4,), "landing" (S,)}}``."""
        out: dict = {}
        for s in self.subjects:
            for r in s.release_errors:
                e = out.setdefault(r.label, {"goal": r.goal, "kind": r.kind, "bank": r.bank, "errors": [], "landing": []})
                e["errors"].append(r.error)
                e["landing"].append(r.landing)
        for e in out.values():
            err = np.array(e.pop("errors"))
            e["mean"], e["max"] = err.mean(axis=0), err.max(axis=0)
            e["landing"] = np.array(e["landing"])
        return out

    def summary(self) -> dict:
        """Headline numbers (all derived from the results)."""
        cfg = self.config
        rates = {c: self.shoot_rate(c).mean(axis=0) for c in ALL_CONDITIONS}
        out: dict = {"shoot_rate_mean": {c: dict(zip(map(_key, cfg.distances), r)) for c, r in rates.items()}}
        for c in BANKS:
            per_subject = self.mvc_tests(c)
            out[f"mvc_{c}"] = {
                "pairs": len(per_subject),
                "lower": sum(r.lower for r in per_subject),
                "lower_significant": sum(r.lower and r.significant for r in per_subject),
                "higher_significant": sum((not r.lower) and r.significant for r in per_subject),
                "mean_ratio": float(np.mean([r.mean / r.mean_na for r in per_subject])),
            }
            est = np.array([s.condition(c).goal_estimate for s in self.subjects])  # (S, D, n)
            out[f"goal_estimate_{c}"] = {_key(d): {"mean": float(np.nanmean(est[:, i])), "sd": float(np.nanstd(est[:, i]))} for i, d in enumerate(cfg.distances)}
        return out

    # --- serialisation ----------------------------------------------------------------------

    def to_dict(self) -> dict:
        """Every number of the study as plain JSON types (NaN -> None)."""
        cfg = self.config
        statistics = {
            "shoot_rate": {c: _jsonable(self.shoot_rate(c)) for c in ALL_CONDITIONS},
            "shoot_rate_tests": {c: _jsonable(self.shoot_rate_tests(c)) for c in ALL_CONDITIONS[1:]},
            "mvc_tests": {c: [_jsonable(r) for r in self.mvc_tests(c)] for c in BANKS},
            "mvc_tests_pooled": {c: [_jsonable(r) for r in self.mvc_tests(c, pooled=True)] for c in BANKS},
            "release_errors": _jsonable(self.release_errors()),
            "summary": _jsonable(self.summary()),
        }
        return {
            "format": "goalassist-study",
            "version": 1,
            "simulated": True,
            "note": "SIMULATED subjects (goalassist.SimulatedSubject); no recordings of people.",
            "config": _jsonable(cfg.to_dict()),
            "muscles": list(MUSCLES),
            "channels": list(CHANNELS),
            "conditions": list(ALL_CONDITIONS),
            "trajectory_columns": list(TRAJECTORY_COLUMNS),
            "subjects": [_jsonable(s) for s in self.subjects],
            "statistics": statistics,
        }

    def to_json(self) -> str:
        """`to_dict` as deterministic JSON text (no timestamps or timings)."""
        return json.dumps(self.to_dict(), indent=1, allow_nan=False) + "\n"


def _key(d: float) -> str:
    return f"{d:g}"


def _jsonable(obj):
    """Plain JSON types: dataclasses to dicts, arrays to lists, NaN/inf to None."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        d = {f.name: _jsonable(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
        if isinstance(obj, ConditionTrials):
            d["shoot_rate"] = _jsonable(obj.shoot_rate)
        return d
    if isinstance(obj, dict):
        return {str(k): _jsonable(x) for k, x in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(x) for x in obj]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist())
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        x = float(obj)
        return x if math.isfinite(x) else None
    if obj is None or isinstance(obj, str):
        return obj
    raise TypeError(f"cannot serialise {type(obj).__name__}")


# --- one subject ------------------------------------------------------------------------------


def subject_seeds(config: StudyConfig) -> list[int]:
    """The `SimulatedSubject` seed of each subject (from ``SeedSequence(seed).spawn(n)``)."""
    return [int(s.generate_state(1)[0]) for s in np.random.SeedSequence(config.seed).spawn(config.n_subjects)]


class _Setup:
    """A subject, its policies, banks and weight maps (cheap: rebuilt in each worker)."""

    def __init__(self, index: int, seed: int, config: StudyConfig):
        self.index, self.seed, self.config = index, seed, config
        self.id = f"S{index + 1}"
        self.sim = SimulatedSubject(seed=seed, subject_id=self.id)
        self.body = self.sim.body
        self.policies = plan_bank_policies(self.body, self.sim.task, config)
        self.banks = {b: BlendedPolicy([self.policies[g] for g in config.bank(b)], temperature=config.temperature) for b in BANKS}
        self.wmaps = {b: calibrate_weights(self.banks[b], self.body, goal_range=(config.bank(b)[0], config.bank(b)[-1])) for b in BANKS}

    def task(self, d: float) -> ThrowTask:
        return dataclasses.replace(self.sim.task, distance=d)


def plan_bank_policies(body: Subject, task: ThrowTask, config: StudyConfig) -> dict:
    """Optimal policies (goal m -> Policy) for every goal the study needs, on `body`'s arm."""
    goals = sorted(set(config.bank_goals) | set(config.bank5_goals) | set(config.distances))
    return {g: plan_throw(body, dataclasses.replace(task, distance=g)) for g in goals}


def study_banks(subject: SubjectResult, config: StudyConfig) -> dict:
    """Re-plan a subject's banks (``{"A": BlendedPolicy, "A5": BlendedPolicy}``) from its
    anthropometrics, e.g. to save them; planning is deterministic, so these are the banks
    the study used."""
    body = Subject(body_mass=subject.body_mass, height=subject.height)
    policies = plan_bank_policies(body, ThrowTask(), config)
    return {b: BlendedPolicy([policies[g] for g in config.bank(b)], temperature=config.temperature) for b in BANKS}


def _pam_profile(plant: ArmPam, trial, horizon: int) -> np.ndarray:
    """PAM joint torque (N m) at each plan step of a trial, shape (horizon, 2)."""
    start = trial.n_samples - 1 - horizon  # samples before the plan's first step (the hold)
    prev = np.vstack([np.zeros((1, 2)), trial.pressure_ref[:-1]])
    states = np.hstack([trial.q, trial.qd, trial.pressure, prev])[start : start + horizon]
    return np.array([plant.pam_torques(x) for x in states])


def _rollout_profile(blend: BlendedPolicy, task: ThrowTask, weights) -> np.ndarray:
    xs = blend.rollout(task.start_state(), weights)
    return np.array([blend.model.pam_torques(x) for x in xs[:-1]])


def _known_goal_controller(blend, wmap, d: float, config: StudyConfig) -> AssistController:
    return AssistController(blend, goal_model=(np.zeros(12), float(d)), weights=wmap, latency_ms=config.latencies_ms[0], window_ms=config.window_ms)


def _movement(trial) -> slice:
    """Kinematic samples from the motion onset to the release (from the start of the
    recording if the shoulder never reaches the onset threshold)."""
    try:
        return slice(motion_onset(trial.qd[:, 0]), trial.n_samples)
    except ValueError:
        return slice(0, trial.n_samples)


def _record(condition: str, distances, trials, estimates=None, estimator=None, latency_ms=None, window_ms=None) -> ConditionTrials:
    """Per-trial outcomes; `trials[i][k]` is throw k at distances[i]."""
    D, n = len(distances), len(trials[0])
    out = {
        "scored": np.zeros((D, n), dtype=bool),
        "miss": np.zeros((D, n)),
        "goal_estimate": np.full((D, n), np.nan),
        "goal_estimate_offline": np.full((D, n), np.nan),
        "pls_score": np.full((D, n), np.nan),
        "mvc": np.zeros((D, n, len(CHANNELS))),
        "torque": np.zeros((D, n, 2)),
        "peak_pressure": np.zeros((D, n, 2)),
        "release": np.zeros((D, n, 4)),
    }
    for i in range(D):
        for k, t in enumerate(trials[i]):
            span = _movement(t)
            out["scored"][i, k] = bool(t.scored)
            out["miss"][i, k] = t.miss
            out["mvc"][i, k] = 100.0 * t.envelope[2 * span.start :].mean(axis=0)
            out["torque"][i, k] = np.abs(t.tau_human[span]).mean(axis=0)
            out["peak_pressure"][i, k] = t.pressure.max(axis=0)
            out["release"][i, k] = np.concatenate([t.q[-1], t.qd[-1]])
            if estimates is not None and estimates[i][k] is not None:
                out["goal_estimate"][i, k] = estimates[i][k]
            if estimator is not None:
                try:
                    psi = trial_features(t, latency_ms, window_ms)[None, :]
                except ValueError:
                    continue
                out["goal_estimate_offline"][i, k] = estimator.predict(psi)[0]
                out["pls_score"][i, k] = estimator.project(psi)[0, 0]
    return ConditionTrials(condition=condition, distances=tuple(distances), **out)


def middle_distance(config: StudyConfig) -> float:
    """The test distance of the blend comparison (the paper's 2 m): the middle one."""
    return config.distances[len(config.distances) // 2]


def blend_labels(config: StudyConfig) -> tuple[str, str, str]:
    """Labels of the noise-free blends for `middle_distance`: bank A with equal weights (the
    paper's ``w = (0.5, 0.5)``), bank A calibrated, bank A5 calibrated."""
    d = _key(middle_distance(config))
    n = len(config.bank_goals)
    equal = "w = (0.5, 0.5)" if n == 2 else f"w = 1/{n} each"
    return (f"A blend {d} m, {equal}", f"A blend {d} m, calibrated", f"A5 blend {d} m, calibrated")


def _policies_part(s: _Setup) -> dict:
    """Release errors and trajectories of the noise-free policies."""
    cfg = s.config
    body = s.body
    errors = []

    def add(label, kind, bank, goal, weights, xs):
        task = s.task(goal)
        target = task.release_target(body)
        flight = ball_flight(body, xs[-1], task)
        errors.append(ReleaseError(label, kind, bank, goal, tuple(float(w) for w in weights), np.abs(xs[-1, :4] - target), flight.distance, flight.scored))

    trajectories = {}
    for d in sorted(set(cfg.distances) | {cfg.bank_goals[0], cfg.bank_goals[-1]}):
        xs = s.policies[d].solution.x
        if d in cfg.distances:
            add(f"optimal {_key(d)} m", "optimal", "", d, (), xs)
        trajectories[f"optimal {_key(d)} m"] = xs[:, :6]
    mid = middle_distance(cfg)
    x0 = s.task(mid).start_state()
    n_a = s.banks["A"].n_policies
    equal = np.full(n_a, 1.0 / n_a)
    labels = blend_labels(cfg)
    for label, bank, w in ((labels[0], "A", equal), (labels[1], "A", s.wmaps["A"](mid)), (labels[2], "A5", s.wmaps["A5"](mid))):
        xs = s.banks[bank].rollout(x0, w)
        add(label, "blend", bank, mid, w, xs)
        trajectories[label] = xs[:, :6]
    for g in cfg.blend_goals:
        task = s.task(g)
        opt = s.policies[g] if g in s.policies else plan_throw(body, task)
        add(f"optimal {_key(g)} m", "optimal", "", g, (), opt.solution.x)
        for b in BANKS:
            add(f"{b} blend {_key(g)} m, calibrated", "blend", b, g, s.wmaps[b](g), s.banks[b].rollout(task.start_state(), s.wmaps[b](g)))
    # the paper's comparisons first, in a stable order, without duplicates
    seen, unique = set(), []
    for r in errors:
        if r.label not in seen:
            seen.add(r.label)
            unique.append(r)
    return {
        "policy_status": {_key(g): p.solution.status for g, p in s.policies.items()},
        "release_errors": tuple(unique),
        "time": np.arange(s.policies[mid].solution.x.shape[0]) * s.sim.dt,
        "trajectories": trajectories,
        "targets": {_key(d): s.task(d).release_target(body) for d in sorted(set(cfg.distances) | set(cfg.bank_goals))},
    }


def _na_part(s: _Setup) -> ConditionTrials:
    cfg = s.config
    trials = [[s.sim.throw(d, k, session=TEST_SESSION, condition="NA") for k in range(cfg.throws)] for d in cfg.distances]
    return _record("NA", cfg.distances, trials)


def _expected_assist(s: _Setup, bank: str, d: float) -> tuple[np.ndarray, float, int]:
    """The PAM torque (N, 2) the wearer expects at distance `d`, the last adaptation change
    (N m) and the rounds used."""
    cfg = s.config
    blend, wmap = s.banks[bank], s.wmaps[bank]
    horizon = s.sim.task.horizon
    if cfg.expectation == "rollout":
        return _rollout_profile(blend, s.task(d), wmap(d)), 0.0, 0
    twin = SimulatedSubject(seed=s.seed, motor_noise=0.0, planning_noise=0.0, subject_id=s.id)
    ctrl = _known_goal_controller(blend, wmap, d, cfg)
    expected = np.zeros((horizon, 2))
    change = math.nan
    for rounds in range(1, cfg.adaptation_rounds + 1):
        trial = twin.throw(d, 0, session=ADAPT_SESSION, assist=ctrl, expected_assist=expected, condition="adapt")
        new = _pam_profile(s.sim.plant, trial, horizon)
        change = float(np.sqrt(np.mean((new - expected) ** 2)))
        expected = new
        if change < cfg.adaptation_tol:
            break
    return expected, change, rounds


def _bank_part(s: _Setup, bank: str) -> BankResult:
    cfg = s.config
    blend, wmap = s.banks[bank], s.wmaps[bank]
    goals = sorted(set(cfg.distances) | set(cfg.train_goals))
    expected, change, rounds = {}, {}, {}
    for d in goals:
        expected[d], change[d], rounds[d] = _expected_assist(s, bank, d)

    # Training session: assisted with the goal known.
    train = []
    for g in cfg.train_goals:
        ctrl = _known_goal_controller(blend, wmap, g, cfg)
        train.append([s.sim.throw(g, k, session=TRAIN_SESSION, assist=ctrl, expected_assist=expected[g], condition=f"train-{bank}") for k in range(cfg.throws)])
    flat = [t for row in train for t in row]
    n_splits = min(5, cfg.throws)
    sel = select_latency(flat, cfg.latencies_ms, (cfg.window_ms,), groups="block", n_splits=n_splits)
    X, y = onset_features(flat, sel.latency_ms, sel.window_ms)
    est = GoalEstimator(n_components=1).fit(X, y)
    coef, intercept = est.to_linear()
    mu = est.project(X)[:, 0]
    slope, offset = np.polyfit(mu, est.predict(X), 1)
    training = _record(f"train-{bank}", cfg.train_goals, train, estimator=est, latency_ms=sel.latency_ms, window_ms=sel.window_ms)

    # Test session: the online controller with the estimated goal.
    ctrl = AssistController(blend, goal_model=(coef, intercept), weights=wmap, latency_ms=sel.latency_ms, window_ms=sel.window_ms)
    trials, estimates = [], []
    for d in cfg.distances:
        row, est_row = [], []
        for k in range(cfg.throws):
            row.append(s.sim.throw(d, k, session=TEST_SESSION, assist=ctrl, expected_assist=expected[d], condition=bank))
            est_row.append(ctrl.goal_estimate)
        trials.append(row)
        estimates.append(est_row)
    known = [
        [s.sim.throw(d, k, session=TEST_SESSION, assist=_known_goal_controller(blend, wmap, d, cfg), expected_assist=expected[d], condition=f"{bank}-known") for k in range(cfg.throws)]
        for d in cfg.distances
    ]
    fit = GoalModelFit(
        latency_ms=sel.latency_ms,
        window_ms=sel.window_ms,
        cv_latencies_ms=np.array([r.latency_ms for r in sel.table]),
        cv_rmse=np.array([r.rmse for r in sel.table]),
        cv_rmse_sd=np.array([r.rmse_std for r in sel.table]),
        cv_splits=n_splits,
        coef=coef,
        intercept=intercept,
        score_slope=float(slope),
        score_offset=float(offset),
        training=training,
    )
    return BankResult(
        name=bank,
        goals=cfg.bank(bank),
        weights=np.array([wmap(d) for d in cfg.distances]),
        adaptation_change=np.array([change[d] for d in cfg.distances]),
        adaptation_rounds=np.array([rounds[d] for d in cfg.distances], dtype=np.int64),
        expected_torque=np.array([expected[d].mean(axis=0) for d in cfg.distances]),
        goal_model=fit,
        trials=_record(bank, cfg.distances, trials, estimates, est, sel.latency_ms, sel.window_ms),
        known_goal=_record(f"{bank}-known", cfg.distances, known),
    )


#: The independent pieces of one subject's work (run as separate joblib tasks).
PARTS = ("policies", "NA") + BANKS


def _run_part(index: int, seed: int, config: StudyConfig, part: str):
    s = _Setup(index, seed, config)
    if part == "policies":
        return _policies_part(s)
    if part == "NA":
        return _na_part(s)
    return _bank_part(s, part)


def _part_trials(config: StudyConfig, part: str) -> int:
    d, n = len(config.distances), config.throws
    if part == "policies":
        return 0
    if part == "NA":
        return d * n
    adapt_goals = len(set(config.distances) | set(config.train_goals))
    return (config.adaptation_rounds * adapt_goals if config.expectation == "adapted" else 0) + n * len(config.train_goals) + 2 * d * n


def run_study(config: StudyConfig | None = None, progress: bool = True) -> StudyResult:
    """Run the simulated study.

    Parameters
    ----------
    config : StudyConfig or None
        None = the defaults (3 subjects, 10 throws per distance and condition).
    progress : bool
        Show a tqdm bar (simulated throws) on stderr.

    Returns
    -------
    StudyResult
    """
    import joblib
    from joblib import Parallel, delayed
    from tqdm.auto import tqdm

    config = StudyConfig() if config is None else config
    if not isinstance(config, StudyConfig):
        raise ValueError(f"config must be a StudyConfig, got {type(config).__name__}")
    seeds = subject_seeds(config)
    tasks = [(i, part) for i in range(config.n_subjects) for part in PARTS]
    # Longest first: the assisted parts dominate, so they start before the short ones.
    order = sorted(range(len(tasks)), key=lambda j: -_part_trials(config, tasks[j][1]))
    # joblib >= 1.4 hands results back as they finish; older ones in submission order.
    unordered = tuple(int(x) for x in joblib.__version__.split(".")[:2]) >= (1, 4)
    parallel = Parallel(n_jobs=config.jobs, return_as="generator_unordered" if unordered else "generator")
    total = config.n_subjects * config.n_trials()
    done: dict = {}
    with tqdm(total=total, desc="simulated throws", unit="throw", disable=not progress) as bar:
        jobs = (delayed(_tagged)(j, tasks[j][0], seeds[tasks[j][0]], config, tasks[j][1]) for j in order)
        for j, payload in parallel(jobs):
            done[j] = payload
            i, part = tasks[j]
            bar.update(_part_trials(config, part))
            bar.set_postfix_str(f"S{i + 1} {part} done")
    subjects = []
    for i in range(config.n_subjects):
        parts = {part: done[tasks.index((i, part))] for part in PARTS}
        sim = SimulatedSubject(seed=seeds[i], subject_id=f"S{i + 1}")
        subjects.append(
            SubjectResult(
                subject=sim.subject_id,
                seed=seeds[i],
                body_mass=sim.body_mass,
                height=sim.height,
                strength=np.array(sim.strength),
                motor_noise=sim.motor_noise,
                emd_ms=sim.emd * 1e3,
                na=parts["NA"],
                banks={b: parts[b] for b in BANKS},
                **parts["policies"],
            )
        )
    return StudyResult(config=config, subjects=tuple(subjects))


def _tagged(j: int, index: int, seed: int, config: StudyConfig, part: str):
    return j, _run_part(index, seed, config, part)


__all__ = [
    "ALL_CONDITIONS",
    "BANKS",
    "CONDITIONS",
    "KNOWN_GOAL",
    "BankResult",
    "ConditionTrials",
    "GoalModelFit",
    "MvcTest",
    "ReleaseError",
    "StudyConfig",
    "StudyResult",
    "SubjectResult",
    "blend_labels",
    "middle_distance",
    "run_study",
    "study_banks",
    "subject_seeds",
]

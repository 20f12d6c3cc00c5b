"""Settings of the simulated study (`StudyConfig`) and the parameters a sweep may vary.

Everything that changes a result is a field of `StudyConfig` and is written to
``results.json``; execution settings (`jobs`, the Dask scheduler) are not.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from .. import _validation as v
from .._core import DEFAULT_WINDOW_MS
from ..assist import ASSIST_MODES, ESTIMATORS  # the controller's modes and the estimator variants (`goalassist.assist`)
from ..wearer.robot import ROBOT_PARAMETERS, RobotSpec, check_robot_override
from ..wearer.parameters import RELEASE_RULES, REPLAN_RULES
from ..wearer.parameters import check as check_wearer
from .wearer_params import WEARER_PARAMETERS

#: Ablation switches of the throw (each restores the earlier harness when switched back):
#: ``release`` "sensed" (the wearer lets go when its estimate reaches the planned release
#: point) or "clock" (exactly `horizon` ticks after its movement start); ``scoring``
#: "geometry" (ball, ring and rims as bodies, closest-approach miss) or "centre" (centre
#: crossing within hoop - ball radius, saturating miss); ``entry`` "max-margin" (the entry
#: angle per distance whose release velocity has the widest margin to rim contact) or "fixed50" (50 deg).
SCORING_RULES = ("geometry", "centre")
ENTRY_RULES = ("max-margin", "fixed50")
#: How the distances of a block are ordered (`StudyConfig.order`).
ORDERS = ("random", "fixed")
#: The assisted conditions and their banks.
BANKS = ("A", "A5")
#: The mode of the paper's scheme: the reference of every comparison, run as condition "A".
REFERENCE_MODE = "lbc-clock"


def arm_parts(arm: str) -> tuple[str, str | None]:
    """An assist arm, ``"<mode>"`` or ``"<mode>/<estimator>"`` (e.g. ``"lbc-clock/refined"``:
    the paper's controller with the refined estimator), as ``(mode, estimator or None)``;
    None runs the study's online estimator (`StudyConfig.estimator`)."""
    mode, _, estimator = str(arm).partition("/")
    if mode not in ASSIST_MODES:
        raise ValueError(f"assist mode must be one of {ASSIST_MODES}, got {arm!r}")
    if estimator and estimator not in ESTIMATORS:
        raise ValueError(f"assist {arm!r}: the estimator after '/' must be one of {ESTIMATORS}")
    return mode, estimator or None


def mode_condition(mode: str) -> str:
    """The condition an assist arm (`arm_parts`) runs as: ``"A"`` for the reference,
    ``"A:<arm>"`` else."""
    arm_parts(mode)
    return "A" if mode == REFERENCE_MODE else f"A:{mode}"
#: Test conditions in report order: no robot, robot worn without assist, assist with the
#: paper's 1 m + 3 m bank, assist with the five-policy bank (goal estimated online).
CONDITIONS = ("NR", "NA", "A", "A5")
#: The diagnostic: the same banks with the controller *given* the true goal.
KNOWN_GOAL = ("A-known", "A5-known")
ALL_CONDITIONS = CONDITIONS + KNOWN_GOAL
#: How each condition is named everywhere (stdout, JSON ``condition_labels``, report, figures).
CONDITION_LABELS = {
    "NR": "NR (no robot)",
    "NA": "NA (robot, no assist)",
    "A": "A (1 m + 3 m bank, goal estimated)",
    "A5": "A5 (five-policy bank, goal estimated)",
    "A-known": "A, goal given (diagnostic)",
    "A5-known": "A5, goal given (diagnostic)",
}


def distance_key(d: float) -> str:
    """A distance (m) as the key of results.json's per-distance entries: ``"2"``, ``"2.5"``."""
    return f"{d:g}"


#: The wide latency grid of the cross-validation (ms): 0-150 ms in 10 ms steps, so that the
#: chosen latency can lie inside the grid (the paper's 60-100 ms is its middle).
WIDE_LATENCIES_MS = tuple(float(x) for x in range(0, 151, 10))
#: Controller parameters a sweep may vary (besides the wearer's).
CONTROLLER_PARAMETERS = {
    "temperature": ("LBC temperature of both banks", 1e-2, 1e8, ""),
    "latency": ("fixed feature latency (ms) instead of the CV choice", 0.0, 150.0, "ms"),
    "robot_error": ("scale on the robot's drawn model errors and sensor noise", 0.0, 3.0, "x"),
}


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
        Local worker processes; None = all cores. Never changes a result and is
        not written to ``results.json``.
    bank_goals, bank5_goals : tuple of float
        Goals (m) of the paper's bank (condition A) and of the five-policy bank (A5).
    train_goals : tuple of float
        Goals (m) of the paper's estimator training throws (1 and 3 m).
    known_goal_goals : tuple of float
        Goals (m) of the assisted goal-known block (the estimator's training data; it holds
        the paper's `train_goals` and the extra goals the ``train123``/``monotone`` variants
        and the hold-one-goal-out check need).
    latencies_ms : tuple of float
        Candidate feature latencies (ms) for grouped CV.
    window_ms : float
        Feature window (ms).
    latency_ms : float or None
        A fixed latency (ms) instead of the CV choice (for sweeps); None = CV.
    temperature : float or None
        LBC temperature of both banks; None = the core's default.
    estimator : {"paper", "train123", "monotone"}
        The variant that drives the online controller (`ESTIMATORS`); all are evaluated
        offline on the same throws.
    blend_goals : tuple of float
        Goals (m) at which both banks' noise-free blends are compared with the optimum.
    wearer : tuple of (str, float)
        Overrides of the simulated wearer's parameters (`WEARER_PARAMETERS`), applied to
        every subject; the rest are drawn per subject.
    robot_error : float
        Scale on each simulated robot's drawn model errors and pressure-sensor noise
        (`goalassist.wearer.robot`); 1 = the stated ranges, 0 = every robot is exactly the
        nominal one the controller plans on.
    robot_burden : bool
        True: the exoskeleton carries its bladder force and friction (planned for, nominally,
        by the banks). False: the old robot (slack PAMs at 0 MPa, no friction), for ablations.
    robot : tuple of (str, float)
        Overrides of the robot's nominal entries (`ROBOT_PARAMETERS`), for sweeps.
    release, scoring, entry : str
        The throw's ablation switches (`RELEASE_RULES`, `SCORING_RULES`, `ENTRY_RULES`).
    replan : {"converged", "capped"}
        How the wearers' re-plans end: ``"converged"`` (to the plan tolerance, or counted as
        not converged) or ``"capped"``, the old rule of at most 60 iterations, whose unfinished
        plans add miss spread (for the ablation).
    order : {"random", "fixed"}
        Order of the distances within each block: ``"random"`` drawn per subject and block
        from the subject's seed (`goalassist.study.protocol.distance_order`); ``"fixed"``
        always `distances` as given (1 -> 2 -> 3 m, the old protocol; for the ablation).
    assist : tuple of str
        Assist modes (`ASSIST_MODES`) run on bank A with the goal estimated online, each as
        its own condition from the same post-familiarisation wearer and the same draws
        (`mode_condition`); ``"lbc-clock"`` is condition A itself and always runs, as the
        reference. An entry ``"<mode>/<estimator>"`` runs the mode with that estimator
        variant instead of `estimator` (`arm_parts`; ``"lbc-clock/refined"`` against A is
        the paired test of refinement). Written to ``results.json`` only when it is not the
        default.
    """

    n_subjects: int = 3
    throws: int = 10
    distances: tuple[float, ...] = (1.0, 2.0, 3.0)
    seed: int = 0
    jobs: int | None = 2
    bank_goals: tuple[float, ...] = (1.0, 3.0)
    bank5_goals: tuple[float, ...] = (1.0, 1.5, 2.0, 2.5, 3.0)
    train_goals: tuple[float, ...] = (1.0, 3.0)
    known_goal_goals: tuple[float, ...] = (1.0, 2.0, 3.0)
    latencies_ms: tuple[float, ...] = WIDE_LATENCIES_MS
    window_ms: float = DEFAULT_WINDOW_MS
    latency_ms: float | None = None
    temperature: float | None = None
    estimator: str = "paper"
    blend_goals: tuple[float, ...] = (1.25, 1.75, 2.0, 2.25, 2.75)
    wearer: tuple = ()
    robot_error: float = 1.0
    robot_burden: bool = True
    robot: tuple = ()
    release: str = "sensed"
    scoring: str = "geometry"
    entry: str = "max-margin"
    replan: str = "converged"
    order: str = "random"
    assist: tuple[str, ...] = (REFERENCE_MODE,)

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
        for name, at_least in (("distances", 1), ("bank_goals", 2), ("bank5_goals", 2), ("train_goals", 2), ("known_goal_goals", 2), ("blend_goals", 1)):
            g = _goals(getattr(self, name), name)
            _increasing(g, name, at_least)
            put(name, g)
        lat = tuple(float(v.real(x, "latencies_ms")) for x in self.latencies_ms)
        if not lat or min(lat) < 0:
            raise ValueError(f"latencies_ms must be non-empty and >= 0 ms, got {lat}")
        put("latencies_ms", lat)
        put("window_ms", v.positive(self.window_ms, "window_ms"))
        if self.latency_ms is not None:
            x = v.real(self.latency_ms, "latency_ms")
            lo, hi = CONTROLLER_PARAMETERS["latency"][1:3]
            if not lo <= x <= hi:
                raise ValueError(f"latency_ms must lie in [{lo:g}, {hi:g}] ms, got {x:g}")
            put("latency_ms", x)
        if self.temperature is not None:
            put("temperature", v.positive(self.temperature, "temperature"))
        if self.order not in ORDERS:
            raise ValueError(f"order must be one of {ORDERS}, got {self.order!r}")
        if self.estimator not in ESTIMATORS:
            raise ValueError(f"estimator must be one of {ESTIMATORS}, got {self.estimator!r}")
        missing = [g for g in self.train_goals if g not in self.known_goal_goals]
        if missing:
            raise ValueError(f"train_goals {missing} must be among known_goal_goals {self.known_goal_goals}")
        for bank in ("bank_goals", "bank5_goals"):
            g = getattr(self, bank)
            for name in ("distances", "train_goals", "known_goal_goals", "blend_goals"):
                outside = [d for d in getattr(self, name) if not g[0] <= d <= g[-1]]
                if outside:
                    raise ValueError(f"{name} {outside} lie outside {bank} ({g[0]:g}-{g[-1]:g} m): a blend cannot reach them")
        for name, allowed in (("release", RELEASE_RULES), ("scoring", SCORING_RULES), ("entry", ENTRY_RULES)):
            if getattr(self, name) not in allowed:
                raise ValueError(f"{name} must be one of {allowed}, got {getattr(self, name)!r}")
        if self.replan not in REPLAN_RULES:
            raise ValueError(f"replan must be one of {REPLAN_RULES}, got {self.replan!r}")
        wearer = dict(self.wearer.items() if isinstance(self.wearer, dict) else (tuple(p) for p in self.wearer))
        put("wearer", tuple(sorted((str(k), check_wearer(k, x)) for k, x in wearer.items())))
        modes = (self.assist,) if isinstance(self.assist, str) else tuple(self.assist)
        if not modes or len(set(modes)) != len(modes):
            raise ValueError(f"assist must be distinct modes among {ASSIST_MODES}, got {self.assist!r}")
        try:
            for m in modes:
                arm_parts(m)
        except ValueError:
            raise ValueError(f"assist must be distinct modes among {ASSIST_MODES} (or MODE/ESTIMATOR, the estimator among {ESTIMATORS}), got {self.assist!r}") from None
        put("assist", modes)
        spec = RobotSpec(error=self.robot_error, burden=self.robot_burden, overrides=self.robot)  # validates all three
        put("robot_error", spec.error)
        put("robot_burden", spec.burden)
        put("robot", spec.overrides)

    def robot_spec(self) -> RobotSpec:
        """The exoskeleton every simulated wearer of this study wears."""
        return RobotSpec(error=self.robot_error, burden=self.robot_burden, overrides=self.robot)

    def bank(self, name: str) -> tuple[float, ...]:
        """Goals (m) of bank ``"A"`` or ``"A5"``."""
        if name not in BANKS:
            raise ValueError(f"bank must be one of {BANKS}, got {name!r}")
        return self.bank_goals if name == "A" else self.bank5_goals

    def to_dict(self) -> dict:
        """The settings that define the results (everything but `jobs`)."""
        d = dataclasses.asdict(self)
        del d["jobs"]
        d["wearer"] = dict(self.wearer)
        d["robot"] = dict(self.robot)
        if self.assist == (REFERENCE_MODE,):
            del d["assist"]  # the default run's results.json stays as it was
        return d

    def extra_modes(self) -> tuple[str, ...]:
        """The assist modes besides the reference (each its own condition, `mode_condition`)."""
        return tuple(m for m in self.assist if m != REFERENCE_MODE)

    @classmethod
    def from_dict(cls, d: dict, jobs: int | None = 1) -> StudyConfig:
        """The inverse of `to_dict` (e.g. from ``results.json``), with `jobs` given."""
        names = {f.name for f in dataclasses.fields(cls)} - {"jobs"}
        unknown = sorted(set(d) - names)
        if unknown:
            raise ValueError(f"unknown StudyConfig settings {unknown}")
        return cls(**{k: tuple(x) if isinstance(x, list) else x for k, x in d.items()}, jobs=jobs)

    def with_parameter(self, name: str, value: float) -> StudyConfig:
        """This configuration with one sweep parameter set: a wearer parameter
        (`WEARER_PARAMETERS`), a robot entry (`ROBOT_PARAMETERS`), ``robot_error``,
        ``temperature`` or ``latency`` (ms)."""
        if name == "robot_error":
            return dataclasses.replace(self, robot_error=value)
        if name in ROBOT_PARAMETERS:
            return dataclasses.replace(self, robot=tuple({**dict(self.robot), name: check_robot_override(name, value)}.items()))
        if name == "temperature":
            return dataclasses.replace(self, temperature=value)
        if name == "latency":
            return dataclasses.replace(self, latency_ms=value)
        return dataclasses.replace(self, wearer=tuple({**dict(self.wearer), name: check_wearer(name, value)}.items()))


def sweep_parameters() -> dict:
    """Every parameter a sweep may vary: name -> (description, low, high, unit)."""
    out = {name: (p.description, p.low, p.high, p.unit) for name, p in WEARER_PARAMETERS.items()}
    out.update({name: (p.description, p.low, p.high, p.unit) for name, p in ROBOT_PARAMETERS.items()})
    out.update(CONTROLLER_PARAMETERS)
    return out


def check_sweep_value(name: str, value) -> float:
    """`value` for sweep parameter `name`; ValueError naming it (and its range) otherwise."""
    params = sweep_parameters()
    if name not in params:
        raise ValueError(f"unknown sweep parameter {name!r}; known: {', '.join(sorted(params))}")
    _, lo, hi, unit = params[name]
    return v.table_value(name, value, lo, hi, unit)

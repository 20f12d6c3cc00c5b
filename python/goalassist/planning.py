"""Optimal control: the quadratic cost family, the iLQR/iLQG solve (started from a control guess
or, multiple shooting, from a state guess: see :func:`solve`) and the optimal throw policies."""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field, fields, replace

import numpy as np

from . import _core
from . import _validation as v
from .subject import Subject
from .throw import ThrowTask


@dataclass(frozen=True)
class Cost:
    """The cost family every problem uses, in these exact units (so results compare with peers).

    ``running = dt [1/2 (u-u_ref)' R (u-u_ref) + 1/2 du' Rd du + 1/2 (x-x_ref)' Q (x-x_ref)
    + joint-range penalty]``, ``terminal = 1/2 (x_N - x_target)' Qf (x_N - x_target)``, with
    ``du = (u_k - u_{k-1}) / dt``. Weights are scalars, diagonals (vectors) or full symmetric
    PSD matrices; ``None`` switches a term off. ``Rd`` needs a model whose state carries the
    previous command (``ArmPam``). The range penalty acts on state entries with a finite
    ``x_min``/``x_max`` (use ``-inf``/``inf`` elsewhere).
    """

    R: object = None
    Rd: object = None
    Q: object = None
    Qf: object = None
    x_target: object = None
    x_ref: object = None
    u_ref: object = None
    x_min: object = None
    x_max: object = None
    limit_weight: float = _core.DEFAULT_LIMIT_WEIGHT
    limit_width: float = _core.DEFAULT_LIMIT_WIDTH

    def as_dict(self) -> dict:
        return {f.name: getattr(self, f.name) for f in fields(self)}


@dataclass(frozen=True)
class MotorNoise:
    """Signal-dependent motor noise for the generalised iLQG (Todorov & Li 2005).

    The command is perturbed before it enters the plant, ``x' = f(x, u + eps)``, with
    independent ``eps_i ~ N(0, sigma_i^2)`` and ``sigma_i = scale_i |u_i| + constant_i``.
    The solver then minimises the second-order expected cost: each knot adds
    ``1/2 sum_i sigma_i(u)^2 (f_u' V'_xx f_u)_ii`` to its Q-function, which changes ``Q_u``,
    ``Q_uu`` and so the feedforward and the feedback gains (larger commands cost more because
    they are noisier). ``scale`` is dimensionless, ``constant`` is in the control's units;
    each is a scalar (every control) or one entry per control, finite and ``>= 0``. Zero noise
    is plain iLQR.
    """

    scale: object = 0.0
    constant: object = 0.0

    def __post_init__(self):
        for name in ("scale", "constant"):
            raw = getattr(self, name)
            # finite_array makes 0-d input 1-d; keep a scalar a scalar.
            a = v.finite_array(raw, f"noise.{name}").reshape(np.shape(raw))
            if a.ndim > 1:
                raise ValueError(f"noise.{name} must be a scalar or a 1-D array, got shape {a.shape}")
            if np.any(a < 0):
                raise ValueError(f"noise.{name} must be >= 0, got {a.tolist()}")
            object.__setattr__(self, name, float(a) if a.ndim == 0 else a)

    def std(self, u) -> np.ndarray:
        """Noise standard deviation ``scale |u| + constant`` for commands `u` (..., nu)."""
        return np.asarray(self.scale) * np.abs(np.asarray(u, dtype=float)) + np.asarray(self.constant)


@dataclass(frozen=True)
class Solution:
    """An iLQR solution along a horizon of N steps.

    Attributes
    ----------
    x : ndarray, shape (N+1, nx)
        Nominal states.
    u : ndarray, shape (N, nu)
        Nominal controls.
    k : ndarray, shape (N, nu)
        Feedforward of the final backward pass (about 0 at convergence).
    K : ndarray, shape (N, nu, nx)
        Feedback gains (zero rows where a control limit is active).
    v : ndarray, shape (N+1,)
        Cost-to-go of the returned trajectory; ``v[0] == cost``.
    vx : ndarray, shape (N+1, nx)
    vxx : ndarray, shape (N+1, nx, nx)
        Value gradient and Hessian at the nominal (final backward pass, mu = 0).
    cost : float
        Deterministic cost of the nominal trajectory.
    iterations : int
        Accepted iLQR steps.
    status : str
        ``converged``, ``max-iterations``, ``diverged``, ``non-finite`` or
        ``stationary-start`` (how the solve ended; the last: no step was taken from a start
        where every control sits on a bound with a zero gradient at some, e.g. muscles at
        zero excitation and activation, whose force curve is flat there; it is not a
        minimum, start from a small excitation); `plan_throw` turns ``converged`` into ``unreachable`` when the optimum still
        misses the release target (the throw needs more than the pressure limit gives).
    dt : float
        Step (s).
    trace : dict
        Per outer iteration: ``cost`` (with noise, the merit the line search tested), ``mu``,
        ``step_length`` (0 when rejected).
    noise_cost : float
        Second-order expected extra cost of motor noise under the policy (0 without noise).
    """

    x: np.ndarray
    u: np.ndarray
    k: np.ndarray
    K: np.ndarray
    v: np.ndarray
    vx: np.ndarray
    vxx: np.ndarray
    cost: float
    iterations: int
    status: str
    dt: float
    trace: dict = field(repr=False, compare=False)
    noise_cost: float = 0.0

    @property
    def expected_cost(self) -> float:
        """``cost + noise_cost``: the expected cost of the closed-loop policy, to second order."""
        return self.cost + self.noise_cost

    @property
    def converged(self) -> bool:
        return self.status == "converged"

    @property
    def horizon(self) -> int:
        return self.u.shape[0]


def solve(
    model,
    x0,
    cost: Cost,
    horizon: int,
    dt: float,
    u_init=None,
    u_min=None,
    u_max=None,
    max_iter: int = _core.DEFAULT_MAX_ITER,
    tol: float = _core.DEFAULT_TOL,
    noise: MotorNoise | None = None,
    x_init=None,
) -> Solution:
    """Solve the optimal control problem from `x0` with control-limited iLQR.

    With ``noise`` (a :class:`MotorNoise`) it is the generalised iLQG: the plan and its
    feedback gains are optimal for the expected cost under that signal-dependent noise
    (``Solution.expected_cost``); ``None`` is plain iLQR.

    Starts. By default the solve starts from the controls ``u_init`` (zero if ``None``) and
    linearises around their rollout: every iterate is a trajectory of the model (single
    shooting). ``x_init`` (shape ``(N+1, nx)``) adds a state guess for every knot (multiple
    shooting, as crocoddyl's FDDP): the nominal ``(x_init, u_init)`` need not be a trajectory,
    and its gaps ``f_0 = x0 - x_init[0]``, ``f_{k+1} = f(x_k, u_k) - x_{k+1}`` are carried
    in the backward pass. Each knot's value model is re-centred on the state the dynamics
    reach, ``V_x <- V_x + V_xx f_k``, so the knot before it sees
    ``Q_x = l_x + f_x' (V'_x + V'_xx f_{k+1})`` and ``Q_u = l_u + f_u' (V'_x + V'_xx f_{k+1})``
    (``Q_xx``, ``Q_uu``, ``Q_ux`` as usual). A forward step of length ``s`` leaves
    ``(1 - s) f`` of every gap open, so the first full step lands on a trajectory from ``x0``
    and single shooting takes over; convergence is only declared with the gaps closed, and a
    solve capped before that returns the closed-loop rollout of its last nominal.

    Which start: ``u_init`` when a control guess resembling the movement is at hand (a
    throw's constant pressure, the previous plan); ``x_init = np.tile(x0, (horizon + 1, 1))``
    (the state held at the start, as crocoddyl's examples start) when there is none and the
    unpowered rollout is misleading, e.g. an arm that falls under gravity, where single
    shooting from zero torque can settle in a local minimum twice as costly; a state path
    through the wanted movement when one is known. ``x_init=None`` is exactly the
    single-shooting solve.

    The GIL is released during the solve. The controls stay within ``[u_min, u_max]``
    intersected with the model's actuator limits (0-0.8 MPa for ``ArmPam``).
    Bad input raises ``ValueError`` naming the argument; how the solve ended is
    ``Solution.status``.
    """
    if not isinstance(cost, Cost):
        raise ValueError(f"cost must be a goalassist.Cost, got {type(cost).__name__}")
    horizon = v.positive_int(horizon, "horizon", _core.MAX_HORIZON)
    max_iter = v.positive_int(max_iter, "max_iter", _core.MAX_ITER)
    dt = v.positive(dt, "dt")
    tol = v.real(tol, "tol")
    scale, constant = _noise_parts(noise)
    d = _core.solve(model, x0, horizon, dt, cost.as_dict(), u_init, u_min, u_max, max_iter, tol, scale, constant, x_init)
    return Solution(dt=dt, **d)


def _noise_parts(noise):
    if noise is not None and not isinstance(noise, MotorNoise):
        raise ValueError(f"noise must be a goalassist.MotorNoise or None, got {type(noise).__name__}")
    return (None, None) if noise is None else (np.asarray(noise.scale, dtype=float), np.asarray(noise.constant, dtype=float))


class Solver:
    """A reusable iLQR/iLQG solver: the workspace is allocated once, here.

    ``solve(x0, u_init=None, x_init=None)`` runs a solve like :func:`solve`; ``solve(x0, warm=True,
    shift=1)`` starts from the previous solution's controls shifted by ``shift`` knots (the
    receding-horizon re-plan after one ``dt``; ``shift=0`` re-plans the same window).
    ``update(model=None, cost=None)`` replaces the model (of the same kind) and/or the cost of
    later solves, so a planner whose model or target changes between plans keeps one
    workspace. The Rust side of a solve allocates nothing; only the returned arrays are new.
    Each solve returns what :func:`solve` returns for the same problem and start, bit for
    bit. Arguments and errors are those of :func:`solve`.
    """

    def __init__(self, model, cost: Cost, horizon: int, dt: float, u_min=None, u_max=None, max_iter: int = _core.DEFAULT_MAX_ITER, tol: float = _core.DEFAULT_TOL, noise: MotorNoise | None = None):
        if not isinstance(cost, Cost):
            raise ValueError(f"cost must be a goalassist.Cost, got {type(cost).__name__}")
        self.dt = v.positive(dt, "dt")
        scale, constant = _noise_parts(noise)
        self._core = _core.Solver(model, v.positive_int(horizon, "horizon"), self.dt, cost.as_dict(), u_min, u_max, v.positive_int(max_iter, "max_iter"), v.real(tol, "tol"), scale, constant)

    def solve(self, x0, u_init=None, x_init=None, warm: bool = False, shift: int = 0) -> Solution:
        d = self._core.solve(x0, u_init, bool(warm), shift, x_init)
        return Solution(dt=self.dt, **d)

    def update(self, model=None, cost: Cost | None = None) -> None:
        """Solve later problems on `model` and/or under `cost` (None keeps the current one)."""
        if cost is not None and not isinstance(cost, Cost):
            raise ValueError(f"cost must be a goalassist.Cost, got {type(cost).__name__}")
        self._core.update(model, None if cost is None else cost.as_dict())


def solve_many(problems, threads: int | None = None) -> list[Solution]:
    """Solve independent problems on all cores (GIL released), in order.

    Each problem is a dict of :func:`solve`'s argument names (``model``, ``x0``, ``cost``,
    ``horizon``, ``dt`` and optionally ``u_init``, ``x_init``, ``u_min``, ``u_max``, ``max_iter``,
    ``tol``, ``noise``); each result equals, bit for bit, what :func:`solve` returns for it.
    ``threads`` caps the worker threads (default: the number of cores).
    """
    core = []
    for i, p in enumerate(problems):
        if not isinstance(p, dict):
            raise ValueError(f"problems[{i}] must be a dict, got {type(p).__name__}")
        p = dict(p)
        cost = p.get("cost")
        if not isinstance(cost, Cost):
            raise ValueError(f"problems[{i}]: cost must be a goalassist.Cost, got {type(cost).__name__}")
        p["cost"] = cost.as_dict()
        p["noise_scale"], p["noise_constant"] = _noise_parts(p.pop("noise", None))
        core.append(p)
    if threads is not None:
        threads = v.positive_int(threads, "threads")
    return [Solution(dt=float(p["dt"]), **d) for p, d in zip(core, _core.solve_many(core, threads))]


@dataclass(frozen=True)
class ThrowWeights:
    """Weights of the paper's throw cost: terminal ``Ca E_a^2 + Cv E_v^2`` on the
    release angles and velocities, running ``Cp Pref^2 + Cpd dPref^2``, and the joint range
    (rad) guarded by the smooth penalty.

    ``limit_weight`` is 1e5, ten times the generic ``Cost`` default: with 1e4 the elbow of the
    default 3 m throw dips 0.0006 rad below its 0.1 rad limit; 1e5 keeps the 1-3 m throws
    inside with about 0.03 rad to spare, for a cost change under 2 %.
    """

    Ca: float = 1e4
    Cv: float = 1e3
    Cp: float = 1.0
    Cpd: float = 1.0
    joint_min: tuple[float, float] = (-1.2, 0.1)
    joint_max: tuple[float, float] = (2.6, 2.4)
    limit_weight: float = 1e5

    def cost(self, x_target) -> Cost:
        """The throw as a `Cost` for the 8-state ArmPam, to `x_target` (4 or 8 entries):
        ``Qf = 2 diag(Ca, Ca, Cv, Cv, 0, 0, 0, 0)``, ``R = 2 Cp``, ``Rd = 2 Cpd``."""
        target = np.zeros(8)
        target[:4] = np.asarray(x_target, dtype=float)[:4]
        inf = np.inf
        return Cost(
            R=2.0 * self.Cp,
            Rd=2.0 * self.Cpd,
            Qf=2.0 * np.array([self.Ca, self.Ca, self.Cv, self.Cv, 0, 0, 0, 0], dtype=float),
            x_target=target,
            x_min=np.array([*self.joint_min, -inf, -inf, -inf, -inf, -inf, -inf]),
            x_max=np.array([*self.joint_max, inf, inf, inf, inf, inf, inf]),
            limit_weight=self.limit_weight,
        )


@dataclass(frozen=True)
class Policy:
    """An optimal throw: the solution on the plant it was planned for.

    Attributes
    ----------
    solution : Solution
    task : ThrowTask
    subject : Subject
    model : ArmPam
    weights : ThrowWeights
    """

    solution: Solution
    task: ThrowTask
    subject: Subject
    model: object
    weights: ThrowWeights

    @property
    def release_state(self) -> np.ndarray:
        """Simulated state at release (the final knot), `[q1, q2, qd1, qd2]`."""
        return self.solution.x[-1, :4]

    @property
    def release_error(self) -> np.ndarray:
        """`|release_state - target|`, shape (4,)."""
        return np.abs(self.release_state - self.task.release_target(self.subject))


#: Largest release error (angles rad, velocities rad/s) of a throw `plan_throw` calls reached.
#: Reachable throws end within a few mrad and mrad/s of their target (the paper reports
#: 0.002-0.008 rad and 0.004-0.034 rad/s). For the default subject every throw up to 4 m
#: stays within 0.01 rad and rad/s, while 5 m, past what 0.8 MPa can give, misses by 0.07-0.12;
#: the tolerance sits between, ten times the paper's errors.
RELEASE_TOLERANCE = (0.03, 0.3)


#: Constant pressures (MPa) a throw's plan starts from again when the default start ends off
#: its release target (`plan_throw`).
RETRY_STARTS = (0.05, 0.2, 0.3)


def plan_throw(
    subject: Subject,
    task: ThrowTask,
    weights: ThrowWeights | None = None,
    pam=None,
    u_init=None,
    max_iter: int = 500,
    release_tolerance=RELEASE_TOLERANCE,
) -> Policy:
    """The optimal ArmPam policy from the task's start to its release target.

    Pressures are limited to 0-0.8 MPa; the joints are kept in ``weights``' range. The
    default warm start is a constant 0.1 MPa, which lifts the arm off gravity. iLQR finds a
    local optimum: when that start ends far from the release target, the solve is repeated
    from the constant starts in `RETRY_STARTS` and the lowest cost is kept, so a throw is
    called unreachable only when no start reaches it (seen: a steep 1 m entry, where the
    0.1 MPa start settled at a cost 2e4 times the optimum's that 0.05 MPa reached).

    A throw the arm cannot make within the pressure limit still has an optimum, which
    falls short. When the solve converged but the release angles or velocities miss their
    target by more than `release_tolerance` (rad, rad/s), the solution's status is
    ``"unreachable"`` instead of ``"converged"`` and an `OutOfRangeWarning` names the
    distance, the release error and where the ball lands.
    """
    weights = weights or ThrowWeights()
    tol_q, tol_qd = v.pair(release_tolerance, "release_tolerance")
    model = _core.ArmPam(subject, pam)
    cost = weights.cost(task.release_target(subject))
    starts = [u_init] if u_init is not None else [np.full((task.horizon, 2), p) for p in (0.1, *RETRY_STARTS)]
    solver = Solver(model, cost, task.horizon, task.dt, max_iter=max_iter)  # one workspace for every start
    for i, start in enumerate(starts):
        candidate = solver.solve(task.start_state(), u_init=start)
        if i == 0 or candidate.cost < sol.cost:
            sol = candidate
        policy = Policy(solution=sol, task=task, subject=subject, model=model, weights=weights)
        err = policy.release_error
        if err[:2].max() <= tol_q and err[2:].max() <= tol_qd:
            break
    if sol.status == "converged" and (err[:2].max() > tol_q or err[2:].max() > tol_qd):
        from .throw import ball_flight

        policy = replace(policy, solution=replace(sol, status="unreachable"))
        lands = ball_flight(subject, policy.release_state, task).distance
        warnings.warn(
            f"distance {task.distance:g} m is out of reach within the {model.u_max.max():g} MPa limit: the optimal throw releases "
            f"{err[:2].max():.3f} rad and {err[2:].max():.3f} rad/s off target (release_tolerance {tol_q:g} rad, {tol_qd:g} rad/s) "
            f"and lands at {lands:.2f} m; status 'unreachable'",
            v.OutOfRangeWarning,
            stacklevel=2,
        )
    return policy

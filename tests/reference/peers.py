"""The torque-driven TwoLinkArm reach problem in goalassist and in pinocchio + crocoddyl
(same dynamics, semi-implicit Euler step and cost units).

Shared by ``tests/test_peer_solver.py`` and ``benches/compare_peers.py``; crocoddyl and
pinocchio are imported only by the functions that need them.

Frames: pinocchio's gravity is ``(0, 0, -g)``, so the arm swings in pinocchio's y-z plane
about revolute-x joints. Rotating the hanging link ``(0, -1)`` of the (y, z) plane by +q
about +x gives ``(sin q, -cos q)``, so goalassist's (x forward, y up) is pinocchio's (y, z)
with the same angle signs.

Discretisation and cost units map one to one: crocoddyl's
``IntegratedActionModelEuler`` is ``v' = v + dt a; q' = q + dt v'``, its running cost is
``dt`` times the differential cost, its terminal ``calc(x)`` is not scaled, and
``ActivationModelWeightedQuad(w)`` is ``1/2 r' diag(w) r``. Viscous damping is not part of
pinocchio's ABA; with damping the actuation model below applies ``tau = u - B qd``.
"""

from __future__ import annotations

import os
import tempfile
from dataclasses import dataclass

import numpy as np

import goalassist as ga


@dataclass(frozen=True)
class ReachProblem:
    """Reach from `x0` to the posture and velocity `x_target` in `horizon` steps of `dt`.

    Cost (goalassist's running-cost convention): ``dt [1/2 u' R u + 1/2 x' Q x]`` per step and
    ``1/2 (x_N - x_target)' Qf (x_N - x_target)`` at the end (``x_ref = 0``, ``u_ref = 0``).
    """

    arm: ga.TwoLinkArm
    x0: np.ndarray
    x_target: np.ndarray
    R: np.ndarray
    Q: np.ndarray
    Qf: np.ndarray
    horizon: int
    dt: float
    u_min: np.ndarray | None = None
    u_max: np.ndarray | None = None

    @property
    def limited(self) -> bool:
        return self.u_min is not None or self.u_max is not None

    def cost(self) -> ga.Cost:
        return ga.Cost(R=self.R, Q=self.Q, Qf=self.Qf, x_target=self.x_target, x_ref=np.zeros(4), u_ref=np.zeros(2))


def with_damping(arm: ga.TwoLinkArm, damping) -> ga.TwoLinkArm:
    return ga.TwoLinkArm(
        masses=arm.masses, lengths=arm.lengths, coms=arm.coms, inertias=arm.inertias,
        gravity=arm.gravity, damping=tuple(float(b) for b in damping),
    )


def reach_problem(dt: float = 1e-3, duration: float = 0.5, damping=(0.0, 0.0), u_min=None, u_max=None) -> ReachProblem:
    """The default subject's arm, from hanging (elbow 0.1 rad, at rest) to a throw-like
    release state ``q = (1.2, 1.0) rad, qd = (3, 2) rad/s`` in `duration` seconds.

    Weights: ``R = 0.1 I`` (1/(N m)^2 s), ``Q = diag(0, 0, 0.01, 0.01)`` on the joint
    velocities, ``Qf = 2 diag(1e4, 1e4, 1e3, 1e3)`` (the throw weights Ca = 1e4, Cv = 1e3).
    """
    horizon = int(round(duration / dt))
    return ReachProblem(
        arm=with_damping(ga.Subject().arm(), damping),
        x0=np.array([0.0, 0.1, 0.0, 0.0]),
        x_target=np.array([1.2, 1.0, 3.0, 2.0]),
        R=np.array([0.1, 0.1]),
        Q=np.array([0.0, 0.0, 0.01, 0.01]),
        Qf=2.0 * np.array([1e4, 1e4, 1e3, 1e3]),
        horizon=horizon,
        dt=dt,
        u_min=None if u_min is None else np.asarray(u_min, dtype=float),
        u_max=None if u_max is None else np.asarray(u_max, dtype=float),
    )


def basin_reach(dt: float = 1e-2, duration: float = 0.5, u_min=None, u_max=None) -> ReachProblem:
    """Li & Todorov's (2004) reaching task (energy plus a terminal state cost, torque-driven
    two-link arm) on the default subject's arm in the vertical plane, from ``q = (1.1, -0.2)``
    at rest to ``q = (1.5, 2.0) rad, qd = (-0.8, 0.4) rad/s``, weights as `reach_problem`.

    Chosen because single shooting from zero torque (the arm falls first) ends in a local
    minimum about twice as costly as the one reached from the state held at ``x0``.
    """
    p = reach_problem(dt=dt, duration=duration, u_min=u_min, u_max=u_max)
    return ReachProblem(**{**p.__dict__, "x0": np.array([1.1, -0.2, 0.0, 0.0]), "x_target": np.array([1.5, 2.0, -0.8, 0.4])})


def li_todorov_reach(dt: float = 1e-2, duration: float = 0.5, u_min=None, u_max=None) -> ReachProblem:
    """A reach of Li & Todorov's (2004) own arm: links 0.30 and 0.33 m, masses 1.4 and 1.0 kg,
    COMs 0.11 and 0.16 m, inertias 0.025 and 0.045 kg m^2, in the horizontal plane (no
    gravity; their joint friction is left out), energy ``R = 2e-4`` plus a terminal state cost
    ``Qf = 2 diag(1, 1, 0.01, 0.01)``, from ``q = (0.3, 1.2)`` to ``q = (1.0, 1.6)`` at rest.
    Without gravity the arm held at rest is the rollout of zero torque: both starts coincide.
    Unbounded, the optimum's elbow torque starts at 3.3 N m and falls below 2.6 N m by the
    fifth knot; the shoulder's stays within 4.4 N m.
    """
    arm = ga.TwoLinkArm(masses=(1.4, 1.0), lengths=(0.30, 0.33), coms=(0.11, 0.16), inertias=(0.025, 0.045), gravity=0.0, damping=(0.0, 0.0))
    return ReachProblem(
        arm=arm, x0=np.array([0.3, 1.2, 0.0, 0.0]), x_target=np.array([1.0, 1.6, 0.0, 0.0]), R=np.array([2e-4, 2e-4]),
        Q=np.zeros(4), Qf=2.0 * np.array([1.0, 1.0, 0.01, 0.01]), horizon=int(round(duration / dt)), dt=dt,
        u_min=None if u_min is None else np.asarray(u_min, dtype=float),
        u_max=None if u_max is None else np.asarray(u_max, dtype=float),
    )


def held_state(p: ReachProblem) -> np.ndarray:
    """The state guess crocoddyl's examples start from: ``x0`` at every knot, shape (N+1, 4)."""
    return np.tile(np.asarray(p.x0, dtype=float), (p.horizon + 1, 1))


def solve_goalassist(p: ReachProblem, tol: float = 1e-8, max_iter: int = 200, held: bool = False) -> ga.Solution:
    """Cold start: ``u_init = None`` is zero torque; `held` adds the state guess `held_state`."""
    x_init = held_state(p) if held else None
    return ga.solve(p.arm, p.x0, p.cost(), p.horizon, p.dt, u_min=p.u_min, u_max=p.u_max, max_iter=max_iter, tol=tol, x_init=x_init)


# --- pinocchio / crocoddyl ------------------------------------------------------------


def pinocchio_arm(arm: ga.TwoLinkArm):
    """pinocchio model of `arm` (revolute-x joints, links hanging along -z) with a "hand" frame."""
    import pinocchio as pin

    (m1, m2), (l1, l2), (c1, c2), (i1, i2) = arm.masses, arm.lengths, arm.coms, arm.inertias
    model = pin.Model()
    model.name = "two_link_arm"
    # Only the inertia about x enters planar motion; the others are unequal on purpose.
    shoulder = model.addJoint(0, pin.JointModelRX(), pin.SE3.Identity(), "shoulder")
    model.appendBodyToJoint(shoulder, pin.Inertia(m1, np.array([0.0, 0.0, -c1]), np.diag([i1, i1, 0.1 * i1])), pin.SE3.Identity())
    elbow = model.addJoint(shoulder, pin.JointModelRX(), pin.SE3(np.eye(3), np.array([0.0, 0.0, -l1])), "elbow")
    model.appendBodyToJoint(elbow, pin.Inertia(m2, np.array([0.0, 0.0, -c2]), np.diag([i2, i2, 0.1 * i2])), pin.SE3.Identity())
    model.addFrame(pin.Frame("hand", elbow, pin.SE3(np.eye(3), np.array([0.0, 0.0, -l2])), pin.FrameType.OP_FRAME))
    model.gravity.linear = np.array([0.0, 0.0, -arm.gravity])
    return model


def _damped_actuation_type():
    import crocoddyl

    class DampedActuation(crocoddyl.ActuationModelAbstract):
        """``tau = u - B qd``: the TwoLinkArm's viscous damping as part of the actuation."""

        def __init__(self, state, damping):
            crocoddyl.ActuationModelAbstract.__init__(self, state, state.nv)
            self.damping = np.asarray(damping, dtype=float)
            self.nq = state.nq

        def calc(self, data, x, u=None):
            qd = x[self.nq:]
            data.tau[:] = (0.0 if u is None else u) - self.damping * qd

        def calcDiff(self, data, x, u=None):
            data.dtau_dx[:, self.nq:] = -np.diag(self.damping)
            data.dtau_du[:, :] = np.eye(self.nu)

        def commands(self, data, x, tau):
            data.u[:] = tau + self.damping * x[self.nq:]

        def torqueTransform(self, data, x, u):
            data.Mtau[:, :] = np.eye(self.nu)

    return DampedActuation


def crocoddyl_problem(p: ReachProblem, nthreads: int | None = None):
    """``crocoddyl.ShootingProblem`` of `p`; `nthreads` None keeps crocoddyl's default.

    A damped arm uses a Python actuation model, which runs single-threaded.
    """
    import crocoddyl

    state = crocoddyl.StateMultibody(pinocchio_arm(p.arm))
    damped = any(b != 0.0 for b in p.arm.damping)
    actuation = _damped_actuation_type()(state, p.arm.damping) if damped else crocoddyl.ActuationModelFull(state)
    nu = actuation.nu

    def quad(weights, residual):
        return crocoddyl.CostModelResidual(state, crocoddyl.ActivationModelWeightedQuad(np.asarray(weights, dtype=float)), residual)

    running_costs = crocoddyl.CostModelSum(state, nu)
    running_costs.addCost("control", quad(p.R, crocoddyl.ResidualModelControl(state, nu)), 1.0)
    running_costs.addCost("state", quad(p.Q, crocoddyl.ResidualModelState(state, np.zeros(state.nx), nu)), 1.0)
    terminal_costs = crocoddyl.CostModelSum(state, nu)
    terminal_costs.addCost("target", quad(p.Qf, crocoddyl.ResidualModelState(state, np.asarray(p.x_target, dtype=float), nu)), 1.0)

    dam = crocoddyl.DifferentialActionModelFreeFwdDynamics(state, actuation, running_costs)
    if p.limited:
        inf = np.full(nu, np.inf)
        dam.u_lb = -inf if p.u_min is None else p.u_min
        dam.u_ub = inf if p.u_max is None else p.u_max
    running = crocoddyl.IntegratedActionModelEuler(dam, p.dt)
    terminal = crocoddyl.IntegratedActionModelEuler(crocoddyl.DifferentialActionModelFreeFwdDynamics(state, actuation, terminal_costs), 0.0)
    problem = crocoddyl.ShootingProblem(np.asarray(p.x0, dtype=float), [running] * p.horizon, terminal)
    if damped:
        nthreads = 1  # Python models must not be called from crocoddyl's OpenMP threads
    if nthreads is not None:
        set_nthreads(problem, nthreads)
    return problem


def set_nthreads(problem, nthreads: int) -> bool:
    """Set ``problem.nthreads``; False when crocoddyl refuses (a build without
    multithreading, or a problem with Python-derived models: it then stays at 1).

    crocoddyl says so only by a warning on the C++ stderr, which is captured here.
    """
    with tempfile.TemporaryFile() as captured:
        saved = os.dup(2)
        os.dup2(captured.fileno(), 2)
        try:
            problem.nthreads = nthreads
        finally:
            os.dup2(saved, 2)
            os.close(saved)
        captured.seek(0)
        return b"multithreading support is not enabled" not in captured.read()


def crocoddyl_solver(p: ReachProblem, problem, th_stop: float, held: bool = False):
    """FDDP (BoxFDDP with torque limits) and the start: zero torque with its rollout, or with
    the state held at ``x0`` (`held`, infeasible)."""
    import crocoddyl

    solver = crocoddyl.SolverBoxFDDP(problem) if p.limited else crocoddyl.SolverFDDP(problem)
    solver.th_stop = th_stop
    us = [np.zeros(problem.runningModels[0].nu) for _ in range(p.horizon)]
    xs = list(held_state(p)) if held else problem.rollout(us)
    return solver, xs, us


@dataclass(frozen=True)
class PeerSolution:
    """crocoddyl's result in goalassist's sign conventions: ``u = u_nom + K (x - x_nom)``."""

    x: np.ndarray
    u: np.ndarray
    K: np.ndarray
    vx: np.ndarray
    vxx: np.ndarray
    cost: float
    iterations: int
    converged: bool


def solve_crocoddyl(p: ReachProblem, th_stop: float = 1e-16, max_iter: int = 1000, nthreads: int | None = None,
                    reg_min: float | None = None, held: bool = False) -> PeerSolution:
    """`reg_min` None keeps crocoddyl's (1e-9), which it adds to ``Q_uu`` even at convergence:
    on this problem that moves K by ~7e-6 of its size (``Q_uu`` is ~1e-4 at dt = 1 ms).
    `held`: start from the state held at ``x0`` with zero torque (``is_feasible=False``)."""
    problem = crocoddyl_problem(p, nthreads)
    solver, xs, us = crocoddyl_solver(p, problem, th_stop, held)
    if reg_min is None:
        converged = solver.solve(xs, us, max_iter, not held)
    else:
        solver.reg_min = reg_min
        converged = solver.solve(xs, us, max_iter, not held, reg_min)
    return PeerSolution(
        x=np.array(solver.xs),
        u=np.array(solver.us),
        K=-np.array(solver.K),  # crocoddyl: u = u_nom - k - K dx
        vx=np.array(solver.Vx),
        vxx=np.array(solver.Vxx),
        cost=float(solver.cost),
        iterations=int(solver.iter),
        converged=bool(converged),
    )

"""goalassist's iLQR against crocoddyl's FDDP on the torque-driven TwoLinkArm.

The problem is ``reference.peers.reach_problem`` (the default subject's arm, 0.5 s from
hanging to a throw-like release state). The peer model is checked piece by piece first
(dynamics, Euler step, Jacobians, cost units), so that a disagreement of the optima can only
come from a solver.

Tolerances: optimal cost to 1e-6 relative; controls to 1e-4 N m absolute (the optimal
torques peak at 15-20 N m, so about 5e-6 of the peak); feedback gains K and the value
Hessian vxx to 1e-6, the value gradient vx to 1e-5, relative to their largest entry.
Both solvers are run to tight convergence (goalassist ``tol=1e-14``, crocoddyl
``th_stop=1e-16``): iLQR/FDDP converge linearly on this problem, and at goalassist's
default ``tol=1e-8`` the controls are still ~4e-3 N m from the optimum. crocoddyl's
``reg_min`` is lowered from 1e-9 to 1e-15 because it stays added to ``Q_uu`` (~1e-4 at
dt = 1 ms) and would move K by ~7e-6 of its size.
"""

from __future__ import annotations

import numpy as np
import pytest


crocoddyl = pytest.importorskip("crocoddyl")
pin = pytest.importorskip("pinocchio")

from reference import peers  # noqa: E402  (after the importorskips)

COST_RTOL = 1e-6
CONTROL_ATOL = 1e-4  # N m
GAIN_RTOL = 1e-6  # of max |K|, and of max |vxx|
VX_RTOL = 1e-5  # of max |vx|: first order in the remaining state error (~5e-6)
GA_TOL = 1e-14
CROC_TH_STOP = 1e-16
CROC_REG_MIN = 1e-15

CASES = {
    "undamped_dt1e-3": dict(dt=1e-3),
    "undamped_dt1e-2": dict(dt=1e-2),
    "damped_dt1e-3": dict(dt=1e-3, damping=(0.1, 0.1)),
    # The shoulder stays inside its limit, the elbow saturates on most of the horizon.
    "torque_limited_dt1e-3": dict(dt=1e-3, u_min=(-20.0, -4.0), u_max=(20.0, 4.0)),
}


def random_states(rng, n):
    x = np.column_stack([rng.uniform(-np.pi, np.pi, (n, 2)), rng.uniform(-8.0, 8.0, (n, 2))])
    u = rng.uniform(-30.0, 30.0, (n, 2))
    return x, u


@pytest.fixture(scope="module")
def undamped():
    return peers.reach_problem()


def test_pinocchio_arm_is_the_two_link_arm(undamped):
    rng = np.random.default_rng(3)
    arm = undamped.arm
    model = peers.pinocchio_arm(arm)
    data = model.createData()
    hand = model.getFrameId("hand")
    x, u = random_states(rng, 500)
    for xi, ui in zip(x, u):
        q, qd = xi[:2], xi[2:]
        qdd = pin.aba(model, data, q, qd, ui)
        np.testing.assert_allclose(arm.forward_dynamics(q, qd, ui), qdd, rtol=0, atol=1e-9)
        pin.framesForwardKinematics(model, data, q)
        np.testing.assert_allclose(data.oMf[hand].translation, [0.0, *arm.hand_position(q)], rtol=0, atol=1e-12)


@pytest.mark.parametrize("damping", [(0.0, 0.0), (0.1, 0.3)])
def test_crocoddyl_step_jacobians_and_cost_units(damping):
    rng = np.random.default_rng(4)
    p = peers.reach_problem(dt=1e-2, damping=damping)
    problem = peers.crocoddyl_problem(p)
    running, terminal = problem.runningModels[0], problem.terminalModel
    rd, td = running.createData(), terminal.createData()
    x, u = random_states(rng, 200)
    for xi, ui in zip(x, u):
        running.calc(rd, xi, ui)
        running.calcDiff(rd, xi, ui)
        np.testing.assert_allclose(rd.xnext, p.arm.step(xi, ui, p.dt), rtol=0, atol=1e-12)
        fx, fu = p.arm.jacobians(xi, ui, p.dt)
        np.testing.assert_allclose(rd.Fx, fx, rtol=1e-10, atol=1e-10)
        np.testing.assert_allclose(rd.Fu, fu, rtol=1e-10, atol=1e-10)
        running_cost = p.dt * (0.5 * ui @ (p.R * ui) + 0.5 * xi @ (p.Q * xi))
        assert rd.cost == pytest.approx(running_cost, rel=1e-13)
        terminal.calc(td, xi)
        e = xi - p.x_target
        assert td.cost == pytest.approx(0.5 * e @ (p.Qf * e), rel=1e-13)  # not dt-scaled


def test_crocoddyl_prices_goalassist_trajectory_the_same(undamped):
    sol = peers.solve_goalassist(undamped, tol=1e-6)
    problem = peers.crocoddyl_problem(undamped)
    np.testing.assert_allclose(problem.rollout(list(sol.u)), sol.x, rtol=0, atol=1e-12)
    assert problem.calc(list(sol.x), list(sol.u)) == pytest.approx(sol.cost, rel=1e-12)


@pytest.mark.parametrize("case", list(CASES), ids=list(CASES))
def test_same_optimum_as_crocoddyl(case):
    p = peers.reach_problem(**CASES[case])
    ours = peers.solve_goalassist(p, tol=GA_TOL, max_iter=500)
    peer = peers.solve_crocoddyl(p, th_stop=CROC_TH_STOP, max_iter=1000, reg_min=CROC_REG_MIN)
    cost_rel = abs(ours.cost - peer.cost) / peer.cost
    du = float(np.max(np.abs(ours.u - peer.u)))
    dx = float(np.max(np.abs(ours.x - peer.x)))
    dk = float(np.max(np.abs(ours.K - peer.K)) / np.max(np.abs(peer.K)))
    dvx = float(np.max(np.abs(ours.vx - peer.vx)) / np.max(np.abs(peer.vx)))
    dvxx = float(np.max(np.abs(ours.vxx - peer.vxx)) / np.max(np.abs(peer.vxx)))
    print(f"\n[peer {case}] N={p.horizon} dt={p.dt:g}: cost goalassist {ours.cost:.12f} ({ours.iterations} it, {ours.status}) "
          f"crocoddyl {peer.cost:.12f} ({peer.iterations} it); cost rel diff {cost_rel:.1e}, "
          f"max |du| {du:.1e} N m (max |u| {np.max(np.abs(peer.u)):.1f}), max |dx| {dx:.1e}, rel diff K {dk:.1e} vx {dvx:.1e} vxx {dvxx:.1e}")
    assert ours.status == "converged"
    assert peer.converged
    assert cost_rel <= COST_RTOL
    assert du <= CONTROL_ATOL
    assert dk <= GAIN_RTOL
    assert dvx <= VX_RTOL
    assert dvxx <= GAIN_RTOL
    if p.limited:
        at_limit = np.isclose(ours.u, p.u_min, rtol=0, atol=1e-9) | np.isclose(ours.u, p.u_max, rtol=0, atol=1e-9)
        assert at_limit[:, 1].sum() > p.horizon // 2  # the box-QP is really exercised
        assert not at_limit[:, 0].any()
        assert np.all(ours.u >= p.u_min) and np.all(ours.u <= p.u_max)


def test_default_tol_stops_near_the_torque_limited_optimum():
    """At the default tol a run of shortened steps must not stop the solve: before the
    full-step-only cost-change test, a 2^-9 step after 8 rejected line searches ended it as
    'converged' 7.7e-5 above this optimum, 0.4 N m away from it."""
    p = peers.reach_problem(**CASES["torque_limited_dt1e-3"])
    optimum = peers.solve_crocoddyl(p, th_stop=CROC_TH_STOP, max_iter=1000, reg_min=CROC_REG_MIN).cost
    ours = peers.solve_goalassist(p)  # defaults: tol=1e-8, max_iter=200
    assert ours.status == "converged"
    # 100 tol: the unconstrained problems end ~1e-8 above their optimum at this tol.
    assert (ours.cost - optimum) / optimum <= 1e-6


# --- the state warm start ---------------------------------------------------------------

HELD_CASES = {
    "basin_reach_dt1e-2": lambda: peers.basin_reach(),
    # The elbow saturates at the end of the reach (BoxFDDP against the box-QP).
    "basin_reach_torque_limited_dt1e-2": lambda: peers.basin_reach(u_min=(-20.0, -15.0), u_max=(20.0, 15.0)),
    "li_todorov_arm_dt1e-2": lambda: peers.li_todorov_reach(),
    # Their arm with the elbow limited to 2.5 N m: it saturates at the start of the reach.
    "li_todorov_arm_torque_limited_dt1e-2": lambda: peers.li_todorov_reach(u_min=(-10.0, -2.5), u_max=(10.0, 2.5)),
}
# crocoddyl stops on an absolute test (the squared gradient against th_stop). Li & Todorov's
# cost is ~1e-4 of the others, its gradients as much smaller: at 1e-16 BoxFDDP stops on the
# torque-limited case 4e-9 above the optimum, a shoulder torque 8.5e-4 N m away; at 1e-24 it
# reaches it (1.6e-11, 1.6e-5 N m).
HELD_CROC_TH_STOP = {"li_todorov_arm_dt1e-2": 1e-24, "li_todorov_arm_torque_limited_dt1e-2": 1e-24}


@pytest.mark.parametrize("case", list(HELD_CASES), ids=list(HELD_CASES))
def test_held_state_start_reaches_crocoddyls_optimum_from_its_default_start(case):
    """Started as crocoddyl's examples start (the state held at x0 at every knot, zero torque,
    infeasible), goalassist's multiple-shooting iLQR and crocoddyl's FDDP end at the same
    optimum. On the basin reach, single shooting from the rollout of zero torque ends in a
    local minimum at least 50 % costlier, so agreeing with FDDP there takes the gaps."""
    p = HELD_CASES[case]()
    ours = peers.solve_goalassist(p, tol=GA_TOL, max_iter=500, held=True)
    th_stop = HELD_CROC_TH_STOP.get(case, CROC_TH_STOP)
    peer = peers.solve_crocoddyl(p, th_stop=th_stop, max_iter=1000, reg_min=CROC_REG_MIN, held=True)
    cold = peers.solve_goalassist(p, tol=GA_TOL, max_iter=500)
    cost_rel = abs(ours.cost - peer.cost) / peer.cost
    du = float(np.max(np.abs(ours.u - peer.u)))
    print(f"\n[held {case}] cost goalassist {ours.cost:.12f} ({len(ours.trace['cost'])} it, {ours.status}), crocoddyl {peer.cost:.12f} "
          f"({peer.iterations} it); rel diff {cost_rel:.1e}, max |du| {du:.1e} N m; zero-torque rollout start: {cold.cost:.6f} "
          f"({(cold.cost - peer.cost) / peer.cost:+.0%})")
    assert ours.status == "converged" and peer.converged
    assert cost_rel <= COST_RTOL
    assert du <= CONTROL_ATOL
    # Returned as a trajectory of the model (the gaps are closed).
    np.testing.assert_allclose(p.arm.rollout(p.x0, ours.u, p.dt), ours.x, rtol=0, atol=1e-12)
    if case.startswith("basin"):
        assert cold.status == "converged" and cold.cost > 1.5 * peer.cost
    else:
        assert abs(cold.cost - peer.cost) <= COST_RTOL * peer.cost
    if p.limited:
        at_limit = np.isclose(ours.u, p.u_min, rtol=0, atol=1e-9) | np.isclose(ours.u, p.u_max, rtol=0, atol=1e-9)
        assert at_limit[:, 1].sum() >= 3
        assert np.all(ours.u >= p.u_min) and np.all(ours.u <= p.u_max)

"""The reusable ga.Solver and ga.solve_many: the same numbers as ga.solve, bit for bit."""

import numpy as np
import pytest

import goalassist as ga
from test_ilqg import REACH_COST, REACH_X0, same


def test_a_reused_solver_gives_solve_s_answer_every_time():
    arm = ga.Subject().arm()
    ref = ga.solve(arm, REACH_X0, REACH_COST, 50, 0.01, noise=ga.MotorNoise(scale=0.2))
    s = ga.Solver(arm, REACH_COST, 50, 0.01, noise=ga.MotorNoise(scale=0.2))
    same(ref, s.solve(REACH_X0))
    same(ref, s.solve(REACH_X0))
    again = s.solve(REACH_X0, warm=True)
    assert again.converged and again.iterations <= 1
    assert abs(again.expected_cost - ref.expected_cost) <= 1e-9 * ref.expected_cost


def test_receding_horizon_re_plans_from_the_reached_state():
    arm, dt = ga.Subject().arm(), 0.01
    s = ga.Solver(arm, REACH_COST, 50, dt)
    sol = s.solve(REACH_X0)
    x = REACH_X0
    for _ in range(10):
        x = arm.step(x, sol.u[0], dt)
        sol = s.solve(x, warm=True, shift=1)
        assert sol.converged and sol.iterations <= 3
        np.testing.assert_array_equal(sol.x[0], x)


def test_solve_many_is_bit_identical_to_the_sequential_solves():
    s = ga.Subject()
    arm = s.arm()
    problems = [dict(model=arm, x0=REACH_X0, cost=ga.Cost(R=1e-2, Qf=np.array([1e3, 1e3, 10.0, 10.0]), x_target=np.array([q1, 1.4, 0, 0])), horizon=50, dt=0.01) for q1 in (0.8, 1.0, 1.2, 1.4)]
    problems.append(dict(problems[0], noise=ga.MotorNoise(scale=0.3, constant=0.02)))
    task = ga.ThrowTask(distance=2.0)
    problems.append(dict(model=ga.ArmPam(s), x0=task.start_state(), cost=ga.ThrowWeights().cost(task.release_target(s)), horizon=task.horizon, dt=task.dt, u_init=np.full((task.horizon, 2), 0.1), max_iter=500))
    problems.append(dict(model=ga.LinearModel([[1.0, 0.1], [0.0, 1.0]], [[0.0], [0.1]]), x0=[1.0, 0.0], cost=ga.Cost(R=0.1, Qf=10.0), horizon=30, dt=0.1))
    solve_keys = {"model", "x0", "cost", "horizon", "dt", "u_init", "max_iter", "noise"}
    sequential = [ga.solve(**{k: p[k] for k in p if k in solve_keys}) for p in problems]
    for threads in (None, 1, 2):
        for a, b in zip(sequential, ga.solve_many(problems, threads=threads)):
            same(a, b)


def test_an_updated_solver_gives_solve_s_answer_for_the_new_model_and_cost():
    # Two arms of different mass and two targets through one Solver, in an order that
    # changes model and cost separately: each solve is the fresh solve of its problem.
    heavy = ga.Subject(body_mass=90.0).arm()
    light = ga.Subject(body_mass=55.0).arm()
    far = ga.Cost(R=1e-2, Qf=np.array([1e3, 1e3, 10.0, 10.0]), x_target=np.array([1.5, 1.0, 0.0, 0.0]))
    noise = ga.MotorNoise(scale=0.2)
    s = ga.Solver(heavy, REACH_COST, 50, 0.01, noise=noise)
    for model, cost, update in ((heavy, REACH_COST, {}), (light, REACH_COST, {"model": light}), (light, far, {"cost": far}), (heavy, REACH_COST, {"model": heavy, "cost": REACH_COST})):
        s.update(**update)
        same(ga.solve(model, REACH_X0, cost, 50, 0.01, noise=noise), s.solve(REACH_X0))
    # The bounds are the caller's inside each model's limits: a PAM arm of lower p_max.
    subject = ga.Subject()
    task = ga.ThrowTask(distance=2.0)
    cost = ga.ThrowWeights().cost(task.release_target(subject))
    u0 = np.full((task.horizon, 2), 0.1)
    arms = [ga.ArmPam(subject), ga.ArmPam(subject, pam=ga.PamParams(p_max=0.5))]
    s = ga.Solver(arms[0], cost, task.horizon, task.dt, u_max=[0.6, 0.7], max_iter=30)
    for arm in arms[::-1]:
        s.update(model=arm)
        same(ga.solve(arm, task.start_state(), cost, task.horizon, task.dt, u_init=u0, u_max=[0.6, 0.7], max_iter=30), s.solve(task.start_state(), u_init=u0))


def test_update_refuses_another_kind_of_model_and_keeps_the_solver():
    arm = ga.Subject().arm()
    s = ga.Solver(arm, REACH_COST, 20, 0.01)
    ref = s.solve(REACH_X0)
    with pytest.raises(ValueError, match="model"):
        s.update(model=ga.ArmPam(ga.Subject()))
    with pytest.raises(ValueError, match="cost"):
        s.update(cost={"R": 1.0})
    with pytest.raises(ValueError, match="Qf"):
        s.update(model=ga.Subject(body_mass=90.0).arm(), cost=ga.Cost(Qf=-np.ones(4)))
    same(ref, s.solve(REACH_X0))


@pytest.mark.parametrize(
    "make, match",
    [
        (lambda: ga.Solver(ga.Subject().arm(), REACH_COST, 5, 0.01).solve(REACH_X0, warm=True), "warm"),
        (lambda: ga.Solver(ga.Subject().arm(), REACH_COST, 5, 0.01).solve(REACH_X0, u_init=np.zeros((5, 2)), warm=True), "u_init"),
        (lambda: ga.Solver(ga.Subject().arm(), REACH_COST, 5, 0.01).solve([0.0, np.nan, 0, 0]), "x0"),
        (lambda: ga.solve_many([dict(model=ga.Subject().arm(), x0=REACH_X0, cost=REACH_COST, horizon=5, dt=0.01, speed=1)]), r"problems\[0\].*speed"),
        (lambda: ga.solve_many([dict(model=ga.Subject().arm(), x0=REACH_X0, cost=REACH_COST, horizon=5, dt=0.01), dict(model=ga.Subject().arm(), x0=[1.0], cost=REACH_COST, horizon=5, dt=0.01)]), r"problems\[1\].*x0"),
        (lambda: ga.solve_many([dict(model=ga.Subject().arm(), x0=REACH_X0, cost=REACH_COST, dt=0.01)]), r"problems\[0\].*horizon"),
    ],
)
def test_bad_reuse_raises_value_error(make, match):
    with pytest.raises(ValueError, match=match):
        make()

"""iLQR through Python: the LQ closed form, the optimal throws, the value expansion."""

import numpy as np
import pytest

import goalassist as ga

# Paper (Furukawa & Morimoto), release errors of the optimal 1 m and 3 m throws: the larger
# of the two per quantity.
PAPER_ANGLE_ERROR = 0.008  # rad
PAPER_VELOCITY_ERROR = 0.034  # rad/s


def riccati(a, b, q, r, qf, n, dt):
    """Finite-horizon discrete Riccati for running cost dt (x'Qx + u'Ru)/2, terminal x'Qf x/2."""
    p = qf.copy()
    ks, ps = [None] * n, [None] * (n + 1)
    ps[n] = p
    for t in reversed(range(n)):
        quu = dt * r + b.T @ p @ b
        k = -np.linalg.solve(quu, b.T @ p @ a)
        p = dt * q + a.T @ p @ a + (b.T @ p @ a).T @ k
        p = 0.5 * (p + p.T)
        ks[t], ps[t] = k, p
    return np.array(ks), np.array(ps)


def test_lq_gives_the_riccati_solution_in_one_iteration(rng):
    dt, n = 0.01, 120
    a = np.eye(4) + dt * rng.normal(size=(4, 4))
    b = dt * rng.normal(size=(4, 2))
    q, r, qf = np.diag([1.0, 2.0, 0.1, 0.3]), np.array([[0.5, 0.1], [0.1, 0.2]]), 30.0 * np.eye(4)
    sol = ga.solve(ga.LinearModel(a, b), rng.normal(size=4), ga.Cost(R=r, Q=q, Qf=qf), n, dt)
    ks, ps = riccati(a, b, q, r, qf, n, dt)
    assert sol.converged and sol.iterations == 1
    np.testing.assert_allclose(sol.K, ks, rtol=0, atol=1e-9 * np.abs(ks).max())
    np.testing.assert_allclose(sol.vxx, ps, rtol=0, atol=1e-9 * np.abs(ps).max())
    # The controls are the feedback law along the optimal trajectory.
    np.testing.assert_allclose(sol.u, np.einsum("tij,tj->ti", ks, sol.x[:-1]), atol=1e-10)
    assert sol.v[0] == sol.cost
    assert sol.x.flags.c_contiguous and sol.K.flags.c_contiguous and sol.vxx.flags.c_contiguous


@pytest.fixture(scope="module")
def throws():
    s = ga.Subject()
    return {d: ga.plan_throw(s, ga.ThrowTask(distance=d)) for d in (1.0, 2.0, 3.0)}


@pytest.mark.parametrize("distance", [1.0, 2.0, 3.0])
def test_optimal_throws_release_at_the_target_and_score(throws, distance):
    p = throws[distance]
    assert p.solution.converged, p.solution.status
    err = p.release_error
    print(f"{distance} m: release error q {err[:2]} rad, qd {err[2:]} rad/s, {p.solution.iterations} iterations")
    assert np.all(err[:2] <= PAPER_ANGLE_ERROR) and np.all(err[2:] <= PAPER_VELOCITY_ERROR)
    flight = ga.ball_flight(p.subject, p.release_state, p.task)
    assert flight.scored, flight.miss


@pytest.mark.parametrize("distance", [1.0, 2.0, 3.0])
def test_throws_respect_pressure_limits_and_joint_range_and_are_smooth(throws, distance):
    p = throws[distance]
    x, u, w = p.solution.x, p.solution.u, p.weights
    assert np.all((u >= 0.0) & (u <= 0.8))
    assert np.all((x[:, 4:] >= 0.0) & (x[:, 4:] <= 0.8))
    for j in range(2):
        assert w.joint_min[j] <= x[:, j].min() and x[:, j].max() <= w.joint_max[j], (j, x[:, j].min(), x[:, j].max())
    assert x[:, 1].min() > 0.0  # the elbow never hyperextends
    rate = np.abs(np.diff(u, axis=0)).max(axis=0) / p.task.dt
    print(f"{distance} m: peak pressure {u.max(axis=0)} MPa, peak rate {rate} MPa/s")
    # Smooth: the command never moves more than 10 MPa/s (0.01 MPa per 1 ms tick), and each
    # joint's command rises and falls as one burst (few sign changes of its slope).
    assert np.all(rate < 10.0)
    for j in range(2):
        du = np.diff(u[:, j])
        du = du[np.abs(du) > 1e-6]
        assert np.count_nonzero(np.diff(np.sign(du))) <= 4


def test_value_expansion_is_the_cost_to_go(throws):
    sol = throws[2.0].solution
    assert sol.v[0] == sol.cost
    assert np.all(np.diff(sol.v) <= 0)
    assert sol.vx.shape == (401, 8) and sol.vxx.shape == (401, 8, 8)
    np.testing.assert_allclose(sol.vxx, np.swapaxes(sol.vxx, 1, 2), atol=1e-9)
    # The final knot's expansion is the terminal cost's.
    task, subject = throws[2.0].task, throws[2.0].subject
    target = task.release_target(subject)
    qf = 2 * np.array([1e4, 1e4, 1e3, 1e3])
    np.testing.assert_allclose(sol.vx[-1, :4], qf * (sol.x[-1, :4] - target), rtol=1e-12)


def test_value_expansion_predicts_re_solving_from_a_perturbed_start(throws):
    p = throws[2.0]
    sol, w = p.solution, p.weights
    cost = w.cost(p.task.release_target(p.subject))
    dx = np.array([2e-3, -1e-3, 3e-3, 1e-3, 0, 0, 0, 0])
    resolved = ga.solve(p.model, p.task.start_state() + dx, cost, 400, 1e-3, u_init=sol.u, tol=1e-12, max_iter=500)
    first = sol.v[0] + sol.vx[0] @ dx
    second = first + 0.5 * dx @ sol.vxx[0] @ dx
    assert abs(resolved.cost - second) < 0.1 * abs(resolved.cost - first)


def test_warm_start_from_the_solution_converges_at_once(throws):
    p = throws[3.0]
    cost = p.weights.cost(p.task.release_target(p.subject))
    again = ga.solve(p.model, p.task.start_state(), cost, 400, 1e-3, u_init=p.solution.u)
    assert again.converged and again.iterations <= 2
    assert abs(again.cost - p.solution.cost) <= 1e-8 * p.solution.cost


def test_statuses_are_reported_not_raised():
    s = ga.Subject()
    task = ga.ThrowTask(distance=1.0)
    capped = ga.plan_throw(s, task, max_iter=2)
    assert capped.solution.status == "max-iterations" and not capped.solution.converged
    blowup = ga.solve(ga.LinearModel([[1e200]], [[1.0]]), [1.0], ga.Cost(Qf=1.0), 10, 0.1)
    assert blowup.status == "non-finite"


def test_user_bounds_stay_inside_the_actuator_limits():
    s = ga.Subject()
    task = ga.ThrowTask(distance=3.0)
    plant = ga.ArmPam(s)
    cost = ga.ThrowWeights().cost(task.release_target(s))
    sol = ga.solve(plant, task.start_state(), cost, 400, 1e-3, u_init=np.full((400, 2), 0.1), u_min=-5.0, u_max=[0.5, 5.0])
    assert sol.u.min() >= 0.0 and sol.u[:, 0].max() <= 0.5 and sol.u[:, 1].max() <= 0.8

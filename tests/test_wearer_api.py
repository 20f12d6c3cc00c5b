"""The wearer's steppable API: a throw stepped tick by tick is the same throw, trials drawn
in a loop differ, snapshots restore, and the no-robot condition has no robot in it."""

import numpy as np
import pytest

import goalassist as ga
from goalassist.wearer import SimulatedSubject
from goalassist.wearer import PRESSURE_MAX


@pytest.fixture(scope="module")
def wearer():
    return SimulatedSubject(seed=5)


class ConstantAssist:
    def __init__(self, u):
        self.u = np.asarray(u, dtype=float)

    def tick(self, t, emg, q, qd, pressure):
        return self.u


def test_stepping_by_hand_is_the_same_throw(wearer):
    before = wearer.state()
    run = wearer.start_throw(2.0, 3, condition="A")
    n = 0
    while not run.done:
        s = run.tick([0.2, 0.3])
        n += 1
        assert s.emg.shape == (2, 8) and s.q.shape == (2,) and s.pressure.shape == (2,)
    snap = wearer.state()
    stepped = run.finish(learn=False)
    wearer.restore(before)  # the same wearer: plans warm-start from the same ones
    looped = wearer.throw(2.0, 3, assist=ConstantAssist([0.2, 0.3]), learn=False)
    assert stepped.equals(looped)
    assert n == stepped.n_samples - 1
    assert run.finish() is stepped and wearer.state()["log"] == snap["log"]
    with pytest.raises(ValueError, match="over"):
        run.tick([0.0, 0.0])


def test_finish_before_release_is_refused(wearer):
    run = wearer.start_throw(1.0, 0)
    with pytest.raises(ValueError, match="not over"):
        run.finish()


def test_commands_are_made_safe_before_they_reach_the_plant(wearer):
    run = wearer.start_throw(1.0, 0)
    for u in ([np.nan, np.inf], [5.0, -3.0], [1e300, -1e300]):
        run.tick(u)
    applied = run._records()["pressure_ref"]
    assert np.all((applied >= 0) & (applied <= PRESSURE_MAX))
    assert applied[0].tolist() == [0.0, 0.0]
    assert applied[1].tolist() == [PRESSURE_MAX, 0.0]
    with pytest.raises(ValueError, match="command"):
        run.tick([0.1, 0.2, 0.3])


def test_throws_in_a_loop_differ_and_restore_repeats_them():
    w = SimulatedSubject(seed=6)
    snap = w.state()
    first = [w.throw(2.0) for _ in range(3)]  # the counter draws k = 0, 1, 2; the wearer learns
    assert not first[0].equals(first[1]) and not first[1].equals(first[2])
    w.restore(snap)
    again = [w.throw(2.0) for _ in range(3)]
    assert all(a.equals(b) for a, b in zip(first, again))
    with pytest.raises(ValueError, match="state"):
        w.restore({"nope": 1})


def test_no_robot_condition_has_no_robot(wearer):
    nr = wearer.throw(1.0, 0, robot=False)
    na = wearer.throw(1.0, 0)
    assert nr.condition == "NR" and na.condition == "NA"
    assert np.all(nr.pressure == 0.0) and np.all(nr.pressure_ref == 0.0)
    # Without the robot's 1.6 kg of links the same person needs less shoulder torque to hold the start.
    hold_nr = np.abs(nr.tau_human[:50]).mean(axis=0)
    hold_na = np.abs(na.tau_human[:50]).mean(axis=0)
    assert hold_nr[0] < hold_na[0]
    assert abs(nr.miss) < 0.3  # the plan on its own arm still goes near the hoop
    with pytest.raises(ValueError, match="assist"):
        wearer.throw(1.0, 0, robot=False, assist=ConstantAssist([0.1, 0.1]))


def test_an_aim_drifted_short_of_the_release_point_still_plans():
    """After a run of long misses the aim correction can ask for a throw closer than the hand
    lets go (a 57-throw assisted session of the hardware stand-in did, and crashed it): the
    plan then aims at the nearest distance the geometry allows, and the throw goes on."""
    from goalassist.wearer.throw_run import AIM_MARGIN

    w = SimulatedSubject(seed=0)
    w._aim[True].c = np.array([-1.5, 0.0])  # aim(1 m) = -0.5 m
    run = w.start_throw(1.0, session=0, condition="A")
    assert run.aimed < 0
    nearest = w.task.release_point(w.body)[0] + AIM_MARGIN
    np.testing.assert_allclose(run.plan.x[-1, :4], ga.ThrowTask(distance=nearest).release_target(w.body), atol=0.05)
    while not run.done:
        run.tick(np.zeros(2))
    assert np.isfinite(run.finish().miss)


def test_re_plans_converge_or_say_so_and_capped_restores_the_old_cap():
    """A re-plan runs to the plan tolerance (converged), not to a cap that acts as noise;
    ``replan="capped"`` is the old rule for the ablation: at most REPLAN_MAX_ITER iterations.
    Both warm-start only from a plan to the same distance (the order of throws must not matter)."""
    from goalassist.wearer.subject import PLAN_MAX_ITER, REPLAN_MAX_ITER

    plans = {}
    for rule in ("converged", "capped"):
        w = SimulatedSubject(seed=0, replan=rule)
        first = w.start_throw(2.0).plan
        # The next throw to 2 m (aim and planning noise moved a little) is a re-plan.
        again = w.start_throw(2.0).plan
        plans[rule] = (first, again)
        assert first.converged
        np.testing.assert_array_equal(w._warm_start(True, 2.0, w.task.horizon), again.u)
        assert w._warm_start(True, 3.0, w.task.horizon) is None
    print({r: [(p.status, p.iterations) for p in ps] for r, ps in plans.items()})
    assert plans["converged"][1].converged and plans["converged"][1].iterations < PLAN_MAX_ITER
    capped = plans["capped"][1]
    assert capped.iterations <= REPLAN_MAX_ITER
    assert capped.converged or capped.status == "max-iterations"


def test_a_warm_start_is_aligned_on_the_release_when_the_horizon_changes():
    w = SimulatedSubject(seed=0)
    u = np.arange(12.0).reshape(4, 3)
    w._plans[(True, 1.0)] = ga.Solution(x=None, u=u, k=None, K=None, v=None, vx=None, vxx=None, cost=0.0, iterations=0, status="converged", dt=1e-3, trace={})
    np.testing.assert_array_equal(w._warm_start(True, 1.0, 4), u)
    np.testing.assert_array_equal(w._warm_start(True, 1.0, 2), u[2:])
    np.testing.assert_array_equal(w._warm_start(True, 1.0, 6), np.r_[u[:1], u[:1], u])
    assert w._warm_start(False, 1.0, 4) is None
    assert w._warm_start(True, 1.5, 4) is None  # never another distance's plan: the order of throws must not matter


def test_an_unknown_replan_rule_is_refused():
    with pytest.raises(ValueError, match="replan"):
        SimulatedSubject(seed=0, replan="fast")
    from goalassist.study.config import StudyConfig

    with pytest.raises(ValueError, match="replan"):
        StudyConfig(replan="fast")
    assert StudyConfig().replan == "converged" and StudyConfig(replan="capped").to_dict()["replan"] == "capped"

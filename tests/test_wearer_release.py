"""The wearer lets go of the ball: when its estimate reaches the planned release point, with
release-timing jitter; every trial ends; the robot learns of the release only through the
fingertip tactile marker, after its delay."""

import numpy as np
import pytest

import goalassist as ga
from goalassist.wearer import SimulatedSubject
from goalassist.wearer.subject import LATEST_RELEASE_MS

#: A wearer without motor, sensory or planning noise: only the release jitter varies.
QUIET = dict(noise_scale=0.0, noise_constant=0.0, angle_noise=0.0, velocity_noise=0.0, vision_noise=0.0, planning_noise=0.0)


class ConstantAssist:
    def __init__(self, u):
        self.u = np.asarray(u, dtype=float)

    def tick(self, t, emg, q, qd, pressure):
        return self.u


def _run(w, d, k, hold_back=False):
    run = w.start_throw(d, k)
    while not run.done:
        if hold_back and run._i >= run.n_hold:
            x = run._x
            x[2:4] = 0.0  # the arm is held where it is: it never gets to the release point
            run._x = x
        run.tick(np.zeros(2))
    return run, run.finish(learn=False)


@pytest.fixture(scope="module")
def jittered():
    w = SimulatedSubject(seed=2, release_jitter_ms=10.0, **QUIET)
    return w, [_run(w, 2.0, k) for k in range(16)]


def test_release_jitter_has_the_parameters_mean_and_sd(jittered):
    w, runs = jittered
    lag = np.array([r.release_tick - r.trigger_tick for r, _ in runs])
    assert all(r.release_by == "trigger" for r, _ in runs)
    sd = w.params.release_jitter_ms  # ms = ticks
    assert abs(lag.mean()) < 2.5 * sd / np.sqrt(lag.size)
    assert 0.6 * sd < lag.std(ddof=1) < 1.4 * sd  # chi-square, 15 dof: 2.5 SD of the estimate
    # without noise the rule asks for the same moment every time, within a tick, at the plan's release
    triggers = np.array([r.trigger_tick - r.plan_release_tick for r, _ in runs])
    assert np.ptp(triggers) <= 2 and np.all(np.abs(triggers) <= 3)


def test_the_trial_ends_at_the_release_and_the_marker_follows_by_the_sensor_delay(jittered):
    w, runs = jittered
    for run, trial in runs:
        assert trial.n_samples == run.release_tick + 1
        assert trial.release_time == pytest.approx(trial.time[-1], abs=1e-12)
        assert run.marker_tick == run.release_tick + round(w.params.tactile_delay_ms)
        assert trial.marker_time - trial.release_time == pytest.approx(round(w.params.tactile_delay_ms) * 1e-3, abs=1e-12)
        flight = ga.ball_flight(w.body, np.concatenate([trial.q[-1], trial.qd[-1]]), ga.ThrowTask(distance=2.0))
        assert flight.miss == trial.miss


def test_a_slower_arm_releases_later():
    """A wearer that believes the robot light under-drives the heavier real arm and lets go
    later than its plan; one that believes it heavy over-drives and lets go earlier."""
    lags = {}
    for prior in (0.3, 3.0):
        w = SimulatedSubject(seed=2, exo_mass_prior=prior, release_jitter_ms=0.0, **QUIET)
        run, _ = _run(w, 2.0, 0)
        lags[prior] = run.release_tick - run.plan_release_tick
    assert lags[0.3] > lags[3.0] + 3


def test_every_trial_ends_even_if_the_hand_never_gets_there():
    w = SimulatedSubject(seed=2, **QUIET)
    run, trial = _run(w, 2.0, 0, hold_back=True)
    assert run.release_by == "latest" and run.trigger_tick is None
    assert run.release_tick == run.plan_release_tick + round(LATEST_RELEASE_MS)
    assert trial.n_samples == run.release_tick + 1 and np.isfinite(trial.miss)


def test_the_clock_rule_releases_horizon_ticks_after_the_movement_start():
    w = SimulatedSubject(seed=2, release="clock")
    run, trial = _run(w, 2.0, 0)
    assert run.release_by == "clock" and run.release_tick == run.n_hold + w.task.horizon == trial.n_samples - 1
    with pytest.raises(ValueError, match="release"):
        SimulatedSubject(seed=2, release="tick")


def test_a_robot_held_at_zero_pressure_gives_the_unassisted_throw_bit_for_bit():
    w = SimulatedSubject(seed=2)
    snap = w.state()
    na = w.throw(1.0, 0, learn=False)
    w.restore(snap)
    zero = w.throw(1.0, 0, assist=ConstantAssist([0.0, 0.0]), condition="NA", learn=False)
    assert zero.equals(na)

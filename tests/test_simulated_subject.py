"""Simulated subjects (SPEC 9): reproducible, distinct, physiological enough to test the chain."""

import numpy as np
import pytest

import goalassist as ga
from goalassist.emg import envelope, percent_mvc
from goalassist.features import feature_window
from goalassist.simulated_subject import CHANNELS, MOMENT_ARMS, MUSCLES, SimulatedSubject
from goalassist.trials import TrialSet


@pytest.fixture(scope="module")
def subject():
    return SimulatedSubject(seed=3)


@pytest.fixture(scope="module")
def trials(subject):
    return subject.throw_trials(distances=(1.0, 2.0, 3.0), n=10)


def test_same_seed_gives_identical_arrays(trials):
    again = SimulatedSubject(seed=3).throw_trials(distances=(1.0, 2.0, 3.0), n=10)
    assert len(again) == len(trials) == 30
    for a, b in zip(trials, again):
        assert a.equals(b)


def test_a_trial_does_not_depend_on_what_else_is_simulated(subject, trials):
    fresh = SimulatedSubject(seed=3)
    fresh.throw_trials(distances=(3.0,), n=2)  # other draws first
    assert fresh.throw(2.0, 4).equals(trials.select(goal=2.0)[4])
    assert not subject.throw(2.0, 4, session=1).equals(trials.select(goal=2.0)[4])


def test_pickles_for_joblib(subject, trials):
    import pickle

    clone = pickle.loads(pickle.dumps(subject))
    assert clone.throw(1.0, 0).equals(trials[0])


def test_subjects_differ_and_overrides_keep_the_other_draws():
    a, b = SimulatedSubject(seed=0), SimulatedSubject(seed=1)
    for name in ("body_mass", "height", "motor_noise", "emd", "sensor_noise", "preparation"):
        assert getattr(a, name) != getattr(b, name)
    assert not np.allclose(a.strength, b.strength) and not np.allclose(a.emg_gain, b.emg_gain)
    c = SimulatedSubject(seed=0, body_mass=90.0, emd_ms=75)
    assert c.body_mass == 90.0 and c.emd == pytest.approx(0.075) and c.n_emd == 75
    assert c.height == a.height and c.motor_noise == a.motor_noise
    np.testing.assert_array_equal(c.emg_gain, a.emg_gain)
    assert 60e-3 <= a.emd <= 100e-3 and 60e-3 <= b.emd <= 100e-3


def test_trials_differ_and_carry_their_labels(trials, subject):
    assert isinstance(trials, TrialSet)
    goals = trials.goals
    np.testing.assert_array_equal(goals, np.repeat([1.0, 2.0, 3.0], 10))
    first = trials[0]
    assert first.subject == subject.subject_id == "sim3" and first.condition == "NA"
    assert first.channels == CHANNELS and len(MUSCLES) == 8
    assert first.rate == 1000.0 and first.emg_rate == 2000.0
    assert first.emg.shape == (2 * first.n_samples - 1, 8) == first.envelope.shape
    assert first.tau_human.shape == (first.n_samples, 2)
    # no two trials alike (motor noise, planning variability, hold duration)
    for a, b in zip(list(trials)[:-1], list(trials)[1:]):
        assert a.n_samples != b.n_samples or not np.array_equal(a.q, b.q)
    # NA: the robot is worn but the PAMs stay vented
    assert all(np.all(t.pressure == 0.0) and np.all(t.pressure_ref == 0.0) for t in trials)


def test_outcome_is_the_ball_flight_from_the_final_state(trials, subject):
    for t in list(trials)[::7]:
        flight = ga.ball_flight(subject.body, np.concatenate([t.q[-1], t.qd[-1]]), ga.ThrowTask(distance=t.goal))
        assert flight.miss == t.miss and flight.scored == t.scored
    # a throw that is mostly on target: the human's own plan works
    misses = np.abs([t.miss for t in trials])
    assert np.median(misses) < ga.ThrowTask().tolerance


def test_noise_free_subject_hits_the_hoop_centre():
    quiet = SimulatedSubject(seed=3, motor_noise=0.0, planning_noise=0.0, sensor_noise=0.0)
    for d in (1.0, 2.0, 3.0):
        t = quiet.throw(d)
        assert t.scored and abs(t.miss) < 0.05, (d, t.miss)


def test_motor_noise_grows_with_the_torque():
    """Signal-dependent noise (Harris & Wolpert 1998): against a noise-free twin (same draws
    otherwise), the torque scatters more where it is large: late in a 3 m throw."""
    noisy = SimulatedSubject(seed=3, planning_noise=0.0)
    quiet = SimulatedSubject(seed=3, planning_noise=0.0, motor_noise=0.0)
    scatter = {}
    for d in (1.0, 3.0):
        late = []
        for k in range(4):
            a, b = noisy.throw(d, k), quiet.throw(d, k)
            n_move = a.n_samples - 1 - noisy.task.horizon
            late.append(np.std((a.tau_human - b.tau_human)[n_move + 250 :, 0]))
            torque = np.mean(np.abs(b.tau_human[n_move + 250 :, 0]))
        scatter[d] = (np.mean(late), torque)
    assert scatter[3.0][1] > 2.5 * scatter[1.0][1]  # the far throw needs much more torque
    assert scatter[3.0][0] > 1.5 * scatter[1.0][0]  # ... and scatters more


def test_strength_limits_clip_the_torque():
    weak = SimulatedSubject(seed=3, strength=(20.0, 15.0))
    t = weak.throw(3.0)
    # the neural command is clipped; intrinsic visco-elasticity adds a little on top
    assert np.abs(t.tau_human[:, 0]).max() < 20.0 + 2.0 and np.abs(t.tau_human[:, 1]).max() < 15.0 + 1.5
    assert not t.scored


def test_hold_then_movement(trials, subject):
    for t in trials:
        w = feature_window(t, latency_ms=100, window_ms=30)
        n_move = t.n_samples - 1 - subject.task.horizon  # the plan starts here
        # onset shortly after the movement starts, never during the hold
        assert n_move <= w.onset < n_move + 60
        # still during the hold: far below the onset threshold
        assert np.abs(t.qd[: n_move - 20, 0]).max() < 0.15


def test_emg_rises_before_the_movement(trials, subject):
    """Motor preparation and the electro-mechanical delay: the envelope changes before the
    onset, differently for different goals."""
    for t in trials:
        n_move = t.n_samples - 1 - subject.task.horizon
        env = t.envelope[::2]  # at the 1 kHz ticks
        rest = env[n_move - 250 : n_move - 200].mean(axis=0)
        before = env[n_move - 20 : n_move].mean(axis=0)
        assert np.abs(before - rest).max() > 0.02
    pre = {d: np.mean([t.envelope[2 * (t.n_samples - 1 - subject.task.horizon - 40)] for t in trials.select(goal=d)], axis=0) for d in (1.0, 3.0)}
    assert np.abs(pre[3.0] - pre[1.0]).max() > 0.02


def test_emg_is_normalised_to_the_subjects_own_mvc(trials, subject):
    mvc = subject.mvc_trial()
    assert mvc.condition == "MVC" and np.isnan(mvc.goal)
    np.testing.assert_allclose(subject.emg_max, envelope(mvc.emg).max(axis=0))
    np.testing.assert_allclose(percent_mvc(envelope(mvc.emg), subject.emg_max).max(axis=0), 1.0)
    peak = np.max([t.envelope.max(axis=0) for t in trials], axis=0)
    assert np.all(peak > 0.05) and np.all(peak < 1.2)  # fractions of MVC
    # the moment-arm map: flexors fire for flexion torque, extensors for extension
    flex, ext = subject.activation(np.array([10.0, 10.0])), subject.activation(np.array([-10.0, -10.0]))
    assert np.all(flex[MOMENT_ARMS[0] + MOMENT_ARMS[1] > 0] > ext[MOMENT_ARMS[0] + MOMENT_ARMS[1] > 0])


class RecordingAssist:
    """Records every tick; commands `pressure` (MPa) from `start` (s) on."""

    def __init__(self, pressure=(0.0, 0.0), start=0.0):
        self.pressure = np.asarray(pressure, dtype=float)
        self.start = start
        self.calls = []
        self.resets = 0

    def reset(self):
        self.resets += 1
        self.calls = []

    def tick(self, t, emg, q, qd, pressure):
        self.calls.append((t, emg.copy(), q.copy(), qd.copy(), pressure.copy()))
        return self.pressure if t >= self.start else np.zeros(2)


def test_assist_interface(subject, trials):
    assist = RecordingAssist()
    t = subject.throw(2.0, 0, assist=assist)
    assert assist.resets == 1 and t.condition == "A"
    assert len(assist.calls) == t.n_samples - 1  # every tick but the release
    times = np.array([c[0] for c in assist.calls])
    np.testing.assert_allclose(times, t.time[:-1])
    for i in (0, 100, len(assist.calls) - 1):
        _, emg, q, qd, p = assist.calls[i]
        assert emg.shape == (8,) and q.shape == qd.shape == p.shape == (2,)
        np.testing.assert_allclose(emg, t.envelope[2 * i], rtol=1e-12)  # the latest sample, %MVC
        np.testing.assert_array_equal(q, t.q[i])
    # a vented assist is the NA condition: the same throw
    na = trials.select(goal=2.0)[0]
    np.testing.assert_array_equal(t.q, na.q)
    np.testing.assert_allclose(t.envelope, na.envelope, rtol=0, atol=1e-12)


def test_pressure_changes_the_throw_and_expected_assist_lowers_the_effort(subject, trials):
    na = trials.select(goal=2.0)[0]
    n_move = na.n_samples - 1 - subject.task.horizon
    # a shoulder assist from the movement start that the human does not expect
    shoulder = dict(pressure=(0.2, 0.0), start=n_move * subject.dt)
    pushed = subject.throw(2.0, 0, assist=RecordingAssist(**shoulder))
    assert pushed.pressure[:, 0].max() > 0.1 and np.all(pushed.pressure_ref <= 0.2)
    assert pushed.miss > na.miss + 0.1  # the robot's push sends the ball long
    # the torque the PAMs produced, on the plan's steps: what the human learns to expect
    plant = ga.ArmPam(subject.body)
    states = np.hstack([pushed.q, pushed.qd, pushed.pressure, pushed.pressure_ref])
    pam = np.array([plant.pam_torques(x) for x in states[n_move:-1]])
    adapted = subject.throw(2.0, 0, assist=RecordingAssist(**shoulder), expected_assist=pam)
    effort = np.mean(np.abs(adapted.tau_human[n_move:, 0])) / np.mean(np.abs(na.tau_human[n_move:, 0]))
    assert effort < 0.7
    assert abs(adapted.miss - na.miss) < 0.05  # the human keeps its planned throw
    # the preparatory co-contraction scales with the human's own planned effort
    k = n_move - 30
    assert np.all(adapted.envelope[2 * k] <= na.envelope[2 * k] + 0.01)
    assert adapted.envelope[2 * k].sum() < na.envelope[2 * k].sum()


@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"seed": -1}, "seed"),
        ({"seed": 1.5}, "seed"),
        ({"body_mass": 0.0}, "body_mass"),
        ({"strength": (50.0,)}, "strength"),
        ({"strength": (50.0, -1.0)}, "strength"),
        ({"emg_gain": np.ones(7)}, "emg_gain"),
        ({"emd_ms": 0.0}, "emd_ms"),
        ({"motor_noise": -0.1}, "motor_noise"),
        ({"hold": (0.4, 0.3)}, "hold"),
        ({"task": "throw"}, "task"),
    ],
)
def test_bad_constructor_arguments_name_the_argument(kwargs, name):
    with pytest.raises(ValueError, match=name):
        SimulatedSubject(**kwargs)


def test_bad_trial_arguments_name_the_argument(subject):
    with pytest.raises(ValueError, match="distances"):
        subject.throw_trials(distances=(1.0, -2.0), n=1)
    with pytest.raises(ValueError, match="distances"):
        subject.throw_trials(distances=(), n=1)
    with pytest.raises(ValueError, match="n must be"):
        subject.throw_trials(distances=(1.0,), n=0)
    with pytest.raises(ValueError, match="assist"):
        subject.throw(1.0, assist=object())
    with pytest.raises(ValueError, match="expected_assist"):
        subject.throw(1.0, expected_assist=np.zeros((10, 2)))
    with pytest.raises(ValueError, match="k must be"):
        subject.throw(1.0, -1)

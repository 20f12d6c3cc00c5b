"""The simulated wearer's parts, each against something independent of its code: the
steady-state Kalman filter from the Riccati equation, the two-state model's fixed point,
rigid-body dynamics integrated by the Rust core, Lloyd & Besier's EMG-activation formula."""

import numpy as np
import pytest
from scipy import linalg

import goalassist as ga
from goalassist.wearer import electrodes
from goalassist.wearer.learning import AimCorrector, TwoRateLearner
from goalassist.wearer.parameters import PARAMETERS, WearerParams, check, force_cv, markdown_table
from reference.wearer_tick import MODEL_ACCELERATION_SD, DelayedEstimator, DelayLine, EfferenceCopy

# --- parameters -------------------------------------------------------------------------------


def test_every_parameter_has_a_range_a_source_and_draws_inside_it():
    rng = np.random.default_rng(0)
    for p in PARAMETERS:
        assert p.low <= p.high and p.source and p.unit and p.description
        for _ in range(200):
            assert p.low <= p.sample(rng) <= p.high
    table = markdown_table()
    assert all(f"`{p.name}`" in table for p in PARAMETERS)


def test_overrides_are_checked_and_leave_the_other_draws_alone():
    a = WearerParams.draw(np.random.default_rng(1))
    b = WearerParams.draw(np.random.default_rng(1), noise_scale=0.3)
    assert b.noise_scale == 0.3
    assert {k: v for k, v in a.to_dict().items() if k != "noise_scale"} == {k: v for k, v in b.to_dict().items() if k != "noise_scale"}
    with pytest.raises(ValueError, match=r"proprioceptive_delay_ms = 500 is outside its range \[20, 80\] ms"):
        check("proprioceptive_delay_ms", 500)
    with pytest.raises(ValueError, match="unknown wearer parameter 'motor_nois'"):
        check("motor_nois", 0.1)
    with pytest.raises(ValueError, match="emg_gain"):
        check("emg_gain", [1e-3] * 7)


def test_force_cv_is_the_discrete_filter_gain():
    # White noise through a(s+1) = (1-c) a(s) + c u(s): var gain c^2 / (1 - (1-c)^2), by simulation.
    rng = np.random.default_rng(2)
    c, n = 0.05, 400_000
    from scipy.signal import lfilter

    y = lfilter([c], [1, -(1 - c)], rng.standard_normal(n))[1000:]
    assert force_cv(1.0, 1e-3 / c) == pytest.approx(y.std(), rel=0.02)


# --- sensing (the numpy reference of the core's tick, tests/reference/wearer_tick.py) ----------


def test_delay_line_gives_back_what_was_pushed_delay_ticks_ago():
    line = DelayLine(3, np.zeros(2))
    out = []
    for t in range(8):
        line.push(np.array([t, -t], dtype=float))
        out.append(line.delayed()[0])
    assert out == [0, 0, 0, 0, 1, 2, 3, 4]  # t - 3, the initial value before that
    assert DelayLine(0, np.zeros(1)).delayed().tolist() == [0.0]
    with pytest.raises(ValueError):
        DelayLine(-1, np.zeros(1))


def _linear_estimator(commands, **kw):
    dt = 1e-3
    a = np.eye(4) + dt * np.array([[0, 0, 1, 0], [0, 0, 0, 1], [-40, 5, -2, 0], [3, -60, 0, -3]])
    b = dt * np.array([[0, 0], [0, 0], [2.0, 0.3], [0.1, 1.5]])
    model = ga.LinearModel(a, b)
    est = DelayedEstimator(model, np.zeros(4), dt, commands, angle_noise=0.01, velocity_noise=0.1, motor_sd=lambda u: np.full(2, 0.5), **kw)
    return model, a, b, est


def test_the_estimate_is_the_steady_state_kalman_filter():
    commands = np.zeros((5000, 2))
    _, a, b, est = _linear_estimator(commands, start_tick=0)
    for _ in range(3000):
        est.update(np.zeros(4))
    q = b @ np.diag([0.25, 0.25]) @ b.T
    q[2:4, 2:4] += np.eye(2) * (MODEL_ACCELERATION_SD * 1e-3) ** 2
    h = np.hstack([np.eye(4), np.zeros((4, 0))])
    r = np.diag([1e-4, 1e-4, 1e-2, 1e-2]) + 1e-12 * np.eye(4)
    prior = linalg.solve_discrete_are(a.T, h.T, q, r)  # steady-state predicted covariance
    posterior = prior - prior @ h.T @ np.linalg.solve(h @ prior @ h.T + r, h @ prior)
    np.testing.assert_allclose(est.P, posterior, rtol=1e-6, atol=1e-14)


def test_the_estimator_reads_only_delayed_samples():
    """Two wearers whose true state differs from tick m on have identical estimates (and so
    identical commands) until tick m + d: nothing newer than d ticks reaches the estimate."""
    d, m, n = 25, 40, 120
    runs = []
    for corrupt in (False, True):
        commands = np.zeros((n + 10, 2))
        _, _, _, est = _linear_estimator(EfferenceCopy(commands), start_tick=-d - 1)
        line = DelayLine(d, np.zeros(4))
        predictions = []
        for i in range(n):
            truth = np.full(4, 0.01 * i)
            if corrupt and i >= m:
                truth = truth + 1e3
            line.push(truth)
            est.update(line.delayed())
            predictions.append(est.predict(i + 5))
        runs.append(np.array(predictions))
    same = np.all(runs[0] == runs[1], axis=1)
    assert same[: m + d].all() and not same[m + d]


def test_predict_rolls_the_efference_copy_forward():
    commands = np.tile([1.0, -0.5], (50, 1))
    model, _, _, est = _linear_estimator(commands, start_tick=0)
    np.testing.assert_allclose(est.predict(7), model.rollout(est.x, commands[0:7], 1e-3)[-1], rtol=0, atol=1e-15)
    with pytest.raises(ValueError, match="already at tick"):
        est.predict(-1)
    held = EfferenceCopy(commands)
    np.testing.assert_array_equal(held[-3:2], np.tile([1.0, -0.5], (5, 1)))
    np.testing.assert_array_equal(held[-4:-1], np.tile([1.0, -0.5], (3, 1)))


# --- learning -----------------------------------------------------------------------------------


def test_two_rate_learner_reaches_the_two_state_fixed_point():
    """Constant perturbation P, error e = P - theta: the fixed point solves
    x_f = A_f x_f + B_f (P - x_f - x_s), x_s = A_s x_s + B_s (P - x_f - x_s)."""
    af, bf, as_, bs, p = 0.92, 0.03, 0.996, 0.004, 1.0
    learner = TwoRateLearner([0.0], af, bf, as_, bs)
    for _ in range(20000):
        learner.update(p - learner.value)
    m = np.array([[1 - af + bf, bf], [bs, 1 - as_ + bs]])
    xf, xs = np.linalg.solve(m, [bf * p, bs * p])
    assert learner.fast[0] == pytest.approx(xf, rel=1e-9) and learner.slow[0] == pytest.approx(xs, rel=1e-9)


def test_two_rate_learner_shows_spontaneous_recovery():
    """Smith et al. (2006): adapt, de-adapt to zero output, then clamp the error at 0: the
    output rebounds towards the first adaptation (the slow state still holds it)."""
    learner = TwoRateLearner([0.0], 0.92, 0.03, 0.996, 0.004)
    for _ in range(300):
        learner.update(1.0 - learner.value)
    while learner.value[0] > 0:
        learner.update(-1.0 - learner.value)
    values = []
    for _ in range(50):
        learner.update(0.0)
        values.append(learner.value[0])
    assert max(values) > 0.1


def test_aim_correction_removes_a_constant_bias_and_generalises_linearly():
    aim = AimCorrector(0.3)
    bias = lambda d: 0.1 + 0.05 * (d - 2.0)  # noqa: E731  (the ball goes long by this much)
    for _ in range(100):
        for d in (1.0, 3.0):
            aim.update(d, (aim.aim(d) - d) + bias(d))
    for d in (1.0, 2.0, 3.0):  # 2 m was never practised
        assert aim.aim(d) - d == pytest.approx(-bias(d), abs=1e-6)


# --- electrodes -----------------------------------------------------------------------------------


@pytest.mark.parametrize("shape", [-2.9, -1.5, -0.3])
def test_emg_amplitude_inverts_lloyd_and_besiers_activation(shape):
    e = np.linspace(0.0, 1.0, 101)
    activation = (np.exp(shape * e) - 1.0) / (np.exp(shape) - 1.0)  # Lloyd & Besier (2003)
    np.testing.assert_allclose(electrodes.emg_amplitude(activation, shape), e, atol=1e-12)


def test_every_channel_has_a_primary_muscle_and_some_crosstalk():
    w = electrodes.mixing_matrix(0.1)
    assert w.shape == (8, 6)
    assert np.all(w.max(axis=1) == 1.0)
    assert np.all((w > 0).sum(axis=1) == 2) and np.all(w.sum(axis=1) == pytest.approx(1.1))
    assert set(electrodes.PRIMARY) == set(range(6))  # every muscle is under some electrode


def test_the_docs_list_every_parameter_as_the_table_says():
    from pathlib import Path

    from goalassist.wearer.parameters import rst_table

    page = (Path(__file__).parent.parent / "docs" / "wearer.rst").read_text()
    assert page.rstrip().endswith(rst_table().rstrip()), "regenerate with: python -m goalassist.wearer.parameters --rst"

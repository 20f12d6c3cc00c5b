"""The goal estimate refined during the movement: the Rust controller's online estimates equal
`Refinement.predict` on the recorded trial, they follow the movement, and the weights move no
faster than the cap."""

import numpy as np
import pytest

import goalassist as ga
from goalassist.refinement import DEFAULT_HORIZON_MS, refinement_times
from goalassist.wearer import SimulatedSubject


@pytest.fixture(scope="module")
def trained():
    subj = SimulatedSubject(seed=3)
    train = subj.throw_trials(distances=(1.0, 3.0), n=4)
    X, y = ga.onset_features(train, latency_ms=80, window_ms=30)
    est = ga.GoalEstimator(n_components=1).fit(X, y)
    refinement = ga.fit_refinement(train, latency_ms=80, window_ms=30)
    s = ga.Subject()
    bank = ga.BlendedPolicy([ga.plan_throw(s, ga.ThrowTask(distance=d)) for d in (1.0, 3.0)])
    return subj, est, refinement, bank, ga.calibrate_weights(bank, s)


def test_the_models_fall_due_every_10_ms_up_to_the_horizon(trained):
    _, _, refinement, _, _ = trained
    np.testing.assert_array_equal(refinement_times(), np.arange(10.0, DEFAULT_HORIZON_MS + 1, 10.0))
    assert refinement.coef.shape == (20, 24) and refinement.intercept.shape == (20,)
    np.testing.assert_array_equal(refinement.times_ms, refinement_times())


class Logged:
    """The controller, and its goal estimate after each refinement."""

    def __init__(self, ctrl):
        self.ctrl, self.estimates = ctrl, {}

    def reset(self):
        self.ctrl.reset()
        self.estimates = {}

    def tick(self, *args):
        u = self.ctrl.tick(*args)
        if self.ctrl.goal_estimate is not None:
            self.estimates[self.ctrl.refinements_applied] = self.ctrl.goal_estimate
        return u


def test_online_refined_estimates_equal_the_offline_ones(trained):
    subj, est, refinement, bank, wmap = trained
    ctrl = ga.assist_controller(bank, est.to_linear(), calibrated=wmap, latency_ms=80, window_ms=30, refinement=refinement)
    for k, d in enumerate((1.0, 2.0, 3.0)):
        log = Logged(ctrl)
        trial = subj.throw(d, k, session=1, assist=log)
        offline = refinement.predict(trial, 80, 30)
        online, onset = log.estimates, log.estimates[0]
        n = max(online)
        assert n >= 15, f"the throw lasted {n * 10} ms past its onset only"
        assert abs(onset - est.predict(ga.onset_features([trial], 80, 30)[0])[0]) < 1e-9
        for j in range(1, n + 1):
            assert abs(online[j] - offline[j - 1]) < 1e-9, (d, j, online[j], offline[j - 1])
        assert np.isnan(offline[n:]).all(), "no estimate the controller could not make"

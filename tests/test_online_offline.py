"""The Rust controller's online goal estimate equals the offline pipeline's
`est.predict(onset_features(trial))` on the same simulated trial."""

import pytest

import goalassist as ga
from goalassist.wearer import SimulatedSubject


@pytest.mark.parametrize("latency_ms", [60, 80, 100])
def test_online_estimate_equals_offline_prediction(latency_ms):
    subj = SimulatedSubject(seed=3)
    train = subj.throw_trials(distances=(1.0, 3.0), n=4)
    X, y = ga.onset_features(train, latency_ms=latency_ms, window_ms=30)
    est = ga.GoalEstimator(n_components=1).fit(X, y)
    s = ga.Subject()
    bank = ga.BlendedPolicy([ga.plan_throw(s, ga.ThrowTask(distance=d)) for d in (1.0, 3.0)])
    ctrl = ga.AssistController(bank, goal_model=est.to_linear(), weights=ga.calibrate_weights(bank, s), latency_ms=latency_ms, window_ms=30)
    for k, d in enumerate((1.0, 2.0, 3.0)):
        ctrl.reset()
        trial = subj.throw(d, k, session=1, assist=ctrl)
        offline = est.predict(ga.onset_features([trial], latency_ms=latency_ms, window_ms=30)[0])[0]
        assert ctrl.goal_estimate is not None
        assert abs(ctrl.goal_estimate - offline) < 1e-9, (d, ctrl.goal_estimate, offline)
        assert not ctrl.fault

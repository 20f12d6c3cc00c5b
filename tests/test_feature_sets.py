"""The feature sets beyond the paper's: what each reads, and a comparison on the same throws."""

import numpy as np
import pytest

import goalassist as ga
from goalassist.study.feature_sets import FEATURE_SETS, fit_feature_sets, set_features, score_feature_sets
from goalassist.wearer import SimulatedSubject


@pytest.fixture(scope="module")
def throws():
    subj = SimulatedSubject(seed=3)
    train = list(subj.throw_trials(distances=(1.0, 3.0), n=5))
    test = [list(subj.throw_trials(distances=(d,), n=2, session=7, learn=False)) for d in (1.0, 2.0, 3.0)]
    return train, test


def test_each_set_reads_the_windows_it_names(throws):
    t = throws[0][0]
    psi = ga.trial_features(t, 80, 30)
    np.testing.assert_array_equal(set_features(t, "paper", 80, 30), psi)
    w = set_features(t, "windows", 80, 30)
    assert w.shape == (36,)
    np.testing.assert_array_equal(w[12:24], ga.trial_features(t, 110, 30))
    np.testing.assert_array_equal(w[24:], ga.trial_features(t, 140, 30))
    s = set_features(t, "slopes", 80, 30)
    np.testing.assert_allclose(s[12:], (psi[:8] - w[12:20]) / 0.03, rtol=1e-12)
    onset = set_features(t, "onset-time", 80, 30)[-1]
    assert onset == pytest.approx(t.time[ga.motion_onset(t.qd[:, 0])] - t.time[0], abs=1e-12)
    # The simulated wearer holds 0.30-0.40 s before it moves, whatever the goal.
    assert 0.25 < onset < 0.5
    with pytest.raises(ValueError, match="feature set must be one of"):
        set_features(t, "bogus", 80, 30)


def test_the_comparison_scores_every_set_on_the_same_throws(throws):
    train, test = throws
    fitted = fit_feature_sets(train, 80, 30, 5)
    assert list(fitted) == list(FEATURE_SETS)
    assert len({f["n_train"] for f in fitted.values()}) == 1, "every set on the same throws"
    for f in fitted.values():
        assert f["estimator"] is not None and 0 < f["cv_rmse"] < 5
    # The paper's set is the onset estimator refitted: its CV is select_latency's at that latency.
    sel = ga.select_latency(train, (80.0,), (30.0,), n_splits=5)
    assert fitted["paper"]["cv_rmse"] == pytest.approx(sel.table[0].rmse, rel=1e-12)
    rmse = score_feature_sets(fitted, test, 80, 30)
    assert all(len(r) == 3 and np.isfinite(r).all() for r in rmse.values())
    # Too few throws: NaN and no estimator, never an error.
    few = fit_feature_sets(train[:2], 80, 30, 5)
    assert all(np.isnan(f["cv_rmse"]) and f["estimator"] is None for f in few.values())
    assert all(np.isnan(r).all() for r in score_feature_sets(few, test, 80, 30).values())

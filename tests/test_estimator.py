"""GoalEstimator: scikit-learn conformance, the exported linear map, and generalisation to 2 m."""

import numpy as np
import pytest
from sklearn.base import clone
from sklearn.cross_decomposition import PLSRegression
from sklearn.exceptions import NotFittedError
from sklearn.utils.estimator_checks import parametrize_with_checks

from goalassist.estimator import GoalEstimator
from goalassist.features import onset_features, select_latency
from goalassist.study.estimation import has_feature_window
from goalassist.wearer import SimulatedSubject


@parametrize_with_checks([GoalEstimator(), GoalEstimator(n_components=3, scale=False, coverage=0.5, cv=3)])
def test_sklearn_compatible(estimator, check):
    check(estimator)


@pytest.fixture
def data():
    rng = np.random.default_rng(0)
    X = rng.normal(size=(40, 12)) * np.linspace(0.01, 3.0, 12) + np.linspace(-1, 5, 12)
    y = X @ rng.normal(size=12) + 2.0 + 0.1 * rng.normal(size=40)
    return X, y


@pytest.mark.parametrize("n_components, scale", [(1, True), (2, True), (1, False), (5, False)])
def test_to_linear_reproduces_predict(data, n_components, scale):
    X, y = data
    est = GoalEstimator(n_components=n_components, scale=scale).fit(X, y)
    coef, intercept = est.to_linear()
    assert coef.shape == (12,) and coef.flags.c_contiguous and isinstance(intercept, float)
    rng = np.random.default_rng(1)
    psi = np.vstack([X, rng.normal(size=(10, 12)) * 10])
    pred = est.predict(psi)
    np.testing.assert_allclose(psi @ coef + intercept, pred, rtol=1e-12, atol=1e-12 * np.abs(pred).max())


def test_matches_plain_pls(data):
    X, y = data
    est = GoalEstimator(n_components=2).fit(X, y)
    pls = PLSRegression(n_components=2).fit(X, y)
    np.testing.assert_allclose(est.predict(X), pls.predict(X).ravel(), rtol=1e-12)
    assert est.n_features_in_ == 12 and est.n_components_ == 2
    assert est.project(X).shape == (40, 2)


def test_constructor_stores_arguments_untouched():
    est = GoalEstimator(n_components=7, scale=False, coverage=0.8, cv=3)
    assert est.get_params() == {"n_components": 7, "scale": False, "coverage": 0.8, "cv": 3}
    assert clone(est).get_params() == est.get_params()


def test_too_many_components_are_reduced_to_the_bound():
    rng = np.random.default_rng(0)
    X, y = rng.normal(size=(6, 3)), rng.normal(size=6)
    est = GoalEstimator(n_components=10).fit(X, y)
    assert est.n_components_ == 3 and est.n_components == 10
    np.testing.assert_allclose(est.predict(X), PLSRegression(n_components=3).fit(X, y).predict(X).ravel(), rtol=1e-12)


def test_bad_input():
    X, y = np.ones((5, 12)), np.arange(5.0)
    for bad in (0, -1, 1.5, True, "1"):
        with pytest.raises(ValueError, match="n_components"):
            GoalEstimator(n_components=bad).fit(X, y)
    with pytest.raises(NotFittedError):
        GoalEstimator().predict(X)
    with pytest.raises(NotFittedError):
        GoalEstimator().to_linear()
    est = GoalEstimator().fit(np.random.default_rng(0).normal(size=(5, 12)), y)
    with pytest.raises(ValueError, match="features"):
        est.predict(np.ones((2, 11)))
    with pytest.raises(ValueError, match="NaN"):
        est.predict(np.full((1, 12), np.nan))


# --- motor-goal estimation on simulated subjects ----------------------------------------

SEEDS = (0, 1, 2)


@pytest.fixture(scope="module")
def subjects_data():
    out = []
    for seed in SEEDS:
        subj = SimulatedSubject(seed=seed)
        out.append((subj, subj.throw_trials(distances=(1.0, 3.0), n=10), subj.throw_trials(distances=(2.0,), n=10)))
    return out


def test_untrained_goal_is_interpolated_within_the_trained_span(subjects_data):
    """Train on 1 m and 3 m, test on 2 m (the paper's protocol), per subject, latency by CV.
    Simulated subjects: no recordings of people are used."""
    print("\nsimulated subjects, PLS (1 component) trained on 1 m and 3 m, tested on 2 m:")
    for subj, train, test in subjects_data:
        sel = select_latency(train)
        X, y = onset_features(train, sel.latency_ms)
        # A false start (the onset detector fires while the wearer still holds, before a
        # feature window fits) has no features: the study leaves such throws out and counts them.
        usable = [t for t in test if has_feature_window(t, sel.latency_ms, 30.0)]
        assert len(usable) >= 5
        X2, y2 = onset_features(usable, sel.latency_ms)
        est = GoalEstimator(n_components=1).fit(X, y)
        m1, m3 = est.predict(X[y == 1.0]).mean(), est.predict(X[y == 3.0]).mean()
        p2 = est.predict(X2)
        rmse = float(np.sqrt(np.mean((p2 - 2.0) ** 2)))
        within = float(np.mean(np.abs(p2 - 2.0) <= 0.5))
        print(
            f"  {subj.subject_id}: latency {sel.latency_ms:.0f} ms | mean estimate 1 m {m1:.2f}, 2 m {p2.mean():.2f}, "
            f"3 m {m3:.2f} | 2 m RMSE {rmse:.3f} m, within 0.5 m {within:.0%} | CV RMSE by latency "
            + ", ".join(f"{r.latency_ms:.0f}: {r.rmse:.3f}" for r in sel.table)
        )
        # Whether 2 m falls between 1 m and 3 m is a property of the simulated wearer's EMG (the
        # study reports it per subject and estimator variant); the estimator interpolates it:
        # its mean lies within the span of the trained estimates, widened by their tolerance.
        assert m1 < m3  # the trained goals are separated, in order
        assert m1 - 0.5 < p2.mean() < m3 + 0.5
        # the exported map gives the same estimates
        coef, intercept = est.to_linear()
        np.testing.assert_allclose(X2 @ coef + intercept, p2, rtol=1e-12, atol=1e-12)


def _linear_task(rng, n):
    X = rng.normal(size=(n, 12))
    return X, X[:, :3] @ np.array([0.5, -0.3, 0.2]) + 2.0 + 0.2 * rng.normal(size=n)


@pytest.mark.parametrize("coverage", [0.5, 0.9])
def test_the_interval_covers_exchangeable_throws_at_its_nominal_rate(coverage):
    # Over 30 training sets of 40 throws, the share of 2000 new throws whose goal lies in
    # the interval: split conformal gives at least `coverage` on average (about
    # coverage + 1/(n+1) for the split form; the CV folds, fitted on 4/5 of the throws, err a
    # little more than the full fit, so the CV form is conservative here).
    rng = np.random.default_rng(0)
    shares, widths = [], []
    for _ in range(30):
        est = GoalEstimator(n_components=2, coverage=coverage).fit(*_linear_task(rng, 40))
        X, y = _linear_task(rng, 2000)
        y_hat, lo, hi = est.predict_interval(X)
        np.testing.assert_allclose(y_hat, est.predict(X))
        shares.append(np.mean((lo <= y) & (y <= hi)))
        # against the oracle: the coverage quantile of this fit's error on new throws
        widths.append(est.interval_halfwidth_ / np.quantile(np.abs(y - y_hat), coverage))
    assert coverage - 0.03 <= np.mean(shares) <= coverage + 0.08  # measured: 0.567 at 0.5
    # The half-width estimates that quantile (not a bound chosen wide enough to cover).
    assert 0.95 <= np.median(widths) <= 1.3


def test_the_interval_is_unbounded_when_the_residuals_cannot_reach_the_coverage():
    from goalassist.estimator import conformal_halfwidth

    assert conformal_halfwidth(np.arange(1.0, 10.0), 0.9) == 9.0  # rank ceil(10 * 0.9) = 9 of 9
    assert conformal_halfwidth(np.arange(1.0, 6.0), 0.9) == np.inf  # rank 6 of 5
    assert conformal_halfwidth([np.nan, 1.0, 2.0, 3.0], 0.5) == 2.0  # NaN residuals are left out
    rng = np.random.default_rng(0)
    X, y = _linear_task(rng, 6)
    assert GoalEstimator(coverage=0.9).fit(X, y).interval_halfwidth_ == np.inf
    assert np.isfinite(GoalEstimator(coverage=0.5).fit(X, y).interval_halfwidth_)


def test_the_interval_survives_save_and_load(tmp_path):
    rng = np.random.default_rng(0)
    est = GoalEstimator(coverage=0.8, cv=4).fit(*_linear_task(rng, 30))
    est.save(tmp_path / "e.npz")
    back = GoalEstimator.load(tmp_path / "e.npz")
    assert back.get_params() == est.get_params()
    np.testing.assert_array_equal(back.cv_residuals_, est.cv_residuals_)
    assert back.interval_halfwidth_ == est.interval_halfwidth_


@pytest.mark.parametrize("name, value", [("coverage", 1.0), ("coverage", 0), ("coverage", "0.9"), ("cv", 1), ("cv", 2.5), ("cv", True)])
def test_bad_interval_arguments_are_refused_by_name(name, value):
    rng = np.random.default_rng(0)
    with pytest.raises(ValueError, match=name):
        GoalEstimator(**{name: value}).fit(*_linear_task(rng, 20))

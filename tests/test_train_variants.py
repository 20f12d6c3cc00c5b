"""`goalassist train --estimator NAME`: the study's goal-estimator variants, trained on
recordings, saved with what `goalassist run` needs to blend as the study does."""

import numpy as np
import pytest

import goalassist as ga
from goalassist.wearer import SimulatedSubject
from goalassist.cli import main
from goalassist.assist import estimator_variant, variant_maps, weight_map


@pytest.fixture(scope="module")
def trials_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("train") / "throws.npz"
    # 5 per goal: the paper's 10 training throws bound its 90 % interval (split-conformal
    # needs ceil(0.9 (n + 1)) <= n residuals).
    ga.save_trials(path, SimulatedSubject(seed=0).throw_trials(distances=(1.0, 2.0, 3.0), n=5))
    return path


def train(trials_file, tmp_path, variant):
    out = tmp_path / f"{variant}.npz"
    assert main(["train", "--trials", str(trials_file), "--out", str(out), "--latency-ms", "80", "--estimator", variant]) == 0
    return ga.GoalEstimator.load(out)


def test_each_variant_trains_on_its_goals_and_saves_its_map(trials_file, tmp_path, capsys):
    trials = [t for t in ga.load_trials(trials_file) if not np.isnan(t.goal)]
    calibrated = ga.WeightMap.monotone([1.0, 3.0], [0.0, 1.0], 2)
    for variant, goals in (("paper", [1.0, 3.0]), ("train123", [1.0, 2.0, 3.0]), ("monotone", [1.0, 2.0, 3.0]), ("cautious", [1.0, 3.0]), ("refined", [1.0, 3.0])):
        est = train(trials_file, tmp_path, variant)
        ctx = est.context_
        assert ctx["variant"] == variant and ctx["goals"] == goals
        # The same fit as the study's, on the same throws.
        X, y = ga.onset_features([t for t in trials if t.goal in goals], 80, 30)
        np.testing.assert_allclose(est.predict(X), ga.GoalEstimator().fit(X, y).predict(X), atol=1e-12)
        maps = variant_maps(variant, est.predict(X), y)
        fit = estimator_variant(est)
        assert fit["interval_halfwidth"] == est.interval_halfwidth_
        assert fit["sigmoid_a"] == maps["sigmoid_a"] and np.array_equal(fit["map_x"], maps["map_x"]) and np.array_equal(fit["map_y"], maps["map_y"])
        wm = weight_map(fit, calibrated)
        if variant == "refined":  # the paper's estimate and sigmoid, and the refinement the study fits
            expected = ga.fit_refinement([t for t in trials if t.goal in goals], 80, 30)
            np.testing.assert_allclose(fit["refinement"].coef, expected.coef, atol=1e-12)
            np.testing.assert_allclose(fit["refinement"].intercept, expected.intercept, atol=1e-12)
            assert fit["refinement"].every_ms == 10.0 and wm.kind == "sigmoid"
            # What `goalassist run` builds from the file refines during a throw.
            s = ga.Subject()
            bank = ga.BlendedPolicy([ga.plan_throw(s, ga.ThrowTask(distance=d)) for d in (1.0, 3.0)])
            ctrl = ga.assist_controller(bank, est.to_linear(), fit, latency_ms=80, window_ms=30, refinement=fit["refinement"])
            SimulatedSubject(seed=0).throw(3.0, 0, session=9, assist=ctrl)
            assert ctrl.refinements_applied >= 15
        else:
            assert fit["refinement"] is None
        if variant in ("paper", "refined"):
            assert fit["sigmoid_a"] > 0 and wm.kind == "sigmoid"
            z = fit["sigmoid_a"] * 2.0 + fit["sigmoid_b"]
            assert wm(2.0)[1] == pytest.approx(1 / (1 + np.exp(-z)), rel=1e-12)
        elif variant == "cautious":  # the paper's sigmoid, read h lower
            h = est.interval_halfwidth_
            assert np.isfinite(h) and h > 0
            z = fit["sigmoid_a"] * (2.0 - h) + fit["sigmoid_b"]
            assert wm.kind == "sigmoid" and wm(2.0)[1] == pytest.approx(1 / (1 + np.exp(-z)), rel=1e-12)
        elif variant == "monotone":
            assert fit["map_x"].size >= 2 and np.all(np.diff(fit["map_y"]) >= 0)
            for x in np.linspace(0.5, 3.5, 7):
                assert wm.position(x) == pytest.approx(calibrated.position(float(np.interp(x, fit["map_x"], fit["map_y"]))), abs=1e-9)
        else:
            assert wm is calibrated
        assert f"Trained the goal estimator ({variant})" in capsys.readouterr().out


def test_an_old_file_is_train123_and_a_bad_name_is_refused(trials_file, tmp_path):
    est = train(trials_file, tmp_path, "train123")
    est.context_ = {k: v for k, v in est.context_.items() if k not in ("variant", "sigmoid_a", "sigmoid_b", "map_x", "map_y")}
    fit = estimator_variant(est)
    assert fit["name"] == "train123" and fit["map_x"].size == 0 and fit["sigmoid_a"] is None
    with pytest.raises(SystemExit):
        main(["train", "--trials", str(trials_file), "--out", str(tmp_path / "x.npz"), "--estimator", "bogus"])

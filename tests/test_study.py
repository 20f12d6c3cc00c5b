"""The simulated study (SPEC 9): structure, sanity, the physics of the effort, determinism.

One small study (1 subject, 3 throws per distance and condition) is run once for the module;
a second run of the same configuration in parallel checks that ``results.json`` is
byte-identical and independent of `jobs`.
"""

import json
import math

import numpy as np
import pytest

import goalassist as ga
from goalassist.simulated_subject import CHANNELS, MOMENT_ARMS
from goalassist.study import ALL_CONDITIONS, BANKS, CONDITIONS, StudyConfig, StudyResult, blend_labels, run_study, subject_seeds, study_banks

SMALL = dict(n_subjects=1, throws=3, seed=0)


@pytest.fixture(scope="module")
def small():
    return run_study(StudyConfig(**SMALL, jobs=1), progress=False)


def test_config_validates_and_round_trips():
    cfg = StudyConfig()
    assert (cfg.n_subjects, cfg.throws, cfg.distances, cfg.seed, cfg.jobs) == (3, 10, (1.0, 2.0, 3.0), 0, 2)
    assert cfg.bank_goals == (1.0, 3.0) and cfg.bank5_goals == (1.0, 1.5, 2.0, 2.5, 3.0)
    assert cfg.latencies_ms == (60.0, 70.0, 80.0, 90.0, 100.0) and cfg.window_ms == 30.0
    assert "jobs" not in cfg.to_dict()
    assert StudyConfig.from_dict(json.loads(json.dumps(cfg.to_dict())), jobs=2) == cfg
    for kwargs, name in [
        ({"throws": 1}, "throws"),
        ({"n_subjects": 0}, "n_subjects"),
        ({"seed": -1}, "seed"),
        ({"jobs": 0}, "jobs"),
        ({"distances": (1.0, 3.5)}, "distances"),
        ({"bank_goals": (3.0, 1.0)}, "bank_goals"),
        ({"expectation": "psychic"}, "expectation"),
        ({"window_ms": 0.0}, "window_ms"),
    ]:
        with pytest.raises(ValueError, match=name):
            StudyConfig(**kwargs)


def test_seeds_come_from_spawned_seed_sequences():
    cfg = StudyConfig(n_subjects=3, seed=7)
    children = np.random.SeedSequence(7).spawn(3)
    assert subject_seeds(cfg) == [int(c.generate_state(1)[0]) for c in children]
    # subject i's seed depends on (seed, i) only, not on how many subjects there are
    assert subject_seeds(StudyConfig(n_subjects=1, seed=7)) == subject_seeds(cfg)[:1]


def test_structure(small):
    assert isinstance(small, StudyResult) and small.subject_ids == ("S1",)
    s = small.subjects[0]
    D, n = 3, 3
    for c in ALL_CONDITIONS:
        t = s.condition(c)
        assert t.scored.shape == (D, n) and t.scored.dtype == bool
        assert t.mvc.shape == (D, n, 8) and t.release.shape == (D, n, 4) and t.torque.shape == (D, n, 2)
        assert np.all(np.isfinite(t.miss)) and np.all(np.isfinite(t.mvc)) and np.all(t.mvc > 0)
        assert np.all(t.peak_pressure <= 0.8 + 1e-9)
    assert np.all(s.na.peak_pressure == 0) and np.all(np.isnan(s.na.goal_estimate))
    for b in BANKS:
        bank = s.banks[b]
        assert bank.goals == small.config.bank(b)
        np.testing.assert_allclose(bank.weights.sum(axis=1), 1.0)
        assert bank.goal_model.latency_ms in small.config.latencies_ms
        assert bank.goal_model.coef.shape == (12,)
        assert np.all(np.isfinite(bank.trials.goal_estimate))  # an onset was found in every assisted throw
        # the Rust controller's online estimate is the fitted estimator on the same window
        np.testing.assert_allclose(bank.trials.goal_estimate, bank.trials.goal_estimate_offline, atol=1e-9)
        assert np.all(bank.trials.peak_pressure.max(axis=2) > 0.05)  # the robot did push
    assert set(s.policy_status.values()) == {"converged"}
    for key in ("optimal 1 m", "optimal 3 m", *blend_labels(small.config)):
        assert s.trajectories[key].shape == (401, 6)


def test_rates_and_p_values_are_in_range(small):
    for c in ALL_CONDITIONS:
        r = small.shoot_rate(c)
        assert r.shape == (1, 3) and np.all((r >= 0) & (r <= 1))
        if c != "NA":
            for row in small.shoot_rate_tests(c):
                assert 0 <= row["p"] <= 1 and 0 <= row["scored"] <= row["n"]
    for b in BANKS:
        for pooled in (False, True):
            tests = small.mvc_tests(b, pooled=pooled)
            assert len(tests) == 3 * 8
            for t in tests:
                assert math.isnan(t.p) or 0 <= t.p <= 1
                assert t.sd >= 0 and t.sd_na >= 0 and t.n == 3


def test_assistance_lowers_the_effort_where_the_physics_says_it_must(small):
    """Why: each joint has one *flexor* PAM, and the throw is driven by flexion torque at both
    joints. Under A the wearer lowers its own feedforward by the PAM torque it expects, so its
    flexion torque, and with it the activation of every muscle with a flexor moment arm
    (AD, PMC, BBL at the shoulder; BBL, BRA, BRD at the elbow), must fall at every distance;
    so must the mean absolute joint torque. The effect is large (the robot supplies most of
    the torque), so even 3 throws a side give p < 0.05 at 1 m and 2 m, where the robot's
    share is largest."""
    s = small.subjects[0]
    flexors = [CHANNELS[m] for m in range(8) if MOMENT_ARMS[0, m] > 0 or MOMENT_ARMS[1, m] > 0]
    assert flexors == ["AD", "PMC", "BBL", "BRA", "BRD"]
    for b in BANKS:
        assert np.all(s.condition(b).torque.mean(axis=1) < s.na.torque.mean(axis=1))
        for t in small.mvc_tests(b):
            if t.muscle in flexors:
                assert t.mean < t.mean_na, t
                if t.distance in (1.0, 2.0):
                    assert t.p < 0.05, t


def test_release_errors(small):
    rel = {r.label: r for r in small.subjects[0].release_errors}
    for d in (1, 2, 3):
        r = rel[f"optimal {d} m"]
        assert r.kind == "optimal" and r.scored
        assert np.all(r.error[:2] < 0.005) and np.all(r.error[2:] < 0.01)  # rad, rad/s
    equal, calibrated, five = (rel[k] for k in blend_labels(small.config))
    assert equal.weights == (0.5, 0.5)
    # SPEC 7's finding: equal weights at the default temperature land short of 2 m
    assert equal.landing < 1.9
    # the calibrated map lands at the goal; the five-policy bank holds the 2 m optimum
    assert abs(calibrated.landing - 2.0) < 0.01 and abs(five.landing - 2.0) < 0.01
    np.testing.assert_allclose(five.error, rel["optimal 2 m"].error, atol=0.005)
    # a larger bank brings the blend closer to the optimum between bank A's policies
    for g in small.config.blend_goals:
        assert rel[f"A5 blend {g:g} m, calibrated"].error.max() <= rel[f"A blend {g:g} m, calibrated"].error.max() + 1e-9


def test_json_holds_every_number_and_no_nan(small):
    text = small.to_json()
    data = json.loads(text)  # allow_nan=False when writing: strict JSON
    assert data["simulated"] is True and "SIMULATED" in data["note"]
    assert "jobs" not in data["config"]
    assert data["conditions"] == list(ALL_CONDITIONS)
    st = data["statistics"]
    assert set(st["shoot_rate"]) == set(ALL_CONDITIONS)
    assert len(st["mvc_tests"]["A"]) == 24
    s = data["subjects"][0]
    assert np.array(s["banks"]["A"]["trials"]["mvc"]).shape == (3, 3, 8)
    assert "time" not in json.dumps(data["config"])  # no timings


def test_results_json_is_deterministic_and_independent_of_jobs(small):
    again = run_study(StudyConfig(**SMALL, jobs=2), progress=False)
    assert again.to_json() == small.to_json()


@pytest.mark.slow
def test_a_subjects_results_do_not_depend_on_how_many_subjects_run():
    two = run_study(StudyConfig(**{**SMALL, "n_subjects": 2}, jobs=2), progress=False)
    one = run_study(StudyConfig(**SMALL, jobs=1), progress=False)
    assert json.loads(two.to_json())["subjects"][0] == json.loads(one.to_json())["subjects"][0]


def test_banks_are_replanned_identically(small, tmp_path):
    banks = study_banks(small.subjects[0], small.config)
    assert banks["A"].n_policies == 2 and banks["A5"].n_policies == 5
    x0 = ga.ThrowTask().start_state()
    xs = banks["A"].rollout(x0, np.array([0.5, 0.5]))
    np.testing.assert_array_equal(xs[:, :6], small.subjects[0].trajectories[blend_labels(small.config)[0]])
    ga.save_policies(tmp_path / "a.gab", banks["A"])
    np.testing.assert_array_equal(ga.load_policies(tmp_path / "a.gab").rollout(x0, [0.5, 0.5]), xs)


def test_conditions_are_named(small):
    assert CONDITIONS == ("NA", "A", "A5")
    with pytest.raises(ValueError, match="condition"):
        small.subjects[0].condition("B")
    with pytest.raises(ValueError, match="condition"):
        small.mvc_tests("NA")
    with pytest.raises(ValueError, match="config"):
        run_study({"n_subjects": 1})

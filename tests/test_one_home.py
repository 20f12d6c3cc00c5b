"""One home per concept: defaults read from Rust, the controller's onset test, bank files read
in one pass with each error named by its cause, weight maps warning outside their range."""

import inspect
import re
import warnings
from pathlib import Path

import numpy as np
import pytest

import goalassist as ga
from goalassist import _core, emg

LIN = ga.LinearModel([[1.0, 0.01], [0.0, 1.0]], [[0.0], [0.01]])


@pytest.fixture(scope="module")
def lq_bank():
    sols = [ga.solve(LIN, [0.0, 0.0], ga.Cost(R=1.0, Qf=10.0, x_target=[g, 0.0]), 40, 0.01) for g in (-1.0, 1.0)]
    return ga.BlendedPolicy(sols, model=LIN, temperature=0.5)


def test_python_defaults_are_the_rust_ones():
    assert ga.Cost().limit_weight == _core.DEFAULT_LIMIT_WEIGHT
    assert ga.Cost().limit_width == _core.DEFAULT_LIMIT_WIDTH
    assert inspect.signature(ga.solve).parameters["max_iter"].default == _core.DEFAULT_MAX_ITER
    assert inspect.signature(ga.solve).parameters["tol"].default == _core.DEFAULT_TOL
    assert emg.ONSET_THRESHOLD == _core.ONSET_THRESHOLD == 0.2
    assert _core.DEFAULT_TEMPERATURE == 1e4


def test_onset_is_the_controllers_test():
    rng = np.random.default_rng(3)
    for _ in range(50):
        qd = rng.normal(0.0, 0.3, 40)
        above = np.flatnonzero(qd > 0.2)
        expected = int(above[0]) if above.size else None
        assert _core.motion_onset(qd) == expected == _core.motion_onset(qd, 0.2)
        if expected is not None:
            assert emg.motion_onset(qd) == expected
    # NaN never crosses, and equality is not a crossing.
    assert _core.motion_onset([0.2, np.nan, 0.3]) == 2
    with pytest.raises(ValueError, match="NaN at sample 1"):
        emg.motion_onset([0.2, np.nan, 0.3])


def test_bank_file_reads_once_and_names_each_cause(lq_bank, tmp_path):
    data = lq_bank.to_bytes("{}")
    f = _core.BankFile(data)
    assert (f.nx, f.nu, f.n_policies, f.metadata) == (2, 1, 2, "{}")
    np.testing.assert_array_equal(f.policy_arrays(1)["u"], lq_bank.policy_arrays(1)["u"])
    loaded = f.bank(LIN, list(lq_bank.policies))
    assert loaded == lq_bank and loaded.model == LIN
    with pytest.raises(ga.PolicyFileError, match=r"3 trailing bytes after its checksum"):
        _core.BankFile(data + b"abc")
    with pytest.raises(ga.PolicyFileError, match="checksum"):
        _core.BankFile(data[:-5] + bytes([data[-5] ^ 1]) + data[-4:])
    with pytest.raises(ga.PolicyFileError, match=r"\(nx, nu\) = \(2, 1\), expected \(1, 1\)"):
        f.bank(ga.LinearModel([[1.0]], [[1.0]]), [None, None])
    with pytest.raises(ValueError, match="items must have 2 entries"):
        f.bank(LIN, [None])
    # The file loader reports trailing bytes as such, too.
    path = tmp_path / "bank.gab"
    ga.save_policies(path, lq_bank)
    path.write_bytes(path.read_bytes() + b"\0")
    with pytest.raises(ga.PolicyFileError, match="1 trailing bytes"):
        ga.load_policies(path)


def test_a_loaded_bank_keeps_its_actuator_limits():
    s = ga.Subject()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ga.OutOfRangeWarning)  # short throws miss; the bank is what counts
        bank = ga.BlendedPolicy([ga.plan_throw(s, ga.ThrowTask(distance=d, horizon=60)) for d in (1.0, 3.0)])
    data = bank.to_bytes("{}")
    softer = ga.ArmPam(s, pam=ga.PamParams(p_max=0.6))
    with pytest.raises(ga.PolicyFileError, match="actuator limits differ"):
        _core.BankFile(data).bank(softer, list(bank.policies))
    with pytest.raises(ga.PolicyFileError, match="actuator limits differ"):
        ga.BlendedPolicy.from_bytes(softer, data, list(bank.policies))


def test_weight_map_warns_outside_its_calibrated_range():
    wmap = ga.WeightMap.monotone([1.0, 2.0, 3.0], [0.0, 0.6, 1.0], 2)
    with warnings.catch_warnings():
        warnings.simplefilter("error", ga.OutOfRangeWarning)
        for g in (1.0, 1.7, 3.0):
            wmap(g)
        ga.WeightMap.sigmoid(2.0, -4.0)(50.0)
    with pytest.warns(ga.OutOfRangeWarning, match=r"^goal 0.25 m is outside the weight map's calibrated range \[1.00, 3.00\] m; it gets the weights of 1.00 m$"):
        w = wmap(0.25)
    np.testing.assert_array_equal(w, wmap.__call__(1.0))
    with pytest.warns(ga.OutOfRangeWarning, match=r"goal 4.5 m .* weights of 3.00 m"):
        np.testing.assert_array_equal(wmap(4.5), [0.0, 1.0])


def test_arm_pam_rollout_with_torque_is_the_steps():
    plant = ga.ArmPam(ga.Subject())
    x0 = np.array([-0.5, 0.35, 0.0, 0.0, 0.1, 0.1, 0.1, 0.1])
    us = np.full((25, 2), 0.3)
    taus = np.column_stack([np.linspace(0, 1, 25), np.linspace(0, -0.5, 25)])
    xs = plant.rollout(x0, us, 1e-3, tau_ext=taus)
    x = np.asarray(x0, float)
    for k in range(25):
        x = plant.step(x, us[k], 1e-3, tau_ext=taus[k])
        np.testing.assert_array_equal(xs[k + 1], x)
    with pytest.raises(ValueError, match="tau_ext"):
        plant.rollout(x0, us, 1e-3, tau_ext=taus[:3])


def test_hand_kinematics_are_the_arm_models_to_the_bit():
    import math

    from goalassist.throw import hand_jacobian, hand_position

    s = ga.Subject(height=1.81, body_mass=80.0)
    l1, l2 = s.upper_arm_length, s.link2_length
    arm = s.arm()
    for q in np.random.default_rng(7).uniform(-3.0, 3.0, (500, 2)):
        q12 = q[0] + q[1]
        pos = np.array([l1 * math.sin(q[0]) + l2 * math.sin(q12), -l1 * math.cos(q[0]) - l2 * math.cos(q12)])
        jac = np.array([[l1 * math.cos(q[0]) + l2 * math.cos(q12), l2 * math.cos(q12)], [l1 * math.sin(q[0]) + l2 * math.sin(q12), l2 * math.sin(q12)]])
        np.testing.assert_array_equal(hand_position(s, q), pos)
        np.testing.assert_array_equal(arm.hand_position(q), pos)
        np.testing.assert_array_equal(hand_jacobian(s, q), jac)


# --- one home for what the package had several of ------------------------------------------

PACKAGE = Path(ga.__file__).parent
SOURCES = {p.relative_to(PACKAGE).as_posix(): p.read_text() for p in sorted(PACKAGE.rglob("*.py"))}


def _files_with(pattern: str) -> list[str]:
    """The package's modules whose source matches `pattern` (a regular expression, multiline)."""
    rx = re.compile(pattern, re.M)
    return [name for name, text in SOURCES.items() if rx.search(text)]


def test_latency_and_window_defaults_are_the_cores():
    from goalassist import assist, features, trial_plots
    from goalassist.study import StudyConfig

    assert (_core.DEFAULT_LATENCY_MS, _core.DEFAULT_WINDOW_MS) == (80.0, 30.0)
    for f in (features.feature_window, features.trial_features, features.onset_features, trial_plots.plot_trial, assist.assist_controller):
        p = inspect.signature(f).parameters
        assert (p["latency_ms"].default, p["window_ms"].default) == (_core.DEFAULT_LATENCY_MS, _core.DEFAULT_WINDOW_MS), f.__name__
    assert inspect.signature(features.select_latency).parameters["windows_ms"].default == (_core.DEFAULT_WINDOW_MS,)
    assert StudyConfig().window_ms == _core.DEFAULT_WINDOW_MS
    # No module writes a latency or window default as a number of its own (signatures, options).
    assert _files_with(r"\b(latency_ms|window_ms)\b\s*(:\s*float)?\s*=\s*\(?\d") == []
    assert _files_with(r"--(latency|window)-ms\"[^\n]*default=\d") == []


def test_the_pressure_limit_is_the_cores():
    from goalassist.realtime.safety import safe_command
    from goalassist.wearer import PRESSURE_MAX as wearer_limit

    assert ga.PRESSURE_MAX == _core.PRESSURE_MAX == wearer_limit == 0.8
    assert safe_command([5.0, -1.0]).tolist() == [_core.PRESSURE_MAX, 0.0]
    assert _files_with(r"^\s*\w*(P_MAX|PRESSURE_MAX)\w*\s*=\s*\d") == []
    assert _files_with(r"clip\([^\n]*\b0\.8\)") == []


def test_the_assist_modes_are_the_controllers():
    from goalassist import assist
    from goalassist.study import config

    assert assist.ASSIST_MODES is config.ASSIST_MODES is _core.ASSIST_MODES
    assert _core.ASSIST_MODES[0] == _core.DEFAULT_MODE == inspect.signature(assist.assist_controller).parameters["mode"].default
    assert _files_with(r"^ASSIST_MODES\s*=") == []


def test_wearer_parameters_have_one_range_check():
    from goalassist.study import StudyConfig
    from goalassist.wearer.parameters import check

    with pytest.raises(ValueError) as direct:
        check("emd_ms", 100)
    with pytest.raises(ValueError) as study:
        StudyConfig(wearer={"emd_ms": 100})
    assert str(direct.value) == str(study.value) == "emd_ms = 100 is outside its range [0, 70] ms"
    assert _files_with(r"is outside its (valid )?range") == ["_validation.py"]  # every table range check is table_value's


def test_trial_files_are_told_apart_in_one_place(tmp_path):
    from goalassist.recordings import file_kind
    from goalassist.wearer import SimulatedSubject

    assert _files_with(r"x89HDF") == ["recordings.py"]
    assert _files_with(r"splitext") == []  # by content, never by the file's name
    trials = SimulatedSubject(seed=4).throw_trials(distances=(1.0,), n=1)
    ga.save_trials(tmp_path / "trials.npz", trials)
    named_wrong = (tmp_path / "trials.npz").rename(tmp_path / "trials.h5")
    assert file_kind(named_wrong) == "npz"
    assert ga.load_any_trials([named_wrong])[0].equals(ga.load_trials(named_wrong)[0])
    (tmp_path / "junk").write_bytes(b"no such format")
    with pytest.raises(ga.TrialFileError, match="load_any_trials"):
        ga.load_any_trials(tmp_path / "junk")


def test_files_are_written_atomically_in_one_place(tmp_path):
    from goalassist._validation import atomic_path

    assert _files_with(r"os\.replace\(") == ["_validation.py"]
    target = tmp_path / "out.txt"
    target.write_text("old")
    with pytest.raises(RuntimeError):
        with atomic_path(target) as tmp:
            open(tmp, "w").write("half")
            raise RuntimeError("the writer died")
    assert target.read_text() == "old" and sorted(p.name for p in tmp_path.iterdir()) == ["out.txt"]
    with atomic_path(target, ".npz") as tmp:
        assert tmp.endswith(".npz") and tmp != str(target)
        open(tmp, "w").write("new")
    assert target.read_text() == "new" and sorted(p.name for p in tmp_path.iterdir()) == ["out.txt"]

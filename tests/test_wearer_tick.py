"""The wearer's tick in the Rust core (`_core.WearerThrow`) is the numpy tick it replaced
(`tests/reference/wearer_tick.py`): from the same wearer state, with the same plan and the
same random draws, a throw has the same release tick and tactile marker, and its joint
traces, EMG, torques, pressures and miss agree to `RTOL` of their scale; what the wearer
learns from it agrees too.

`RTOL = 1e-9`: the two differ only in floating-point rounding (summation order, FMA, an LU
against a Cholesky solve, scipy's and the core's normal CDF), which the closed loop carries
to at most ~1e-11 of a trace's scale over a throw (measured); any modelling difference is
far larger (a one-tick delay moves q by qd dt ~ 1e-2 rad, leaving out the model-error
variance moves the estimate by ~1e-5). Sequences are compared throw by throw from the same
state: a difference of 1e-13 in a belief can send the next plan (converged to its 1e-4
tolerance) to other excitations, so beliefs that differ by rounding do not give equal plans.
"""

import contextlib

import numpy as np
import pytest

from goalassist.wearer import SimulatedSubject
from goalassist.wearer.throw_run import ThrowRun
from reference.wearer_tick import PythonThrow

RTOL = 1e-9
TRACES = ("q", "qd", "emg", "envelope", "tau_human", "pressure", "pressure_ref")


class ConstantAssist:
    def __init__(self, u):
        self.u = np.asarray(u, dtype=float)

    def tick(self, t, emg, q, qd, pressure):
        return self.u


@contextlib.contextmanager
def numpy_tick(monkeypatch):
    with monkeypatch.context() as m:
        m.setattr(ThrowRun, "_start", staticmethod(lambda setup: PythonThrow(**setup)))
        yield


def both(monkeypatch, w: SimulatedSubject, throw):
    """`throw(w)` on the numpy tick, then again from the same state on the core's (which the
    wearer keeps). The plan depends on the state only, so it is made once and reused."""
    snapshot, made = w.state(), []
    plan = w.plan
    w.plan = lambda *a, **k: made.append(plan(*a, **k)) or made[-1]
    with numpy_tick(monkeypatch):
        reference = throw(w)
    learned = (w.log[-1] if len(w.log) > snapshot["log"] else None, w.belief)
    w.restore(snapshot)
    w.plan = lambda *a, **k: made.pop(0)
    core = throw(w)
    del w.plan
    assert not made, "the core's throw planned as often as the numpy one"
    return reference, core, learned, (w.log[-1] if len(w.log) > snapshot["log"] else None, w.belief)


def assert_same_throw(reference, core):
    assert core.n_samples == reference.n_samples
    assert core.release_time == reference.release_time and core.marker_time == reference.marker_time
    for name in TRACES:
        a, b = getattr(core, name), getattr(reference, name)
        scale = max(np.abs(b).max(), 1e-300)
        assert np.abs(a - b).max() <= RTOL * scale, f"{name}: {np.abs(a - b).max():.3e} of {scale:.3e}"
    assert core.miss == pytest.approx(reference.miss, abs=RTOL) and core.scored == reference.scored


def assert_same_learning(reference, core):
    (log_r, belief_r), (log_c, belief_c) = reference, core
    assert (log_r is None) == (log_c is None)
    if log_r is not None:
        assert {k: v for k, v in log_c.items() if isinstance(v, (str, bool, int))} == {k: v for k, v in log_r.items() if isinstance(v, (str, bool, int))}
        if "identified" in log_r:
            np.testing.assert_allclose(log_c["identified"], log_r["identified"], rtol=RTOL, atol=RTOL)
    assert belief_c == pytest.approx(belief_r, rel=RTOL, abs=RTOL)


def test_a_learning_wearer_with_and_without_the_robot_throws_the_same(monkeypatch):
    w = SimulatedSubject(seed=3)
    throws = [
        lambda w: w.throw(2.0, 0),
        lambda w: w.throw(1.0, 0, robot=False),
        lambda w: w.throw(3.0, 1, assist=ConstantAssist([0.3, 0.1])),
    ]
    for throw in throws:
        reference, core, learned_r, learned_c = both(monkeypatch, w, throw)
        assert_same_throw(reference, core)
        assert_same_learning(learned_r, learned_c)
    assert [e["release"] for e in w.log] == ["trigger"] * 3  # released by its senses, the robot learned


@pytest.mark.parametrize("robot", [True, False])
def test_release_by_the_clock_is_the_same_throw(monkeypatch, robot):
    w = SimulatedSubject(seed=4, release="clock")
    reference, core, *_ = both(monkeypatch, w, lambda w: w.throw(2.0, 0, robot=robot, learn=False))
    assert_same_throw(reference, core)
    assert core.release_time == pytest.approx((core.n_samples - 1) * w.dt)


def _stepped(w, *, slack=False, hold_back=False):
    """A throw stepped by hand with a pulsing PAM command; `hold_back` stops the arm (it never
    reaches the release point: the latest-release guard ends it)."""
    run = w.start_throw(2.0, 0, slack=slack)
    while not run.done:
        if hold_back and run._i >= run.n_hold:
            x = run._x
            x[2:4] = 0.0
            run._x = x
        run.tick([0.4 * (run._i % 50 < 25), 0.2])
    return run.finish(learn=False), run.release_by


@pytest.mark.parametrize("kind", ["slack", "hold_back"])
def test_a_slack_wearer_and_a_held_arm_are_the_same_throw(monkeypatch, kind):
    w = SimulatedSubject(seed=6)
    (reference, by_r), (core, by_c), *_ = both(monkeypatch, w, lambda w: _stepped(w, **{kind: True}))
    assert by_c == by_r and (by_c == "latest") == (kind == "hold_back")
    assert_same_throw(reference, core)


@pytest.fixture(scope="module")
def setup():
    """The core's set-up of one throw (wearer 0, 1 m, with the robot)."""
    made, start = [], ThrowRun._start
    with pytest.MonkeyPatch.context() as m:  # restores the staticmethod itself
        m.setattr(ThrowRun, "_start", staticmethod(lambda s: made.append(s) or start(s)))
        SimulatedSubject(seed=0).start_throw(1.0, 0)
    return made[0]


@pytest.mark.parametrize(
    "name, bad",
    [
        ("plant", "an arm"),
        ("rest_model", None),
        ("x0", np.zeros(10)),
        ("xi", np.zeros((5, 6))),
        ("gains", np.zeros((3, 6, 9))),
        ("carrier", np.full((3, 8), np.nan)),
        ("emd", -1),
        ("latest", 10**12),
        ("noise_scale", -0.1),
        ("emg_shape", 0.5),
        ("release_point", None),
    ],
)
def test_a_bad_set_up_is_refused_naming_the_argument(setup, name, bad):
    from goalassist import _core

    with pytest.raises(ValueError, match=name):
        _core.WearerThrow(**{**setup, name: bad})


def test_a_bad_command_is_refused_and_an_unsafe_one_made_safe(setup):
    from goalassist import _core

    run = _core.WearerThrow(**setup)
    with pytest.raises(ValueError, match="command"):
        run.tick([0.1, 0.2, 0.3])
    run.tick([np.nan, 7.0])
    assert run.records()[4][0].tolist() == [0.0, 0.8]  # pressure_ref: vented and clamped
    with pytest.raises(ValueError, match="state"):
        run.state = np.zeros(3)

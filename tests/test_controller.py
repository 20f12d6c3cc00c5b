"""AssistController: phases, goal estimate, fault handling and the safety contract."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import goalassist as ga


@pytest.fixture(scope="module")
def bank():
    s = ga.Subject()
    return ga.BlendedPolicy([ga.plan_throw(s, ga.ThrowTask(distance=d)) for d in (1.0, 3.0)])


@pytest.fixture(scope="module")
def wmap(bank):
    return ga.calibrate_weights(bank, ga.Subject())


def make(bank, wmap, coef=None, intercept=2.0):
    coef = np.zeros(12) if coef is None else coef
    return ga.AssistController(bank, goal_model=(coef, intercept), weights=wmap, latency_ms=80, window_ms=30)


REST = dict(emg=np.full(8, 0.05), q=np.array([-0.5, 0.35]), qd=np.zeros(2), pressure=np.zeros(2))


def test_waits_estimates_at_onset_blends_then_vents(bank, wmap):
    coef = np.r_[np.full(8, 2.0), np.zeros(4)]
    c = make(bank, wmap, coef=coef, intercept=1.0)
    assert (c.latency_ticks, c.window_ticks) == (80, 30)
    for i in range(300):
        emg = np.full(8, 0.05 if i < 150 else 0.15)
        u = c.tick(i * 1e-3, emg, REST["q"], REST["qd"], REST["pressure"])
        assert c.phase == "waiting-for-onset" and np.all(u == 0)
    assert c.goal_estimate is None
    # Onset at t = 0.3 s: the window is samples 191..220 (ending 80 ms before the onset), all
    # at the raised EMG level 0.15 -> goal = 8 * 2 * 0.15 + 1 = 3.4 m.
    u = c.tick(0.300, np.full(8, 0.15), REST["q"], [0.3, 0.0], REST["pressure"])
    assert c.phase == "assisting" and c.step == 0
    assert c.goal_estimate == pytest.approx(3.4, abs=1e-12)
    np.testing.assert_allclose(c.weights, wmap(3.4))
    np.testing.assert_allclose(u, bank.control(np.r_[REST["q"], 0.3, 0.0, 0, 0, 0, 0], 0, wmap(3.4)), atol=1e-15)
    for k in range(1, 400):
        c.tick(0.300 + k * 1e-3, np.full(8, 0.15), REST["q"], [0.3, 0.0], REST["pressure"])
        assert c.step == k
    u = c.tick(0.700, np.full(8, 0.15), REST["q"], [0.3, 0.0], REST["pressure"])
    assert c.phase == "past-horizon" and np.all(u == 0)


def test_window_straddling_the_start_of_recording_uses_what_exists(bank, wmap):
    c = make(bank, wmap, coef=np.r_[np.ones(8), np.zeros(4)], intercept=0.0)
    for i in range(10):
        c.tick(i * 1e-3, np.full(8, 0.1), REST["q"], REST["qd"], REST["pressure"])
    c.tick(0.010, np.full(8, 0.1), REST["q"], [1.0, 0.0], REST["pressure"])
    assert c.goal_estimate == pytest.approx(0.8)


def test_late_emg_filled_in_gives_the_same_estimate(bank, wmap):
    """`revise_emg` writes a tick's EMG in after the tick (the live loop's late EMG): ticking
    with a placeholder and filling in 3 ticks later gives the estimate of the true EMG."""
    coef = np.r_[np.linspace(1.0, 2.0, 8), np.zeros(4)]
    on_time, late = make(bank, wmap, coef=coef, intercept=0.5), make(bank, wmap, coef=coef, intercept=0.5)
    emg = lambda i: 0.02 + 1e-3 * i * np.linspace(1.0, 1.5, 8)  # noqa: E731
    for i in range(200):
        qd = [0.3, 0.0] if i == 199 else REST["qd"]
        on_time.tick(i * 1e-3, emg(i), REST["q"], qd, REST["pressure"])
        late.tick(i * 1e-3, np.full(8, 9.0), REST["q"], qd, REST["pressure"])
        if i >= 3 and i < 199:
            assert late.revise_emg(3, emg(i - 3)) is True
    assert late.phase == on_time.phase == "assisting"
    assert late.goal_estimate == on_time.goal_estimate
    # The onset averaged ticks 90..119: too late to change them; older than the history: gone.
    with pytest.raises(ValueError, match="ticks_ago = 100: the onset's goal estimate has already averaged"):
        late.revise_emg(100, emg(99))
    assert late.revise_emg(150, emg(49)) is False
    with pytest.raises(ValueError, match="emg must have shape"):
        late.revise_emg(0, np.zeros(7))
    with pytest.raises(ValueError, match="ticks_ago must be >= 0"):
        late.revise_emg(-1, emg(0))


def test_non_finite_input_latches_a_fault_until_reset(bank, wmap):
    c = make(bank, wmap)
    u = c.tick(0.0, REST["emg"], [np.nan, 0.35], REST["qd"], REST["pressure"])
    assert c.fault and c.phase == "fault: non-finite input" and np.all(u == 0)
    u = c.tick(0.001, **REST)
    assert c.fault and np.all(u == 0)
    c.reset()
    c.tick(0.0, **REST)
    assert not c.fault
    c.tick(-0.5, **REST)
    assert c.phase == "fault: time went backwards"


def test_bad_construction_names_the_argument(bank, wmap):
    with pytest.raises(ValueError, match="goal_model"):
        ga.AssistController(bank, goal_model=(np.zeros(11), 0.0), weights=wmap)
    with pytest.raises(ValueError, match="goal_model"):
        ga.AssistController(bank, goal_model=(np.full(12, np.nan), 0.0), weights=wmap)
    with pytest.raises(ValueError, match="latency_ms"):
        ga.AssistController(bank, goal_model=(np.zeros(12), 0.0), weights=wmap, latency_ms=-1)
    with pytest.raises(ValueError, match="window_ms"):
        ga.AssistController(bank, goal_model=(np.zeros(12), 0.0), weights=wmap, window_ms=0)
    with pytest.raises(ValueError, match="weights"):
        ga.AssistController(bank, goal_model=(np.zeros(12), 0.0), weights=ga.WeightMap.monotone([1, 2, 3], [0, 1, 2], 3))
    lin = ga.LinearModel([[1.0]], [[1e-3]])
    sol = ga.solve(lin, [0.0], ga.Cost(R=1.0, Qf=1.0), 10, 1e-3)
    with pytest.raises(ValueError, match="ArmPam"):
        ga.AssistController(ga.BlendedPolicy([sol, sol], model=lin), goal_model=(np.zeros(12), 0.0), weights=wmap)
    c = make(bank, wmap)
    with pytest.raises(ValueError, match="emg"):
        c.tick(0.0, np.zeros(7), REST["q"], REST["qd"], REST["pressure"])


@pytest.mark.parametrize(
    "field, value, reason",
    [
        ("qd", [-1e200, 0.0], "qd1 above the joint speed limit"),
        ("qd", [0.3, 31.0], "qd2 above the joint speed limit"),
        ("q", [3.2, 0.35], "q1 outside the joint range"),
        ("q", [-0.5, -0.5], "q2 outside the joint range"),
        ("pressure", [0.0, 0.95], "pressure 2 outside 0-0.8 MPa"),
        ("pressure", [-0.2, 0.0], "pressure 1 outside 0-0.8 MPa"),
    ],
)
def test_states_outside_the_physical_envelope_fault_and_vent(bank, wmap, field, value, reason):
    c = make(bank, wmap)
    onset = dict(REST, qd=np.array([0.3, 0.0]))
    c.tick(0.0, **onset)
    assert c.phase == "assisting"
    u = c.tick(0.001, **dict(onset, **{field: np.array(value)}))
    assert c.fault and c.fault_reason == reason and c.phase == "fault: outside the physical envelope"
    assert np.all(u == 0)
    u = c.tick(0.002, **onset)  # latched
    assert c.fault and np.all(u == 0)
    c.reset()
    assert not c.fault and c.fault_reason is None


def test_states_just_inside_the_envelope_are_obeyed(bank, wmap):
    c = make(bank, wmap)
    c.tick(0.0, emg=REST["emg"], q=np.array([2.6 + 0.49, 0.1 - 0.49]), qd=np.array([29.9, -29.9]), pressure=np.array([-0.09, 0.89]))
    assert not c.fault and c.phase == "assisting"


def test_a_backswing_does_not_start_the_assistance(bank, wmap):
    # Shoulder extension (negative qd1) of any speed is the backswing, not the throw.
    c = make(bank, wmap)
    for i, v in enumerate(np.linspace(-0.21, -5.0, 200)):
        u = c.tick(i * 1e-3, REST["emg"], REST["q"], [v, 0.0], REST["pressure"])
        assert c.phase == "waiting-for-onset" and np.all(u == 0), (i, v)
    c.tick(0.2, REST["emg"], REST["q"], [0.2, 0.0], REST["pressure"])
    assert c.phase == "waiting-for-onset"  # the threshold is strict: qd1 > 0.2 rad/s
    c.tick(0.201, REST["emg"], REST["q"], [0.2001, 0.0], REST["pressure"])
    assert c.phase == "assisting" and c.step == 0
    assert ga.motion_onset([-0.3, -5.0, 0.1, 0.25]) == 2 + 1


@pytest.mark.parametrize("kwargs, name", [({"latency_ms": 1e12}, "latency_ms"), ({"latency_ms": 1e30}, "latency_ms"), ({"window_ms": 1e12}, "window_ms"), ({"latency_ms": 2000.0001}, "latency_ms")])
def test_durations_have_documented_maxima(bank, wmap, kwargs, name):
    with pytest.raises(ValueError, match=name):
        ga.AssistController(bank, goal_model=(np.zeros(12), 0.0), weights=wmap, **kwargs)
    c = ga.AssistController(bank, goal_model=(np.zeros(12), 0.0), weights=wmap, latency_ms=ga._core.MAX_LATENCY_MS, window_ms=ga._core.MAX_WINDOW_MS)
    assert (c.latency_ticks, c.window_ticks) == (2000, 2000)


wild = st.one_of(st.floats(-5, 5), st.just(np.nan), st.just(np.inf), st.just(-np.inf), st.floats(-1e300, 1e300), st.just(0.25))


@settings(max_examples=100, deadline=None)
@given(st.lists(st.tuples(wild, st.lists(wild, min_size=14, max_size=14)), min_size=1, max_size=120))
def test_every_command_is_finite_and_inside_the_limits(ticks):
    c = _CTRL["c"]
    c.reset()
    for t, m in ticks:
        m = np.array(m)
        u = c.tick(t, m[:8], m[8:10], m[10:12], m[12:14])
        assert u.shape == (2,) and np.all(np.isfinite(u)) and np.all((u >= 0.0) & (u <= 0.8)), u
        if not (np.isfinite(t) and np.all(np.isfinite(m))):
            assert c.fault and np.all(u == 0)
        if c.fault:
            assert np.all(u == 0) and c.fault_reason


_CTRL: dict = {}


@pytest.fixture(autouse=True, scope="module")
def _controller_for_hypothesis(bank, wmap):
    _CTRL["c"] = make(bank, wmap, coef=np.linspace(-1, 1, 12), intercept=2.0)


def _refining(bank, wmap, coef, intercept, every_ms=10.0, rate=5.0):
    return ga.AssistController(bank, goal_model=(np.linspace(-1, 1, 12), 2.0), weights=wmap, latency_ms=80, window_ms=30,
                               refinement=(coef, intercept, every_ms, rate))


def test_a_bad_refinement_is_refused_by_name(bank, wmap):
    good = (np.zeros((3, 24)), np.full(3, 2.0))
    for bad, name in (((np.zeros((3, 12)), good[1]), "refinement coef"), ((good[0], np.zeros(4)), "refinement intercept"),
                      ((np.full((3, 24), np.nan), good[1]), "refinement")):
        with pytest.raises(ValueError, match=name):
            _refining(bank, wmap, *bad)
    with pytest.raises(ValueError, match="refine_every_ms"):
        _refining(bank, wmap, *good, every_ms=0.0)
    with pytest.raises(ValueError, match="max_weight_rate"):
        _refining(bank, wmap, *good, rate=np.inf)
    with pytest.raises(ValueError, match="refinement"):
        ga.AssistController(bank, goal_model=(np.zeros(12), 2.0), weights=wmap, mode="emg-proportional", refinement=(*good, 10.0, 5.0))


@settings(max_examples=60, deadline=None)
@given(scale=st.sampled_from([0.0, 1.0, 1e6, 1e300]), ticks=st.lists(st.tuples(wild, st.lists(wild, min_size=14, max_size=14)), min_size=1, max_size=60))
def test_a_refining_controller_keeps_every_command_inside_the_limits(scale, ticks):
    c = _CTRL["refining"]
    c.reset()
    # Lead it into the assistance, then anything: the refined estimates may be huge.
    for j in range(120):
        c.tick(j * 1e-3, REST["emg"], REST["q"], np.array([0.5 if j >= 115 else 0.0, 0.0]), REST["pressure"])
    for t, m in ticks:
        with np.errstate(all="ignore"):  # inf * 0 is NaN: one more bad input
            m = np.array(m) * scale
        u = c.tick(0.12 + abs(t) if np.isfinite(t) else t, m[:8], m[8:10], m[10:12], m[12:14])
        assert u.shape == (2,) and np.all(np.isfinite(u)) and np.all((u >= 0.0) & (u <= 0.8)), u


@pytest.fixture(autouse=True, scope="module")
def _refining_controller_for_hypothesis(bank, wmap):
    _CTRL["refining"] = _refining(bank, wmap, np.linspace(-50, 50, 20 * 24).reshape(20, 24), np.linspace(-10, 10, 20), every_ms=1.0)

"""Linear Bellman combination through Python: the exactness check on a composite LQ problem, throw blends,
calibrated weight maps and larger banks."""

import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import goalassist as ga
from goalassist.blend import landing_curve, position_weights

DT = 1e-3
#: The target family of the first study (the fixed 50 deg entry and the centre-crossing rule),
#: on which these tests' numbers were measured. docs/blending.md's temperature table is now
#: measured on the default throw (per-distance entry, geometric scoring) by
#: scripts/blend_regimes.py; there the 5-policy bank's worst velocity error is 0.37 of the
#: 2-policy bank's (1.25 against 3.38 rad/s at lambda 1e4), not < 0.25 as on this family.
FAMILY = ga.ThrowTask(entry_angle=np.radians(50.0), scoring="centre")


def throw_task(**kwargs):
    return dataclasses.replace(FAMILY, **kwargs)

# Paper: blended 2 m policy (w = 0.5, 0.5) release errors, angles and velocities.
PAPER_BLEND = {"angle": (0.0038, 0.015), "velocity": (0.0067, 0.09)}


def lq_policy(target):
    lin = ga.LinearModel([[1.0]], [[DT]])
    return lin, ga.solve(lin, [0.0], ga.Cost(R=1.0, Qf=10.0, x_target=[target]), 1000, DT)


def closed_form(w, x, k, lam, n=1000, targets=(-1.0, 1.0)):
    """Composite optimum of the 1-D LQ problem: ``1/P_k = 1/qf + (N - k) dt / r`` exactly for
    ``x' = x + dt u`` with cost ``1/2 r u^2 dt`` (r = 1, qf = 10), so
    ``v_i = P_k (x - t_i)^2 / 2``, ``u_i = -P_k (x - t_i) / r`` and
    ``u = sum_i alpha_i u_i`` with ``alpha_i ∝ w_i exp(-v_i / lambda)``."""
    p = 1.0 / (1.0 / 10.0 + (n - k) * DT)
    t = np.asarray(targets)
    logits = np.log(w) - 0.5 * p * (x - t) ** 2 / lam
    a = np.exp(logits - logits.max())
    a /= a.sum()
    return float(a @ (-p * (x - t))), a


def test_lbc_exactness_with_the_projects_own_solve():
    lin, left = lq_policy(-1.0)
    _, right = lq_policy(1.0)
    blend = ga.BlendedPolicy([left, right], temperature=0.5, model=lin)
    printed = [((0.8, 0.2), -0.5, -0.383641), ((0.8, 0.2), 0.0, -0.545455), ((0.8, 0.2), 0.3, -0.406025), ((0.5, 0.5), 0.0, 0.0), ((0.5, 0.5), 0.3, 0.179187)]
    for w, x, expected in printed:  # the closed form against its 6-digit values
        assert abs(closed_form(w, x, 0, 0.5)[0] - expected) < 5e-7
    for k in (0, 1, 500, 999):
        for w, x in [((0.8, 0.2), -0.5), ((0.8, 0.2), 0.0), ((0.8, 0.2), 0.3), ((0.5, 0.5), 0.3), ((0.3, 0.7), 1.5)]:
            expected, alphas = closed_form(w, x, k, 0.5)
            u = blend.control([x], k, w)[0]
            assert abs(u - expected) < 1e-6, (k, w, x, u, expected)
            a = blend.alphas([x], k, w)
            np.testing.assert_allclose(a, alphas, rtol=0, atol=1e-6)
            assert abs(a.sum() - 1.0) < 1e-14


def test_alphas_sum_to_one_and_zero_weights_stay_zero_for_any_values():
    lin, left = lq_policy(-1.0)
    _, right = lq_policy(1.0)
    for lam in (1e-300, 1e-10, 0.5, 1e300):
        blend = ga.BlendedPolicy([left, right], temperature=lam, model=lin)
        for x in (0.0, 1e150, -1e150, 1e300):
            for w in ((0.0, 1.0), (1.0, 0.0), (1e-300, 1.0), (0.3, 0.7)):
                a = blend.alphas([x], 0, w)
                assert np.all(np.isfinite(a)) and abs(a.sum() - 1.0) < 1e-15, (lam, x, w, a)
                assert all(ai == 0.0 for ai, wi in zip(a, w) if wi == 0.0), (lam, x, w, a)
    blend = ga.BlendedPolicy([left, right], temperature=0.5, model=lin)
    for bad in ((0.0, 0.0), (-1.0, 2.0), (np.nan, 1.0), (np.inf, 1.0)):
        with pytest.raises(ValueError, match="weights"):
            blend.alphas([0.0], 0, bad)


def test_temperature_to_infinity_gives_alpha_to_w():
    lin, left = lq_policy(-1.0)
    _, right = lq_policy(1.0)
    w = np.array([0.8, 0.2])
    gaps = [np.abs(ga.BlendedPolicy([left, right], temperature=lam, model=lin).alphas([0.3], 0, w) - w).max() for lam in (0.1, 1.0, 10.0, 1e3, 1e6)]
    assert all(b < a for a, b in zip(gaps, gaps[1:])), gaps
    assert gaps[-1] < 1e-6
    # And lambda -> 0 picks the cheaper policy outright.
    assert ga.BlendedPolicy([left, right], temperature=1e-3, model=lin).alphas([0.3], 0, w)[1] > 1 - 1e-12


@pytest.fixture(scope="module")
def subject():
    return ga.Subject()


@pytest.fixture(scope="module")
def optimal(subject):
    return {d: ga.plan_throw(subject, throw_task(distance=d)) for d in (1.0, 1.5, 2.0, 2.5, 3.0)}


@pytest.fixture(scope="module")
def bank2(optimal):
    return ga.BlendedPolicy([optimal[1.0], optimal[3.0]])


@pytest.fixture(scope="module")
def bank5(optimal):
    return ga.BlendedPolicy([optimal[d] for d in (1.0, 1.5, 2.0, 2.5, 3.0)])


def release_error(blend, weights, subject, distance):
    task = throw_task(distance=distance)
    x = blend.rollout(task.start_state(), weights)[-1]
    return np.abs(x[:4] - task.release_target(subject)), ga.ball_flight(subject, x, task)


def test_half_half_blend_against_the_2m_optimum_next_to_the_papers(bank2, optimal, subject):
    err, flight = release_error(bank2, [0.5, 0.5], subject, 2.0)
    opt = optimal[2.0].release_error
    print(f"w = (0.5, 0.5): release error vs the 2 m target q {err[:2]} rad, qd {err[2:]} rad/s; lands at {flight.distance:.2f} m")
    print(f"2 m optimum: q {opt[:2]} rad, qd {opt[2:]} rad/s; paper blend: {PAPER_BLEND}")
    # A prototype's finding, confirmed: alpha ~ w lands short of 2 m (about 1.4 m),
    # far outside the paper's blended errors, because 1 m and 3 m are different movements.
    assert 1.2 < flight.distance < 1.6
    assert err[2:].max() > 10 * PAPER_BLEND["velocity"][1]


def test_landing_distance_versus_w2_for_a_few_temperatures(optimal, subject):
    task = throw_task(distance=2.0)
    w2 = np.linspace(0, 1, 11)
    curves = {}
    for lam in (10.0, 100.0, 1e4):
        b = ga.BlendedPolicy([optimal[1.0], optimal[3.0]], temperature=lam)
        curves[lam] = np.array([ga.ball_flight(subject, b.rollout(task.start_state(), [1 - w, w])[-1], task).distance for w in w2])
        print(f"lambda {lam:g}: landing distance {np.round(curves[lam], 2)} m for w2 = 0 .. 1")
    # Low temperature: a knife edge (most of the 1 -> 3 m change within one 0.1 step of w2);
    # the default: continuous and monotone, no step larger than 0.6 m.
    assert np.max(np.diff(curves[10.0])) > 1.0
    assert np.all(np.diff(curves[1e4]) > 0) and np.max(np.diff(curves[1e4])) < 0.6


@pytest.mark.parametrize("kind", ["monotone", "sigmoid"])
def test_calibrated_blends_score_between_the_calibration_knots(bank2, subject, kind):
    wmap = ga.calibrate_weights(bank2, subject, kind=kind, task=FAMILY)
    knots = np.linspace(1.0, 3.0, 21)
    goals = [1.37, 1.83, 2.13, 2.51, 2.77]
    assert not np.isin(goals, knots).any()
    misses = []
    for g in goals:
        task = throw_task(distance=g)
        f = ga.ball_flight(subject, bank2.rollout(task.start_state(), wmap(g))[-1], task)
        misses.append(f.miss)
        if kind == "monotone":
            assert f.scored, (g, f.miss)
    print(f"{kind}: misses {np.round(misses, 3)} m" + (f", a = {wmap.a:.3f}, b = {wmap.b:.3f}" if kind == "sigmoid" else ""))
    if kind == "sigmoid":
        assert wmap.a > 0
        # Documented, not required: the two-parameter sigmoid cannot follow the landing curve.
        assert max(np.abs(misses)) > FAMILY.tolerance


def test_larger_banks_bring_blends_close_to_the_true_optimum(bank2, bank5, optimal, subject):
    goals = [1.25, 1.75, 2.25, 2.75]
    report = {}
    for name, bank in (("2 policies", bank2), ("5 policies", bank5)):
        wmap = ga.calibrate_weights(bank, subject, task=FAMILY)
        errs = []
        for g in goals:
            err, f = release_error(bank, wmap(g), subject, g)
            assert f.scored, (name, g, f.miss)
            errs.append(err)
        report[name] = np.max(errs, axis=0)
        print(f"{name}: worst release error over {goals} m: q {report[name][:2]} rad, qd {report[name][2:]} rad/s")
    assert np.all(report["5 policies"] < 0.25 * report["2 policies"])


def test_position_weights_and_landing_curve(bank5, subject):
    np.testing.assert_allclose(position_weights(2.25, 5), [0, 0, 0.75, 0.25, 0])
    curve = landing_curve(bank5, subject, per_segment=4)
    assert curve.positions.shape == (17,)
    np.testing.assert_allclose(curve.distances[::4], [1.0, 1.5, 2.0, 2.5, 3.0], atol=0.01)


def test_bank_checks(optimal, subject):
    lin, sol = lq_policy(1.0)
    with pytest.raises(ValueError, match="model"):
        ga.BlendedPolicy([sol, sol])
    with pytest.raises(ValueError, match="policies"):
        ga.BlendedPolicy([optimal[1.0]])
    short = ga.plan_throw(subject, throw_task(distance=2.0, horizon=300))
    with pytest.raises(ValueError, match="horizon"):
        ga.BlendedPolicy([optimal[1.0], short])
    other = ga.plan_throw(ga.Subject(body_mass=90.0), throw_task(distance=2.0))
    with pytest.raises(ValueError, match="different model"):
        ga.BlendedPolicy([optimal[1.0], other])
    b = ga.BlendedPolicy([optimal[1.0], optimal[3.0]])
    x = ga.ThrowTask().start_state()
    for bad, name in (([0.5], "weights"), ([-1.0, 2.0], "weights"), ([0.0, 0.0], "weights"), ([np.nan, 1.0], "weights")):
        with pytest.raises(ValueError, match=name):
            b.control(x, 0, bad)
    with pytest.raises(ValueError, match="k"):
        b.control(x, -1, [0.5, 0.5])
    with pytest.raises(ValueError, match="x"):
        b.control(np.zeros(4), 0, [0.5, 0.5])
    with pytest.raises(ValueError, match="temperature"):
        ga.BlendedPolicy([optimal[1.0], optimal[3.0]], temperature=0.0)
    with pytest.raises(ValueError, match="kind"):
        ga.calibrate_weights(b, subject, kind="linear")
    with pytest.raises(ValueError, match="goal_range"):
        ga.calibrate_weights(b, subject, goal_range=(0.5, 4.0))


def test_past_the_horizon_the_blend_vents(bank2):
    x = ga.ThrowTask().start_state()
    np.testing.assert_array_equal(bank2.control(x, 400, [0.5, 0.5]), [0.0, 0.0])
    np.testing.assert_array_equal(bank2.control(x, 10_000, [0.5, 0.5]), [0.0, 0.0])


@settings(max_examples=200, deadline=None)
@given(
    x=st.lists(st.floats(-1e6, 1e6), min_size=8, max_size=8),
    k=st.integers(0, 600),
    w2=st.floats(0.0, 1.0),
)
def test_blended_commands_are_always_inside_the_limits(x, k, w2):
    b = _BANK.get("b")
    if b is None:
        s = ga.Subject()
        b = _BANK.setdefault("b", ga.BlendedPolicy([ga.plan_throw(s, throw_task(distance=d)) for d in (1.0, 3.0)]))
    u = b.control(x, k, [1 - w2, w2] if w2 < 1 else [0.0, 1.0])
    assert np.all(np.isfinite(u)) and np.all((u >= 0) & (u <= 0.8))


_BANK: dict = {}

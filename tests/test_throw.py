"""Throw geometry: release targets, the entry angle per distance, ball flight and the hoop judge."""

import math

import numpy as np
import pytest
from scipy.optimize import brentq, minimize_scalar

import goalassist as ga
from goalassist.throw import hand_jacobian, hand_position, launch, max_margin_entry_angle, min_speed_entry_angle, velocity_margin

FIFTY = math.radians(50.0)


@pytest.mark.parametrize("distance, expected", [(1.0, (2.2, 9.5)), (2.0, (5.9, 6.3)), (3.0, (8.4, 4.5))])
def test_release_targets_match_the_prototype(distance, expected):
    # The design prototype's targets at its fixed 50 deg entry, for its shoulder 1.0 m above the floor.
    target = ga.ThrowTask(distance=distance, entry_angle=FIFTY).release_target(ga.Subject(shoulder_height=1.0))
    np.testing.assert_allclose(target[:2], np.radians([20.0, 65.0]))
    np.testing.assert_allclose(target[2:], expected, atol=0.05)
    assert np.all(target[2:] >= 0)


def _trajectory(subject, state, t):
    p = hand_position(subject, state[:2]) + (0.0, subject.shoulder_height)
    vel = hand_jacobian(subject, state[:2]) @ state[2:4]
    return np.column_stack([p[0] + vel[0] * t, p[1] + vel[1] * t - 0.5 * subject.gravity * t**2])


def _state_with_velocity(subject, task, vel):
    q = np.asarray(task.release_posture)
    return np.concatenate([q, np.linalg.solve(hand_jacobian(subject, q), vel)])


@pytest.mark.parametrize("distance", [1.0, 2.0, 3.0])
def test_the_target_scores_through_the_centre_at_its_entry_angle(default_subject, distance):
    task = ga.ThrowTask(distance=distance)
    beta = task.entry_angle_for(default_subject)
    flight = ga.ball_flight(default_subject, task.release_target(default_subject), task)
    assert flight.scored and flight.reached_hoop_height
    assert abs(flight.miss) < 1e-9 and np.all(flight.rim_clearance > 0.02)
    vx, vy = flight.release_velocity
    vy_hoop = vy - default_subject.gravity * flight.flight_time
    assert math.isclose(math.atan2(-vy_hoop, vx), beta, abs_tol=1e-9)


def test_the_least_speed_entry_angle_has_perpendicular_release_and_entry_velocities(default_subject):
    for d, h in [(0.55, 0.85), (1.55, 0.85), (2.55, 0.85), (3.0, -0.4)]:
        beta = min_speed_entry_angle(d, h)
        v, phi = launch(d, h, beta, 9.81)
        release = v * np.array([math.cos(phi), math.sin(phi)])
        t = d / release[0]
        entry = release - np.array([0.0, 9.81 * t])
        assert abs(release @ entry) / (v * np.linalg.norm(entry)) < 1e-9
        # and it is the least speed (an independent minimisation over the entry angle)
        best = minimize_scalar(lambda b: launch(d, h, b, 9.81)[0], bounds=(0.01, 1.5), method="bounded", options={"xatol": 1e-10})
        assert abs(best.x - beta) < 1e-5


def _disc_radius(d, h, beta, task, g=9.81, directions=48):
    """Brute force: the largest velocity error (relative to speed, any direction) before the
    ball touches a rim, stepping out along each direction on densely sampled flights."""
    v0, phi = launch(d, h, beta, g)
    vel = v0 * np.array([math.cos(phi), math.sin(phi)])
    t = np.linspace(0.0, 3.0, 30_001)
    reach, r = task.ball_radius + task.rim_radius, task.hoop_radius + task.rim_radius
    rims = np.array([[d - r, h], [d + r, h]])

    def touches(w):
        c = np.column_stack([w[0] * t, w[1] * t - 0.5 * g * t**2])
        return any(np.min(np.hypot(*(c - rim).T)) <= reach for rim in rims)

    best = np.inf
    for th in np.linspace(0.0, 2 * np.pi, directions, endpoint=False):
        u = np.array([math.cos(th), math.sin(th)])
        hi = 0.0025 * v0
        while not touches(vel + hi * u):
            hi += 0.0025 * v0
            assert hi < v0
        lo = hi - 0.0025 * v0
        for _ in range(20):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if not touches(vel + mid * u) else (lo, mid)
        best = min(best, lo)
    return best / v0


@pytest.mark.parametrize("distance", [1.0, 3.0])
def test_the_entry_angle_maximises_the_margin_to_the_rims(default_subject, distance):
    task = ga.ThrowTask(distance=distance)
    d, h = task._offsets(default_subject)
    args = (default_subject.gravity, task.hoop_radius, task.ball_radius, task.rim_radius)
    beta = task.entry_angle_for(default_subject)
    assert beta == max_margin_entry_angle(d, h, *args)
    m = velocity_margin(d, h, beta, *args)
    # first order against a brute-force disc in velocity space
    assert abs(m - _disc_radius(d, h, beta, task)) < 0.1 * m
    for other in (beta - math.radians(1.0), beta + math.radians(1.0), FIFTY):
        assert velocity_margin(d, h, other, *args) < m
    assert beta > min_speed_entry_angle(d, h)  # the slowest throw would not fit between the rims


def test_fifty_degrees_at_one_metre_hits_the_near_rim(default_subject):
    task = ga.ThrowTask(distance=1.0, entry_angle=FIFTY)
    f = ga.ball_flight(default_subject, task.release_target(default_subject), task)
    assert f.rim_clearance[0] < 0 and not f.scored and abs(f.miss) < 1e-9
    assert ga.ball_flight(default_subject, task.release_target(default_subject), ga.ThrowTask(distance=1.0, entry_angle=FIFTY, scoring="centre")).scored


@pytest.mark.parametrize("gap, scored", [(-1e-3, False), (1e-3, True)])
@pytest.mark.parametrize("rim", [0, 1])
def test_a_ball_that_clips_a_rim_by_a_millimetre_misses(default_subject, gap, scored, rim):
    task = ga.ThrowTask(distance=2.0)
    target = task.release_target(default_subject)
    vel = hand_jacobian(default_subject, target[:2]) @ target[2:]

    def clearance(scale):
        return ga.ball_flight(default_subject, _state_with_velocity(default_subject, task, scale * vel), task).rim_clearance[rim]

    lo, hi = (0.95, 1.0) if rim == 0 else (1.0, 1.05)
    scale = brentq(lambda s: clearance(s) - gap, lo, hi, xtol=1e-14)
    state = _state_with_velocity(default_subject, task, scale * vel)
    f = ga.ball_flight(default_subject, state, task)
    assert f.scored is scored
    # the gap, measured on a densely sampled flight (not the cubic the judge solves)
    c = _trajectory(default_subject, state, np.linspace(0.0, 2.0, 2_000_001))
    dense = np.min(np.hypot(*(c - task.rim_points[rim]).T)) - task.ball_radius - task.rim_radius
    assert abs(dense - gap) < 2e-6


@pytest.mark.parametrize("distance", [1.0, 2.0, 3.0])
def test_faster_release_goes_long_slower_goes_short(default_subject, distance):
    task = ga.ThrowTask(distance=distance)
    target = task.release_target(default_subject)
    for scale, sign in [(1.05, 1), (0.95, -1)]:
        s = target.copy()
        s[2:] *= scale
        flight = ga.ball_flight(default_subject, s, task)
        assert sign * flight.miss > 0.01, (scale, flight.miss)


@pytest.mark.parametrize("distance", [1.0, 3.0])
def test_the_miss_is_continuous_and_monotone_in_release_speed(default_subject, distance):
    """From far too slow (never reaching the hoop plane) through the near rim, the hoop and the
    far rim to long: the miss rises without a jump."""
    task = ga.ThrowTask(distance=distance)
    target = task.release_target(default_subject)
    scales = np.linspace(0.5, 1.2, 3501)
    flights = []
    for k in scales:
        s = target.copy()
        s[2:] *= k
        flights.append(ga.ball_flight(default_subject, s, task))
    miss = np.array([f.miss for f in flights])
    assert np.all(np.diff(miss) > 0)
    assert np.max(np.diff(miss)) < 0.01  # 0.02 % of speed never moves the miss 1 cm
    reached = np.array([f.reached_hoop_height for f in flights])
    scored = np.array([f.scored for f in flights])
    assert not reached[0] and reached[-1] and scored.any() and not scored[0] and not scored[-1]
    assert np.all(np.isfinite(miss)) and miss[0] < -0.2 and miss[-1] > 0.2


def test_the_miss_is_the_closest_approach_to_the_hoop_centre(default_subject):
    task = ga.ThrowTask(distance=2.0)
    for scale in (0.6, 0.97, 1.03):
        s = task.release_target(default_subject)
        s[2:] *= scale
        f = ga.ball_flight(default_subject, s, task)
        c = _trajectory(default_subject, s, np.linspace(0.0, 2.0, 2_000_001))
        assert abs(abs(f.miss) - np.min(np.hypot(c[:, 0] - task.distance, c[:, 1] - task.hoop_height))) < 1e-6
        assert np.sign(f.miss) == np.sign(scale - 1.0)


def test_the_centre_rule_measures_the_miss_at_the_hoop_plane(default_subject):
    task = ga.ThrowTask(distance=2.0, scoring="centre")
    s = task.release_target(default_subject)
    s[2:] *= 1.05
    f = ga.ball_flight(default_subject, s, task)
    # Independent integration of the projectile until it descends through the hoop height.
    t = np.linspace(0.0, 3.0, 3_000_001)
    c = _trajectory(default_subject, s, t)
    i = np.flatnonzero((c[:-1, 1] >= task.hoop_height) & (c[1:, 1] < task.hoop_height))[-1]
    assert abs(c[i, 0] - task.distance - f.miss) < 1e-5
    assert f.scored is (abs(f.miss) <= task.tolerance)


def test_a_weak_throw_that_never_reaches_the_rim_is_short(default_subject):
    for scoring in ("geometry", "centre"):
        task = ga.ThrowTask(distance=3.0, scoring=scoring)
        s = task.release_target(default_subject)
        s[2:] *= 0.3
        f = ga.ball_flight(default_subject, s, task)
        assert not f.reached_hoop_height and not f.scored and f.miss < 0


def test_scoring_window_is_rim_minus_ball(default_subject):
    task = ga.ThrowTask(distance=2.0)
    assert math.isclose(task.tolerance, 0.2286 - 0.119)
    np.testing.assert_allclose(task.rim_points, [[2.0 - 0.2286 - 0.0079375, 1.5], [2.0 + 0.2286 + 0.0079375, 1.5]])


@pytest.mark.parametrize(
    "kwargs, name",
    [({"distance": 0.0}, "distance"), ({"horizon": 0}, "horizon"), ({"dt": -1e-3}, "dt"), ({"entry_angle": 2.0}, "entry_angle"), ({"start": (0.1,)}, "start"),
     ({"scoring": "rim"}, "scoring"), ({"rim_radius": 0.0}, "rim_radius")],
)
def test_bad_tasks_name_the_argument(kwargs, name):
    with pytest.raises(ValueError, match=name):
        ga.ThrowTask(**kwargs)


def test_bad_release_state_is_refused(default_subject):
    task = ga.ThrowTask()
    with pytest.raises(ValueError, match="release_state"):
        ga.ball_flight(default_subject, [0.1, 0.2, np.nan, 1.0], task)
    with pytest.raises(ValueError, match="release_state"):
        ga.ball_flight(default_subject, [0.1, 0.2], task)


def test_the_closest_approach_matches_a_dense_flight():
    """The cubic's closed-form roots against the flight sampled every 10 us, over random
    releases and points: far, near, behind the ball, and throws with one or three turning points."""
    from goalassist.throw import _closest_approach

    rng = np.random.default_rng(3)
    t = np.linspace(0.0, 3.0, 300_001)
    for _ in range(200):
        p0, point = rng.normal(size=2), rng.normal(size=2) * 2.0
        vel = rng.normal(size=2) * rng.choice([0.01, 1.0, 6.0])
        c = np.column_stack([p0[0] + vel[0] * t, p0[1] + vel[1] * t - 4.905 * t**2])
        dense = np.hypot(*(c - point).T)
        dist, when = _closest_approach(p0, vel, 9.81, point)
        i = int(np.argmin(dense))
        if 0 < i < t.size - 1:  # an interior least distance: refine it between the samples
            f = lambda s: math.hypot(p0[0] + vel[0] * s - point[0], p0[1] + vel[1] * s - 4.905 * s * s - point[1])  # noqa: E731
            res = minimize_scalar(f, bounds=(t[i - 1], t[i + 1]), method="bounded", options={"xatol": 1e-12})
            assert dist <= res.fun + 1e-12 and abs(dist - res.fun) < 1e-9
        elif i == 0:
            assert abs(dist - dense[0]) < 1e-9


def test_the_margin_gradient_is_the_envelope_of_the_closest_approach(default_subject):
    """``|d gap / d v| = t*``: the margin with the exact gradient against central differences."""
    from goalassist.throw import _closest_approach

    task = ga.ThrowTask(distance=2.0)
    d, h = task._offsets(default_subject)
    g, reach = default_subject.gravity, task.ball_radius + task.rim_radius
    for beta in np.radians([45.0, 60.0, 75.0]):
        v0, phi = launch(d, h, beta, g)
        vel = v0 * np.array([math.cos(phi), math.sin(phi)])
        step, margins = 1e-6 * v0, []
        for rim in task.rim_points - np.array([task.distance - d, task.hoop_height - h]):
            gap = lambda w: _closest_approach(np.zeros(2), w, g, rim)[0] - reach  # noqa: E731
            grad = [(gap(vel + step * e) - gap(vel - step * e)) / (2.0 * step) for e in np.eye(2)]
            margins.append(gap(vel) / math.hypot(*grad))
        assert math.isclose(velocity_margin(d, h, beta, g, task.hoop_radius, task.ball_radius, task.rim_radius), min(margins) / v0, rel_tol=1e-8)

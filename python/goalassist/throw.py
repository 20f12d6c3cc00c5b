"""The basketball throw: release target for a goal distance, and the ball's flight.

Frame: x forward, y up, origin at the shoulder, which sits `subject.shoulder_height` above
the floor. The ball is released at the final time with its centre at the hand.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from . import _core
from . import _validation as v
from .subject import Subject


#: Scoring rules (`ThrowTask.scoring`): ``"geometry"`` judges ball, rims and hoop as bodies
#: (`ball_flight`); ``"centre"`` is the earlier rule, the ball centre's crossing of the hoop
#: plane within ``hoop_radius - ball_radius``, short by the apex distance if it never gets there.
SCORING = ("geometry", "centre")


@dataclass(frozen=True)
class ThrowTask:
    """A throw to a hoop `distance` m in front of the shoulder.

    Parameters
    ----------
    distance : float
        Horizontal shoulder-to-hoop-centre distance (m).
    hoop_height : float
        Hoop centre above the floor (m).
    hoop_radius, ball_radius : float
        Inner radius of the ring (18 in inside diameter) and the ball's radius (m).
    rim_radius : float
        Radius of the ring's tube (m): the rules allow a ring of at most 5/8 in (15.9 mm,
        NFHS Rule 1-10) or 16-20 mm (FIBA Basketball Equipment) diameter.
    release_posture : (float, float)
        Joint angles at release (rad): 20 and 65 degrees by default.
    entry_angle : float or None
        Descent angle of the ball through the hoop centre, below horizontal (rad); None (the
        default) chooses it per distance, `entry_angle_for`.
    scoring : {"geometry", "centre"}
        How `ball_flight` judges a throw (`SCORING`).
    start : (float, float)
        Joint angles at rest when the movement begins (rad); pressures start at 0.
    horizon : int
        Steps from the start to the release.
    dt : float
        Step (s).
    """

    distance: float = 2.0
    hoop_height: float = 1.5
    hoop_radius: float = 0.2286
    ball_radius: float = 0.119
    rim_radius: float = 0.0079375
    release_posture: tuple[float, float] = (math.radians(20.0), math.radians(65.0))
    entry_angle: float | None = None
    scoring: str = "geometry"
    start: tuple[float, float] = (-0.5, 0.35)
    horizon: int = 400
    dt: float = 1e-3

    def __post_init__(self):
        v.positive(self.distance, "distance")
        v.real(self.hoop_height, "hoop_height")
        v.positive(self.hoop_radius, "hoop_radius")
        v.positive(self.ball_radius, "ball_radius")
        v.positive(self.rim_radius, "rim_radius")
        if self.ball_radius >= self.hoop_radius:
            raise ValueError("ball_radius must be smaller than hoop_radius")
        object.__setattr__(self, "release_posture", v.pair(self.release_posture, "release_posture"))
        object.__setattr__(self, "start", v.pair(self.start, "start"))
        if self.entry_angle is not None:
            beta = v.real(self.entry_angle, "entry_angle")
            if not 0 < beta < math.pi / 2:
                raise ValueError(f"entry_angle must be in (0, pi/2) rad or None, got {beta}")
            object.__setattr__(self, "entry_angle", float(beta))
        if self.scoring not in SCORING:
            raise ValueError(f"scoring must be one of {SCORING}, got {self.scoring!r}")
        object.__setattr__(self, "horizon", v.positive_int(self.horizon, "horizon", _core.MAX_HORIZON))
        v.positive(self.dt, "dt")

    @property
    def duration(self) -> float:
        """Start to release (s)."""
        return self.horizon * self.dt

    @property
    def tolerance(self) -> float:
        """Largest horizontal offset of the ball centre at the hoop plane that can score (m)."""
        return self.hoop_radius - self.ball_radius

    @property
    def rim_points(self) -> np.ndarray:
        """Centres of the ring's tube in the throwing plane, near and far, ``(2, 2)``: x from the
        shoulder, y above the floor."""
        r = self.hoop_radius + self.rim_radius
        return np.array([[self.distance - r, self.hoop_height], [self.distance + r, self.hoop_height]])

    def start_state(self) -> np.ndarray:
        """ArmPam state at the start: at rest, pressures and previous command 0."""
        return np.array([*self.start, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])

    def release_point(self, subject: Subject) -> np.ndarray:
        """The hand at release, ``(x, y)`` m: forward of the shoulder, above the floor. A goal
        must lie beyond ``x``."""
        return hand_position(subject, np.asarray(self.release_posture)) + (0.0, subject.shoulder_height)

    def _offsets(self, subject: Subject) -> tuple[float, float]:
        pos = self.release_point(subject)
        d, h = self.distance - pos[0], self.hoop_height - pos[1]
        if d <= 0:
            raise ValueError(
                f"distance must be more than {pos[0]:.3f} m (the release point's distance from the shoulder), got {self.distance:g} m"
            )
        return d, h

    def entry_angle_for(self, subject: Subject) -> float:
        """The entry angle of this throw (rad): `entry_angle` if set, else the angle whose
        release velocity has the widest relative margin to rim contact
        (`max_margin_entry_angle`), chosen per distance."""
        if self.entry_angle is not None:
            return self.entry_angle
        d, h = self._offsets(subject)
        return max_margin_entry_angle(d, h, subject.gravity, self.hoop_radius, self.ball_radius, self.rim_radius)

    def release_target(self, subject: Subject) -> np.ndarray:
        """Release state `[q1, q2, qd1, qd2]` that sends the ball through the hoop centre
        descending at `entry_angle_for(subject)`.

        ``tan(phi) = tan(beta) + 2H/D``, ``v^2 = g D^2 (1 + tan^2 phi) / (2 (D tan beta + H))``,
        ``qd = J(q_r)^-1 v (cos phi, sin phi)``, with `D, H` the horizontal and vertical
        offsets from the release point to the hoop centre.
        """
        q = np.asarray(self.release_posture)
        d, h = self._offsets(subject)
        beta = self.entry_angle_for(subject)
        if d * math.tan(beta) + h <= 0:
            pos = self.release_point(subject)
            raise ValueError(
                f"hoop_height {self.hoop_height:g} m cannot be reached descending at entry_angle {math.degrees(beta):.0f} deg "
                f"from the release point {pos[1]:.3f} m above the floor, {d:.3f} m short of the hoop"
            )
        speed, phi = launch(d, h, beta, subject.gravity)
        qd = np.linalg.solve(hand_jacobian(subject, q), speed * np.array([math.cos(phi), math.sin(phi)]))
        return np.array([q[0], q[1], qd[0], qd[1]])


def launch(d: float, h: float, beta: float, g: float) -> tuple[float, float]:
    """Release speed (m/s) and angle above horizontal (rad) of the projectile that passes a
    point `d` m ahead and `h` m above descending at `beta` below horizontal."""
    tan_b = math.tan(beta)
    tan_phi = tan_b + 2.0 * h / d
    return math.sqrt(g * d * d * (1.0 + tan_phi**2) / (2.0 * (d * tan_b + h))), math.atan(tan_phi)


def min_speed_entry_angle(d: float, h: float) -> float:
    """Entry angle of the slowest projectile to a point `d` ahead, `h` above (rad):
    ``beta = pi/4 - atan2(h, d)/2``, at which release and entry velocities are perpendicular
    (Brancazio 1981)."""
    return math.pi / 4.0 - 0.5 * math.atan2(h, d)


def velocity_margin(d: float, h: float, beta: float, g: float, hoop_radius: float, ball_radius: float, rim_radius: float) -> float:
    """How far the release velocity of the throw through the hoop centre at `beta` can move, in
    any direction, before the ball touches a rim, relative to its speed: ``min over the rims of
    gap / |d gap / d v| / |v|``, with ``gap`` the least distance of the ball centre from the rim
    tube centre minus ``ball_radius + rim_radius`` (first order in the velocity error).
    Negative when the central throw already touches a rim. Frame: release point at the origin,
    hoop centre at ``(d, h)``.

    The gradient is exact: the least distance is reached at a time ``t* > 0`` where its time
    derivative vanishes, so (envelope theorem) ``d gap / d v = t* e`` with ``e`` the unit vector
    from the rim to the ball, and ``|d gap / d v| = t*``."""
    v0, phi = launch(d, h, beta, g)
    vel = (v0 * math.cos(phi), v0 * math.sin(phi))
    reach, r = ball_radius + rim_radius, hoop_radius + rim_radius
    margins = []
    for rim in ((d - r, h), (d + r, h)):
        dist, t = _closest_approach((0.0, 0.0), vel, g, rim)
        margins.append((dist - reach) / t if t > 0 else math.inf)
    return min(margins) / v0


@functools.lru_cache(maxsize=4096)
def max_margin_entry_angle(d: float, h: float, g: float, hoop_radius: float, ball_radius: float, rim_radius: float) -> float:
    """The entry angle (rad) that maximises `velocity_margin`: the throw through the hoop centre
    whose release velocity can err furthest, relative to its speed and in any direction, before
    the ball touches a rim. Release errors of a person grow with the command (signal-dependent
    noise), so relative errors of speed and direction alike are what to guard against: a flat
    entry leaves no room between the rims, a steep one magnifies every direction error by its
    long, high flight. Searched on a 2 deg grid from the least-speed angle
    (`min_speed_entry_angle`) to 88 deg, then refined (bounded Brent)."""
    from scipy.optimize import minimize_scalar

    f = lambda beta: -velocity_margin(d, h, beta, g, hoop_radius, ball_radius, rim_radius)  # noqa: E731
    grid = np.radians(np.arange(max(math.degrees(min_speed_entry_angle(d, h)), 2.0), 88.0, 2.0))
    best = grid[int(np.argmin([f(b) for b in grid]))]
    step = math.radians(2.0)
    res = minimize_scalar(f, bounds=(max(best - step, 1e-3), min(best + step, math.radians(89.0))), method="bounded", options={"xatol": 1e-7})
    return float(res.x)


def _closest_approach(p0, vel, g: float, point) -> tuple[float, float]:
    """Least distance from `point` to the ball centre ``p0 + vel t - (0, g t^2 / 2)`` over
    ``t >= 0``, and its time: the best of ``t = 0`` and the real non-negative roots of the cubic
    ``d/dt |c(t) - point|^2 / 2 = 0`` (`_cubic_roots`)."""
    rx, ry = float(p0[0]) - float(point[0]), float(p0[1]) - float(point[1])
    vx, vy = float(vel[0]), float(vel[1])
    ay = -0.5 * g
    candidates = [0.0] + [t for t in _cubic_roots(2.0 * ay * ay, 3.0 * ay * vy, vx * vx + vy * vy + 2.0 * ay * ry, rx * vx + ry * vy) if t > 0]
    best = min((math.hypot(rx + vx * t, ry + (vy + ay * t) * t), t) for t in candidates)
    return best[0], best[1]


def _cubic_roots(a: float, b: float, c: float, d: float) -> list[float]:
    """Real roots of ``a t^3 + b t^2 + c t + d`` (``a > 0``): Cardano's or the trigonometric
    form of the depressed cubic, each root then polished by two Newton steps on the cubic
    itself (the closed forms lose digits near double roots; near one the distance is flat
    in ``t``, so what is left does not matter to `_closest_approach`)."""
    b, c, d = b / a, c / a, d / a
    shift = b / 3.0
    p = c - b * shift
    q = d - c * shift + 2.0 * shift**3
    disc = 0.25 * q * q + p**3 / 27.0
    if disc > 0.0:
        w = -0.5 * q - math.copysign(math.sqrt(disc), q)
        u = math.copysign(abs(w) ** (1.0 / 3.0), w)
        roots = [u - p / (3.0 * u) if u != 0.0 else 0.0]
    elif p == 0.0:
        roots = [0.0]
    else:
        m = 2.0 * math.sqrt(-p / 3.0)
        theta = math.acos(max(-1.0, min(1.0, 3.0 * q / (p * m)))) / 3.0
        roots = [m * math.cos(theta - 2.0 * math.pi * k / 3.0) for k in range(3)]
    polished = []
    for s in roots:
        t = s - shift
        for _ in range(2):
            slope = (3.0 * t + 2.0 * b) * t + c
            if slope == 0.0:
                break
            t -= (((t + b) * t + c) * t + d) / slope
        polished.append(t)
    return polished


def hand_position(subject: Subject, q) -> np.ndarray:
    """Ball centre relative to the shoulder (m): the arm model's kinematics (``ilqr``),
    ``l1 (sin q1, -cos q1) + l2 (sin(q1+q2), -cos(q1+q2))``."""
    return _core.hand_position((subject.upper_arm_length, subject.link2_length), q)


def hand_jacobian(subject: Subject, q) -> np.ndarray:
    """d hand / d q, shape (2, 2)."""
    return _core.hand_jacobian((subject.upper_arm_length, subject.link2_length), q)


@dataclass(frozen=True)
class BallFlight:
    """Outcome of a throw.

    Attributes
    ----------
    scored : bool
        ``"geometry"``: the ball passes down through the hoop plane between the rims and
        touches neither rim at any time of its flight (`ball_flight`). ``"centre"``: its centre
        crosses the hoop plane descending within `hoop_radius - ball_radius` of the centre.
    miss : float
        Signed miss (m), + = long. ``"geometry"``: the least distance of the ball centre from
        the hoop centre over the flight, + when the ball passes above the hoop centre, - below
        (finite and continuous for every throw). ``"centre"``: the horizontal miss at the hoop
        plane; a ball that never rises to it is short by the distance of its apex.
    distance : float
        Horizontal distance from the shoulder where the ball descends through the hoop plane
        (m); its apex distance if it never gets there.
    reached_hoop_height : bool
    release_position, release_velocity : ndarray, shape (2,)
        World frame: x from the shoulder, y above the floor.
    flight_time : float
        Release to the hoop-plane crossing (s); to the apex if it never gets there.
    rim_clearance : ndarray, shape (2,)
        Least gap between the ball's surface and the near and far rim tube over the flight (m);
        negative = contact.
    """

    scored: bool
    miss: float
    distance: float
    reached_hoop_height: bool
    release_position: np.ndarray
    release_velocity: np.ndarray
    flight_time: float
    rim_clearance: np.ndarray


def ball_flight(subject: Subject, release_state, task: ThrowTask) -> BallFlight:
    """Projectile flight (no drag) of the ball released from `release_state`
    (`[q1, q2, qd1, qd2, ...]`; extra entries such as pressures are ignored), judged by
    ``task.scoring``.

    Geometry: in the throwing plane the ring is two tube centres ``N, F`` at hoop height,
    ``hoop_radius + rim_radius`` either side of the hoop centre ``C``. The ball touches a rim
    when its centre comes within ``ball_radius + rim_radius`` of that point at any
    ``t >= 0`` (least distance: the roots of a cubic). It scores when it touches neither and
    crosses the hoop plane descending between ``N`` and ``F`` (and did not rise through the
    ring). The miss is ``sign(y(x_C) - y_C) min_t |c(t) - C|``: the ball's closest approach to
    the hoop centre, + if it passes above it.
    """
    s = v.finite_array(release_state, "release_state")
    if s.ndim != 1 or s.shape[0] < 4:
        raise ValueError(f"release_state must be a state vector with at least 4 entries, got shape {s.shape}")
    q, qd = s[:2], s[2:4]
    pos = hand_position(subject, q) + (0.0, subject.shoulder_height)
    vel = hand_jacobian(subject, q) @ qd
    g = subject.gravity
    # y(t) = y0 + vy t - g t^2 / 2 reaches the hoop plane on the way down at the later root.
    disc = vel[1] ** 2 + 2.0 * g * (pos[1] - task.hoop_height)
    reached = disc >= 0 and (vel[1] + math.sqrt(disc)) / g > 0
    t = (vel[1] + math.sqrt(disc)) / g if reached else max(vel[1] / g, 0.0)
    x = pos[0] + vel[0] * t
    reach = task.ball_radius + task.rim_radius
    clearance = np.array([_closest_approach(pos, vel, g, rim)[0] - reach for rim in task.rim_points])
    if task.scoring == "centre":
        miss = x - task.distance
        scored = reached and abs(miss) <= task.tolerance
    else:
        centre = np.array([task.distance, task.hoop_height])
        miss = _passes_above(pos, vel, g, centre) * _closest_approach(pos, vel, g, centre)[0]
        r = task.hoop_radius + task.rim_radius
        t_up = (vel[1] - math.sqrt(disc)) / g if reached else -1.0
        rose_through = t_up > 0 and abs(pos[0] + vel[0] * t_up - task.distance) < r
        scored = reached and abs(x - task.distance) < r and not rose_through and bool(np.all(clearance > 0))
    return BallFlight(
        scored=bool(scored),
        miss=float(miss),
        distance=float(x),
        reached_hoop_height=bool(reached),
        release_position=pos,
        release_velocity=vel,
        flight_time=float(t),
        rim_clearance=clearance,
    )


def _passes_above(p0: np.ndarray, vel: np.ndarray, g: float, point: np.ndarray) -> float:
    """+1 if the ball centre is above `point` when it is level with it horizontally, else -1
    (also when it never gets there)."""
    if vel[0] <= 0:
        return 1.0 if p0[0] > point[0] else -1.0
    t = (point[0] - p0[0]) / vel[0]
    if t < 0:
        return 1.0
    return 1.0 if p0[1] + vel[1] * t - 0.5 * g * t * t >= point[1] else -1.0

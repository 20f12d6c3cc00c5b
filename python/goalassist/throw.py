"""The basketball throw: release target for a goal distance, and the ball's flight.

Frame: x forward, y up, origin at the shoulder, which sits `subject.shoulder_height` above
the floor. The ball is released at the final time with its centre at the hand.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import _core
from . import _validation as v
from .subject import Subject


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
        m.
    release_posture : (float, float)
        Joint angles at release (rad): 20 and 65 degrees by default.
    entry_angle : float
        Descent angle of the ball through the hoop centre, below horizontal (rad).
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
    release_posture: tuple[float, float] = (math.radians(20.0), math.radians(65.0))
    entry_angle: float = math.radians(50.0)
    start: tuple[float, float] = (-0.5, 0.35)
    horizon: int = 400
    dt: float = 1e-3

    def __post_init__(self):
        v.positive(self.distance, "distance")
        v.real(self.hoop_height, "hoop_height")
        v.positive(self.hoop_radius, "hoop_radius")
        v.positive(self.ball_radius, "ball_radius")
        if self.ball_radius >= self.hoop_radius:
            raise ValueError("ball_radius must be smaller than hoop_radius")
        object.__setattr__(self, "release_posture", v.pair(self.release_posture, "release_posture"))
        object.__setattr__(self, "start", v.pair(self.start, "start"))
        beta = v.real(self.entry_angle, "entry_angle")
        if not 0 < beta < math.pi / 2:
            raise ValueError(f"entry_angle must be in (0, pi/2) rad, got {beta}")
        object.__setattr__(self, "horizon", v.positive_int(self.horizon, "horizon", _core.MAX_HORIZON))
        v.positive(self.dt, "dt")

    @property
    def duration(self) -> float:
        """Start to release (s)."""
        return self.horizon * self.dt

    @property
    def tolerance(self) -> float:
        """Largest horizontal offset of the ball centre that still scores (m)."""
        return self.hoop_radius - self.ball_radius

    def start_state(self) -> np.ndarray:
        """ArmPam state at the start: at rest, pressures and previous command 0."""
        return np.array([*self.start, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])

    def release_point(self, subject: Subject) -> np.ndarray:
        """The hand at release, ``(x, y)`` m: forward of the shoulder, above the floor. A goal
        must lie beyond ``x``."""
        return hand_position(subject, np.asarray(self.release_posture)) + (0.0, subject.shoulder_height)

    def release_target(self, subject: Subject) -> np.ndarray:
        """Release state `[q1, q2, qd1, qd2]` that sends the ball through the hoop centre
        descending at `entry_angle`.

        ``tan(phi) = tan(beta) + 2H/D``, ``v^2 = g D^2 (1 + tan^2 phi) / (2 (D tan beta + H))``,
        ``qd = J(q_r)^-1 v (cos phi, sin phi)``, with `D, H` the horizontal and vertical
        offsets from the release point to the hoop centre.
        """
        q = np.asarray(self.release_posture)
        pos = self.release_point(subject)
        d, h = self.distance - pos[0], self.hoop_height - pos[1]
        if d <= 0:
            raise ValueError(
                f"distance must be more than {pos[0]:.3f} m (the release point's distance from the shoulder), got {self.distance:g} m"
            )
        tan_b = math.tan(self.entry_angle)
        tan_phi = tan_b + 2.0 * h / d
        denom = 2.0 * (d * tan_b + h)
        if denom <= 0:
            raise ValueError(
                f"hoop_height {self.hoop_height:g} m cannot be reached descending at entry_angle {math.degrees(self.entry_angle):.0f} deg "
                f"from the release point {pos[1]:.3f} m above the floor, {d:.3f} m short of the hoop"
            )
        speed = math.sqrt(subject.gravity * d * d * (1.0 + tan_phi**2) / denom)
        phi = math.atan(tan_phi)
        qd = np.linalg.solve(hand_jacobian(subject, q), speed * np.array([math.cos(phi), math.sin(phi)]))
        return np.array([q[0], q[1], qd[0], qd[1]])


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
        The ball centre crossed the hoop plane descending within `hoop_radius - ball_radius`
        of the hoop centre.
    miss : float
        Signed horizontal miss at the hoop plane (m), + = long. A ball that never rises to the
        hoop plane counts as short by the distance of its apex from the hoop.
    distance : float
        Horizontal distance from the shoulder where the ball descends through the hoop plane
        (m); its apex distance if it never gets there.
    reached_hoop_height : bool
    release_position, release_velocity : ndarray, shape (2,)
        World frame: x from the shoulder, y above the floor.
    flight_time : float
        Release to the hoop-plane crossing (s); to the apex if it never gets there.
    """

    scored: bool
    miss: float
    distance: float
    reached_hoop_height: bool
    release_position: np.ndarray
    release_velocity: np.ndarray
    flight_time: float


def ball_flight(subject: Subject, release_state, task: ThrowTask) -> BallFlight:
    """Projectile flight (no drag) of the ball released from `release_state`
    (`[q1, q2, qd1, qd2, ...]`; extra entries such as pressures are ignored)."""
    s = v.finite_array(release_state, "release_state")
    if s.ndim != 1 or s.shape[0] < 4:
        raise ValueError(f"release_state must be a state vector with at least 4 entries, got shape {s.shape}")
    q, qd = s[:2], s[2:4]
    pos = hand_position(subject, q) + (0.0, subject.shoulder_height)
    vel = hand_jacobian(subject, q) @ qd
    g = subject.gravity
    # y(t) = y0 + vy t - g t^2 / 2 reaches the hoop plane on the way down at the later root.
    disc = vel[1] ** 2 + 2.0 * g * (pos[1] - task.hoop_height)
    if disc >= 0:
        t = (vel[1] + math.sqrt(disc)) / g
        reached = t > 0
    else:
        reached = False
    if not reached:
        t = max(vel[1] / g, 0.0)
    x = pos[0] + vel[0] * t
    miss = x - task.distance
    return BallFlight(
        scored=bool(reached and abs(miss) <= task.tolerance),
        miss=float(miss),
        distance=float(x),
        reached_hoop_height=bool(reached),
        release_position=pos,
        release_velocity=vel,
        flight_time=float(t),
    )

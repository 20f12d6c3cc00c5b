"""A wearer and the exoskeleton: Winter's anthropometrics, robot links and the ball combined
into the two links of a `TwoLinkArm` by the parallel-axis theorem (SPEC 3.2)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

from . import _validation as v
from ._core import TwoLinkArm


class Segment(NamedTuple):
    """One row of Winter's table: fractions of body mass M and height H."""

    mass: float  # segment mass / M
    length: float  # segment length / H
    com: float  # COM distance from the proximal joint / segment length
    gyration: float  # radius of gyration about the COM / segment length


#: D. A. Winter, *Biomechanics and Motor Control of Human Movement*, 4th ed. (2009),
#: Table 4.1. The forearm+hand COM and radius of gyration are fractions of the forearm length.
WINTER_UPPER_ARM = Segment(mass=0.028, length=0.186, com=0.436, gyration=0.322)
WINTER_FOREARM_HAND = Segment(mass=0.022, length=0.146, com=0.682, gyration=0.468)
WINTER_HAND_LENGTH = 0.108  # hand length / H


@dataclass(frozen=True)
class ExoskeletonLinks:
    """The robot's own links: mass (kg), COM from the proximal joint (m), inertia (kg m^2)."""

    upper_mass: float = 1.0
    upper_com: float = 0.15
    upper_inertia: float = 0.010
    forearm_mass: float = 0.6
    forearm_com: float = 0.12
    forearm_inertia: float = 0.004

    def __post_init__(self):
        for name in ("upper_mass", "upper_com", "upper_inertia", "forearm_mass", "forearm_com", "forearm_inertia"):
            value = v.real(getattr(self, name), name)
            if value < 0:
                raise ValueError(f"{name} must be >= 0, got {value}")


class _Body(NamedTuple):
    mass: float
    com: float  # from the proximal joint (m)
    inertia: float  # about its own COM (kg m^2)


def _combine(bodies: list[_Body]) -> _Body:
    """Rigid bodies on one link as one: total mass, common COM, parallel-axis inertia."""
    mass = sum(b.mass for b in bodies)
    com = sum(b.mass * b.com for b in bodies) / mass
    inertia = sum(b.inertia + b.mass * (b.com - com) ** 2 for b in bodies)
    return _Body(mass, com, inertia)


@dataclass(frozen=True)
class Subject:
    """A seated wearer holding a ball, in the exoskeleton.

    Parameters
    ----------
    body_mass : float
        kg.
    height : float
        m.
    ball_mass : float
        kg, a point mass at the hand (link 2 ends at the ball centre).
    exoskeleton : ExoskeletonLinks or None
        The robot's links; ``None`` for the arm alone.
    damping : (float, float)
        Viscous joint damping (N m s/rad), shoulder and elbow.
    shoulder_height : float
        Seated shoulder height above the floor (m).
    gravity : float
        m/s^2.
    """

    body_mass: float = 70.0
    height: float = 1.70
    ball_mass: float = 0.6
    exoskeleton: ExoskeletonLinks | None = field(default_factory=ExoskeletonLinks)
    damping: tuple[float, float] = (0.1, 0.1)
    shoulder_height: float = 1.0
    gravity: float = 9.81

    def __post_init__(self):
        v.positive(self.body_mass, "body_mass")
        v.positive(self.height, "height")
        if v.real(self.ball_mass, "ball_mass") < 0:
            raise ValueError(f"ball_mass must be >= 0, got {self.ball_mass}")
        damping = v.pair(self.damping, "damping")
        if min(damping) < 0:
            raise ValueError(f"damping must be >= 0, got {damping}")
        object.__setattr__(self, "damping", damping)
        v.real(self.shoulder_height, "shoulder_height")
        v.real(self.gravity, "gravity")
        if self.exoskeleton is not None and not isinstance(self.exoskeleton, ExoskeletonLinks):
            raise ValueError("exoskeleton must be an ExoskeletonLinks or None")

    @property
    def upper_arm_length(self) -> float:
        """Shoulder to elbow (m): link 1."""
        return WINTER_UPPER_ARM.length * self.height

    @property
    def forearm_length(self) -> float:
        return WINTER_FOREARM_HAND.length * self.height

    @property
    def hand_length(self) -> float:
        return WINTER_HAND_LENGTH * self.height

    @property
    def link2_length(self) -> float:
        """Elbow to the ball centre (m): forearm plus half the hand (SPEC 6)."""
        return self.forearm_length + 0.5 * self.hand_length

    def _links(self) -> tuple[_Body, _Body]:
        m = self.body_mass
        lu, lf = self.upper_arm_length, self.forearm_length
        ua, fh = WINTER_UPPER_ARM, WINTER_FOREARM_HAND
        upper = [_Body(ua.mass * m, ua.com * lu, ua.mass * m * (ua.gyration * lu) ** 2)]
        fore = [_Body(fh.mass * m, fh.com * lf, fh.mass * m * (fh.gyration * lf) ** 2)]
        if self.ball_mass > 0:
            fore.append(_Body(self.ball_mass, self.link2_length, 0.0))
        exo = self.exoskeleton
        if exo is not None:
            upper.append(_Body(exo.upper_mass, exo.upper_com, exo.upper_inertia))
            fore.append(_Body(exo.forearm_mass, exo.forearm_com, exo.forearm_inertia))
        return _combine(upper), _combine(fore)

    def arm(self) -> TwoLinkArm:
        """The combined human + exoskeleton + ball arm."""
        upper, fore = self._links()
        return TwoLinkArm(
            masses=(upper.mass, fore.mass),
            lengths=(self.upper_arm_length, self.link2_length),
            coms=(upper.com, fore.com),
            inertias=(upper.inertia, fore.inertia),
            gravity=self.gravity,
            damping=self.damping,
        )

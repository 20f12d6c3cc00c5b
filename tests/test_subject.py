"""Subject: Winter's segments + exoskeleton links + ball combined by the parallel-axis theorem."""

import math

import numpy as np
import pytest

import goalassist as ga
from goalassist.subject import WINTER_FOREARM_HAND, WINTER_UPPER_ARM


def test_default_subject_links_by_hand():
    s = ga.Subject()
    m, h = 70.0, 1.70
    lu, lf, hand = 0.186 * h, 0.146 * h, 0.108 * h
    l2 = lf + hand / 2
    # Link 1: human upper arm + exoskeleton upper link.
    mu, cu, iu = 0.028 * m, 0.436 * lu, 0.028 * m * (0.322 * lu) ** 2
    m1 = mu + 1.0
    c1 = (mu * cu + 1.0 * 0.15) / m1
    i1 = iu + mu * (cu - c1) ** 2 + 0.010 + 1.0 * (0.15 - c1) ** 2
    # Link 2: forearm + hand, exoskeleton forearm link, ball at the hand.
    mf, cf, i_f = 0.022 * m, 0.682 * lf, 0.022 * m * (0.468 * lf) ** 2
    m2 = mf + 0.6 + 0.6
    c2 = (mf * cf + 0.6 * 0.12 + 0.6 * l2) / m2
    i2 = i_f + mf * (cf - c2) ** 2 + 0.004 + 0.6 * (0.12 - c2) ** 2 + 0.6 * (l2 - c2) ** 2
    arm = s.arm()
    np.testing.assert_allclose(arm.masses, (m1, m2), rtol=1e-14)
    np.testing.assert_allclose(arm.lengths, (lu, l2), rtol=1e-14)
    np.testing.assert_allclose(arm.coms, (c1, c2), rtol=1e-14)
    np.testing.assert_allclose(arm.inertias, (i1, i2), rtol=1e-14)
    assert arm.damping == (0.1, 0.1)
    assert math.isclose(s.link2_length, 0.2 * h)


def test_arm_alone_and_without_ball():
    bare = ga.Subject(exoskeleton=None, ball_mass=0.0).arm()
    m, h = 70.0, 1.70
    np.testing.assert_allclose(bare.masses, (WINTER_UPPER_ARM.mass * m, WINTER_FOREARM_HAND.mass * m))
    np.testing.assert_allclose(bare.coms[0], 0.436 * 0.186 * h)
    np.testing.assert_allclose(bare.inertias[0], 0.028 * m * (0.322 * 0.186 * h) ** 2)


def test_heavier_taller_subject_has_more_inertia():
    a = ga.Subject().arm()
    b = ga.Subject(body_mass=90.0, height=1.90).arm()
    assert all(x > y for x, y in zip(b.inertias, a.inertias))
    assert all(x > y for x, y in zip(b.masses, a.masses))


@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"body_mass": -1.0}, "body_mass"),
        ({"height": 0.0}, "height"),
        ({"ball_mass": -0.1}, "ball_mass"),
        ({"damping": (0.1, -0.1)}, "damping"),
        ({"damping": (0.1,)}, "damping"),
        ({"body_mass": float("nan")}, "body_mass"),
    ],
)
def test_bad_subjects_name_the_argument(kwargs, name):
    with pytest.raises(ValueError, match=name):
        ga.Subject(**kwargs)


def test_negative_exoskeleton_mass_is_refused():
    with pytest.raises(ValueError, match="forearm_mass"):
        ga.ExoskeletonLinks(forearm_mass=-0.6)

"""Defaults that live in two places agree: the Rust test/bench plant and `Subject()`,
and the PAM defaults and the documented Tondu-Lopez constants."""

import math
import pathlib
import re

import numpy as np

import goalassist as ga
from goalassist import _core

ROOT = pathlib.Path(__file__).resolve().parents[1]


def rust_default_arm():
    src = (ROOT / "crates/ilqr/src/testing.rs").read_text()
    body = src[src.index("pub fn default_subject_arm") :]
    vals = {}
    for key in ("masses", "lengths", "coms", "inertias", "damping"):
        m = re.search(rf"{key}: \[([^\]]+)\]", body)
        vals[key] = tuple(float(v) for v in m.group(1).split(","))
    gravity = re.search(r"gravity: ([0-9.]+|crate::GRAVITY)", body).group(1)
    vals["gravity"] = _core.GRAVITY if gravity == "crate::GRAVITY" else float(gravity)
    return vals


def test_rust_default_subject_arm_is_the_python_default_subject():
    arm = ga.Subject().arm()
    rust = rust_default_arm()
    for key, value in rust.items():
        np.testing.assert_allclose(getattr(arm, key), value, rtol=1e-15, err_msg=key)


def test_pam_defaults_are_the_documented_ones():
    p = ga.PamParams()
    assert math.isclose(p.alpha0, math.radians(23))
    assert (p.k, p.l0, p.r0, p.rp, p.q0, p.eps0) == (1.25, 0.30, 0.010, 0.03, 0.0, 0.05)
    assert (p.p_max, p.tc_rise, p.tc_fall, p.kappa) == (0.8, 0.08, 0.4, 200.0)
    np.testing.assert_array_equal(ga.ArmPam(ga.Subject()).u_max, [0.8, 0.8])
    np.testing.assert_array_equal(ga.ArmPam(ga.Subject()).u_min, [0.0, 0.0])


def test_throw_defaults_are_the_documented_ones():
    t = ga.ThrowTask()
    assert (t.hoop_height, t.hoop_radius, t.ball_radius, t.horizon, t.dt) == (1.5, 0.2286, 0.119, 400, 1e-3)
    np.testing.assert_allclose(t.start, (-0.5, 0.35))
    w = ga.ThrowWeights()
    assert (w.Ca, w.Cv, w.Cp, w.Cpd) == (1e4, 1e3, 1.0, 1.0)
    assert w.joint_min == (-1.2, 0.1) and w.joint_max == (2.6, 2.4)
    assert w.limit_weight == 1e5  # tuned, see ThrowWeights
    assert ga.Cost().limit_weight == 1e4 and ga.Cost().limit_width == 0.02

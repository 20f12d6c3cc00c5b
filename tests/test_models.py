"""Plant models through the bindings: shapes, orientation of returned arrays, PAM physics."""

import math
import pickle

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import goalassist as ga

DT = 1e-3


@pytest.fixture(scope="module")
def plant():
    return ga.ArmPam(ga.Subject(), pam=ga.PamParams())


def central_jacobians(model, x, u, h=1e-6):
    fx = np.column_stack([(model.step(x + h * e, u, DT) - model.step(x - h * e, u, DT)) / (2 * h) for e in np.eye(len(x))])
    fu = np.column_stack([(model.step(x, u + h * e, DT) - model.step(x, u - h * e, DT)) / (2 * h) for e in np.eye(len(u))])
    return fx, fu


@pytest.mark.parametrize("which", ["arm", "armpam", "linear"])
def test_jacobians_come_back_row_major_and_match_differences(which, rng):
    # The exhaustive Jacobian checks (1000+ states, limits, switch) are in crates/ilqr/tests;
    # this one checks that the binding returns f_x[i, j] = d x'_i / d x_j, not its transpose.
    if which == "arm":
        model, x, u = ga.Subject().arm(), np.array([0.3, 1.1, -2.0, 3.0]), np.array([5.0, -2.0])
    elif which == "armpam":
        model, x, u = ga.ArmPam(ga.Subject()), np.array([0.3, 1.1, -2.0, 3.0, 0.3, 0.5, 0.2, 0.1]), np.array([0.4, 0.2])
    else:
        a, b = rng.normal(size=(4, 4)), rng.normal(size=(4, 2))
        model, x, u = ga.LinearModel(a, b), rng.normal(size=4), rng.normal(size=2)
    fx, fu = model.jacobians(x, u, DT)
    assert fx.shape == (model.nx, model.nx) and fu.shape == (model.nx, model.nu)
    assert fx.flags.c_contiguous and fu.flags.c_contiguous
    nfx, nfu = central_jacobians(model, x, u)
    np.testing.assert_allclose(fx, nfx, atol=1e-7)
    np.testing.assert_allclose(fu, nfu, atol=1e-7)
    assert not np.allclose(fx, fx.T)


def test_linear_model_is_exactly_ax_plus_bu(rng):
    a, b = rng.normal(size=(4, 4)), rng.normal(size=(4, 2))
    lin = ga.LinearModel(a, b)
    x, u = rng.normal(size=4), rng.normal(size=2)
    np.testing.assert_allclose(lin.step(x, u, DT), a @ x + b @ u, rtol=1e-14)
    np.testing.assert_array_equal(lin.A, a)
    np.testing.assert_array_equal(lin.B, b)


def test_linear_model_reads_sliced_and_fortran_inputs(rng):
    big = rng.normal(size=(8, 8))
    a = big[::2, 1::2]  # non-contiguous view
    b = np.asfortranarray(rng.normal(size=(4, 2)))
    lin = ga.LinearModel(a, b)
    np.testing.assert_array_equal(lin.A, a)
    np.testing.assert_array_equal(lin.B, b)


def test_rollout_is_repeated_step(plant, rng):
    x0 = ga.ThrowTask().start_state()
    us = rng.uniform(0, 0.8, size=(50, 2))
    xs = plant.rollout(x0, us, DT)
    assert xs.shape == (51, 8)
    x = x0
    for k, u in enumerate(us):
        x = plant.step(x, u, DT)
        np.testing.assert_array_equal(xs[k + 1], x)


def test_arm_step_is_semi_implicit_euler():
    arm = ga.Subject().arm()
    x, u = np.array([0.2, 0.9, 1.5, -0.7]), np.array([3.0, 1.0])
    qdd = arm.forward_dynamics(x[:2], x[2:], u)
    v1 = x[2:] + DT * qdd
    np.testing.assert_allclose(arm.step(x, u, DT), np.r_[x[:2] + DT * v1, v1], rtol=1e-15)


def test_external_torque_adds_to_the_pam_torque(plant):
    x = np.array([0.2, 0.9, 1.5, -0.7, 0.3, 0.2, 0.3, 0.2])
    tau_pam = plant.pam_torques(x)
    arm = plant.arm
    qdd = arm.forward_dynamics(x[:2], x[2:4], tau_pam + np.array([2.0, -1.0]))
    out = plant.step(x, [0.3, 0.2], DT, tau_ext=[2.0, -1.0])
    np.testing.assert_allclose(out[2:4], x[2:4] + DT * qdd, rtol=1e-14)


def tondu_lopez(p, eps, alpha0=math.radians(23), k=1.25, r0=0.01):
    a, b = 3 / math.tan(alpha0) ** 2, 1 / math.sin(alpha0) ** 2
    return math.pi * r0**2 * p * 1e6 * (a * (1 - k * eps) ** 2 - b)


def test_force_table_matches_the_formula():
    pam = ga.PamParams()
    for p in (0.0, 0.2, 0.5, 0.8):
        for eps in (0.0, 0.05, 0.1, 0.15, 0.2, 0.25):
            f, df_dp, _ = pam.force(p, eps)
            assert math.isclose(f, tondu_lopez(p, eps), rel_tol=1e-12, abs_tol=1e-9)
            assert math.isclose(df_dp, tondu_lopez(1.0, eps), rel_tol=1e-12)


def test_torque_is_pulley_times_force_where_the_cable_is_taut():
    pam = ga.PamParams()
    for q in (-0.4, 0.0, 0.5, 1.2):
        eps, _ = pam.contraction(q)
        assert math.isclose(eps, 0.05 + 0.03 * q / 0.30, rel_tol=1e-12)
        tau, _, _ = pam.torque(0.6, q)
        assert math.isclose(tau, 0.03 * tondu_lopez(0.6, eps), rel_tol=1e-9)


def time_to_63(pam, p0, p_ref, dt=1e-4):
    target = p0 + (1 - math.exp(-1)) * (p_ref - p0)
    p, t = p0, 0.0
    while (p - target) * (p0 - target) > 0:
        p = pam.pressure_step(p, p_ref, dt)[0]
        t += dt
    return t


@pytest.mark.parametrize("dt", [1e-4, 1e-3])
def test_pressure_step_responses_show_the_papers_time_constants(dt):
    pam = ga.PamParams()
    rise, fall = time_to_63(pam, 0.0, 0.8, dt), time_to_63(pam, 0.8, 0.0, dt)
    assert abs(rise - 0.08) <= 0.05 * 0.08, rise
    assert abs(fall - 0.4) <= 0.05 * 0.4, fall


def test_the_time_constant_switch_is_smooth_and_centred():
    pam = ga.PamParams()
    # At Pref = P the switch is mid-way: 1/tc = (1/0.08 + 1/0.4) / 2.
    p1, d_p, d_ref = pam.pressure_step(0.4, 0.4, DT)
    assert p1 == 0.4
    assert math.isclose(d_ref, DT * 0.5 * (1 / 0.08 + 1 / 0.4), rel_tol=1e-12)


finite_or_not = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.floats(-1e6, 1e6))


@settings(max_examples=500, deadline=None)
@given(x=st.lists(finite_or_not, min_size=8, max_size=8), u=st.lists(finite_or_not, min_size=2, max_size=2), dt=st.sampled_from([1e-4, 1e-3, 1e-2, 1.0, 100.0]))
def test_no_pressure_state_or_command_leaves_the_safety_limits(x, u, dt):
    plant = ga.ArmPam(ga.Subject())
    pam = ga.PamParams()
    # The step itself refuses non-finite input loudly...
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(u))):
        with pytest.raises(ValueError):
            plant.step(x, u, dt)
    else:
        out = plant.step(x, u, dt)
        assert np.all((out[4:] >= 0.0) & (out[4:] <= 0.8)), out
    # ...and the pressure law underneath never leaves 0-0.8 MPa, NaN and inf included.
    for p, r in zip(x[4:6], u):
        p1 = pam.pressure_step(p, r, dt)[0]
        assert 0.0 <= p1 <= 0.8, (p, r, p1)


def test_models_pickle_round_trip(plant):
    for m in (plant, plant.arm, ga.LinearModel(np.eye(2), np.ones((2, 1))), ga.PamParams(kappa=150.0)):
        m2 = pickle.loads(pickle.dumps(m))
        assert m2 == m and repr(m2) == repr(m)
    x, u = ga.ThrowTask().start_state(), np.array([0.3, 0.2])
    np.testing.assert_array_equal(pickle.loads(pickle.dumps(plant)).step(x, u, DT), plant.step(x, u, DT))

"""The exoskeleton's burden and the robot as built (`goalassist.wearer.robot`): the bladder's
force at 0 MPa, friction, the drawn model errors, the pressure-sensor noise, the switches, and
that a robot held at 0 MPa still gives the no-assist throws bit for bit."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

import goalassist as ga
from goalassist.subject import ExoskeletonLinks
from goalassist.wearer import SimulatedSubject
from goalassist.wearer.robot import PRESSURE_NOISE_BOUND, ROBOT_PARAMETERS, RobotSpec, pressure_noise

NOMINAL = RobotSpec().nominal_pam()
START, RELEASE = (-0.5, 0.35), (0.35, 1.1344640137963142)


def contraction_angle(pam, eps):
    """The joint angle at which `pam` has the raw contraction `eps`."""
    return pam.q0 + (eps - pam.eps0) * pam.l0 / pam.rp


def test_bladder_force_at_zero_pressure_is_the_stated_spring():
    # The source's curve: a rubber tube of axial stiffness K stretched by (eps_p - eps) pulls
    # with K (eps_p - eps); slack once shorter than its unstretched length.
    K, eps_p = NOMINAL.passive_stiffness, NOMINAL.passive_contraction
    for eps in (-0.1, -0.08, -0.06):  # 6 or more widths w into the stretch
        tau = NOMINAL.torque(0.0, contraction_angle(NOMINAL, eps))[0]
        assert tau == pytest.approx(NOMINAL.rp * K * (eps_p - eps), rel=2e-3)
    assert NOMINAL.torque(0.0, contraction_angle(NOMINAL, 0.3))[0] < 1e-9
    # At 0 MPa the old robot is slack everywhere.
    assert ga.PamParams().torque(0.0, -1.0)[0] == 0.0


def test_passive_torque_at_rest_and_at_release():
    arm = ga.ArmPam(ga.Subject(), NOMINAL)
    x = np.zeros(8)
    x[:2] = START
    rest = arm.pam_torques(x)
    x[:2] = RELEASE
    release = arm.pam_torques(x)
    print(f"passive torque at rest {rest} N m, at release {release} N m")
    # Shoulder at rest length: K w ln 2 through the pulley; the elbow is shorter, slack.
    assert rest[0] == pytest.approx(NOMINAL.rp * NOMINAL.passive_stiffness * NOMINAL.passive_width * np.log(2.0), rel=1e-6)
    assert rest[1] < 1e-3 and np.all(release < 1e-4)


def test_friction_derivatives_are_the_differences():
    h = 1e-6
    for p in (0.05, 0.4, 0.75):
        for qd in (-4.0, -0.2, -0.01, 0.0, 0.05, 3.0):
            tau, d_p, d_qd = NOMINAL.friction(p, qd)
            assert tau * qd <= 0.0
            assert d_qd == pytest.approx((NOMINAL.friction(p, qd + h)[0] - NOMINAL.friction(p, qd - h)[0]) / (2 * h), rel=1e-6, abs=1e-9)
            assert d_p == pytest.approx((NOMINAL.friction(p + h, qd)[0] - NOMINAL.friction(p - h, qd)[0]) / (2 * h), rel=1e-6, abs=1e-9)
    # Fast: Coulomb + braid share + viscous.
    braid = NOMINAL.rp * NOMINAL.braid_friction * np.pi * NOMINAL.r0**2 * 1e6 * 0.8
    assert -NOMINAL.friction(0.8, 5.0)[0] == pytest.approx(NOMINAL.joint_coulomb + braid + 5.0 * NOMINAL.joint_viscous, rel=1e-9)


def test_friction_makes_a_free_swing_lose_energy_faster():
    subject = ga.Subject()
    arm = subject.arm()
    (m1, m2), (l1, _), (c1, c2), g = arm.masses, arm.lengths, arm.coms, arm.gravity

    def energy(x):
        qd = x[2:4]
        v = -g * (m1 * c1 * np.cos(x[0]) + m2 * (l1 * np.cos(x[0]) + c2 * np.cos(x[0] + x[1])))
        return 0.5 * qd @ arm.mass_matrix(x[1]) @ qd + v

    x0 = np.array([1.0, 0.3, 0, 0, 0, 0, 0, 0])
    lost = {}
    for name, pam in (("slack", ga.PamParams()), ("built", dataclasses.replace(RobotSpec(overrides={"passive_stiffness": 0.0}), error=0.0).nominal_pam())):
        xs = ga.ArmPam(subject, pam).rollout(x0, np.zeros((1500, 2)), 1e-3)
        lost[name] = energy(x0) - energy(xs[-1])
    print(f"energy lost in 1.5 s: {lost}")
    assert 0 < lost["slack"] < lost["built"] - 0.3


def test_drawn_robots_are_deterministic_per_seed_and_differ_across_seeds():
    spec = RobotSpec()
    a = spec.draw(np.random.default_rng(np.random.SeedSequence(0, spawn_key=(3,))))
    b = SimulatedSubject(0).robot_built
    assert a == b and SimulatedSubject(0).plant.pams == a.pams
    c = SimulatedSubject(1).robot_built
    assert c.pams != a.pams
    for name, (lo_hi) in (("force_gain", 0.15), ("tc_rise", 0.25), ("tc_fall", 0.25), ("friction", 0.5), ("passive_stiffness", 0.5)):
        for f in a.errors[name] + c.errors[name]:
            assert abs(f - 1.0) <= lo_hi
    # Over many robots the factors fill their ranges.
    rng = np.random.default_rng(5)
    gains = np.array([spec.draw(rng).errors["force_gain"] for _ in range(400)]).ravel()
    assert gains.min() < 0.86 and gains.max() > 1.14 and np.all(np.abs(gains - 1) <= 0.15)


def test_the_drawn_robot_moves_no_other_random_stream():
    # The wearer's own draws (parameters) are those of the exact robot's wearer.
    assert SimulatedSubject(2).params == SimulatedSubject(2, robot=RobotSpec(error=0.0)).params


def test_robot_error_zero_is_the_nominal_plant_exactly():
    spec = RobotSpec(error=0.0)
    built = spec.draw(np.random.default_rng(1))
    assert built.pams == spec.nominal_pams() and built.pressure_noise == 0.0
    w = SimulatedSubject(0, robot=spec)
    assert w.plant.pams == spec.nominal_pams()
    run = w.start_throw(1.0, 0)
    assert np.array_equal(run.sample.pressure, run._x[10:12])
    # The old robot: slack PAMs, no friction, the old links.
    old = SimulatedSubject(0, robot=RobotSpec(error=0.0, burden=False))
    assert old.plant.pams == (ga.PamParams(), ga.PamParams()) and old.body.exoskeleton == ExoskeletonLinks()


def test_pressure_noise_has_its_sd_and_never_leaves_the_envelope():
    e = pressure_noise(0.005, np.random.default_rng(0), 200_000)
    assert e.std() == pytest.approx(0.005, rel=0.01) and abs(e.mean()) < 1e-4
    big = pressure_noise(0.05, np.random.default_rng(0), 10_000)
    assert np.abs(big).max() == PRESSURE_NOISE_BOUND  # cut at half the 0.1 MPa tolerance
    assert not pressure_noise(0.0, np.random.default_rng(0), 10).any()


def test_the_sample_reports_noisy_pressures_and_the_plant_the_true_ones():
    w = SimulatedSubject(0)
    run = w.start_throw(1.0, 0)
    errs = []
    for _ in range(400):
        s = run.tick(np.array([0.4, 0.3]))
        errs.append(s.pressure - run._x[10:12])
    errs = np.array(errs)
    assert errs.std() == pytest.approx(w.robot_built.pressure_noise, rel=0.1)
    assert np.abs(errs).max() <= PRESSURE_NOISE_BOUND


@pytest.mark.parametrize("spec", [RobotSpec(), RobotSpec(error=0.0, burden=False)])
def test_a_robot_held_at_zero_pressure_gives_the_no_assist_throw_bit_for_bit(spec):
    class Zero:
        def tick(self, t, emg, q, qd, pressure):
            return np.zeros(2)

    w = SimulatedSubject(0, robot=spec)
    na = w.throw(2.0, 0, learn=False)
    held = w.throw(2.0, 0, assist=Zero(), condition="NA", learn=False)
    assert held.equals(na)


def test_specs_are_checked():
    with pytest.raises(ValueError, match="robot error"):
        RobotSpec(error=-1.0)
    with pytest.raises(ValueError, match="joint_coulomb = 5 is outside"):
        RobotSpec(overrides={"joint_coulomb": 5})
    with pytest.raises(ValueError, match="unknown robot parameter"):
        RobotSpec(overrides={"wingspan": 1})
    with pytest.raises(ValueError, match="robot must be a RobotSpec"):
        SimulatedSubject(0, robot="heavy")
    with pytest.raises(ValueError, match="joint_coulomb"):
        ga.PamParams(joint_coulomb=-0.1)


def test_every_assumption_is_sweepable_and_documented():
    from goalassist.study.config import StudyConfig, check_sweep_value, sweep_parameters

    doc = (Path(__file__).parents[1] / "docs" / "robot.rst").read_text()
    for name, p in ROBOT_PARAMETERS.items():
        assert f"``{name}``" in doc, name
        if p.assumption:
            assert name in sweep_parameters()
            assert check_sweep_value(name, p.value) == p.value
    cfg = StudyConfig(n_subjects=1, throws=2)
    assert cfg.with_parameter("joint_coulomb", 0.6).robot_spec().nominal_pam().joint_coulomb == 0.6
    assert cfg.with_parameter("robot_error", 0.0).robot_spec().error == 0.0
    back = StudyConfig.from_dict(cfg.with_parameter("exo_upper_mass", 1.5).to_dict())
    assert back.robot_spec().links().upper_mass == 1.5


def test_a_robot_sweep_point_reaches_the_banks_and_the_wearer():
    from goalassist.study import StudyConfig
    from goalassist.study.protocol import Setup, subject_seeds

    cfg = StudyConfig(n_subjects=1, throws=2).with_parameter("joint_coulomb", 0.6)
    s = Setup(0, subject_seeds(cfg)[0], cfg)
    assert s.policies[1.0].model.pams[0].joint_coulomb == 0.6  # the nominal robot the bank plans on
    drawn = [p.joint_coulomb for p in s.wearer.plant.pams]
    assert all(0.6 * 0.5 <= c <= 0.6 * 1.5 for c in drawn) and drawn != [0.6, 0.6]  # the robot as built


def test_reproduce_takes_the_robot_error(tmp_path, capsys):
    from goalassist.cli import build_parser, main
    from goalassist.study.commands import _study_config

    args = build_parser().parse_args(["reproduce", "--robot-error", "0"])
    assert _study_config(args, "reproduce", robot_error=args.robot_error).robot_error == 0.0
    assert build_parser().parse_args(["reproduce"]).robot_error == 1.0
    with pytest.raises(SystemExit, match="robot error must be a finite number >= 0"):
        main(["reproduce", "--out", str(tmp_path), "--robot-error", "-1", "--quiet"])


def test_the_noisiest_reading_stays_inside_the_controllers_envelope():
    # A controller fed the worst readings the noise can give (0 - bound, 0.8 + bound MPa) does
    # not fault; one 0.06 MPa further out does (its tolerance is 0.1 MPa).
    s = ga.Subject()
    bank = ga.BlendedPolicy([ga.plan_throw(s, ga.ThrowTask(distance=d)) for d in (1.0, 3.0)])
    wmap = ga.calibrate_weights(bank, s)

    def faults(pressure):
        c = ga.AssistController(bank, goal_model=(np.zeros(12), 2.0), weights=wmap, latency_ms=80, window_ms=30)
        c.tick(0.0, np.full(8, 0.05), np.array([-0.5, 0.35]), np.zeros(2), np.asarray(pressure, dtype=float))
        return c.fault

    b = PRESSURE_NOISE_BOUND
    assert not faults([-b, 0.8 + b]) and not faults([0.8 + b, -b])
    assert faults([-b - 0.06, 0.0]) and faults([0.0, 0.8 + b + 0.06])

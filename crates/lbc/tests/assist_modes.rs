//! The assist modes: `lbc-phase` equals `lbc-clock` on the plan's timing and follows a wearer
//! 30 % faster or slower, or one who pauses and takes another path; `transparent` cancels the robot's own links; every mode keeps the
//! safety contract.

use ilqr::testing::burdened_pam;
use ilqr::{TwoLinkArm, TwoLinkArmParams};
use lbc::testing::{throw_bank, throw_policies};
use lbc::{AssistController, AssistMode, BlendedPolicy, EmgProportional, ExoCompensation, GoalModel, Measurement, Phase, PolicyArrays, PolicyTable, WeightMap};
use nalgebra::{SVector, Vector2};
use proptest::prelude::*;

/// The robot's links of `goalassist.ExoskeletonLinks()` on the default subject's joint axes.
fn exo_links() -> TwoLinkArm {
    TwoLinkArm::new(TwoLinkArmParams { masses: [1.0, 0.6], lengths: [0.3162, 0.34], coms: [0.15, 0.12], inertias: [0.010, 0.004], gravity: ilqr::GRAVITY, damping: [0.0, 0.0] }).unwrap()
}

fn exo() -> ExoCompensation {
    ExoCompensation::new(exo_links(), [burdened_pam(); 2]).unwrap()
}

/// A controller on `bank` whose goal is `goal` m (no EMG dependence), weights 1 m -> policy 0.
fn controller(bank: BlendedPolicy<8, 2>, goal: f64, mode: AssistMode) -> AssistController {
    let model = GoalModel { coef: SVector::zeros(), intercept: goal };
    let map = WeightMap::monotone(vec![1.0, 3.0], vec![0.0, 1.0], 2).unwrap();
    AssistController::new(bank, model, map, lbc::limits::DEFAULT_LATENCY_MS, lbc::limits::DEFAULT_WINDOW_MS).unwrap().with_mode(mode).unwrap()
}

fn myoelectric() -> EmgProportional {
    EmgProportional::new(1.0, [0.8; 2]).unwrap()
}

fn modes() -> [AssistMode; 4] {
    [AssistMode::LbcClock, AssistMode::LbcPhase, AssistMode::Transparent(exo()), AssistMode::EmgProportional(myoelectric())]
}

/// `p` from knot `from` on: a plan whose first knot is already moving, so that the onset test
/// fires on the nominal's own knot 0.
fn from_knot(p: &PolicyTable<8, 2>, from: usize) -> PolicyTable<8, 2> {
    PolicyTable::new(PolicyArrays {
        x: p.states()[from..].to_vec(),
        u: p.controls()[from..].to_vec(),
        feedback: p.feedback()[from..].to_vec(),
        v: p.values()[from..].to_vec(),
        v_x: p.value_gradients()[from..].to_vec(),
        v_xx: p.value_hessians()[from..].to_vec(),
        dt: p.dt(),
    })
    .unwrap()
}

fn at_knot(x: &SVector<f64, 8>) -> Measurement {
    Measurement { emg: SVector::zeros(), q: Vector2::new(x[0], x[1]), qd: Vector2::new(x[2], x[3]), pressure: Vector2::new(x[4], x[5]) }
}

#[test]
fn lbc_phase_is_lbc_clock_exactly_on_the_plans_timing() {
    let full = throw_policies(&[0, 2]);
    let from = (0..full[0].horizon()).find(|&k| full[0].nominal_state(k)[2] > 0.3).unwrap();
    let policies: Vec<_> = full.iter().map(|p| from_knot(p, from)).collect();
    let bank = BlendedPolicy::new(policies, lbc::DEFAULT_TEMPERATURE, throw_bank(1.0).bounds().clone()).unwrap();
    let nominal = bank.policies()[0].states().to_vec();
    let (mut clock, mut phase) = (controller(bank.clone(), 1.0, AssistMode::LbcClock), controller(bank.clone(), 1.0, AssistMode::LbcPhase));
    let mut rest = at_knot(&nominal[0]);
    rest.qd = Vector2::zeros();
    for j in 0..120 {
        assert_eq!(clock.tick(j as f64 * 1e-3, &rest), phase.tick(j as f64 * 1e-3, &rest));
    }
    let n = bank.horizon();
    for k in 0..n + 5 {
        let t = 0.12 + k as f64 * 1e-3;
        let m = at_knot(&nominal[k.min(n)]);
        let (a, b) = (clock.tick(t, &m), phase.tick(t, &m));
        assert_eq!(a, b, "tick {k}");
        assert_eq!(clock.phase(), phase.phase(), "tick {k}");
        if k < n {
            assert_eq!(phase.phase_estimate(), Some((k as f64, 1.0)), "tick {k}");
            assert!(matches!(phase.phase(), Phase::Assisting { step } if step == k));
        }
    }
    assert_eq!(phase.phase(), Phase::PastHorizon);
}

/// The reference path at a real phase `s` (knots), linear between knots.
fn along(xs: &[SVector<f64, 8>], s: f64) -> (Vector2<f64>, Vector2<f64>) {
    let k = (s.floor() as usize).min(xs.len() - 2);
    let f = s - k as f64;
    let x = xs[k] + (xs[k + 1] - xs[k]) * f;
    (Vector2::new(x[0], x[1]), Vector2::new(x[2], x[3]))
}

/// A seeded xorshift generator of standard normal draws (Box-Muller).
struct Normal(u64);

impl Normal {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        ((self.0 >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    fn draw(&mut self) -> f64 {
        let (a, b) = (self.uniform(), self.uniform());
        (-2.0 * a.ln()).sqrt() * (std::f64::consts::TAU * b).cos()
    }
}

/// The phase error (knots = ms) at the last tick before the true release, when the measured arm
/// runs the 1 m nominal `c` times as fast as planned, with angle and velocity noise; and the
/// clock mode's error on the same throw.
fn release_errors(c: f64, seed: u64, angle_sd: f64, velocity_sd: f64) -> (f64, f64) {
    let bank = throw_bank(lbc::DEFAULT_TEMPERATURE);
    let xs = bank.policies()[0].states().to_vec();
    let n = bank.horizon() as f64;
    let mut ctrl = controller(bank.clone(), 1.0, AssistMode::LbcPhase);
    let mut r = Normal(0x9E37_79B9_7F4A_7C15 ^ (seed + 1).wrapping_mul(0xBF58_476D_1CE4_E5B9));
    let (mut onset, mut last) = (None, (0.0, 0.0));
    let rest = 200;
    let mut j = 0usize;
    loop {
        let s_true = if j < rest { 0.0 } else { c * (j - rest) as f64 };
        if s_true > n {
            break;
        }
        let (q, qd) = along(&xs, s_true);
        let noisy = Measurement {
            emg: SVector::zeros(),
            q: q + Vector2::new(r.draw(), r.draw()) * angle_sd,
            // Velocity noise once the arm moves (at rest it would be a false start: 0.3 rad/s
            // of noise passes the 0.2 rad/s onset test).
            qd: qd * c + Vector2::new(r.draw(), r.draw()) * if j < rest { 0.0 } else { velocity_sd },
            pressure: Vector2::new(0.1, 0.1),
        };
        ctrl.tick(j as f64 * 1e-3, &noisy);
        assert!(ctrl.fault().is_none(), "{:?}", ctrl.fault());
        if onset.is_none() && ctrl.phase_estimate().is_some() {
            onset = Some(j);
        }
        if let (Some(j0), Some((s, _))) = (onset, ctrl.phase_estimate()) {
            last = ((s - s_true).abs(), (j - j0) as f64 - s_true);
        }
        j += 1;
    }
    (last.0, last.1.abs())
}

/// Bound on the phase error at release (knots = ms) over 0.7-1.3 times the plan's speed, with
/// angle noise of 0.005 rad (SD; more and the controller's continuity check of 0.05 rad faults)
/// and velocity noise of 0.3 rad/s per sample.
const RELEASE_PHASE_BOUND: f64 = 1.0;

#[test]
fn lbc_phase_follows_a_wearer_faster_or_slower_than_the_plan() {
    for &c in &[0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.3] {
        for seed in 0..3 {
            let (phase, clock) = release_errors(c, seed, 0.005, 0.3);
            println!("speed {c}: phase error at release {phase:.2} ms, clock {clock:.1} ms");
            assert!(phase < RELEASE_PHASE_BOUND, "speed {c}, seed {seed}: {phase} knots off at release");
            // The clock counts ticks from the onset: 30 % fast, it is far behind at release.
            if c == 1.3 {
                assert!(clock > 20.0 * RELEASE_PHASE_BOUND, "speed {c}: the clock is only {clock} ms off");
            }
        }
    }
}

/// The phase error (knots = ms) at the last tick before the true release for a wearer unlike
/// the plan: the onset's first 15 knots on time, then 100 ms still, then the rest of the
/// 1 m nominal at 1.3 times its speed, with the elbow `elbow_off` rad off the nominal's path in
/// the middle of the throw (`elbow_off sin(pi s / N)`); velocities are the path's own.
fn pause_and_hurry_error(elbow_off: f64) -> f64 {
    let bank = throw_bank(lbc::DEFAULT_TEMPERATURE);
    let xs = bank.policies()[0].states().to_vec();
    let n = bank.horizon() as f64;
    let mut ctrl = controller(bank.clone(), 1.0, AssistMode::LbcPhase);
    let (rest, go, hold, fast) = (200usize, 15.0, 100usize, 1.3);
    // The true phase at tick j and its rate.
    let truth = |j: usize| -> (f64, f64) {
        if j < rest {
            (0.0, 0.0)
        } else if ((j - rest) as f64) < go {
            ((j - rest) as f64, 1.0)
        } else if j - rest < go as usize + hold {
            (go, 0.0)
        } else {
            (go + fast * (j - rest - go as usize - hold) as f64, fast)
        }
    };
    let bend = |s: f64| elbow_off * (std::f64::consts::PI * s / n).sin();
    let bend_rate = |s: f64| elbow_off * std::f64::consts::PI / n * (std::f64::consts::PI * s / n).cos() / bank.dt();
    let mut last = f64::NAN;
    for j in 0.. {
        let (s, rate) = truth(j);
        if s > n {
            break;
        }
        let (q, qd) = along(&xs, s);
        let m = Measurement {
            emg: SVector::zeros(),
            q: q + Vector2::new(0.0, bend(s)),
            qd: (qd + Vector2::new(0.0, bend_rate(s))) * rate,
            pressure: Vector2::new(0.1, 0.1),
        };
        ctrl.tick(j as f64 * 1e-3, &m);
        assert!(ctrl.fault().is_none(), "{:?}", ctrl.fault());
        if let Some((estimate, _)) = ctrl.phase_estimate() {
            last = (estimate - s).abs();
        }
    }
    last
}

/// A wearer who starts, stops for 100 ms and then hurries (30 % fast) along an elbow path 0.15
/// or 0.3 rad off the plan's: the phase is found again by the release. (The earlier estimator,
/// an extended Kalman filter linearised at its prediction with the velocities among its
/// measurements, was 7 knots off here at 0.15 rad; on the tour's simulated wearer its phase
/// stalled and stood near 200 of 400 knots at the release.)
#[test]
fn lbc_phase_finds_a_wearer_who_pauses_hurries_and_takes_another_path() {
    for off in [0.0, 0.15, 0.3] {
        let e = pause_and_hurry_error(off);
        println!("elbow {off} rad off: phase error at release {e:.2} knots");
        assert!(e < 3.0, "elbow {off} rad off: {e} knots off at release");
    }
}

/// A smooth test motion inside the throw's range: 1 Hz, 0.6 rad at the shoulder, 0.4 at the elbow.
fn motion(t: f64) -> (Vector2<f64>, Vector2<f64>, Vector2<f64>) {
    let w = std::f64::consts::TAU;
    let (a, b) = (0.6, 0.4);
    let q = Vector2::new(0.3 + a * (w * t).sin(), 1.0 + b * (w * t + 0.7).sin());
    let qd = Vector2::new(a * w * (w * t).cos(), b * w * (w * t + 0.7).cos());
    let qdd = Vector2::new(-a * w * w * (w * t).sin(), -b * w * w * (w * t + 0.7).sin());
    (q, qd, qdd)
}

#[test]
fn transparency_inverts_the_links_inverse_dynamics_exactly_where_a_pam_can_pull() {
    // With the true acceleration, the PAM torque at the commanded pressure drives the robot's
    // links alone along the motion: its forward dynamics gives back the motion's acceleration.
    let e = exo();
    let links = exo_links();
    let mut pulled = 0;
    for i in 0..2000 {
        let (q, qd, qdd) = motion(i as f64 * 1e-3);
        let p = e.pressures(&q, &qd, &qdd);
        let tau = Vector2::new(e.pam_torque(0, p[0], q[0], qd[0]), e.pam_torque(1, p[1], q[1], qd[1]));
        let need = links.mass_matrix(q[1]) * (qdd - links.forward_dynamics(&q, &qd, &Vector2::zeros()));
        for j in 0..2 {
            if p[j] > 0.0 && p[j] < 0.8 {
                pulled += 1;
                assert!((tau[j] - need[j]).abs() < 1e-9 * need[j].abs().max(1.0), "t {i} ms joint {j}: {} vs {}", tau[j], need[j]);
            } else if p[j] == 0.0 {
                // Exactly 0 MPa only where the links need less than the PAM gives at 0 MPa.
                assert!(need[j] <= e.pam_torque(j, 0.0, q[j], qd[j]) + 1e-12, "t {i} ms joint {j}");
            }
        }
        let a = links.forward_dynamics(&q, &qd, &tau);
        if p.iter().all(|&v| v > 0.0 && v < 0.8) {
            assert!((a - qdd).amax() < 1e-6, "t {i} ms: {a:?} vs {qdd:?}");
        }
    }
    assert!(pulled > 1000, "{pulled}");
}

#[test]
fn transparent_controller_cancels_the_links_torque_within_the_acceleration_filters_lag() {
    // The controller differentiates the measured velocities; on the 1 Hz motion its residual
    // torque is within 10 % of the links' peak inertial torque `|M_e| A` (A the acceleration
    // amplitudes): the 10 ms low-pass and the half-tick of the backward difference lag a 1 Hz
    // acceleration by 0.066 rad of phase, an error of 6.6 % of its amplitude.
    let w = std::f64::consts::TAU;
    let amplitude = [0.6 * w * w, 0.4 * w * w];
    let e = exo();
    let mut c = controller(throw_bank(1.0), 2.0, AssistMode::Transparent(e));
    let mut worst = 0.0f64;
    for i in 0..2000 {
        let t = i as f64 * 1e-3;
        let (q, qd, qdd) = motion(t);
        let u = *c.tick(t, &Measurement { emg: SVector::zeros(), q, qd, pressure: Vector2::new(0.2, 0.2) }).value();
        assert_eq!(c.phase(), Phase::Compensating);
        if i < 100 {
            continue; // the filter's start
        }
        let need = e.link_torque(&q, &qd, &qdd);
        let m = exo_links().mass_matrix(q[1]);
        let peak_inertial = Vector2::new(m[(0, 0)] * amplitude[0] + m[(0, 1)].abs() * amplitude[1], m[(1, 0)].abs() * amplitude[0] + m[(1, 1)] * amplitude[1]);
        for j in 0..2 {
            if u[j] > 0.0 && u[j] < 0.8 {
                let residual = (e.pam_torque(j, u[j], q[j], qd[j]) - need[j]).abs();
                worst = worst.max(residual / (0.1 * peak_inertial[j]));
            }
        }
    }
    println!("worst residual: {worst:.3} of the tolerance");
    assert!(worst < 1.0, "worst residual {worst} of the tolerance");
}

#[test]
fn transparent_vents_where_a_pam_cannot_help_and_saturates_at_the_limit() {
    let e = exo();
    let z = Vector2::zeros();
    // The start posture, arm behind the body: gravity pulls the links into flexion, the links
    // need an extension torque a flexor PAM cannot give: exactly 0 MPa on both joints.
    assert_eq!(e.pressures(&Vector2::new(-0.5, 0.35), &z, &z), Vector2::zeros());
    // Hanging straight down, still: no gravity torque at the shoulder, nothing to compensate.
    assert_eq!(e.pressures(&Vector2::new(0.0, 0.0), &z, &z), Vector2::zeros());
    // Braking hard (qdd << 0): the wrong sign, 0 MPa.
    assert_eq!(e.pressures(&Vector2::new(0.5, 1.0), &Vector2::new(5.0, 5.0), &Vector2::new(-200.0, -200.0)), Vector2::zeros());
    // The arm raised and held: a positive pressure whose torque is the links' gravity torque.
    let q = Vector2::new(0.35, 1.13);
    let p = e.pressures(&q, &z, &z);
    assert!(p.iter().all(|&v| v > 0.0 && v < 0.8), "{p:?}");
    let g = e.link_torque(&q, &z, &z);
    assert!((e.pam_torque(0, p[0], q[0], 0.0) - g[0]).abs() < 1e-9 && g[0] > 1.0, "{g:?}");
    // An acceleration no PAM can follow: clamped at 0.8 MPa.
    assert_eq!(e.pressures(&q, &z, &Vector2::new(1e4, 1e4)), Vector2::repeat(0.8));
}

#[test]
fn emg_proportional_follows_the_agonists_from_the_first_tick() {
    let law = myoelectric();
    let mut c = controller(throw_bank(1.0), 2.0, AssistMode::EmgProportional(law));
    assert_eq!(c.mode().as_str(), "emg-proportional");
    assert_eq!(*c.planned_max(), Vector2::repeat(0.8));
    // A burst of the shoulder flexors, then of the elbow flexors; the arm at rest (no onset).
    for j in 0..200 {
        let level = 0.6 * (std::f64::consts::PI * j as f64 / 200.0).sin();
        let mut emg = SVector::zeros();
        if j < 100 {
            (emg[0], emg[2]) = (level, level);
        } else {
            (emg[3], emg[5], emg[6]) = (level, level, level);
        }
        let m = Measurement { emg, q: Vector2::new(-0.5, 0.35), qd: Vector2::zeros(), pressure: Vector2::zeros() };
        let u = *c.tick(j as f64 * 1e-3, &m).value();
        assert_eq!(c.phase(), Phase::FollowingEmg);
        assert_eq!(u, Vector2::from(law.pressures(&emg)), "tick {j}");
        let expected = (0.8 * (level - lbc::myoelectric::THRESHOLD) / (1.0 - lbc::myoelectric::THRESHOLD)).max(0.0);
        let (active, idle) = if j < 100 { (u[0], u[1]) } else { (u[1], u[0]) };
        assert!((active - expected).abs() < 1e-12 && idle == 0.0, "tick {j}: {u:?}");
    }
    assert_eq!(c.goal_estimate(), None);
}

#[test]
fn every_mode_ramps_to_zero_after_the_release_and_vents_on_a_fault() {
    for mode in modes() {
        let mut c = controller(throw_bank(1.0), 2.0, mode);
        // EMG at 50 % of MVC: the emg-proportional PAMs are at 0.38 MPa when the ball leaves.
        let moving = Measurement { emg: SVector::repeat(0.5), q: Vector2::new(0.35, 1.13), qd: Vector2::new(0.5, 0.0), pressure: Vector2::new(0.1, 0.1) };
        for j in 0..100 {
            c.tick(j as f64 * 1e-3, &moving);
        }
        c.release(0.1);
        let mut last = f64::INFINITY;
        for j in 100..200 {
            let u = *c.tick(j as f64 * 1e-3, &moving).value();
            assert!(u.iter().all(|v| (0.0..=0.8).contains(v)));
            assert!(u.max() <= last + 1e-15, "{} tick {j}: the ramp rose", mode.as_str());
            last = u.max();
            if j >= 151 {
                assert_eq!(u, Vector2::zeros(), "{} tick {j}", mode.as_str());
            }
        }
        assert_eq!(c.phase(), Phase::Released);
        c.reset();
        c.tick(0.0, &moving);
        let mut bad = moving;
        bad.qd[0] = f64::NAN;
        assert_eq!(*c.tick(0.001, &bad).value(), Vector2::zeros());
        assert!(c.fault().is_some(), "{}", mode.as_str());
        assert_eq!(*c.tick(0.002, &moving).value(), Vector2::zeros());
    }
}

fn wild() -> impl Strategy<Value = f64> {
    prop_oneof![4 => -2.0..2.0f64, 1 => Just(f64::NAN), 1 => Just(f64::INFINITY), 1 => -1e300..1e300f64, 1 => Just(0.21), 2 => 0.0..30.0f64]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    #[test]
    fn every_mode_commands_inside_the_limits(mode in 0usize..4, ticks in prop::collection::vec((wild(), prop::array::uniform2(wild()), prop::array::uniform2(wild()), wild(), wild()), 1..200)) {
        let mut c = controller(throw_bank(1.0), 2.0, modes()[mode]);
        for (j, (release, q, qd, p, e)) in ticks.iter().enumerate() {
            let m = Measurement { emg: SVector::repeat(*e), q: Vector2::from(*q), qd: Vector2::from(*qd), pressure: Vector2::repeat(*p) };
            let t = j as f64 * 1e-3;
            if *release > 1.9 {
                c.release(t);
            }
            let u = *c.tick(t, &m).value();
            prop_assert!(u.iter().all(|v| v.is_finite() && (0.0..=0.8).contains(v)), "{u:?}");
            if !(q.iter().chain(qd.iter()).all(|v| v.is_finite()) && p.is_finite() && e.is_finite()) {
                prop_assert!(c.fault().is_some());
                prop_assert_eq!(u, Vector2::zeros());
            }
        }
    }
}

#[test]
fn transparent_needs_two_pam_commands() {
    // The bank's command has two entries here, so the mode is accepted; its name is reported.
    let c = controller(throw_bank(1.0), 2.0, AssistMode::Transparent(exo()));
    assert_eq!(c.mode().as_str(), "transparent");
    assert_eq!(*c.planned_max(), Vector2::repeat(0.8));
}

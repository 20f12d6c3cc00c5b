//! EMG that arrives after the robot sample it belongs to: the live loop ticks with a
//! placeholder and fills the true envelopes in with `revise_emg` before the onset averages
//! them. The result must be the controller that saw the true EMG at every tick.

use lbc::testing::throw_bank;
use lbc::{AssistController, GoalModel, LateEmg, Measurement, Phase, WeightMap};
use nalgebra::{SVector, Vector2};

fn controller() -> AssistController {
    let goal = GoalModel { coef: SVector::<f64, 12>::from_fn(|i, _| if i < 8 { 1.5 + 0.1 * i as f64 } else { 0.05 }), intercept: 0.4 };
    let map = WeightMap::monotone(vec![1.0, 3.0], vec![0.0, 1.0], 2).unwrap();
    AssistController::new(throw_bank(1e3), goal, map, 80.0, 30.0).unwrap()
}

/// Tick `j` of a throw: EMG rising with time, shoulder moving from tick 150 on.
fn sample(j: usize) -> Measurement {
    let t = j as f64;
    Measurement {
        emg: SVector::from_fn(|i, _| 0.02 + 1e-3 * t * (1.0 + i as f64) + 0.01 * (0.37 * t + i as f64).sin().abs()),
        q: Vector2::new(-0.5 + if j > 150 { 1e-3 * (t - 150.0) } else { 0.0 }, 0.35),
        qd: Vector2::new(if j >= 150 { 0.5 } else { 0.0 }, 0.0),
        pressure: Vector2::new(0.05, 0.02),
    }
}

#[test]
fn late_emg_filled_in_gives_the_controller_that_saw_it_on_time() {
    let mut on_time = controller();
    let mut late = controller();
    let lag = 7; // every tick's EMG arrives 7 ticks later (the last 7 never do)
    for j in 0..400 {
        let t = j as f64 * 1e-3;
        let u_true = on_time.tick(t, &sample(j));
        let mut m = sample(j);
        m.emg = SVector::repeat(0.5); // a placeholder the command never depends on
        let u_late = late.tick(t, &m);
        assert_eq!(u_true, u_late, "tick {j}");
        if j >= lag {
            late.revise_emg(lag, &sample(j - lag).emg).unwrap();
        }
    }
    assert_eq!(on_time.phase(), late.phase());
    assert!(matches!(on_time.phase(), Phase::Assisting { .. }));
    assert_eq!(on_time.goal_estimate(), late.goal_estimate());
    assert_eq!(on_time.weights(), late.weights());
}

#[test]
fn emg_the_onset_has_averaged_cannot_be_revised() {
    let mut c = controller();
    for j in 0..=150 {
        c.tick(j as f64 * 1e-3, &sample(j));
    }
    assert_eq!(c.phase(), Phase::Assisting { step: 0 });
    // The onset (tick 150) averaged ticks 41..=70 (latency 80, window 30): those are used,
    // the younger ones are not (and stay revisable, to no effect on this trial).
    assert_eq!(c.revise_emg(80, &sample(70).emg), Err(LateEmg::AlreadyUsed));
    assert_eq!(c.revise_emg(109, &sample(41).emg), Err(LateEmg::AlreadyUsed));
    assert_eq!(c.revise_emg(79, &sample(71).emg), Ok(()));
    assert_eq!(c.revise_emg(110, &sample(40).emg), Ok(()));
    // Older than the history, or from before a reset: not there to revise.
    assert_eq!(c.revise_emg(111, &sample(39).emg), Err(LateEmg::NotInHistory));
    c.reset();
    assert_eq!(c.revise_emg(0, &sample(0).emg), Err(LateEmg::NotInHistory));
    c.tick(0.0, &sample(0));
    assert_eq!(c.revise_emg(0, &sample(0).emg), Ok(()));
}

#[test]
fn a_non_finite_late_envelope_faults_and_vents() {
    let mut c = controller();
    for j in 0..10 {
        c.tick(j as f64 * 1e-3, &sample(j));
    }
    let mut bad = sample(5).emg;
    bad[3] = f64::NAN;
    assert_eq!(c.revise_emg(4, &bad), Ok(()));
    assert_eq!(c.fault().map(|f| f.as_str()), Some("non-finite input"));
    assert_eq!(c.tick(0.011, &sample(11)).value().amax(), 0.0);
}

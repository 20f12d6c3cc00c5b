//! The goal estimate refined during the movement: the estimates are the models' maps of the
//! onset's and the latest window's features, the weights follow them no faster than the cap,
//! and a controller without refinement is the one it was.

use lbc::refinement::RefinedModel;
use lbc::testing::throw_bank;
use lbc::{AssistController, GoalModel, Measurement, Phase, Refinement, WeightMap};
use nalgebra::{SVector, Vector2};

const ONSET: usize = 150;

fn goal() -> GoalModel {
    GoalModel { coef: SVector::from_fn(|i, _| if i < 8 { 0.01 * (1.0 + 0.1 * i as f64) } else { 0.005 }), intercept: 1.1 }
}

fn map() -> WeightMap {
    WeightMap::monotone(vec![1.0, 3.0], vec![0.0, 1.0], 2).unwrap()
}

/// Tick `j`: EMG rising with time, the shoulder moving from tick `ONSET` on.
fn sample(j: usize) -> Measurement {
    let t = j as f64;
    let moving = j >= ONSET;
    Measurement {
        emg: SVector::from_fn(|i, _| 0.02 + 1e-3 * t * (1.0 + i as f64) + 0.01 * (0.37 * t + i as f64).sin().abs()),
        q: Vector2::new(-0.5 + if moving { 1e-3 * (t - ONSET as f64) } else { 0.0 }, 0.35),
        qd: Vector2::new(if moving { 1.0 } else { 0.0 }, 0.0),
        pressure: Vector2::new(0.05, 0.02),
    }
}

/// Models that move the estimate from about 1.1 m to 2.8 m: the recent window's EMG matters more and more.
fn models(n: usize) -> Vec<RefinedModel> {
    (0..n)
        .map(|j| {
            let w = (j + 1) as f64 / n as f64;
            RefinedModel { onset: goal().coef * (1.0 - w), recent: SVector::from_fn(|i, _| if i < 8 { 0.01 * w } else { 0.0 }), intercept: 1.1 + 1.6 * w }
        })
        .collect()
}

fn mean(lo: usize, hi: usize) -> SVector<f64, 12> {
    let mut out = SVector::<f64, 12>::zeros();
    for j in lo..=hi {
        let m = sample(j);
        out += SVector::<f64, 12>::from_iterator(m.emg.iter().chain(m.q.iter()).chain(m.qd.iter()).copied());
    }
    out / (hi - lo + 1) as f64
}

#[test]
fn each_refined_estimate_is_its_models_map_of_the_two_windows() {
    let n = 8;
    let refinement = Refinement::new(models(n), 10.0, 1e9).unwrap();
    let mut c = AssistController::new(throw_bank(1e3), goal(), map(), 80.0, 30.0).unwrap().with_refinement(refinement).unwrap();
    let onset_psi = mean(ONSET - 80 - 29, ONSET - 80);
    let onset_goal = goal().coef.dot(&onset_psi) + goal().intercept;
    for j in 0..=ONSET + 200 {
        c.tick(j as f64 * 1e-3, &sample(j));
        if j < ONSET {
            continue;
        }
        let k = j - ONSET;
        let applied = (k / 10).min(n);
        assert_eq!(c.refinements_applied(), applied, "tick {j}");
        let made = ONSET + 10 * applied; // the tick the newest model fell due
        let read = made - 20; // the latest window ends LAG_MS = 20 ticks before
        let expected = if applied == 0 { onset_goal } else { models(n)[applied - 1].goal(&onset_psi, &mean(read - 29, read)) };
        // The estimate is made at the tick the model falls due and kept until the next.
        let y = c.goal_estimate().unwrap();
        assert!((y - expected).abs() < 1e-12, "tick {j}: {y} vs {expected}");
        // An uncapped rate puts the weights at the estimate's position at once.
        let mut w = [0.0; 2];
        map().weights(y, &mut w);
        assert!((c.weights()[1] - w[1]).abs() < 1e-12, "tick {j}");
    }
    assert!(c.goal_estimate().unwrap() > onset_goal + 0.5, "the models move the estimate");
}

#[test]
fn the_weights_move_no_faster_than_the_cap() {
    let rate = 5.0;
    let refinement = Refinement::new(models(8), 10.0, rate).unwrap();
    let mut c = AssistController::new(throw_bank(1e3), goal(), map(), 80.0, 30.0).unwrap().with_refinement(refinement).unwrap();
    let mut previous: Option<f64> = None;
    let mut moved = 0.0;
    for j in 0..=ONSET + 300 {
        c.tick(j as f64 * 1e-3, &sample(j));
        if !matches!(c.phase(), Phase::Assisting { .. }) {
            continue;
        }
        let w = c.weights()[1];
        if let Some(p) = previous {
            assert!((w - p).abs() <= rate * 1e-3 + 1e-12, "tick {j}: {p} -> {w}");
            moved += (w - p).abs();
        }
        previous = Some(w);
    }
    assert!(moved > 0.3, "the weights did follow the estimate ({moved})");
    // Once the estimate stays, the weights reach its position.
    let mut w = [0.0; 2];
    map().weights(c.goal_estimate().unwrap(), &mut w);
    assert!((c.weights()[1] - w[1]).abs() < 1e-12);
}

#[test]
fn without_refinement_nothing_changes_and_unplanned_modes_refuse_it() {
    let refinement = Refinement::new(models(3), 10.0, 5.0).unwrap();
    let mut plain = AssistController::new(throw_bank(1e3), goal(), map(), 80.0, 30.0).unwrap();
    // A model that repeats the onset estimate: the same commands, bit for bit.
    let same = RefinedModel { onset: goal().coef, recent: SVector::zeros(), intercept: goal().intercept };
    let mut steady = AssistController::new(throw_bank(1e3), goal(), map(), 80.0, 30.0).unwrap().with_refinement(Refinement::new(vec![same; 5], 10.0, 5.0).unwrap()).unwrap();
    for j in 0..=ONSET + 300 {
        let t = j as f64 * 1e-3;
        assert_eq!(plain.tick(t, &sample(j)), steady.tick(t, &sample(j)), "tick {j}");
    }
    let exo = ilqr::testing::default_arm_pam();
    let transparent = lbc::ModeName::Transparent.mode(&exo, Some(*exo.arm()), 1.0).unwrap();
    let c = AssistController::new(throw_bank(1e3), goal(), map(), 80.0, 30.0).unwrap().with_mode(transparent).unwrap();
    assert!(c.with_refinement(refinement).unwrap_err().to_string().contains("refinement"));
}

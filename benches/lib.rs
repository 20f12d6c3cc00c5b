//! Shared set-up for the criterion benches: the default subject's plant, throw problem and
//! throw bank (the numbers `goalassist.Subject()` computes; `tests/test_defaults.py` checks).

pub use ilqr::testing::{default_arm_pam, throw_problem, throw_warm_start, RELEASE_TARGETS};
pub use lbc::testing::throw_bank;

use lbc::{AssistController, AssistMode, ExoCompensation, GoalModel, Measurement, WeightMap};
use nalgebra::{SVector, Vector2};

/// A controller on the 1 m + 3 m bank, with a goal model that reads the EMG level.
pub fn controller() -> AssistController {
    let goal = GoalModel { coef: SVector::<f64, 12>::from_fn(|i, _| if i < 8 { 2.0 } else { 0.0 }), intercept: 1.0 };
    let map = WeightMap::monotone(vec![1.0, 2.0, 3.0], vec![0.0, 0.77, 1.0], 2).expect("valid map");
    AssistController::new(throw_bank(lbc::DEFAULT_TEMPERATURE), goal, map, 80.0, 30.0).expect("valid controller")
}

/// [`controller`] in `mode`: "lbc-clock", "lbc-phase" or "transparent" (the default robot's
/// links, 1.0 + 0.6 kg, on the default subject's axes, with the burdened PAM joints).
pub fn controller_in(mode: &str) -> AssistController {
    let mode = match mode {
        "lbc-clock" => AssistMode::LbcClock,
        "lbc-phase" => AssistMode::LbcPhase,
        _ => {
            let links = ilqr::TwoLinkArm::new(ilqr::TwoLinkArmParams { masses: [1.0, 0.6], lengths: [0.3162, 0.34], coms: [0.15, 0.12], inertias: [0.010, 0.004], gravity: 9.81, damping: [0.0, 0.0] }).expect("valid links");
            AssistMode::Transparent(ExoCompensation::new(links, [ilqr::testing::burdened_pam(); 2]).expect("valid PAMs"))
        }
    };
    controller().with_mode(mode).expect("valid mode")
}

/// A measurement at rest (`moving = false`) or just past the onset.
pub fn measurement(moving: bool) -> Measurement {
    Measurement {
        emg: SVector::repeat(0.06),
        q: Vector2::new(-0.5, 0.35),
        qd: Vector2::new(if moving { 0.5 } else { 0.0 }, 0.0),
        pressure: Vector2::new(0.05, 0.02),
    }
}

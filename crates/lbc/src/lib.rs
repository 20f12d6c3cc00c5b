//! Real-time linear Bellman combination of pre-computed iLQR policies and the assist
//! controller (da Silva, Durand & Popovic 2009; Todorov 2009). Pure Rust: set-up
//! allocates, a tick does fixed-size mat-vecs only.

pub mod bank_io;
pub mod blend;
pub mod command;
pub mod controller;
pub mod envelope;
pub mod error;
pub mod game;
pub mod limits;
pub mod mode_name;
pub mod myoelectric;
pub mod onset;
pub mod phase;
pub mod policy;
pub mod refinement;
#[cfg(feature = "testing")]
pub mod testing;
pub mod transparent;
pub mod weights;

pub use blend::{bank_model, blend_weights, check_bank_weights, BlendedPolicy, DEFAULT_TEMPERATURE, MAX_POLICIES};
pub use command::Command;
pub use controller::{AssistController, AssistMode, Fault, GoalModel, LateEmg, Measurement, Phase, N_EMG, N_FEATURES};
pub use error::Error;
pub use mode_name::ModeName;
pub use myoelectric::EmgProportional;
pub use phase::PhaseEstimator;
pub use policy::{PolicyArrays, PolicyTable};
pub use refinement::{RefinedModel, Refinement};
pub use transparent::{ExoCompensation, PamJoints};
pub use weights::WeightMap;

pub(crate) fn sigmoid(z: f64) -> f64 {
    ilqr::smooth::sigmoid(z)
}

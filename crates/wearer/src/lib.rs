//! The simulated wearer's 1 kHz tick, in pure Rust: late and noisy senses (`sensing`), the
//! state estimate on its internal model (`estimator`), the feedback command (`command`),
//! signal-dependent motor noise (`motor_noise`), surface EMG (`electrodes`), the release of the
//! ball (`release`), on the true plant (`plant`), composed per tick by `throw_run`.
//!
//! The plan (iLQG on the internal model), the random draws and the learning after a throw are
//! the caller's; a throw here is a function of its set-up, and a tick allocates nothing.

pub mod command;
pub mod electrodes;
pub mod error;
pub mod estimator;
pub mod motor_noise;
pub mod normal;
pub mod plant;
pub mod release;
pub mod sensing;
pub mod throw_run;

pub use command::{FeedbackPlan, Slack};
pub use electrodes::Electrodes;
pub use error::Error;
pub use estimator::{DelayedEstimator, EfferenceCopy, InternalModel, SensorNoise, Vision};
pub use motor_noise::MotorNoise;
pub use plant::Plant;
pub use release::{Release, ReleaseBy, ReleasePlane, ReleaseRule};
pub use sensing::DelayLine;
pub use throw_run::{Draws, Records, ThrowRun, ThrowSetup};

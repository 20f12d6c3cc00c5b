//! Refining the goal estimate during the movement.
//!
//! The paper's estimate is made once, at the motion onset, from a window that ends `latency`
//! before it. The movement that follows carries more of the goal (a throw to 3 m accelerates
//! harder than one to 1 m), so a refined estimator keeps estimating: every `every` ticks after
//! the onset, model `j` (due at tick `(j + 1) every`) maps the onset's features `psi_0` and the
//! features of the latest window `psi_t` (the `window` ticks ending [`LAG_MS`] before the current
//! one) to
//!
//! ```text
//! y_j = c0_j . psi_0 + ct_j . psi_t + d_j,
//! ```
//!
//! an affine map of 24 features fitted offline on the training throws at the same tick. After
//! the last model the estimate stays.
//!
//! The weights follow the estimate through its position along the bank, `s = position(y)`
//! ([`crate::WeightMap::position`]), capped in speed: `|ds/dt| <= max_rate` bank positions per
//! second. Without the cap a new estimate would step the weights, and with them the blended
//! command, every `every` ticks. The default, [`DEFAULT_MAX_RATE`] = 5 positions/s, is a full
//! swing between two neighbouring policies in 200 ms: half the plan's movement time and
//! longer than the PAM's 80 ms rise lag, so the reference moves no faster than the air can
//! follow, while one update's error (the estimate is refreshed every 10 ms from windows that
//! share two thirds of their samples) moves the weights by at most 0.05.

use nalgebra::SVector;

use crate::controller::N_FEATURES;
use crate::error::{invalid, Error};

/// How long before the current tick the latest window ends (ms). EMG reaches a live loop on its
/// own connection and in blocks, after the robot sample it belongs to; the loop fills it in
/// later (`AssistController::revise_emg`). Read 20 ms old, the window holds the EMG that was
/// measured, not the placeholder of a tick still waiting for it, as the onset's 80 ms latency
/// does for the onset estimate.
pub const LAG_MS: f64 = 20.0;
/// Ticks (ms at 1 kHz) between two refined estimates, by default.
pub const DEFAULT_EVERY_MS: f64 = 10.0;
/// How fast the weights' bank position may move (positions per second), by default.
pub const DEFAULT_MAX_RATE: f64 = 5.0;
/// Most models a refinement holds (one per update).
pub const MAX_MODELS: usize = 1000;

/// One refined estimate's affine map: on the onset's features and the latest window's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RefinedModel {
    pub onset: SVector<f64, N_FEATURES>,
    pub recent: SVector<f64, N_FEATURES>,
    pub intercept: f64,
}

impl RefinedModel {
    pub fn goal(&self, onset: &SVector<f64, N_FEATURES>, recent: &SVector<f64, N_FEATURES>) -> f64 {
        self.onset.dot(onset) + self.recent.dot(recent) + self.intercept
    }
}

/// The refined estimator: its models in order, how often they are due, the weights' speed cap.
#[derive(Debug, Clone, PartialEq)]
pub struct Refinement {
    models: Vec<RefinedModel>,
    every_ms: f64,
    max_rate: f64,
}

impl Refinement {
    pub fn new(models: Vec<RefinedModel>, every_ms: f64, max_rate: f64) -> Result<Self, Error> {
        if models.is_empty() || models.len() > MAX_MODELS {
            return invalid("refinement", format!("needs 1 to {MAX_MODELS} models, got {}", models.len()));
        }
        if !models.iter().all(|m| m.onset.iter().chain(m.recent.iter()).all(|v| v.is_finite()) && m.intercept.is_finite()) {
            return Err(Error::NonFinite { name: "refinement" });
        }
        if !(every_ms.is_finite() && every_ms > 0.0 && every_ms <= 1000.0) {
            return invalid("refine_every_ms", format!("must be in (0, 1000] ms, got {every_ms}"));
        }
        if !(max_rate.is_finite() && max_rate > 0.0) {
            return invalid("max_weight_rate", format!("must be finite and > 0 (bank positions per second), got {max_rate}"));
        }
        Ok(Self { models, every_ms, max_rate })
    }

    pub fn models(&self) -> &[RefinedModel] {
        &self.models
    }
    pub fn every_ms(&self) -> f64 {
        self.every_ms
    }
    pub fn max_rate(&self) -> f64 {
        self.max_rate
    }

    /// Ticks of length `dt` (s) between updates, at least one.
    pub fn every_ticks(&self, dt: f64) -> usize {
        ((self.every_ms * 1e-3 / dt).round() as usize).max(1)
    }

    /// The newest model due at clock step `k` (`every` ticks apart), if it is newer than the
    /// `applied` ones: the index to apply.
    pub fn due(&self, k: usize, every: usize, applied: usize) -> Option<usize> {
        let due = (k / every).min(self.models.len());
        (due > applied).then(|| due - 1)
    }
}

/// Where the weights are along the bank during one trial, and where the estimate wants them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Drift {
    pub position: f64,
    pub target: f64,
    /// Models applied since the onset.
    pub applied: usize,
    time: f64,
}

impl Drift {
    /// At the onset (time `t`), at the onset estimate's position.
    pub fn start(position: f64, t: f64) -> Self {
        Self { position, target: position, applied: 0, time: t }
    }

    /// The position at time `t`: toward the target by at most `max_rate (t - t_prev)`.
    pub fn advance(&mut self, t: f64, max_rate: f64) -> f64 {
        let step = max_rate * (t - self.time).max(0.0);
        self.position += (self.target - self.position).clamp(-step, step);
        self.time = t;
        self.position
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model(intercept: f64) -> RefinedModel {
        RefinedModel { onset: SVector::zeros(), recent: SVector::zeros(), intercept }
    }

    #[test]
    fn models_fall_due_every_few_ticks_and_a_late_tick_takes_the_newest() {
        let r = Refinement::new(vec![model(1.0), model(2.0), model(3.0)], 10.0, 5.0).unwrap();
        let every = r.every_ticks(1e-3);
        assert_eq!(every, 10);
        assert_eq!(r.due(9, every, 0), None);
        assert_eq!(r.due(10, every, 0), Some(0));
        assert_eq!(r.due(10, every, 1), None);
        assert_eq!(r.due(35, every, 1), Some(2), "a skipped update is not replayed");
        assert_eq!(r.due(500, every, 3), None, "after the last model the estimate stays");
    }

    #[test]
    fn the_position_moves_at_most_at_the_capped_rate() {
        let mut d = Drift::start(0.0, 0.0);
        d.target = 1.0;
        assert!((d.advance(0.01, 5.0) - 0.05).abs() < 1e-15);
        assert!((d.advance(0.1, 5.0) - 0.5).abs() < 1e-12);
        assert_eq!(d.advance(1.0, 5.0), 1.0, "it stops at the target");
        d.target = 0.8;
        assert!((d.advance(1.01, 5.0) - 0.95).abs() < 1e-12);
        assert!((d.advance(1.01, 5.0) - 0.95).abs() < 1e-12, "no time, no move");
    }

    #[test]
    fn bad_settings_are_refused_by_name() {
        let err = |r: Result<Refinement, Error>| r.unwrap_err().to_string();
        assert!(err(Refinement::new(vec![], 10.0, 5.0)).contains("refinement"));
        assert!(err(Refinement::new(vec![model(f64::NAN)], 10.0, 5.0)).contains("refinement"));
        assert!(err(Refinement::new(vec![model(1.0)], 0.0, 5.0)).contains("refine_every_ms"));
        assert!(err(Refinement::new(vec![model(1.0)], 10.0, f64::INFINITY)).contains("max_weight_rate"));
    }
}

//! Motion onset: the first sample at which the shoulder velocity exceeds a threshold
//! (0.2 rad/s in the paper, chosen because the shoulder leads the elbow in this throw).

pub const DEFAULT_ONSET_THRESHOLD: f64 = 0.2;

/// Index of the first `qd1 > threshold`, if any.
pub fn motion_onset(shoulder_velocity: &[f64], threshold: f64) -> Option<usize> {
    shoulder_velocity.iter().position(|&v| v > threshold)
}

//! Documented maxima of the controller's durations and the physical envelope of the states
//! it acts on. Durations are checked before the history buffer is allocated; a tick whose
//! measurement leaves the envelope latches a fault and vents (0 MPa) rather than obeying a
//! state no arm can be in.
//!
//! Envelope (the throw's joint range, with a margin for sensor offsets and overshoot):
//! `q1 in [-1.2, 2.6]`, `q2 in [0.1, 2.4]` rad, each widened by [`JOINT_MARGIN`];
//! `|qd_j| <= MAX_JOINT_SPEED` (a fast human throw peaks near 15-20 rad/s at the elbow);
//! pressures in `[0, 0.8]` MPa widened by [`PRESSURE_TOLERANCE`] (sensor offset and noise).
//!
//! Continuity between two samples `h` s apart: with `|qdd| <= MAX_JOINT_ACCEL`, the angle
//! travelled differs from the trapezoid of the two reported velocities by at most
//! `A h^2 / 4` (the velocity can bulge above the straight line between its ends by at most
//! `A h / 2` at mid-interval); a sample whose angle moved further than that from the
//! trapezoid, plus [`JOINT_JUMP_TOLERANCE`] for sensor noise and velocity filtering, is a
//! jump no arm makes ([`joint_jump`]). At 1 kHz the bound is 0.05 rad; a 1 rad jump with a
//! reported velocity of 0 breaks it twenty times over.

use crate::error::{invalid, Error};

/// Longest feature latency before the onset (ms). EMG leads the movement by 50-150 ms;
/// two seconds is far beyond any physiological value.
pub const MAX_LATENCY_MS: f64 = 2000.0;
/// Longest feature window (ms).
pub const MAX_WINDOW_MS: f64 = 2000.0;
/// The controller's defaults that interfaces show in their signatures, each written once,
/// here, as a literal (Python reads a compiled signature's defaults only when they are
/// literals): `lbc::signature_defaults!(cb!(args))` is
/// `cb! { (args) latency_ms = 80.0, window_ms = 30.0, mode = "lbc-clock" }`: the feature
/// window of the goal estimate, `window_ms` long and ending `latency_ms` before the onset,
/// and the paper's assist mode. [`DEFAULT_LATENCY_MS`], [`DEFAULT_WINDOW_MS`] and
/// [`DEFAULT_MODE`] are made from it.
#[macro_export]
macro_rules! signature_defaults {
    ($cb:ident ! ($($args:tt)*)) => {
        $cb! { ($($args)*) latency_ms = 80.0, window_ms = 30.0, mode = "lbc-clock" }
    };
}

macro_rules! define_defaults {
    (() latency_ms = $latency:literal, window_ms = $window:literal, mode = $mode:literal) => {
        /// Default feature latency before the onset (ms).
        pub const DEFAULT_LATENCY_MS: f64 = $latency;
        /// Default feature window (ms).
        pub const DEFAULT_WINDOW_MS: f64 = $window;
        /// Default assist mode (the name of [`crate::AssistMode::LbcClock`]).
        pub const DEFAULT_MODE: &str = $mode;
    };
}

signature_defaults!(define_defaults!());

/// Longest history (latency + window) in ticks: 12 features x 8 bytes x 100 000 = 9.6 MB.
pub const MAX_HISTORY_TICKS: usize = 100_000;

/// Joint range of the throw (rad): `[q1_min, q2_min]`, `[q1_max, q2_max]`.
pub const JOINT_MIN: [f64; 2] = [-1.2, 0.1];
pub const JOINT_MAX: [f64; 2] = [2.6, 2.4];
/// How far past the joint range a measured angle may be (rad) before it is impossible.
pub const JOINT_MARGIN: f64 = 0.5;
/// Largest joint speed (rad/s) taken as physical.
pub const MAX_JOINT_SPEED: f64 = 30.0;
/// Largest joint acceleration (rad/s^2) taken as physical: reaching [`MAX_JOINT_SPEED`] from
/// rest in 10 ms. Assumption: above the few hundred rad/s^2 of fast goal-directed arm
/// movements, below the impulsive accelerations of an impact.
pub const MAX_JOINT_ACCEL: f64 = 3000.0;
/// Angle tolerance of the continuity check (rad): encoder noise and the lag of a filtered
/// velocity over one sample (20 rad/s of velocity error for 1 ms is 0.02 rad). Assumption.
pub const JOINT_JUMP_TOLERANCE: f64 = 0.05;
/// Pressure sensor tolerance around `[0, 0.8]` MPa.
pub const PRESSURE_TOLERANCE: f64 = 0.1;
/// The actuator's pressure range is `[0, PRESSURE_MAX]` MPa (its home is the PAM model's).
pub use ilqr::models::pam::PRESSURE_MAX;

/// Which envelope bound a measurement broke (joint index 0 = shoulder, 1 = elbow).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Violation {
    JointAngle(usize),
    JointSpeed(usize),
    Pressure(usize),
}

impl Violation {
    pub fn as_str(&self) -> &'static str {
        match self {
            Violation::JointAngle(0) => "q1 outside the joint range",
            Violation::JointAngle(_) => "q2 outside the joint range",
            Violation::JointSpeed(0) => "qd1 above the joint speed limit",
            Violation::JointSpeed(_) => "qd2 above the joint speed limit",
            Violation::Pressure(0) => "pressure 1 outside 0-0.8 MPa",
            Violation::Pressure(_) => "pressure 2 outside 0-0.8 MPa",
        }
    }
}

/// The first envelope bound `q`, `qd`, `pressure` break, if any (finite inputs).
pub fn envelope_violation(q: &[f64; 2], qd: &[f64; 2], pressure: &[f64; 2]) -> Option<Violation> {
    for j in 0..2 {
        if !(q[j] >= JOINT_MIN[j] - JOINT_MARGIN && q[j] <= JOINT_MAX[j] + JOINT_MARGIN) {
            return Some(Violation::JointAngle(j));
        }
        if !(qd[j].abs() <= MAX_JOINT_SPEED) {
            return Some(Violation::JointSpeed(j));
        }
    }
    (0..2).find(|&j| !(pressure[j] >= -PRESSURE_TOLERANCE && pressure[j] <= PRESSURE_MAX + PRESSURE_TOLERANCE)).map(Violation::Pressure)
}

/// Largest physical distance (rad) of an angle from the trapezoid of its velocities over `h` s.
pub fn jump_bound(h: f64) -> f64 {
    MAX_JOINT_ACCEL * h * h / 4.0 + JOINT_JUMP_TOLERANCE
}

/// The first joint whose angle went from `q0` (velocity `qd0`) to `q1` (velocity `qd1`) in
/// `h` s further than [`jump_bound`] from the trapezoid `h (qd0 + qd1) / 2`, if any
/// (0 = shoulder, 1 = elbow).
pub fn joint_jump(h: f64, q0: &[f64; 2], qd0: &[f64; 2], q1: &[f64; 2], qd1: &[f64; 2]) -> Option<usize> {
    let bound = jump_bound(h);
    (0..2).find(|&j| !((q1[j] - q0[j] - 0.5 * h * (qd0[j] + qd1[j])).abs() <= bound))
}

/// `latency_ms` in `[0, MAX_LATENCY_MS]` and `window_ms` in `(0, MAX_WINDOW_MS]`, converted to
/// ticks of `dt` (s), with the history they need no longer than [`MAX_HISTORY_TICKS`].
pub fn check_durations(latency_ms: f64, window_ms: f64, dt: f64) -> Result<(usize, usize), Error> {
    if !(latency_ms.is_finite() && (0.0..=MAX_LATENCY_MS).contains(&latency_ms)) {
        return invalid("latency_ms", format!("must be in [0, {MAX_LATENCY_MS}] ms, got {latency_ms}"));
    }
    if !(window_ms.is_finite() && window_ms > 0.0 && window_ms <= MAX_WINDOW_MS) {
        return invalid("window_ms", format!("must be in (0, {MAX_WINDOW_MS}] ms, got {window_ms}"));
    }
    let dt_ms = dt * 1e3;
    let (lat, win) = ((latency_ms / dt_ms).round(), (window_ms / dt_ms).round().max(1.0));
    if !(lat + win < MAX_HISTORY_TICKS as f64) {
        return invalid("latency_ms", format!("latency + window = {} ticks of {dt_ms} ms, more than the {MAX_HISTORY_TICKS}-tick history limit", lat + win));
    }
    Ok((lat as usize, win as usize))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn envelope_and_durations() {
        assert_eq!(envelope_violation(&[0.0, 1.0], &[1.0, -1.0], &[0.2, 0.8]), None);
        assert_eq!(envelope_violation(&[0.0, 1.0], &[-1e200, 0.0], &[0.2, 0.8]), Some(Violation::JointSpeed(0)));
        assert_eq!(envelope_violation(&[3.2, 1.0], &[0.0, 0.0], &[0.0, 0.0]), Some(Violation::JointAngle(0)));
        assert_eq!(envelope_violation(&[0.0, 1.0], &[0.0, 0.0], &[0.0, 0.95]), Some(Violation::Pressure(1)));
        assert!(check_durations(1e12, 30.0, 0.01).unwrap_err().to_string().contains("latency_ms"));
        assert!(check_durations(80.0, 1e12, 0.01).unwrap_err().to_string().contains("window_ms"));
        assert!(check_durations(2000.0, 2000.0, 1e-6).is_err());
        assert_eq!(check_durations(80.0, 30.0, 0.01).unwrap(), (8, 3));
        assert_eq!(check_durations(DEFAULT_LATENCY_MS, DEFAULT_WINDOW_MS, 0.001).unwrap(), (80, 30));
        assert_eq!(crate::AssistMode::LbcClock.as_str(), DEFAULT_MODE);
    }

    #[test]
    fn a_jump_is_what_the_velocities_cannot_explain() {
        let h = 1e-3;
        // Moving at 20 rad/s: 0.02 rad in a tick is the trapezoid itself.
        assert_eq!(joint_jump(h, &[0.0, 1.0], &[20.0, 0.0], &[0.02, 1.0], &[20.0, 0.0]), None);
        // The bound, on either side of it (0.05 + 3000e-6 / 4 rad).
        let b = jump_bound(h);
        assert!((b - 0.05075).abs() < 1e-15);
        assert_eq!(joint_jump(h, &[0.0, 1.0], &[0.0, 0.0], &[0.0, 1.0 + 0.99 * b], &[0.0, 0.0]), None);
        assert_eq!(joint_jump(h, &[0.0, 1.0], &[0.0, 0.0], &[0.0, 1.0 - 1.01 * b], &[0.0, 0.0]), Some(1));
        // The stand-in's old release: 1 rad in 1 ms at a reported 0 rad/s.
        assert_eq!(joint_jump(h, &[1.2, 2.0], &[0.0, 0.0], &[0.2, 1.0], &[0.0, 0.0]), Some(0));
        // A gap of 20 ms widens the bound by the acceleration term (0.3 rad).
        assert_eq!(joint_jump(0.02, &[0.0, 1.0], &[0.0, 0.0], &[0.3, 1.0], &[0.0, 0.0]), None);
    }
}

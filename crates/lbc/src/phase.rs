//! Online estimate of the movement phase: how far along its nominal path the measured arm
//! is, so that a policy planned for one duration can follow a wearer who moves faster or
//! slower than the plan.
//!
//! The phase `s` is a real knot index (`s = k` at knot `k` of the nominal; `0 <= s <= N`),
//! the rate `rho = ds/dk` the wearer's speed relative to the plan (1 = on time, 1.3 = 30 %
//! faster). The estimate is an extended Kalman filter on `z = (s, rho)` against the reference
//! path `r(s)` (joint angles) and its velocity `r_v(s)` (joint velocities), each the
//! piecewise-linear interpolation of the nominal's knots. Between two ticks that are `dk`
//! clock ticks apart (the bank's dt, rounded as the clock mode rounds it):
//!
//! ```text
//! predict:  s- = s + rho dk,   rho- = rho,   P- = F P F' + dk diag(sigma_s^2, sigma_rho^2),   F = [[1, dk], [0, 1]]
//! measure:  y = (q1, q2, qd1, qd2) = h(z) + e,   h(z) = ( r(s), rho r_v(s) ),
//!           e ~ N(0, diag(sigma_q^2, sigma_q^2, sigma_qd^2, sigma_qd^2))
//! update:   the four components in turn (scalar EKF updates, linearised at z-):
//!           H_i = dh_i/dz,  S_i = H_i P H_i' + sigma_i^2,  K_i = P H_i' / S_i,
//!           z += K_i (y_i - h_i(z-) - H_i (z - z-)),  P -= K_i H_i P
//! project:  s = clamp(s, s_prev, N),  rho = clamp(rho, RATE_MIN, RATE_MAX)
//! ```
//!
//! with `dr/ds = r_{k+1} - r_k` on the segment `k = floor(s)`, so `dh/ds = (dr/ds, rho dr_v/ds)`
//! and `dh/drho = (0, r_v(s))`. Velocities carry the rate (a wearer twice as fast along the
//! same path has twice the velocity), angles carry the phase whatever the speed, so a time-scaled
//! throw is tracked in both. The projection keeps the estimate monotone (the phase never runs
//! backwards) and causal (only the present sample and the past enter).
//!
//! Exactness: when the measurements are the nominal's knots at the clock's ticks, every
//! innovation is exactly 0, so `s` stays the integer tick count and `rho` exactly 1, and the
//! policies are read at the same knots as the clock mode reads them.
//!
//! The noise levels are modelling choices, not measurements (assumption): `sigma_q`,
//! `sigma_qd` stand for how far a wearer's own path lies from the robot's nominal, far above
//! encoder noise; `sigma_s`, `sigma_rho` let the phase and the speed drift within a throw.

use nalgebra::{Matrix2, Vector2};

/// SD of the phase's own random walk per tick (knots).
pub const PHASE_SD: f64 = 0.05;
/// SD of the rate's random walk per tick (relative speed).
pub const RATE_SD: f64 = 0.005;
/// SD of a measured angle around the reference path (rad).
pub const ANGLE_SD: f64 = 0.05;
/// SD of a measured velocity around the rate-scaled reference velocity (rad/s).
pub const VELOCITY_SD: f64 = 0.5;
/// SD of the phase at the onset (knots): the onset test fires some way into the nominal.
pub const INITIAL_PHASE_SD: f64 = 20.0;
/// SD of the rate at the onset.
pub const INITIAL_RATE_SD: f64 = 0.3;
/// The rates the estimate is held within (half to twice the plan's speed).
pub const RATE_MIN: f64 = 0.5;
pub const RATE_MAX: f64 = 2.0;

/// A reference knot: joint angles and velocities (rad, rad/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Knot {
    pub q: Vector2<f64>,
    pub qd: Vector2<f64>,
}

/// The phase filter of one trial (see the module docs). No allocation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhaseEstimator {
    s: f64,
    rate: f64,
    cov: Matrix2<f64>,
    /// The clock tick of the last update.
    tick: usize,
}

impl Default for PhaseEstimator {
    fn default() -> Self {
        Self::start()
    }
}

impl PhaseEstimator {
    /// At the onset: phase 0, on time, with the initial uncertainty.
    pub fn start() -> Self {
        Self { s: 0.0, rate: 1.0, cov: Matrix2::new(INITIAL_PHASE_SD * INITIAL_PHASE_SD, 0.0, 0.0, INITIAL_RATE_SD * INITIAL_RATE_SD), tick: 0 }
    }

    /// The phase (knots).
    pub fn phase(&self) -> f64 {
        self.s
    }

    /// The rate (relative speed).
    pub fn rate(&self) -> f64 {
        self.rate
    }

    /// One filter step at clock tick `tick` (ticks since the onset) with the measured angles
    /// `q` and velocities `qd`, on the reference path whose knot `k in 0..=horizon` is
    /// `reference(k)`. Returns the phase. A tick older than the last update only measures.
    pub fn update(&mut self, tick: usize, q: &Vector2<f64>, qd: &Vector2<f64>, horizon: usize, reference: impl Fn(usize) -> Knot) -> f64 {
        let previous = self.s;
        self.predict(tick.saturating_sub(self.tick) as f64);
        self.tick = self.tick.max(tick);
        self.measure(q, qd, horizon, reference);
        self.s = self.s.max(previous).clamp(0.0, horizon as f64);
        self.rate = self.rate.clamp(RATE_MIN, RATE_MAX);
        self.s
    }

    fn predict(&mut self, dk: f64) {
        if dk == 0.0 {
            return;
        }
        self.s += self.rate * dk;
        let f = Matrix2::new(1.0, dk, 0.0, 1.0);
        self.cov = f * self.cov * f.transpose() + Matrix2::new(PHASE_SD * PHASE_SD, 0.0, 0.0, RATE_SD * RATE_SD) * dk;
    }

    fn measure(&mut self, q: &Vector2<f64>, qd: &Vector2<f64>, horizon: usize, reference: impl Fn(usize) -> Knot) {
        // Linearise at the prediction, on the segment that holds it; at a knot the reference
        // is the knot itself (so that the nominal's own knots give a zero innovation).
        let (s0, rate0) = (self.s.clamp(0.0, horizon as f64), self.rate);
        let k = (s0.floor() as usize).min(horizon);
        let f = s0 - k as f64;
        let (lo, hi) = if k < horizon { (k, k + 1) } else { (horizon.saturating_sub(1), horizon) };
        let (a, b) = (reference(lo), reference(hi));
        let (dr, drv) = (b.q - a.q, b.qd - a.qd);
        let at = if k < horizon { a } else { b };
        let (r, rv) = (at.q + dr * f, at.qd + drv * f);
        let z0 = Vector2::new(self.s, self.rate);
        let mut z = z0;
        for j in 0..2 {
            let rows = [(q[j], r[j], Vector2::new(dr[j], 0.0), ANGLE_SD), (qd[j], rate0 * rv[j], Vector2::new(rate0 * drv[j], rv[j]), VELOCITY_SD)];
            for (y, h, row, sd) in rows {
                let innovation = y - h - row.dot(&(z - z0));
                let ph = self.cov * row;
                let gain = ph / (row.dot(&ph) + sd * sd);
                z += gain * innovation;
                self.cov -= gain * ph.transpose();
            }
        }
        self.cov = (self.cov + self.cov.transpose()) * 0.5;
        self.s = z[0];
        self.rate = z[1];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A straight path at constant speed: q = (0.01 k, -0.005 k), qd = (10, -5) rad/s at 1 ms.
    fn line(k: usize) -> Knot {
        let k = k as f64;
        Knot { q: Vector2::new(0.01 * k, -0.005 * k), qd: Vector2::new(10.0, -5.0) }
    }

    #[test]
    fn on_the_nominal_the_phase_is_the_tick_count_exactly() {
        let mut e = PhaseEstimator::start();
        for k in 0..=100 {
            let m = line(k);
            assert_eq!(e.update(k, &m.q, &m.qd, 100, line), k as f64);
            assert_eq!(e.rate(), 1.0);
        }
    }

    #[test]
    fn a_faster_wearer_is_tracked_in_phase_and_rate() {
        // 1.3 times the plan's speed: at tick j the arm is at knot 1.3 j, with 1.3 times the velocity.
        let mut e = PhaseEstimator::start();
        let c = 1.3;
        for j in 0..70 {
            let s = c * j as f64;
            let q = Vector2::new(0.01 * s, -0.005 * s);
            e.update(j, &q, &(line(0).qd * c), 100, line);
        }
        assert!((e.phase() - c * 69.0).abs() < 0.5, "{}", e.phase());
        assert!((e.rate() - c).abs() < 0.02, "{}", e.rate());
    }

    #[test]
    fn the_phase_never_runs_backwards() {
        let mut e = PhaseEstimator::start();
        let m = line(50);
        let ahead = e.update(0, &m.q, &m.qd, 100, line);
        let back = line(10);
        assert!(e.update(1, &back.q, &back.qd, 100, line) >= ahead);
    }
}

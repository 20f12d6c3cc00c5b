//! Signal-dependent motor noise on the six excitations (Harris & Wolpert 1998), and the mean
//! drive a noisy command delivers.
//!
//! Each excitation reaches its muscle as `clip(u + (scale |u| + constant) xi, 0, 1)`,
//! `xi ~ N(0, 1)` per 1 ms sample. A wearer that knows its noise predicts with the mean of
//! that, `E[clip(u + sd xi, 0, 1)]`: with `a = -u / sd`, `b = (1 - u) / sd`,
//!
//! ```text
//! E = u (Phi(b) - Phi(a)) + sd (phi(a) - phi(b)) + Phi(-b)
//! ```
//!
//! (the part inside the box, plus the mass clipped at 1); a command at 1 delivers less on
//! average, one at 0 more.

use nalgebra::SVector;

use crate::error::{invalid, Error};
use crate::normal::{cdf, pdf};

/// Excitations are fractions of the maximal drive.
pub const NU: usize = 6;
pub type Excitation = SVector<f64, NU>;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotorNoise {
    /// SD per unit of excitation.
    pub scale: f64,
    /// SD at zero excitation.
    pub constant: f64,
}

impl MotorNoise {
    pub fn new(scale: f64, constant: f64) -> Result<Self, Error> {
        for (name, v) in [("noise_scale", scale), ("noise_constant", constant)] {
            if !(v.is_finite() && v >= 0.0) {
                return invalid(name, format!("must be finite and >= 0, got {v}"));
            }
        }
        Ok(Self { scale, constant })
    }

    /// SD of the noise on each entry of the command `u`.
    pub fn sd<const N: usize>(&self, u: &SVector<f64, N>) -> SVector<f64, N> {
        u.map(|v| self.scale * v.abs() + self.constant)
    }

    /// What reaches the muscles of command `u` with the standard normal draws `xi`.
    pub fn perturb(&self, u: &Excitation, xi: &Excitation) -> Excitation {
        u.zip_zip_map(&self.sd(u), xi, |v, s, x| (v + s * x).clamp(0.0, 1.0))
    }

    /// The mean drive of command `u` (module docs).
    pub fn expected(&self, u: &Excitation) -> Excitation {
        u.zip_map(&self.sd(u), expected_clipped)
    }
}

/// `E[clip(u + sd xi, 0, 1)]`, `xi ~ N(0, 1)`; `clip(u)` without noise.
pub fn expected_clipped(u: f64, sd: f64) -> f64 {
    if sd <= 0.0 {
        return u.clamp(0.0, 1.0);
    }
    let (a, b) = (-u / sd, (1.0 - u) / sd);
    u * (cdf(b) - cdf(a)) + sd * (pdf(a) - pdf(b)) + cdf(-b)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The mean by the midpoint rule over `xi` in [-12, 12] (the rest weighs < 1e-32).
    fn quadrature(u: f64, sd: f64) -> f64 {
        let n = 200_000;
        let h = 24.0 / n as f64;
        (0..n).map(|k| -12.0 + (k as f64 + 0.5) * h).map(|x| (u + sd * x).clamp(0.0, 1.0) * pdf(x) * h).sum()
    }

    #[test]
    fn the_expected_drive_is_the_mean_of_the_clipped_command() {
        for (u, sd) in [(0.0, 0.01), (0.005, 0.02), (0.3, 0.05), (0.5, 0.4), (0.97, 0.1), (1.0, 0.11), (1.2, 0.3), (-0.1, 0.2)] {
            let (want, got) = (quadrature(u, sd), expected_clipped(u, sd));
            assert!((got - want).abs() < 1e-10, "u = {u}, sd = {sd}: {got} vs {want}");
        }
    }

    #[test]
    fn the_noise_pushes_a_command_at_a_limit_inwards_and_vanishes_without_sd() {
        assert!(expected_clipped(0.0, 0.01) > 0.0 && expected_clipped(1.0, 0.11) < 1.0);
        assert_eq!((expected_clipped(0.4, 0.0), expected_clipped(1.3, 0.0), expected_clipped(-0.2, 0.0)), (0.4, 1.0, 0.0));
        // Far inside the box the clip never acts: the mean is the command.
        assert!((expected_clipped(0.5, 0.01) - 0.5).abs() < 1e-15);
    }

    #[test]
    fn perturbed_commands_stay_in_the_box_and_scale_with_the_signal() {
        let noise = MotorNoise::new(0.2, 0.01).unwrap();
        let u = Excitation::from([0.0, 0.1, 0.5, 0.9, 1.0, 0.3]);
        let xi = Excitation::from([-3.0, 1.0, 2.0, 4.0, 1.0, -1.0]);
        let got = noise.perturb(&u, &xi);
        let want = [0.0, 0.1 + 0.03, 0.5 + 2.0 * 0.11, 1.0, 1.0, 0.3 - 0.07];
        for i in 0..NU {
            assert!((got[i] - want[i]).abs() < 1e-15, "{i}: {} vs {}", got[i], want[i]);
        }
        assert!(MotorNoise::new(-0.1, 0.0).is_err() && MotorNoise::new(0.1, f64::NAN).is_err());
    }
}

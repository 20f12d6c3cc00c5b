//! Surface EMG of eight electrodes from the six model muscles' excitations.
//!
//! The amplitude of muscle `m` is the inverse of Lloyd & Besier's (2003) EMG-activation shape,
//! `e = ln(1 + u (e^A - 1)) / A` (`-3 < A < 0`), of its excitation `u` when it is issued; each
//! channel mixes its primary muscle and its neighbours' cross-talk (`mixing`, 8 x 6); the raw
//! sample is `gain_c (mixing e)_c carrier_c + sensor_c`, the carrier band-limited unit noise and
//! `sensor` the amplifier's noise (both drawn by the caller).

use nalgebra::{SMatrix, SVector};

use crate::error::{invalid, Error};
use crate::motor_noise::Excitation;

pub const CHANNELS: usize = 8;
pub type Emg = SVector<f64, CHANNELS>;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Electrodes {
    /// Channel amplitude = `mixing` muscle amplitude.
    pub mixing: SMatrix<f64, CHANNELS, 6>,
    /// Per channel (V at a maximal amplitude).
    pub gain: Emg,
    /// The EMG-activation shape factor `A`.
    pub shape: f64,
}

impl Electrodes {
    pub fn new(mixing: SMatrix<f64, CHANNELS, 6>, gain: Emg, shape: f64) -> Result<Self, Error> {
        if mixing.iter().chain(gain.iter()).any(|v| !v.is_finite()) {
            return Err(Error::NonFinite { name: "mixing/emg_gain" });
        }
        if !(shape.is_finite() && shape < 0.0) {
            return invalid("emg_shape", format!("must be finite and < 0, got {shape}"));
        }
        Ok(Self { mixing, gain, shape })
    }

    /// Recorded amplitude (fraction of maximal) of each muscle's excitation.
    pub fn amplitude(&self, u: &Excitation) -> Excitation {
        let k = self.shape.exp_m1();
        u.map(|v| (v.clamp(0.0, 1.0) * k).ln_1p() / self.shape)
    }

    /// One raw sample (V) of the eight channels.
    pub fn sample(&self, u: &Excitation, carrier: &Emg, sensor: &Emg) -> Emg {
        let amp = self.mixing * self.amplitude(u);
        self.gain.component_mul(&amp).component_mul(carrier) + sensor
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn electrodes(shape: f64) -> Electrodes {
        let mut mixing = SMatrix::<f64, CHANNELS, 6>::zeros();
        for c in 0..CHANNELS {
            mixing[(c, c % 6)] = 1.0;
            mixing[(c, (c + 1) % 6)] = 0.2;
        }
        Electrodes::new(mixing, Emg::from_fn(|c, _| 1e-3 * (c + 1) as f64), shape).unwrap()
    }

    #[test]
    fn the_amplitude_inverts_lloyd_and_besiers_activation() {
        for shape in [-2.9, -1.5, -0.3] {
            let e = electrodes(shape);
            for k in 0..=100 {
                let emg = k as f64 / 100.0;
                let activation = ((shape * emg).exp() - 1.0) / (shape.exp() - 1.0);
                let got = e.amplitude(&Excitation::repeat(activation));
                assert!((got[0] - emg).abs() < 1e-12, "A = {shape}, e = {emg}: {}", got[0]);
            }
        }
    }

    #[test]
    fn a_sample_is_the_gained_mixed_amplitude_on_the_carrier_plus_the_sensor() {
        let e = electrodes(-1.5);
        let u = Excitation::from([0.1, 0.0, 0.5, 1.0, 0.3, 2.0]); // 2.0 is clipped to 1
        let (carrier, sensor) = (Emg::from_fn(|c, _| 1.0 - 0.3 * c as f64), Emg::repeat(1e-5));
        let got = e.sample(&u, &carrier, &sensor);
        let amp = |v: f64| (1.0 + v.min(1.0) * ((-1.5f64).exp() - 1.0)).ln() / -1.5;
        for c in 0..CHANNELS {
            let mixed = amp(u[c % 6]) + 0.2 * amp(u[(c + 1) % 6]);
            let want = 1e-3 * (c + 1) as f64 * mixed * carrier[c] + 1e-5;
            assert!((got[c] - want).abs() < 1e-16, "channel {c}: {} vs {want}", got[c]);
        }
        assert!(Electrodes::new(e.mixing, e.gain, 0.2).is_err());
    }
}

//! The EMG envelope chain of the controller's features, one sample at a time: a band-pass
//! cascade of second-order sections, full-wave rectification, a low-pass cascade.
//!
//! Each section is a biquad `[b0, b1, b2, 1, a1, a2]` in direct form II transposed, with
//! the two state values `z0, z1` carried between calls:
//!
//! ```text
//! y  = b0 x + z0
//! z0 = b1 x - a1 y + z1
//! z1 = b2 x - a2 y
//! ```
//!
//! the recursion (and the order of its floating-point operations) of scipy's `sosfilt`,
//! so the same coefficients give the same samples. The coefficients are designed elsewhere
//! (Butterworth, by scipy); this module only runs them. It exists because the online loop
//! filters two samples per millisecond, where a general array routine's per-call set-up
//! costs more than the filtering itself.

use crate::error::{invalid, Error};

/// Longest cascade accepted (a 40th-order filter): more is a design mistake, not a filter.
pub const MAX_SECTIONS: usize = 20;
/// Most channels filtered in parallel.
pub const MAX_CHANNELS: usize = 1024;

/// A cascade of second-order sections over `channels` parallel signals, with its state.
#[derive(Debug, Clone, PartialEq)]
pub struct SosCascade {
    sections: Vec<[f64; 6]>,
    channels: usize,
    /// `[z0, z1]` of section `s`, channel `c` at `s * channels + c`.
    state: Vec<[f64; 2]>,
}

impl SosCascade {
    /// `sections[s] = [b0, b1, b2, a0, a1, a2]` with `a0 = 1`, all finite; state at rest.
    pub fn new(name: &'static str, sections: Vec<[f64; 6]>, channels: usize) -> Result<Self, Error> {
        if sections.is_empty() || sections.len() > MAX_SECTIONS {
            return invalid(name, format!("needs 1 to {MAX_SECTIONS} sections, got {}", sections.len()));
        }
        if !sections.iter().flatten().all(|v| v.is_finite()) {
            return Err(Error::NonFinite { name });
        }
        if let Some(s) = sections.iter().position(|sec| sec[3] != 1.0) {
            return invalid(name, format!("section {s} has a0 = {}; sections must be normalised to a0 = 1", sections[s][3]));
        }
        if channels == 0 || channels > MAX_CHANNELS {
            return invalid("n_channels", format!("must be in 1..={MAX_CHANNELS}, got {channels}"));
        }
        let state = vec![[0.0; 2]; sections.len() * channels];
        Ok(Self { sections, channels, state })
    }

    pub fn sections(&self) -> &[[f64; 6]] {
        &self.sections
    }

    pub fn channels(&self) -> usize {
        self.channels
    }

    /// The filter memory, section-major (`[z0, z1]` of section `s`, channel `c` at `s * channels + c`).
    pub fn state(&self) -> &[[f64; 2]] {
        &self.state
    }

    /// Replace the filter memory (same layout as [`SosCascade::state`]).
    pub fn set_state(&mut self, state: &[[f64; 2]]) -> Result<(), Error> {
        if state.len() != self.state.len() {
            return invalid("state", format!("needs {} entries, got {}", self.state.len(), state.len()));
        }
        self.state.copy_from_slice(state);
        Ok(())
    }

    pub fn reset(&mut self) {
        self.state.fill([0.0; 2]);
    }

    /// Filter one sample of every channel, in place (`x.len() == channels`).
    #[inline]
    pub fn filter_sample(&mut self, x: &mut [f64]) {
        debug_assert_eq!(x.len(), self.channels);
        for (sec, state) in self.sections.iter().zip(self.state.chunks_exact_mut(self.channels)) {
            let [b0, b1, b2, _, a1, a2] = *sec;
            for (v, z) in x.iter_mut().zip(state.iter_mut()) {
                let input = *v;
                let y = b0 * input + z[0];
                z[0] = b1 * input - a1 * y + z[1];
                z[1] = b2 * input - a2 * y;
                *v = y;
            }
        }
    }
}

/// The envelope chain: band-pass, `|.|`, low-pass, on `channels` signals.
#[derive(Debug, Clone, PartialEq)]
pub struct Envelope {
    band: SosCascade,
    lowpass: SosCascade,
}

impl Envelope {
    pub fn new(band: Vec<[f64; 6]>, lowpass: Vec<[f64; 6]>, channels: usize) -> Result<Self, Error> {
        Ok(Self { band: SosCascade::new("sos_band", band, channels)?, lowpass: SosCascade::new("sos_lowpass", lowpass, channels)? })
    }

    pub fn channels(&self) -> usize {
        self.band.channels
    }

    pub fn band(&self) -> &SosCascade {
        &self.band
    }

    pub fn lowpass(&self) -> &SosCascade {
        &self.lowpass
    }

    /// Both cascades' memory: the band-pass's, then the low-pass's.
    pub fn set_state(&mut self, band: &[[f64; 2]], lowpass: &[[f64; 2]]) -> Result<(), Error> {
        self.band.set_state(band)?;
        self.lowpass.set_state(lowpass)
    }

    pub fn reset(&mut self) {
        self.band.reset();
        self.lowpass.reset();
    }

    /// Filter `samples` (row-major, `n x channels`, oldest first) in place into their
    /// envelope. Non-finite input is filtered like any other value (it stays in the state).
    pub fn process(&mut self, samples: &mut [f64]) -> Result<(), Error> {
        let c = self.channels();
        if !samples.len().is_multiple_of(c) {
            return invalid("chunk", format!("{} values are not whole rows of {c} channels", samples.len()));
        }
        for row in samples.chunks_exact_mut(c) {
            self.band.filter_sample(row);
            row.iter_mut().for_each(|v| *v = v.abs());
            self.lowpass.filter_sample(row);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The 2nd-order Butterworth low-pass at a quarter of the sampling rate, by the bilinear
    /// transform with prewarping (`K = tan(pi/4) = 1`): `b = (1, 2, 1) / (2 + sqrt 2)`,
    /// `a = (1, 0, (2 - sqrt 2) / (2 + sqrt 2))`.
    fn butter2_quarter() -> [f64; 6] {
        let k = 1.0 / (2.0 + std::f64::consts::SQRT_2);
        [k, 2.0 * k, k, 1.0, 0.0, (2.0 - std::f64::consts::SQRT_2) * k]
    }

    #[test]
    fn one_section_is_its_difference_equation() {
        // y[n] = b0 x[n] + b1 x[n-1] + b2 x[n-2] - a1 y[n-1] - a2 y[n-2], from rest.
        let sec = [0.3, -0.2, 0.1, 1.0, -0.5, 0.25];
        let mut f = SosCascade::new("sos", vec![sec], 1).unwrap();
        let x: Vec<f64> = (0..50).map(|i| ((i * 7919) % 13) as f64 - 6.0).collect();
        let (mut y1, mut y2, mut x1, mut x2) = (0.0, 0.0, 0.0, 0.0);
        for &xn in &x {
            let want = sec[0] * xn + sec[1] * x1 + sec[2] * x2 - sec[4] * y1 - sec[5] * y2;
            let mut v = [xn];
            f.filter_sample(&mut v);
            assert!((v[0] - want).abs() <= 1e-12 * (1.0 + want.abs()), "{} vs {want}", v[0]);
            (x2, x1, y2, y1) = (x1, xn, y1, want);
        }
    }

    #[test]
    fn unit_dc_gain_and_nyquist_zero() {
        let mut f = SosCascade::new("sos", vec![butter2_quarter()], 2).unwrap();
        let mut v = [0.0; 2];
        for n in 0..400 {
            v = [1.0, if n % 2 == 0 { 1.0 } else { -1.0 }];
            f.filter_sample(&mut v);
        }
        assert!((v[0] - 1.0).abs() < 1e-12, "DC gain {}", v[0]);
        assert!(v[1].abs() < 1e-12, "Nyquist gain {}", v[1]);
    }

    #[test]
    fn chunks_equal_the_whole_and_reset_restarts() {
        let make = || Envelope::new(vec![butter2_quarter(), [1.0, -2.0, 1.0, 1.0, -1.8, 0.81]], vec![butter2_quarter()], 3).unwrap();
        let x: Vec<f64> = (0..300).map(|i| ((i as f64) * 0.37).sin() * (1.0 + (i % 5) as f64)).collect();
        let mut whole = x.clone();
        make().process(&mut whole).unwrap();
        let mut e = make();
        let mut parts = x.clone();
        for chunk in parts.chunks_mut(3 * 7) {
            e.process(chunk).unwrap();
        }
        assert_eq!(whole, parts);
        e.reset();
        let mut again = x.clone();
        e.process(&mut again).unwrap();
        assert_eq!(whole, again);
    }

    #[test]
    fn bad_filters_are_refused_by_name() {
        let sec = butter2_quarter();
        assert!(SosCascade::new("sos_band", vec![], 8).unwrap_err().to_string().starts_with("sos_band"));
        let mut unnormalised = sec;
        unnormalised[3] = 2.0;
        assert!(SosCascade::new("sos_band", vec![unnormalised], 8).unwrap_err().to_string().contains("a0 = 2"));
        let mut nan = sec;
        nan[1] = f64::NAN;
        assert_eq!(SosCascade::new("sos_lowpass", vec![nan], 8).unwrap_err(), Error::NonFinite { name: "sos_lowpass" });
        assert!(SosCascade::new("sos", vec![sec], 0).unwrap_err().to_string().starts_with("n_channels"));
        let mut e = Envelope::new(vec![sec], vec![sec], 8).unwrap();
        assert!(e.process(&mut [0.0; 12]).unwrap_err().to_string().starts_with("chunk"));
    }
}

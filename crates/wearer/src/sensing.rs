//! Late senses: a sample pushed at a tick comes out `delay` ticks later (proprioception
//! 25-60 ms, vision later still).

use nalgebra::SVector;

/// A ring of `delay + 1` samples, full from the start with the value the sense held before the
/// recording (the wearer was already holding its posture), so a read always has a value.
#[derive(Debug, Clone, PartialEq)]
pub struct DelayLine<const N: usize> {
    ring: Vec<SVector<f64, N>>,
    /// Slot of the newest sample.
    head: usize,
}

impl<const N: usize> DelayLine<N> {
    pub fn new(delay: usize, initial: SVector<f64, N>) -> Self {
        Self { ring: vec![initial; delay + 1], head: 0 }
    }

    pub fn delay(&self) -> usize {
        self.ring.len() - 1
    }

    pub fn push(&mut self, sample: SVector<f64, N>) {
        self.head = (self.head + 1) % self.ring.len();
        self.ring[self.head] = sample;
    }

    /// The sample pushed `delay` ticks ago.
    pub fn delayed(&self) -> SVector<f64, N> {
        self.ring[(self.head + 1) % self.ring.len()]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector1;

    #[test]
    fn a_sample_comes_out_delay_ticks_after_it_went_in() {
        let mut line = DelayLine::new(3, Vector1::new(-1.0));
        let out: Vec<f64> = (0..8)
            .map(|t| {
                line.push(Vector1::new(t as f64));
                line.delayed()[0]
            })
            .collect();
        assert_eq!(out, [-1.0, -1.0, -1.0, 0.0, 1.0, 2.0, 3.0, 4.0]); // t - 3, the initial value before
        let mut now = DelayLine::new(0, Vector1::new(-1.0));
        now.push(Vector1::new(5.0));
        assert_eq!((now.delayed()[0], now.delay(), line.delay()), (5.0, 0, 3));
    }
}

//! From the estimated goal to blend weights `w`: a calibrated monotone table or the paper's sigmoid (eq. 3).
//!
//! `Monotone`: a non-decreasing piecewise-linear map from the goal (m) to a position `s` along
//! the bank (`0 ..= n - 1`); the two neighbouring policies `floor(s)`, `floor(s) + 1` share the
//! weight linearly, the others get 0. Calibrated so the blended throw lands at the goal.
//! `Sigmoid`: the paper's eq. 3 for two policies, `w2 = 1 / (1 + exp(-a y - b))`, `w1 = 1 - w2`.

use crate::error::{invalid, Error};

/// How far (m) a goal may lie outside a monotone map's calibrated range and still count as
/// inside: 2.5 cm, a quarter of a hoop's scoring tolerance. The ends of the range are where
/// the bank's end policies land, a few millimetres to a centimetre or two from the goals they
/// were planned for; asking for those goals gets the end policy's weights, as intended.
pub const RANGE_SLACK: f64 = 0.025;

#[derive(Debug, Clone, PartialEq)]
pub enum WeightMap {
    Monotone { goals: Vec<f64>, positions: Vec<f64>, n_policies: usize },
    Sigmoid { a: f64, b: f64 },
}

impl WeightMap {
    pub fn monotone(goals: Vec<f64>, positions: Vec<f64>, n_policies: usize) -> Result<Self, Error> {
        if goals.len() < 2 || goals.len() != positions.len() {
            return invalid("goals", format!("need >= 2 knots and as many positions, got {} and {}", goals.len(), positions.len()));
        }
        if !goals.iter().chain(&positions).all(|v| v.is_finite()) {
            return Err(Error::NonFinite { name: "goals/positions" });
        }
        if goals.windows(2).any(|w| w[1] <= w[0]) {
            return invalid("goals", "must be strictly increasing");
        }
        if positions.windows(2).any(|w| w[1] < w[0]) {
            return invalid("positions", "must be non-decreasing (the map is monotone)");
        }
        if !(2..=crate::blend::MAX_POLICIES).contains(&n_policies) {
            return invalid("n_policies", format!("must be in [2, {}], got {n_policies}", crate::blend::MAX_POLICIES));
        }
        if positions.iter().any(|&s| s < 0.0 || s > (n_policies - 1) as f64) {
            return invalid("positions", format!("must lie in [0, {}] for a bank of {n_policies}", n_policies.saturating_sub(1)));
        }
        Ok(WeightMap::Monotone { goals, positions, n_policies })
    }

    pub fn sigmoid(a: f64, b: f64) -> Result<Self, Error> {
        if !(a.is_finite() && a > 0.0) {
            return invalid("a", format!("must be finite and > 0 (the paper's a > 0), got {a}"));
        }
        if !b.is_finite() {
            return Err(Error::NonFinite { name: "b" });
        }
        Ok(WeightMap::Sigmoid { a, b })
    }

    /// Bank size this map is for.
    pub fn n_policies(&self) -> usize {
        match self {
            WeightMap::Monotone { n_policies, .. } => *n_policies,
            WeightMap::Sigmoid { .. } => 2,
        }
    }

    /// The goals (m) a monotone map was calibrated over; `None` for the sigmoid, which maps
    /// every goal.
    pub fn goal_range(&self) -> Option<(f64, f64)> {
        match self {
            WeightMap::Monotone { goals, .. } => Some((goals[0], goals[goals.len() - 1])),
            WeightMap::Sigmoid { .. } => None,
        }
    }

    /// The calibrated range if goal `y` lies outside it by more than `RANGE_SLACK`; such a
    /// goal gets the weights of the nearest end. NaN is outside every range.
    pub fn outside_range(&self, y: f64) -> Option<(f64, f64)> {
        let (lo, hi) = self.goal_range()?;
        if y >= lo - RANGE_SLACK && y <= hi + RANGE_SLACK { None } else { Some((lo, hi)) }
    }

    /// Position along the bank for goal `y`, clamped to the calibrated range.
    pub fn position(&self, y: f64) -> f64 {
        match self {
            WeightMap::Sigmoid { a, b } => crate::sigmoid(a * y + b),
            WeightMap::Monotone { goals, positions, .. } => {
                let last = goals.len() - 1;
                if !(y > goals[0]) {
                    return positions[0]; // below the range, and NaN
                }
                if y >= goals[last] {
                    return positions[last];
                }
                let i = goals.partition_point(|&g| g <= y) - 1;
                let f = (y - goals[i]) / (goals[i + 1] - goals[i]);
                positions[i] + f * (positions[i + 1] - positions[i])
            }
        }
    }

    /// Weights for goal `y` into `w[..n]`.
    pub fn weights(&self, y: f64, w: &mut [f64]) {
        self.weights_at(self.position(y), w)
    }

    /// Weights at bank position `s` (clamped to `0 ..= n - 1`) into `w[..n]`.
    pub fn weights_at(&self, s: f64, w: &mut [f64]) {
        let n = self.n_policies();
        let s = s.clamp(0.0, (n - 1) as f64);
        let i = (s.floor() as usize).min(n - 2);
        let f = s - i as f64;
        w[..n].fill(0.0);
        w[i] = 1.0 - f;
        w[i + 1] = f;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn monotone_map_blends_the_two_neighbours() {
        let m = WeightMap::monotone(vec![1.0, 2.0, 3.0], vec![0.0, 1.4, 2.0], 3).unwrap();
        let mut w = [0.0; 3];
        m.weights(1.5, &mut w);
        assert!((w[0] - 0.3).abs() < 1e-12 && (w[1] - 0.7).abs() < 1e-12 && w[2] == 0.0);
        m.weights(2.5, &mut w);
        assert!(w[0] == 0.0 && (w[1] - 0.3).abs() < 1e-12 && (w[2] - 0.7).abs() < 1e-12);
        m.weights(-10.0, &mut w);
        assert_eq!(w, [1.0, 0.0, 0.0]);
        m.weights(10.0, &mut w);
        assert_eq!(w, [0.0, 0.0, 1.0]);
        m.weights(f64::NAN, &mut w);
        assert_eq!(w, [1.0, 0.0, 0.0]);
    }

    #[test]
    fn goals_outside_the_calibrated_range_are_flagged() {
        let m = WeightMap::monotone(vec![1.0, 2.0, 3.0], vec![0.0, 1.4, 2.0], 3).unwrap();
        assert_eq!(m.goal_range(), Some((1.0, 3.0)));
        for y in [1.0, 2.2, 3.0, 0.98, 3.02] {
            assert_eq!(m.outside_range(y), None, "{y}");
        }
        for y in [0.97, 3.03, -1e300, f64::INFINITY, f64::NAN] {
            assert_eq!(m.outside_range(y), Some((1.0, 3.0)), "{y}");
        }
        assert_eq!(WeightMap::sigmoid(1.0, 0.0).unwrap().outside_range(1e9), None);
    }

    #[test]
    fn sigmoid_is_the_papers_eq_3() {
        let m = WeightMap::sigmoid(2.0, -4.0).unwrap();
        let mut w = [0.0; 2];
        m.weights(2.0, &mut w);
        assert!((w[1] - 0.5).abs() < 1e-15 && (w[0] - 0.5).abs() < 1e-15);
        m.weights(3.0, &mut w);
        assert!((w[1] - 1.0 / (1.0 + (-2.0f64).exp())).abs() < 1e-15);
    }

    #[test]
    fn rejects_non_monotone_tables() {
        assert!(WeightMap::monotone(vec![1.0, 2.0], vec![1.0, 0.0], 2).is_err());
        assert!(WeightMap::monotone(vec![2.0, 1.0], vec![0.0, 1.0], 2).is_err());
        assert!(WeightMap::monotone(vec![1.0, 2.0], vec![0.0, 1.5], 2).is_err());
        assert!(WeightMap::sigmoid(-1.0, 0.0).is_err());
    }
}

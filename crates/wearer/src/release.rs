//! When the ball leaves the hand. `Sensed`: the wearer lets go once the hand it predicts for
//! the tick its command acts at, `j`, has passed the plane through the plan's release point
//! `p_r` normal to the plan's release velocity `v_r`, `(p(q_hat_j) - p_r) . v_r >= 0` (finger
//! opening is timed from the hand's path: Hore & Watts 2005); the ball leaves `jitter` ticks
//! after `j`, never before the next tick and never after the latest-release guard. `Clock`:
//! the ball leaves at the guard's tick, the plan's release time.

use ilqr::models::two_link_arm::hand_position;
use nalgebra::Vector2;

/// The plan's release: its hand position and velocity, and the hand kinematics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReleasePlane {
    pub point: Vector2<f64>,
    pub direction: Vector2<f64>,
    /// Upper arm and forearm-to-ball lengths (m).
    pub lengths: [f64; 2],
}

impl ReleasePlane {
    pub fn passed(&self, q: &Vector2<f64>) -> bool {
        (hand_position(self.lengths, q) - self.point).dot(&self.direction) >= 0.0
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ReleaseRule {
    Sensed { plane: ReleasePlane, jitter: i64 },
    Clock,
}

/// What ended the trial.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReleaseBy {
    /// The sensed rule let go.
    Trigger,
    /// The sensed rule never did: the guard.
    Latest,
    /// The clock rule.
    Clock,
}

impl ReleaseBy {
    pub fn as_str(&self) -> &'static str {
        match self {
            Self::Trigger => "trigger",
            Self::Latest => "latest",
            Self::Clock => "clock",
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Release {
    rule: ReleaseRule,
    /// The movement onset: no release before it.
    onset: usize,
    /// The latest release tick (the guard).
    latest: usize,
    tick: usize,
    trigger: Option<usize>,
    by: ReleaseBy,
}

impl Release {
    pub fn new(rule: ReleaseRule, onset: usize, latest: usize) -> Self {
        let by = if rule == ReleaseRule::Clock { ReleaseBy::Clock } else { ReleaseBy::Latest };
        Self { rule, onset, latest, tick: latest, trigger: None, by }
    }

    /// The tick of the release (final once reached; the guard until the rule decides).
    pub fn tick(&self) -> usize {
        self.tick
    }

    /// The tick `j` at which the sensed rule let go, if it did.
    pub fn trigger(&self) -> Option<usize> {
        self.trigger
    }

    pub fn by(&self) -> ReleaseBy {
        self.by
    }

    /// At tick `i`, the hand predicted for tick `j` is at joint angles `q_hat`.
    pub fn check(&mut self, i: usize, j: usize, q_hat: &Vector2<f64>) {
        let ReleaseRule::Sensed { plane, jitter } = self.rule else { return };
        if self.trigger.is_some() || j <= self.onset || i >= self.tick || !plane.passed(q_hat) {
            return;
        }
        self.trigger = Some(j);
        self.tick = (j as i64 + jitter).max(i as i64 + 1).min(self.latest as i64) as usize;
        self.by = ReleaseBy::Trigger;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A straight arm along x (q = (pi/2, 0)) with the plane at x = 0.5 facing +x.
    fn plane() -> ReleasePlane {
        ReleasePlane { point: Vector2::new(0.5, 0.0), direction: Vector2::new(1.0, 0.0), lengths: [0.3, 0.35] }
    }

    fn q_reaching(x: f64) -> Vector2<f64> {
        // Elbow bent so the hand sits at distance x along +x: |hand| = x.
        let (l1, l2) = (0.3f64, 0.35f64);
        let q2 = ((x * x - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)).acos();
        let q1 = std::f64::consts::FRAC_PI_2 - (l2 * q2.sin()).atan2(l1 + l2 * q2.cos());
        Vector2::new(q1, q2)
    }

    #[test]
    fn the_hand_passing_the_plane_lets_go_jitter_ticks_later_inside_the_guard() {
        let mut r = Release::new(ReleaseRule::Sensed { plane: plane(), jitter: 7 }, 300, 1000);
        r.check(400, 420, &q_reaching(0.45));
        assert_eq!((r.trigger(), r.tick(), r.by()), (None, 1000, ReleaseBy::Latest));
        r.check(401, 421, &q_reaching(0.55));
        assert_eq!((r.trigger(), r.tick(), r.by()), (Some(421), 428, ReleaseBy::Trigger));
        r.check(402, 422, &q_reaching(0.6)); // decided once
        assert_eq!(r.tick(), 428);
        assert!((hand_position(plane().lengths, &q_reaching(0.55)) - Vector2::new(0.55, 0.0)).norm() < 1e-12);
    }

    #[test]
    fn never_before_the_next_tick_nor_after_the_guard_nor_in_the_hold() {
        let early = |jitter| {
            let mut r = Release::new(ReleaseRule::Sensed { plane: plane(), jitter }, 300, 1000);
            r.check(500, 520, &q_reaching(0.6));
            r.tick()
        };
        assert_eq!((early(-50), early(900)), (501, 1000));
        let mut hold = Release::new(ReleaseRule::Sensed { plane: plane(), jitter: 0 }, 300, 1000);
        hold.check(280, 300, &q_reaching(0.6));
        assert_eq!(hold.trigger(), None);
        let mut clock = Release::new(ReleaseRule::Clock, 300, 700);
        clock.check(500, 520, &q_reaching(0.6));
        assert_eq!((clock.trigger(), clock.tick(), clock.by().as_str()), (None, 700, "clock"));
    }
}

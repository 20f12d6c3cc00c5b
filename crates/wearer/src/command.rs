//! The wearer's command: the plan's feedforward plus its feedback on the estimate,
//! `u_j = clip(u_plan,j + K_j (x_hat_j - x_plan,j) + c_j, 0, 1)`, for the tick `j` at which the
//! command will act, with `c_j` the co-contraction and resting tone added on every muscle.

use nalgebra::{SMatrix, SVector};

use crate::error::{invalid, Error};
use crate::motor_noise::{Excitation, NU};

/// The internal model's state `[q1, q2, qd1, qd2, a1..a6]`.
pub const NX: usize = 10;
pub type State = SVector<f64, NX>;
pub type Gain = SMatrix<f64, NU, NX>;

/// A passive wearer from tick `from` on: every excitation at the resting `tone`, no drive, no
/// feedback (the check that the robot alone can throw a passive arm).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Slack {
    pub from: usize,
    pub tone: f64,
}

/// Feedforward, reference and gains for every tick a command can act at.
#[derive(Debug, Clone, PartialEq)]
pub struct FeedbackPlan {
    u_ref: Vec<Excitation>,
    x_ref: Vec<State>,
    gains: Vec<Gain>,
    extra: Vec<f64>,
    slack: Option<Slack>,
}

impl FeedbackPlan {
    pub fn new(u_ref: Vec<Excitation>, x_ref: Vec<State>, gains: Vec<Gain>, extra: Vec<f64>, slack: Option<Slack>) -> Result<Self, Error> {
        let n = u_ref.len();
        for (name, len) in [("x_ref", x_ref.len()), ("gains", gains.len()), ("extra", extra.len())] {
            if len != n {
                return Err(Error::Rows { name, expected: n, found: len });
            }
        }
        let finite = u_ref.iter().flat_map(|v| v.iter()).chain(x_ref.iter().flat_map(|v| v.iter())).chain(gains.iter().flat_map(|v| v.iter())).chain(extra.iter()).all(|v| v.is_finite());
        if !finite {
            return Err(Error::NonFinite { name: "u_ref/x_ref/gains/extra" });
        }
        if let Some(s) = slack {
            if !(0.0..=1.0).contains(&s.tone) {
                return invalid("tone", format!("must be in [0, 1], got {}", s.tone));
            }
        }
        Ok(Self { u_ref, x_ref, gains, extra, slack })
    }

    /// Ticks covered (a command can act at `0..len()`).
    pub fn len(&self) -> usize {
        self.u_ref.len()
    }

    pub fn is_empty(&self) -> bool {
        self.u_ref.is_empty()
    }

    /// The command acting at tick `j` from the estimate `x_hat` of the state then.
    pub fn command(&self, j: usize, x_hat: &State) -> Excitation {
        match self.slack {
            Some(s) if j >= s.from => Excitation::repeat(s.tone),
            _ => (self.u_ref[j] + self.gains[j] * (x_hat - self.x_ref[j])).add_scalar(self.extra[j]).map(|v| v.clamp(0.0, 1.0)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plan(slack: Option<Slack>) -> FeedbackPlan {
        let gains = vec![Gain::from_fn(|r, c| if c == r { -2.0 } else { 0.1 * c as f64 }); 3];
        FeedbackPlan::new(vec![Excitation::repeat(0.3); 3], vec![State::repeat(0.5); 3], gains, vec![0.0, 0.05, 0.05], slack).unwrap()
    }

    #[test]
    fn the_command_is_feedforward_plus_feedback_plus_tone_inside_the_box() {
        let p = plan(None);
        let x_hat = State::from_fn(|r, _| 0.5 + 0.01 * r as f64);
        let u = p.command(1, &x_hat);
        for r in 0..NU {
            let feedback: f64 = (0..NX).map(|c| if c == r { -2.0 } else { 0.1 * c as f64 } * 0.01 * c as f64).sum();
            assert!((u[r] - (0.3 + feedback + 0.05)).abs() < 1e-15, "muscle {r}");
        }
        // Row r of K sums to 2.5 - 0.1 r > 0: far above the reference drives every muscle to 1.
        assert_eq!(p.command(0, &State::repeat(10.0)), Excitation::repeat(1.0));
        assert_eq!(p.command(0, &State::repeat(-10.0)), Excitation::zeros());
    }

    #[test]
    fn a_slack_wearer_holds_its_tone_from_its_onset_whatever_it_estimates() {
        let p = plan(Some(Slack { from: 1, tone: 0.02 }));
        assert_eq!(p.command(1, &State::repeat(9.0)), Excitation::repeat(0.02));
        assert_eq!(p.command(0, &State::repeat(0.5)), Excitation::repeat(0.3));
        let bad = FeedbackPlan::new(vec![Excitation::zeros(); 2], vec![State::zeros(); 1], vec![Gain::zeros(); 2], vec![0.0; 2], None);
        assert_eq!(bad, Err(Error::Rows { name: "x_ref", expected: 2, found: 1 }));
    }
}

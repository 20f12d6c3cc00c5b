//! The true plant a throw runs on: the bare arm with its muscles (no robot), or the arm and
//! the exoskeleton's PAMs as one system. Its state is kept in 14 entries,
//! `[q, qd, a1..a6, P1, P2, Pref1_prev, Pref2_prev]`; the bare arm's last four stay 0.

use ilqr::{Dynamics, MuscleArm, MuscleArmPam};
use nalgebra::{SVector, Vector2};

use crate::motor_noise::Excitation;

pub const NX: usize = 14;
pub type PlantState = SVector<f64, NX>;

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Plant {
    Alone(MuscleArm),
    Worn(MuscleArmPam),
}

impl Plant {
    /// State entries the plant uses (10 or 14).
    pub fn nx(&self) -> usize {
        match self {
            Self::Alone(_) => 10,
            Self::Worn(_) => 14,
        }
    }

    pub fn has_robot(&self) -> bool {
        matches!(self, Self::Worn(_))
    }

    /// The PAM command made safe: non-finite entries vent (0 MPa), the rest are clamped to
    /// the actuators' box `[0, p_max]`; zeros without the robot.
    pub fn safe_pressure(&self, command: &Vector2<f64>) -> Vector2<f64> {
        match self {
            Self::Alone(_) => Vector2::zeros(),
            Self::Worn(m) => {
                let limits = m.control_limits();
                Vector2::from_fn(|j, _| if command[j].is_finite() { command[j].clamp(limits.lo[6 + j], limits.hi[6 + j]) } else { 0.0 })
            }
        }
    }

    /// One step under the excitations reaching the muscles and a safe PAM command.
    pub fn step(&self, x: &PlantState, excitation: &Excitation, pressure_ref: &Vector2<f64>, dt: f64) -> PlantState {
        match self {
            Self::Alone(m) => {
                let next = m.step(&x.fixed_rows::<10>(0).into_owned(), excitation, dt);
                let mut out = PlantState::zeros();
                out.fixed_rows_mut::<10>(0).copy_from(&next);
                out
            }
            Self::Worn(m) => {
                let mut u = SVector::<f64, 8>::zeros();
                u.fixed_rows_mut::<6>(0).copy_from(excitation);
                u.fixed_rows_mut::<2>(6).copy_from(pressure_ref);
                m.step(x, &u, dt)
            }
        }
    }

    /// The PAM pressures of the state (MPa); zeros without the robot.
    pub fn pressures(&self, x: &PlantState) -> Vector2<f64> {
        match self {
            Self::Alone(_) => Vector2::zeros(),
            Self::Worn(_) => Vector2::new(x[10], x[11]),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ilqr::testing::{default_muscle_arm, default_muscle_arm_pam};

    #[test]
    fn each_plant_steps_as_its_model_and_the_command_is_made_safe() {
        let (alone, worn) = (Plant::Alone(default_muscle_arm()), Plant::Worn(default_muscle_arm_pam()));
        let mut x = PlantState::zeros();
        x[0] = 0.3;
        x[1] = 0.6;
        x.fixed_rows_mut::<6>(4).fill(0.2);
        let u = Excitation::repeat(0.3);
        let p = worn.safe_pressure(&Vector2::new(f64::NAN, 5.0));
        assert_eq!((p, alone.safe_pressure(&Vector2::new(0.4, 0.4))), (Vector2::new(0.0, 0.8), Vector2::zeros()));
        let next = worn.step(&x, &u, &p, 1e-3);
        let mut u8 = SVector::<f64, 8>::zeros();
        u8.fixed_rows_mut::<6>(0).fill(0.3);
        u8[7] = 0.8;
        assert_eq!(next, default_muscle_arm_pam().step(&x, &u8, 1e-3));
        let next = alone.step(&x, &u, &p, 1e-3);
        assert_eq!(next.fixed_rows::<10>(0).into_owned(), default_muscle_arm().step(&x.fixed_rows::<10>(0).into_owned(), &u, 1e-3));
        assert_eq!(next.fixed_rows::<4>(10).into_owned(), nalgebra::Vector4::zeros());
        assert_eq!((alone.nx(), worn.nx(), worn.has_robot()), (10, 14, true));
    }
}

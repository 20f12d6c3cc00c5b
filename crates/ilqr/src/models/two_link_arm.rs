//! Planar two-link arm, `M(q) qdd + C(q, qd) qd + G(q) + B qd = tau`.
//!
//! Joint 1 is shoulder flexion from the arm hanging down, joint 2 elbow flexion relative
//! to the upper arm; gravity acts in -y. State `[q1, q2, qd1, qd2]`, control `[tau1, tau2]`
//! (N m), discretised by semi-implicit Euler.

use nalgebra::{Matrix2, SMatrix, SVector, Vector2, Vector4};

use crate::dynamics::{Dynamics, Linearization};
use crate::integrator::{positions_velocities, semi_implicit_euler, semi_implicit_euler_jacobian};
use crate::Error;

/// Link parameters: mass (kg), length (m), COM distance from the proximal joint (m),
/// inertia about the COM (kg m^2), viscous damping (N m s/rad), gravity (m/s^2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwoLinkArmParams {
    pub masses: [f64; 2],
    pub lengths: [f64; 2],
    pub coms: [f64; 2],
    pub inertias: [f64; 2],
    pub gravity: f64,
    pub damping: [f64; 2],
}

/// A validated two-link arm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwoLinkArm {
    p: TwoLinkArmParams,
}

/// Forward dynamics and its partial derivatives at one state.
#[derive(Debug, Clone, Copy)]
pub struct ForwardDynamicsDerivatives {
    pub qdd: Vector2<f64>,
    /// d qdd / d q
    pub qdd_q: Matrix2<f64>,
    /// d qdd / d qd
    pub qdd_qd: Matrix2<f64>,
    /// d qdd / d tau = M^-1
    pub qdd_tau: Matrix2<f64>,
}

impl TwoLinkArm {
    pub fn new(p: TwoLinkArmParams) -> Result<Self, Error> {
        let checks: [(&'static str, &[f64]); 4] =
            [("masses", &p.masses), ("lengths", &p.lengths), ("coms", &p.coms), ("inertias", &p.inertias)];
        for (name, values) in checks {
            for &v in values {
                if !v.is_finite() {
                    return Err(Error::NonFinite { name });
                }
            }
        }
        for &m in &p.masses {
            if m <= 0.0 {
                return Err(Error::NotPositive { name: "masses", value: m });
            }
        }
        for &l in &p.lengths {
            if l <= 0.0 {
                return Err(Error::NotPositive { name: "lengths", value: l });
            }
        }
        for &c in &p.coms {
            if c < 0.0 {
                return Err(Error::Negative { name: "coms", value: c });
            }
        }
        for &i in &p.inertias {
            if i < 0.0 {
                return Err(Error::Negative { name: "inertias", value: i });
            }
        }
        if !p.gravity.is_finite() {
            return Err(Error::NonFinite { name: "gravity" });
        }
        for &b in &p.damping {
            if !b.is_finite() {
                return Err(Error::NonFinite { name: "damping" });
            }
            if b < 0.0 {
                return Err(Error::Negative { name: "damping", value: b });
            }
        }
        Ok(Self { p })
    }

    pub fn params(&self) -> &TwoLinkArmParams {
        &self.p
    }

    /// Joint-space inertia matrix `M(q)`; depends on the elbow angle only.
    #[inline]
    pub fn mass_matrix(&self, q2: f64) -> Matrix2<f64> {
        self.mass_matrix_at(q2.cos())
    }

    /// `M` from `cos q2`.
    #[inline]
    fn mass_matrix_at(&self, cos2: f64) -> Matrix2<f64> {
        let TwoLinkArmParams { masses: [m1, m2], lengths: [l1, _], coms: [c1, c2], inertias: [i1, i2], .. } = self.p;
        let m11 = i1 + i2 + m1 * c1 * c1 + m2 * (l1 * l1 + c2 * c2 + 2.0 * l1 * c2 * cos2);
        let m12 = i2 + m2 * (c2 * c2 + l1 * c2 * cos2);
        let m22 = i2 + m2 * c2 * c2;
        Matrix2::new(m11, m12, m12, m22)
    }

    /// Coriolis/centrifugal, gravity and damping terms: `C qd + G + B qd`.
    #[inline]
    fn bias(&self, tr: &Trig, qd: &Vector2<f64>) -> Vector2<f64> {
        let TwoLinkArmParams { masses: [m1, m2], lengths: [l1, _], coms: [c1, c2], gravity: g, damping: [b1, b2], .. } =
            self.p;
        let h = m2 * l1 * c2 * tr.s2;
        let coriolis = Vector2::new(-h * (2.0 * qd[0] * qd[1] + qd[1] * qd[1]), h * qd[0] * qd[0]);
        let s12 = tr.s12;
        let gravity = Vector2::new(g * ((m1 * c1 + m2 * l1) * tr.s1 + m2 * c2 * s12), g * m2 * c2 * s12);
        coriolis + gravity + Vector2::new(b1 * qd[0], b2 * qd[1])
    }

    /// Joint accelerations `qdd = M^-1 (tau - C qd - G - B qd)`.
    #[inline]
    pub fn forward_dynamics(&self, q: &Vector2<f64>, qd: &Vector2<f64>, tau: &Vector2<f64>) -> Vector2<f64> {
        let tr = Trig::new(q);
        let m = self.mass_matrix_at(tr.c2);
        solve_spd2(&m, &(tau - self.bias(&tr, qd)))
    }

    /// `qdd` and its analytic derivatives with respect to `q`, `qd` and `tau`.
    #[inline]
    pub fn forward_dynamics_derivatives(&self, q: &Vector2<f64>, qd: &Vector2<f64>, tau: &Vector2<f64>) -> ForwardDynamicsDerivatives {
        let TwoLinkArmParams { masses: [m1, m2], lengths: [l1, _], coms: [c1, c2], gravity: g, damping: [b1, b2], .. } =
            self.p;
        let tr = Trig::new(q);
        let m = self.mass_matrix_at(tr.c2);
        let m_inv = inverse_spd2(&m);
        let qdd = m_inv * (tau - self.bias(&tr, qd));

        // d/dq [tau - bias - M qdd] with qdd held fixed, then premultiply by M^-1.
        let (s2, c2q) = (tr.s2, tr.c2);
        let h_q2 = m2 * l1 * c2 * c2q;
        let h = m2 * l1 * c2 * s2;
        let c12 = tr.c12;
        let dg_dq1 = Vector2::new(g * ((m1 * c1 + m2 * l1) * tr.c1 + m2 * c2 * c12), g * m2 * c2 * c12);
        let dg_dq2 = Vector2::new(g * m2 * c2 * c12, g * m2 * c2 * c12);
        let dcor_dq2 = Vector2::new(-h_q2 * (2.0 * qd[0] * qd[1] + qd[1] * qd[1]), h_q2 * qd[0] * qd[0]);
        let dm_dq2 = Matrix2::new(-2.0 * m2 * l1 * c2 * s2, -m2 * l1 * c2 * s2, -m2 * l1 * c2 * s2, 0.0);
        let col_q1 = -dg_dq1;
        let col_q2 = -dg_dq2 - dcor_dq2 - dm_dq2 * qdd;
        let qdd_q = m_inv * Matrix2::from_columns(&[col_q1, col_q2]);

        let dcor_dqd1 = Vector2::new(-2.0 * h * qd[1], 2.0 * h * qd[0]);
        let dcor_dqd2 = Vector2::new(-2.0 * h * (qd[0] + qd[1]), 0.0);
        let col_qd1 = -dcor_dqd1 - Vector2::new(b1, 0.0);
        let col_qd2 = -dcor_dqd2 - Vector2::new(0.0, b2);
        let qdd_qd = m_inv * Matrix2::from_columns(&[col_qd1, col_qd2]);

        ForwardDynamicsDerivatives { qdd, qdd_q, qdd_qd, qdd_tau: m_inv }
    }

    /// Semi-implicit Euler step of the mechanics under a joint torque.
    #[inline]
    pub fn step_with_torque(&self, x: &Vector4<f64>, tau: &Vector2<f64>, dt: f64) -> Vector4<f64> {
        let (q, v) = positions_velocities(x);
        let a = self.forward_dynamics(&q, &v, tau);
        let (q1, v1) = semi_implicit_euler(&q, &v, &a, dt);
        Vector4::new(q1[0], q1[1], v1[0], v1[1])
    }

    /// Hand position relative to the shoulder (see [`hand_position`]).
    pub fn hand_position(&self, q: &Vector2<f64>) -> Vector2<f64> {
        hand_position(self.p.lengths, q)
    }

    /// `d hand / d q` (see [`hand_jacobian`]).
    pub fn hand_jacobian(&self, q: &Vector2<f64>) -> Matrix2<f64> {
        hand_jacobian(self.p.lengths, q)
    }
}

/// Hand position relative to the shoulder for link lengths `[l1, l2]` (m):
/// `l1 (sin q1, -cos q1) + l2 (sin(q1+q2), -cos(q1+q2))` (angles from hanging down).
pub fn hand_position(lengths: [f64; 2], q: &Vector2<f64>) -> Vector2<f64> {
    let [l1, l2] = lengths;
    let q12 = q[0] + q[1];
    Vector2::new(l1 * q[0].sin() + l2 * q12.sin(), -l1 * q[0].cos() - l2 * q12.cos())
}

/// `d hand / d q` of [`hand_position`]:
/// `[[l1 cos q1 + l2 cos q12, l2 cos q12], [l1 sin q1 + l2 sin q12, l2 sin q12]]`, `q12 = q1 + q2`.
pub fn hand_jacobian(lengths: [f64; 2], q: &Vector2<f64>) -> Matrix2<f64> {
    let [l1, l2] = lengths;
    let q12 = q[0] + q[1];
    let (c12, s12) = (l2 * q12.cos(), l2 * q12.sin());
    Matrix2::new(l1 * q[0].cos() + c12, c12, l1 * q[0].sin() + s12, s12)
}

#[cfg(test)]
mod kinematics_tests {
    use super::*;

    #[test]
    fn hand_jacobian_is_the_derivative_of_the_position() {
        let (l, q) = ([0.31, 0.42], Vector2::new(0.7, -1.1));
        let j = hand_jacobian(l, &q);
        let h = 1e-6;
        for c in 0..2 {
            let mut dq = Vector2::zeros();
            dq[c] = h;
            let fd = (hand_position(l, &(q + dq)) - hand_position(l, &(q - dq))) / (2.0 * h);
            assert!((fd - j.column(c)).amax() < 1e-9, "column {c}: {fd} vs {}", j.column(c));
        }
        assert!((hand_position(l, &Vector2::zeros()) - Vector2::new(0.0, -0.73)).amax() < 1e-15);
    }
}

/// Sines and cosines of `q1`, `q2` and `q1 + q2`: two `sin_cos` calls, the sum's by the
/// addition formulas (the trigonometry was a fifth of an iLQR iteration on this model).
struct Trig {
    s1: f64,
    c1: f64,
    s2: f64,
    c2: f64,
    s12: f64,
    c12: f64,
}

impl Trig {
    #[inline]
    fn new(q: &Vector2<f64>) -> Self {
        let ((s1, c1), (s2, c2)) = (q[0].sin_cos(), q[1].sin_cos());
        Self { s1, c1, s2, c2, s12: s1 * c2 + c1 * s2, c12: c1 * c2 - s1 * s2 }
    }
}

/// Solve `M x = b` for a 2x2 symmetric positive definite `M` (closed form, no allocation).
#[inline]
pub(crate) fn solve_spd2(m: &Matrix2<f64>, b: &Vector2<f64>) -> Vector2<f64> {
    inverse_spd2(m) * b
}

#[inline]
pub(crate) fn inverse_spd2(m: &Matrix2<f64>) -> Matrix2<f64> {
    let det = m[(0, 0)] * m[(1, 1)] - m[(0, 1)] * m[(1, 0)];
    Matrix2::new(m[(1, 1)], -m[(0, 1)], -m[(1, 0)], m[(0, 0)]) / det
}

impl Dynamics<4, 2> for TwoLinkArm {
    #[inline]
    fn step(&self, x: &SVector<f64, 4>, u: &SVector<f64, 2>, dt: f64) -> SVector<f64, 4> {
        self.step_with_torque(x, u, dt)
    }

    #[inline(always)]
    fn linearize(&self, x: &SVector<f64, 4>, u: &SVector<f64, 2>, dt: f64) -> Linearization<4, 2> {
        let (q, v) = positions_velocities(x);
        let d = self.forward_dynamics_derivatives(&q, &v, u);
        let (q1, v1) = semi_implicit_euler(&q, &v, &d.qdd, dt);
        let mut a_x = SMatrix::<f64, 2, 4>::zeros();
        a_x.fixed_columns_mut::<2>(0).copy_from(&d.qdd_q);
        a_x.fixed_columns_mut::<2>(2).copy_from(&d.qdd_qd);
        let (f_x, f_u) = semi_implicit_euler_jacobian::<4, 2>(&a_x, &d.qdd_tau, dt);
        Linearization { x_next: Vector4::new(q1[0], q1[1], v1[0], v1[1]), f_x, f_u }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn arm() -> TwoLinkArm {
        TwoLinkArm::new(TwoLinkArmParams {
            masses: [2.0, 1.5],
            lengths: [0.3, 0.35],
            coms: [0.15, 0.2],
            inertias: [0.02, 0.015],
            gravity: crate::GRAVITY,
            damping: [0.1, 0.05],
        })
        .unwrap()
    }

    #[test]
    fn hanging_arm_at_rest_is_an_equilibrium() {
        let qdd = arm().forward_dynamics(&Vector2::zeros(), &Vector2::zeros(), &Vector2::zeros());
        assert!(qdd.norm() < 1e-15);
    }

    #[test]
    fn mass_matrix_is_symmetric_positive_definite() {
        for q2 in [-3.0, -1.0, 0.0, 0.5, 2.0, 3.1] {
            let m = arm().mass_matrix(q2);
            assert_eq!(m[(0, 1)], m[(1, 0)]);
            assert!(m[(0, 0)] > 0.0 && m.determinant() > 0.0);
        }
    }

    #[test]
    fn rejects_bad_parameters() {
        let mut p = *arm().params();
        p.masses[1] = -1.0;
        assert!(matches!(TwoLinkArm::new(p), Err(Error::NotPositive { name: "masses", .. })));
        let mut p = *arm().params();
        p.lengths[0] = f64::NAN;
        assert!(matches!(TwoLinkArm::new(p), Err(Error::NonFinite { name: "lengths" })));
        let mut p = *arm().params();
        p.damping[0] = -0.1;
        assert!(matches!(TwoLinkArm::new(p), Err(Error::Negative { name: "damping", .. })));
    }

    #[test]
    fn energy_is_conserved_without_damping_to_first_order() {
        // A stiff check of the equations' consistency: with no damping and no torque,
        // the power balance d/dt (T + V) = 0 holds for the continuous dynamics.
        let mut p = *arm().params();
        p.damping = [0.0, 0.0];
        let arm = TwoLinkArm::new(p).unwrap();
        let q = Vector2::new(0.7, 1.1);
        let qd = Vector2::new(-1.3, 2.4);
        let qdd = arm.forward_dynamics(&q, &qd, &Vector2::zeros());
        let energy = |q: &Vector2<f64>, qd: &Vector2<f64>| {
            let m = arm.mass_matrix(q[1]);
            let TwoLinkArmParams { masses: [m1, m2], lengths: [l1, _], coms: [c1, c2], gravity: g, .. } = p;
            let v = -g * (m1 * c1 * q[0].cos() + m2 * (l1 * q[0].cos() + c2 * (q[0] + q[1]).cos()));
            0.5 * qd.dot(&(m * qd)) + v
        };
        let h = 1e-6;
        let de = (energy(&(q + qd * h), &(qd + qdd * h)) - energy(&(q - qd * h), &(qd - qdd * h))) / (2.0 * h);
        assert!(de.abs() < 1e-7, "dE/dt = {de}");
    }
}

//! The wearer's state estimate: an extended Kalman filter at the lagged time of its newest
//! proprioceptive sample, rolled forward through the internal model (a Smith predictor;
//! Miall & Wolpert 1996).
//!
//! At tick `i` the newest joint sample is of tick `i - d_p`. The filter, on the internal model
//! `x' = f(x, u)` driven by the efference copy `u` (the mean drive of each command sent):
//!
//! ```text
//! x- = f(x, u),   P- = A P A^T + B diag(sd(u)^2) B^T + Q_model
//! K = P- H^T (H P- H^T + R)^-1,   x = x- + K (y - H x-),   P = P- - K H P-
//! ```
//!
//! with `A, B` the model's Jacobians, `sd(u)` the motor noise of the command and `Q_model` the
//! variance of unexpected joint accelerations (`MODEL_ACCELERATION_SD`: the internal model is
//! not exact). Proprioception measures `H = [I_4 0]`. The seen hand is older by `d_v - d_p`
//! ticks; it is fused at the lagged time with `H = [J(q) 0]` and its variance inflated by how
//! far the hand could have moved in that gap, `(|J qd| (d_v - d_p) dt)^2`: in a still posture
//! it sharpens the estimate, during a 3 m/s throw it is all but ignored. The estimate of a later
//! tick is the internal model rolled forward from the lagged one with the commands already sent.
//!
//! The internal model changes at the movement onset (the wearer expects the robot's assist only
//! once it moves): a step from tick `s` uses the resting model for `s < onset`, else the moving
//! one.

use ilqr::models::two_link_arm::{hand_jacobian, hand_position};
use ilqr::Dynamics;
use nalgebra::{SMatrix, SVector, Vector2, Vector4};

use crate::error::{invalid, Error};
use crate::motor_noise::MotorNoise;

/// SD of unexpected joint accelerations the estimator allows for (rad/s^2): assumption, a few
/// rad/s^2, small against a throw's 50-100 rad/s^2.
pub const MODEL_ACCELERATION_SD: f64 = 5.0;
/// Initial variance of every state: the throw starts from a held posture, known well.
pub const INITIAL_VARIANCE: f64 = 1e-6;

/// The commands sent, by the tick at which each acts; before the trial (negative ticks) the
/// first one, the hold, acted.
#[derive(Debug, Clone, Copy)]
pub struct EfferenceCopy<'a, const NU: usize>(pub &'a [SVector<f64, NU>]);

impl<const NU: usize> EfferenceCopy<'_, NU> {
    pub fn at(&self, tick: i64) -> &SVector<f64, NU> {
        &self.0[tick.max(0) as usize]
    }
}

/// The internal model: one for the still posture, one from the movement onset on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InternalModel<M> {
    pub rest: M,
    pub moving: M,
    /// First tick stepped by `moving`.
    pub onset: i64,
}

impl<M> InternalModel<M> {
    /// One model throughout.
    pub fn single(model: M) -> Self
    where
        M: Clone,
    {
        Self { rest: model.clone(), moving: model, onset: i64::MAX }
    }

    pub fn at(&self, tick: i64) -> &M {
        if tick >= self.onset {
            &self.moving
        } else {
            &self.rest
        }
    }
}

/// Vision of the hand: link lengths, noise and lag behind proprioception.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Vision {
    /// Upper arm and forearm-to-ball lengths (m) of the hand kinematics.
    pub lengths: [f64; 2],
    /// SD of the seen hand position (m).
    pub noise: f64,
    /// Ticks by which vision is older than proprioception (`d_v - d_p`).
    pub lag: usize,
}

/// Noise the filter assumes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorNoise {
    /// Proprioceptive SDs of the joint angles (rad) and velocities (rad/s).
    pub angle: f64,
    pub velocity: f64,
    /// On the commands (the same model that perturbs them).
    pub motor: MotorNoise,
}

#[derive(Debug, Clone, PartialEq)]
pub struct DelayedEstimator<M, const NX: usize, const NU: usize> {
    model: InternalModel<M>,
    dt: f64,
    /// The estimate of the state at `lag_tick`, and its covariance.
    x: SVector<f64, NX>,
    p: SMatrix<f64, NX, NX>,
    lag_tick: i64,
    motor: MotorNoise,
    r_proprio: SMatrix<f64, 4, 4>,
    q_model: SMatrix<f64, NX, NX>,
    vision: Option<Vision>,
}

impl<M: Dynamics<NX, NU>, const NX: usize, const NU: usize> DelayedEstimator<M, NX, NU> {
    /// An estimate `x0` of the state at `start_tick`, known to `INITIAL_VARIANCE`.
    pub fn new(model: InternalModel<M>, x0: SVector<f64, NX>, dt: f64, start_tick: i64, noise: SensorNoise, vision: Option<Vision>) -> Result<Self, Error> {
        if NX < 4 {
            return invalid("model", format!("must have the joint state [q1, q2, qd1, qd2] first, got {NX} states"));
        }
        if !(dt.is_finite() && dt > 0.0) {
            return invalid("dt", format!("must be finite and > 0, got {dt}"));
        }
        if x0.iter().any(|v| !v.is_finite()) {
            return Err(Error::NonFinite { name: "x0" });
        }
        for (name, v) in [("angle_noise", noise.angle), ("velocity_noise", noise.velocity), ("vision_noise", vision.map_or(1.0, |v| v.noise))] {
            if !(v.is_finite() && v > 0.0) {
                return invalid(name, format!("must be finite and > 0, got {v}"));
            }
        }
        let (a2, v2) = (noise.angle.powi(2), noise.velocity.powi(2));
        let r_proprio = SMatrix::<f64, 4, 4>::from_diagonal(&Vector4::new(a2, a2, v2, v2)) + SMatrix::<f64, 4, 4>::identity() * 1e-12;
        let mut q_model = SMatrix::<f64, NX, NX>::zeros();
        let acc = (MODEL_ACCELERATION_SD * dt).powi(2);
        q_model[(2, 2)] = acc;
        q_model[(3, 3)] = acc;
        Ok(Self { model, dt, x: x0, p: SMatrix::identity() * INITIAL_VARIANCE, lag_tick: start_tick, motor: noise.motor, r_proprio, q_model, vision })
    }

    /// The estimate of the state at [`Self::lag_tick`].
    pub fn x(&self) -> &SVector<f64, NX> {
        &self.x
    }

    pub fn covariance(&self) -> &SMatrix<f64, NX, NX> {
        &self.p
    }

    pub fn lag_tick(&self) -> i64 {
        self.lag_tick
    }

    /// Advance the lagged estimate by one tick and fuse that tick's joint sample `proprio`
    /// and the (older) seen hand position `vision`.
    pub fn update(&mut self, commands: EfferenceCopy<'_, NU>, proprio: &Vector4<f64>, vision: Option<&Vector2<f64>>) {
        self.predict_covariance(commands.at(self.lag_tick));
        self.lag_tick += 1;
        let mut h = SMatrix::<f64, 4, NX>::zeros();
        h.fixed_columns_mut::<4>(0).fill_with_identity();
        let innovation = proprio - self.x.fixed_rows::<4>(0);
        self.fuse(&h, &self.r_proprio.clone(), &innovation);
        if let (Some(seen), Some(v)) = (vision, self.vision) {
            self.fuse_vision(seen, &v);
        }
    }

    /// `x- = f(x, u)`, `P- = A P A^T + B Sigma_u B^T + Q_model` with the model of the lagged tick.
    fn predict_covariance(&mut self, u: &SVector<f64, NU>) {
        let model = self.model.at(self.lag_tick);
        let lin = model.linearize(&self.x, u, self.dt);
        let var = self.motor.sd(u).map(|s| s * s);
        let b_scaled = SMatrix::<f64, NX, NU>::from_fn(|r, c| lin.f_u[(r, c)] * var[c]);
        self.p = lin.f_x * self.p * lin.f_x.transpose() + b_scaled * lin.f_u.transpose() + self.q_model;
        self.x = model.step(&self.x, u, self.dt);
    }

    fn fuse_vision(&mut self, seen: &Vector2<f64>, v: &Vision) {
        let q = Vector2::new(self.x[0], self.x[1]);
        let (pos, jac) = (hand_position(v.lengths, &q), hand_jacobian(v.lengths, &q));
        let gap = (jac * Vector2::new(self.x[2], self.x[3])).abs() * (v.lag as f64 * self.dt);
        let mut h = SMatrix::<f64, 2, NX>::zeros();
        h.fixed_columns_mut::<2>(0).copy_from(&jac);
        let r = SMatrix::<f64, 2, 2>::from_diagonal(&gap.map(|g| v.noise * v.noise + g * g));
        self.fuse(&h, &r, &(seen - pos));
    }

    /// The Kalman update with measurement matrix `h`, noise `r` and `innovation`.
    fn fuse<const NY: usize>(&mut self, h: &SMatrix<f64, NY, NX>, r: &SMatrix<f64, NY, NY>, innovation: &SVector<f64, NY>) {
        let ph = self.p * h.transpose();
        // `h P h^T + r` is positive definite (r is); a singular one means a non-finite P, and
        // the sample is then left out rather than spreading NaN.
        let Some(gain) = right_divide_spd(&ph, &(h * ph + r)) else { return };
        self.x += gain * innovation;
        self.p -= gain * ph.transpose();
        self.p = (self.p + self.p.transpose()) * 0.5;
    }

    /// The estimate `ahead` ticks after the lagged one, rolled forward with the commands that
    /// act in between (each step with the model of its tick).
    pub fn predict(&self, commands: EfferenceCopy<'_, NU>, ahead: usize) -> SVector<f64, NX> {
        let mut x = self.x;
        for s in self.lag_tick..self.lag_tick + ahead as i64 {
            x = self.model.at(s).step(&x, commands.at(s), self.dt);
        }
        x
    }
}

/// `b s^-1` for a symmetric positive definite `s` (Cholesky, `s = L L^T`); `None` if `s` is not
/// positive definite.
fn right_divide_spd<const R: usize, const N: usize>(b: &SMatrix<f64, R, N>, s: &SMatrix<f64, N, N>) -> Option<SMatrix<f64, R, N>> {
    let mut l = SMatrix::<f64, N, N>::zeros();
    for j in 0..N {
        let d = s[(j, j)] - (0..j).map(|k| l[(j, k)] * l[(j, k)]).sum::<f64>();
        if !(d > 0.0) {
            return None;
        }
        l[(j, j)] = d.sqrt();
        for i in j + 1..N {
            l[(i, j)] = (s[(i, j)] - (0..j).map(|k| l[(i, k)] * l[(j, k)]).sum::<f64>()) / l[(j, j)];
        }
    }
    // Row by row, x s = b  <=>  s x^T = b^T: forward with L, back with L^T.
    let mut x = *b;
    for r in 0..R {
        for j in 0..N {
            x[(r, j)] = (x[(r, j)] - (0..j).map(|k| l[(j, k)] * x[(r, k)]).sum::<f64>()) / l[(j, j)];
        }
        for j in (0..N).rev() {
            x[(r, j)] = (x[(r, j)] - (j + 1..N).map(|k| l[(k, j)] * x[(r, k)]).sum::<f64>()) / l[(j, j)];
        }
    }
    Some(x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sensing::DelayLine;
    use ilqr::models::rollout::rollout;
    use ilqr::LinearModel;
    use nalgebra::{Matrix4, Matrix4x2};

    const DT: f64 = 1e-3;

    fn coupled() -> LinearModel<4, 2> {
        let a = Matrix4::identity() + Matrix4::new(0., 0., 1., 0., 0., 0., 0., 1., -40., 5., -2., 0., 3., -60., 0., -3.) * DT;
        let b = Matrix4x2::new(0., 0., 0., 0., 2.0, 0.3, 0.1, 1.5) * DT;
        LinearModel::new(a, b).unwrap()
    }

    fn noise(angle: f64, velocity: f64, sd: f64) -> SensorNoise {
        SensorNoise { angle, velocity, motor: MotorNoise::new(0.0, sd).unwrap() }
    }

    /// The textbook linear Kalman filter, written out here (Joseph form of the covariance update).
    fn kalman_step(m: &LinearModel<4, 2>, x: &Vector4<f64>, p: &Matrix4<f64>, u: &Vector2<f64>, y: &Vector4<f64>, q: &Matrix4<f64>, r: &Matrix4<f64>) -> (Vector4<f64>, Matrix4<f64>) {
        let (a, b) = (m.a, m.b);
        let x_prior = a * x + b * u;
        let p_prior = a * p * a.transpose() + q;
        let k = p_prior * (p_prior + r).try_inverse().unwrap();
        let i_k = Matrix4::identity() - k;
        (x_prior + k * (y - x_prior), i_k * p_prior * i_k.transpose() + k * r * k.transpose())
    }

    #[test]
    fn right_division_by_a_positive_definite_matrix_solves_it() {
        let s = Matrix4::new(4.0, 1.0, 0.5, 0.0, 1.0, 3.0, 0.2, 0.1, 0.5, 0.2, 2.0, 0.3, 0.0, 0.1, 0.3, 1.0);
        let b = SMatrix::<f64, 3, 4>::from_fn(|r, c| (r * 4 + c) as f64 - 5.0);
        let x = right_divide_spd(&b, &s).unwrap();
        assert!((x * s - b).amax() < 1e-14);
        assert!(right_divide_spd(&b, &(-s)).is_none() && right_divide_spd(&b, &(s * f64::NAN)).is_none());
    }

    #[test]
    fn on_a_linear_model_the_filter_is_the_linear_kalman_filter() {
        let m = coupled();
        let sd = 0.5;
        let mut est = DelayedEstimator::new(InternalModel::single(m), Vector4::zeros(), DT, 0, noise(0.01, 0.1, sd), None).unwrap();
        let commands: Vec<Vector2<f64>> = (0..200).map(|k| Vector2::new((k as f64 * 0.1).sin(), 0.3)).collect();
        let q = m.b * m.b.transpose() * sd * sd + Matrix4::from_diagonal(&Vector4::new(0.0, 0.0, 1.0, 1.0)) * (MODEL_ACCELERATION_SD * DT).powi(2);
        let r = Matrix4::from_diagonal(&Vector4::new(1e-4, 1e-4, 1e-2, 1e-2)) + Matrix4::identity() * 1e-12;
        let (mut x, mut p) = (Vector4::zeros(), Matrix4::identity() * INITIAL_VARIANCE);
        for k in 0..199 {
            let y = Vector4::new(0.01 * k as f64, -0.02, (k as f64 * 0.3).cos(), 0.5);
            est.update(EfferenceCopy(&commands), &y, None);
            (x, p) = kalman_step(&m, &x, &p, &commands[k], &y, &q, &r);
            assert!((est.x() - x).amax() < 1e-12 * (1.0 + x.amax()), "tick {k}: x {} vs {}", est.x(), x);
            assert!((est.covariance() - p).amax() < 1e-12 * p.amax(), "tick {k}: P");
        }
    }

    #[test]
    fn decoupled_states_reach_the_scalar_steady_state_in_closed_form() {
        // Each state its own scalar filter x' = a x + b u + w: the steady prior p solves
        // p^2 + (r (1 - a^2) - q) p - q r = 0, the posterior is p r / (p + r).
        let diag = [0.9, 0.95, 0.8, 0.99];
        let a = Matrix4::from_diagonal(&Vector4::from(diag));
        let b = Matrix4x2::new(0.3, 0., 0., 0., 0., 0., 0., 0.2);
        let sd = 0.4;
        let m = LinearModel::new(a, b).unwrap();
        let mut est = DelayedEstimator::new(InternalModel::single(m), Vector4::zeros(), DT, 0, noise(0.02, 0.05, sd), None).unwrap();
        let commands = vec![Vector2::zeros(); 20_000];
        for _ in 0..20_000 {
            est.update(EfferenceCopy(&commands), &Vector4::zeros(), None);
        }
        let acc = (MODEL_ACCELERATION_SD * DT).powi(2);
        let q = [(0.3 * sd).powi(2), 0.0, acc, (0.2 * sd).powi(2) + acc];
        let r = [0.02f64.powi(2), 0.02f64.powi(2), 0.05f64.powi(2), 0.05f64.powi(2)].map(|v| v + 1e-12);
        for i in 0..4 {
            let c = r[i] * (1.0 - diag[i] * diag[i]) - q[i];
            let prior = 0.5 * (-c + (c * c + 4.0 * q[i] * r[i]).sqrt());
            let posterior = prior * r[i] / (prior + r[i]);
            let got = est.covariance()[(i, i)];
            assert!((got - posterior).abs() <= 1e-9 * posterior.max(1e-300) + 1e-20, "state {i}: {got:e} vs {posterior:e}");
        }
        assert!(est.covariance().iter().enumerate().all(|(k, v)| k % 5 == 0 || *v == 0.0), "decoupled states stay uncorrelated");
    }

    #[test]
    fn nothing_newer_than_the_proprioceptive_delay_reaches_the_estimate() {
        // Two arms whose true state differs from tick m on: identical predictions until m + d.
        let (d, m, n) = (25usize, 40usize, 120usize);
        let commands = vec![Vector2::zeros(); n + 10];
        let runs: Vec<Vec<Vector4<f64>>> = [false, true]
            .iter()
            .map(|&corrupt| {
                let mut est = DelayedEstimator::new(InternalModel::single(coupled()), Vector4::zeros(), DT, -(d as i64) - 1, noise(0.01, 0.1, 0.5), None).unwrap();
                let mut line = DelayLine::new(d, Vector4::zeros());
                (0..n)
                    .map(|i| {
                        let truth = Vector4::repeat(0.01 * i as f64 + if corrupt && i >= m { 1e3 } else { 0.0 });
                        line.push(truth);
                        est.update(EfferenceCopy(&commands), &line.delayed(), None);
                        est.predict(EfferenceCopy(&commands), d + 5)
                    })
                    .collect()
            })
            .collect();
        let first_difference = (0..n).find(|&i| runs[0][i] != runs[1][i]);
        assert_eq!(first_difference, Some(m + d));
    }

    #[test]
    fn predict_rolls_the_efference_copy_forward_with_each_ticks_model() {
        let rest = coupled();
        let moving = LinearModel::new(rest.a * 0.99, rest.b * 3.0).unwrap();
        let commands: Vec<Vector2<f64>> = (0..30).map(|k| Vector2::new(k as f64, -0.5 * k as f64)).collect();
        let model = InternalModel { rest, moving, onset: 4 };
        let x0 = Vector4::new(0.1, -0.2, 0.3, 0.4);
        let est = DelayedEstimator::new(model, x0, DT, -3, noise(0.01, 0.1, 0.5), None).unwrap();
        // Ticks -3..0 act with command 0 (the hold), 0..4 on the resting model, 4..9 on the moving one.
        let before: Vec<Vector2<f64>> = (-3..4).map(|s: i64| commands[s.max(0) as usize]).collect();
        let at_onset = *rollout(&rest, &x0, &before, DT).last().unwrap();
        let want = *rollout(&moving, &at_onset, &commands[4..9], DT).last().unwrap();
        assert_eq!(est.predict(EfferenceCopy(&commands), 12), want);
        assert_eq!(est.predict(EfferenceCopy(&commands), 0), x0);
    }

    #[test]
    fn a_still_hand_is_seen_and_a_fast_one_all_but_ignored() {
        // The same 1 cm visual innovation in q1 moves a still estimate and barely a fast one.
        let lengths = [0.3, 0.35];
        let shift = |qd: f64| {
            let x0 = Vector4::new(0.5, 0.8, qd, 0.0);
            let m = LinearModel::new(Matrix4::identity(), Matrix4x2::zeros()).unwrap();
            let vision = Vision { lengths, noise: 0.005, lag: 100 };
            let mut est = DelayedEstimator::new(InternalModel::single(m), x0, DT, 0, noise(0.05, 1.0, 0.0), Some(vision)).unwrap();
            est.p = Matrix4::identity() * 1e-3;
            let q = Vector2::new(x0[0], x0[1]);
            let seen = hand_position(lengths, &q) + hand_jacobian(lengths, &q) * Vector2::new(0.01, 0.0);
            est.update(EfferenceCopy(&[Vector2::zeros()]), &x0, Some(&seen));
            est.x()[0] - x0[0]
        };
        let (still, fast) = (shift(0.0), shift(10.0));
        assert!(still > 0.003 && fast.abs() < 0.03 * still, "still {still}, fast {fast}");
    }
}

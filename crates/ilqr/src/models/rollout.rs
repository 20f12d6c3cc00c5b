//! Open-loop rollouts of a model: `x[0] = x0`, `x[k+1] = f(x[k], u[k])` for `k < N`, so
//! `N` controls give `N + 1` states. The solver's own rollouts (with costs, into its
//! preallocated buffers) are in `forward_pass`; these allocate the returned trajectory and
//! serve callers that want the states of a control sequence.

use nalgebra::{SVector, Vector2};

use super::arm_pam::ArmPam;
use crate::dynamics::Dynamics;
use crate::Error;

/// The `steps + 1` states of `x[k+1] = step(k, x[k])` from `x0`.
pub fn simulate<const NX: usize>(x0: &SVector<f64, NX>, steps: usize, mut step: impl FnMut(usize, &SVector<f64, NX>) -> SVector<f64, NX>) -> Vec<SVector<f64, NX>> {
    let mut xs = Vec::with_capacity(steps + 1);
    xs.push(*x0);
    for k in 0..steps {
        let next = step(k, &xs[k]);
        xs.push(next);
    }
    xs
}

/// Open-loop rollout of `us` from `x0` with step `dt`: `us.len() + 1` states.
pub fn rollout<M: Dynamics<NX, NU>, const NX: usize, const NU: usize>(model: &M, x0: &SVector<f64, NX>, us: &[SVector<f64, NU>], dt: f64) -> Vec<SVector<f64, NX>> {
    simulate(x0, us.len(), |k, x| model.step(x, &us[k], dt))
}

impl ArmPam {
    /// Open-loop rollout with an extra joint torque `tau_ext[k]` at step `k` (the wearer's
    /// own, say); `None` is no extra torque, i.e. [`rollout`]. Errors if `tau_ext` does not
    /// have one torque per control.
    pub fn rollout_with_torque(&self, x0: &SVector<f64, 8>, us: &[SVector<f64, 2>], tau_ext: Option<&[Vector2<f64>]>, dt: f64) -> Result<Vec<SVector<f64, 8>>, Error> {
        match tau_ext {
            None => Ok(rollout(self, x0, us, dt)),
            Some(t) if t.len() == us.len() => Ok(simulate(x0, us.len(), |k, x| self.step_with_torque(x, &us[k], &t[k], dt))),
            Some(t) => Err(Error::Invalid { name: "tau_ext", reason: format!("has {} torques for {} controls", t.len(), us.len()) }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::{LinearModel, PamParams, TwoLinkArm, TwoLinkArmParams};
    use nalgebra::Vector1;

    #[test]
    fn linear_rollout_is_the_closed_form() {
        // x' = a x + b u: x[k] = a^k x0 + sum_{j<k} a^(k-1-j) b u[j].
        let m = LinearModel::new(nalgebra::Matrix1::new(0.9), nalgebra::Matrix1::new(0.5)).unwrap();
        let us: Vec<_> = (0..5).map(|k| Vector1::new(k as f64 - 2.0)).collect();
        let xs = rollout(&m, &Vector1::new(1.0), &us, 0.1);
        assert_eq!(xs.len(), 6);
        for k in 0..=5 {
            let closed = 0.9f64.powi(k as i32) + (0..k).map(|j| 0.9f64.powi((k - 1 - j) as i32) * 0.5 * us[j][0]).sum::<f64>();
            assert!((xs[k][0] - closed).abs() < 1e-14, "k = {k}: {} vs {closed}", xs[k][0]);
        }
    }

    fn plant() -> ArmPam {
        let arm = TwoLinkArm::new(TwoLinkArmParams { masses: [2.0, 1.5], lengths: [0.3, 0.35], coms: [0.15, 0.2], inertias: [0.02, 0.03], gravity: crate::GRAVITY, damping: [0.1, 0.1] }).unwrap();
        ArmPam::new(arm, [PamParams::default(); 2]).unwrap()
    }

    #[test]
    fn torque_rollout_steps_with_each_torque_and_checks_its_length() {
        let p = plant();
        let x0 = SVector::<f64, 8>::from([0.1, 0.5, 0.0, 0.0, 0.1, 0.1, 0.1, 0.1]);
        let us = vec![SVector::<f64, 2>::new(0.4, 0.2); 20];
        let taus: Vec<_> = (0..20).map(|k| Vector2::new(0.1 * k as f64, -0.05)).collect();
        let xs = p.rollout_with_torque(&x0, &us, Some(&taus), 1e-3).unwrap();
        let mut x = x0;
        for k in 0..20 {
            x = p.step_with_torque(&x, &us[k], &taus[k], 1e-3);
            assert_eq!(xs[k + 1], x);
        }
        assert_eq!(p.rollout_with_torque(&x0, &us, None, 1e-3).unwrap(), rollout(&p, &x0, &us, 1e-3));
        assert!(matches!(p.rollout_with_torque(&x0, &us, Some(&taus[..3]), 1e-3), Err(Error::Invalid { name: "tau_ext", .. })));
    }
}

//! Rollouts: open loop for the initial guess, closed loop for the line search
//! (`u = clamp(u_bar + s k + K (x - x_bar))`, Tassa et al. 2012, 2014).

use nalgebra::SVector;

use crate::solution::Gains;
use crate::cost::Cost;
use crate::dynamics::{ControlBounds, Dynamics};

/// Open-loop rollout of `u` from `x[0]`, writing `x[1..]`; returns the total cost.
pub fn rollout<M, C, const NX: usize, const NU: usize>(model: &M, cost: &C, dt: f64, u: &[SVector<f64, NU>], x: &mut [SVector<f64, NX>]) -> f64
where
    M: Dynamics<NX, NU>,
    C: Cost<NX, NU>,
{
    let mut total = 0.0;
    for t in 0..u.len() {
        total += cost.running(&x[t], &u[t], dt);
        x[t + 1] = model.step(&x[t], &u[t], dt);
    }
    total + cost.terminal(&x[u.len()])
}

/// Closed-loop rollout around the nominal `(x_bar, u_bar)` with step length `s`, writing
/// `(x_new, u_new)`; returns the total cost (possibly non-finite).
#[allow(clippy::too_many_arguments)]
pub fn forward_pass<M, C, const NX: usize, const NU: usize>(
    model: &M,
    cost: &C,
    dt: f64,
    bounds: &ControlBounds<NU>,
    x_bar: &[SVector<f64, NX>],
    u_bar: &[SVector<f64, NU>],
    gains: &Gains<NX, NU>,
    s: f64,
    x_new: &mut [SVector<f64, NX>],
    u_new: &mut [SVector<f64, NU>],
) -> f64
where
    M: Dynamics<NX, NU>,
    C: Cost<NX, NU>,
{
    x_new[0] = x_bar[0];
    let mut total = 0.0;
    for t in 0..u_bar.len() {
        let u = u_bar[t] + gains.feedforward[t] * s + gains.feedback[t] * (x_new[t] - x_bar[t]);
        u_new[t] = bounds.clamp(&u);
        total += cost.running(&x_new[t], &u_new[t], dt);
        x_new[t + 1] = model.step(&x_new[t], &u_new[t], dt);
    }
    total + cost.terminal(&x_new[u_bar.len()])
}

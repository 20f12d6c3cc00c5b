//! The Riccati-like backward pass of control-limited iLQR (Tassa, Erez & Todorov 2012;
//! Tassa, Mansard & Todorov 2014).
//!
//! ```text
//! Q_x  = l_x  + f_x' V'_x          Q_u  = l_u  + f_u' V'_x
//! Q_xx = l_xx + f_x' V'_xx f_x     Q_uu = l_uu + f_u' V'_xx f_u     Q_ux = l_ux + f_u' V'_xx f_x
//! regularised: Q~uu = Q_uu + mu f_u' f_u,  Q~ux = Q_ux + mu f_u' f_x   (V_xx + mu I)
//! k = box-QP(Q~uu, Q_u),  K = -Q~uu_ff^-1 Q~ux_f on the free set, 0 where clamped
//! V_x  = Q_x  + K' Q_u
//! V_xx = Q_xx + K' Q_uu K + K' Q_ux + Q_ux' K
//! ```
//! `V_x` is the closed-loop costate at the nominal (as in crocoddyl), not Tassa 2012's
//! value of the stepped policy (which adds `K' Q_uu k + Q_ux' k`): with it the linear term of
//! the expected reduction, `sum k' Q_u`, is the exact slope of the line search at step 0 for
//! any gains, clamped or regularised ones included, so the acceptance test never rejects a
//! true descent direction. Both agree where `k = 0`, i.e. at convergence.
//!
//! With gaps (a multiple-shooting nominal, see [`crate::solver`]'s state warm start) the
//! nominal's own defects `f_t = f(x_{t-1}, u_{t-1}) - x_t` (`f_0 = x0 - x_0`) enter the value
//! model as in crocoddyl's FDDP (Mastalli et al. 2020): the quadratic value model at knot `t`
//! is expanded about the state the dynamics actually reach, so after the Riccati step
//! `V_x += V_xx f_t`, which makes the next knot's
//! `Q_x = l_x + f_x' (V'_x + V'_xx f')` (and likewise `Q_u`). The gaps add to the expected
//! reduction `sum_t V_x' f_t` (linear) and `-1/2 sum_t f_t' V_xx f_t` (quadratic); the part
//! that depends on the trial trajectory is [`gap_correction`]. With gaps the regularisation
//! is crocoddyl's, `Q_uu + mu I` and `V_xx + mu I`: as `mu` grows the step tends to the
//! rollout of the nominal controls, which closes every gap and which the model then
//! predicts to cost about `1/2 mu sum |f_t|^2`, so a gap-closing step is always accepted
//! before the regularisation runs out.
//!
//! With motor noise (see [`crate::noise`]) `Q_u` and `Q_uu` also carry the expected-cost
//! penalty `P(u) = 1/2 sum_i sigma_i(u)^2 g_i`, `g = diag(f_u' V'_xx f_u)`, which is written
//! to `noise_g` for the line search; without noise that code is not run at all.

use nalgebra::{SMatrix, SVector};

use crate::box_qp::box_qp;
use crate::cost::{CostExpansion, TerminalExpansion};
use crate::dynamics::{ControlBounds, Linearization};
use crate::noise::MotorNoise;
use crate::solution::{Gains, ValueExpansion};

/// Predicted cost change of a step of length `s`: `s * linear + s^2 * quadratic` (< 0 is a decrease).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ExpectedReduction {
    pub linear: f64,
    pub quadratic: f64,
}

impl ExpectedReduction {
    /// Predicted decrease (positive is good) for step length `s`.
    pub fn decrease(&self, s: f64) -> f64 {
        -(s * self.linear + s * s * self.quadratic)
    }
}

/// One backward pass at regularisation `mu`. Writes `gains` and `value` in place; `gains`'s
/// previous feedforward warm-starts each box-QP. `None` if some `Q~uu` restricted to its free
/// set is not positive definite (raise `mu` and call again). `noise_g[t]` receives
/// `diag(f_u' V'_xx f_u)` when `noise` is not zero (left alone otherwise). `gaps` (`N + 1`
/// defects of a multiple-shooting nominal) are carried in the value model; `None` is a
/// nominal that is a rollout (and runs exactly the gap-free arithmetic).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn backward_pass<const NX: usize, const NU: usize>(
    lin: &[Linearization<NX, NU>],
    exp: &[CostExpansion<NX, NU>],
    terminal: &TerminalExpansion<NX>,
    u: &[SVector<f64, NU>],
    bounds: &ControlBounds<NU>,
    mu: f64,
    gains: &mut Gains<NX, NU>,
    value: &mut ValueExpansion<NX>,
    noise: &MotorNoise<NU>,
    noise_g: &mut [SVector<f64, NU>],
    gaps: Option<&[SVector<f64, NX>]>,
) -> Option<ExpectedReduction> {
    let n = u.len();
    let noisy = !noise.is_zero();
    value.v_x[n] = terminal.l_x;
    value.v_xx[n] = terminal.l_xx;
    let mut dv = ExpectedReduction::default();
    if let Some(f) = gaps {
        carry_gap(value, n, &f[n], mu, &mut dv);
    }
    for t in (0..n).rev() {
        let (f, e) = (&lin[t], &exp[t]);
        let (vx, vxx) = (value.v_x[t + 1], value.v_xx[t + 1]);
        let fu_t = f.f_u.transpose();
        let q_x = e.l_x + f.f_x.tr_mul(&vx);
        let mut q_u = e.l_u + fu_t * vx;
        // f_x' V'_xx f_x as (V'_xx f_x)' f_x with V'_xx symmetric: two `tr_mul`s, which
        // inline (the NX x NX `*` stayed a call, compiled without the AVX2 build's vectors).
        let q_xx = e.l_xx + vxx.tr_mul(&f.f_x).tr_mul(&f.f_x);
        let fu_vxx = fu_t * vxx;
        let fu_vxx_fu = fu_vxx * f.f_u;
        let mut q_uu = e.l_uu + fu_vxx_fu;
        if noisy {
            let g = fu_vxx_fu.diagonal();
            let (p_u, p_uu) = noise.penalty_derivatives(&u[t], &g);
            q_u += p_u;
            for i in 0..NU {
                q_uu[(i, i)] += p_uu[i];
            }
            noise_g[t] = g;
        }
        let q_ux = e.l_ux + fu_vxx * f.f_x;
        let (q_uu_reg, q_ux_reg) = if mu == 0.0 {
            // The common case (the schedule drops mu to 0): skip two products that vanish.
            (q_uu, q_ux)
        } else if gaps.is_some() {
            // crocoddyl's: mu I on Q_uu here and on V_xx (in carry_gap).
            (q_uu + SMatrix::<f64, NU, NU>::identity() * mu, q_ux)
        } else {
            (q_uu + (fu_t * f.f_u) * mu, q_ux + (fu_t * f.f_x) * mu)
        };
        let q_uu_reg = (q_uu_reg + q_uu_reg.transpose()) * 0.5;

        let lower = bounds.lo - u[t];
        let upper = bounds.hi - u[t];
        let qp = box_qp(&q_uu_reg, &q_u, &lower, &upper, &gains.feedforward[t])?;
        let k = qp.x;
        let big_k = -qp.solve_free(&q_ux_reg);
        gains.feedforward[t] = k;
        gains.feedback[t] = big_k;

        let kt = big_k.transpose();
        value.v_x[t] = q_x + kt * q_u;
        // K' Q_uu K + K' Q_ux factored as K' (Q_uu K + Q_ux): a third fewer products.
        let v_xx = q_xx + kt * (q_uu * big_k + q_ux) + q_ux.transpose() * big_k;
        value.v_xx[t] = (v_xx + v_xx.transpose()) * 0.5;
        dv.linear += k.dot(&q_u);
        dv.quadratic += 0.5 * k.dot(&(q_uu * k));
        if let Some(f) = gaps {
            carry_gap(value, t, &f[t], mu, &mut dv);
        }
    }
    Some(dv)
}

/// Regularise knot `t`'s value Hessian (`V_xx + mu I`), re-centre its value model on the
/// state the dynamics reach (`V_x += V_xx f`) and add the gap's terms to the expected
/// reduction.
#[inline(always)]
fn carry_gap<const NX: usize>(value: &mut ValueExpansion<NX>, t: usize, f: &SVector<f64, NX>, mu: f64, dv: &mut ExpectedReduction) {
    if mu != 0.0 {
        value.v_xx[t] += SMatrix::<f64, NX, NX>::identity() * mu;
    }
    let vxx_f = value.v_xx[t] * f;
    value.v_x[t] += vxx_f;
    dv.linear += value.v_x[t].dot(f);
    dv.quadratic -= 0.5 * f.dot(&vxx_f);
}

/// The trial-dependent part of the expected reduction with gaps: a step of length `s` whose
/// trajectory is `x_new` around the nominal `x_bar` is predicted to reduce the cost by
/// `decrease(s) + (s - s^2) c` with `c = -sum_t f_t' V_xx,t (x_new,t - x_bar,t)` (crocoddyl's
/// FDDP model; the term vanishes at `s = 1`, when the gaps close).
#[inline(always)]
pub fn gap_correction<const NX: usize>(gaps: &[SVector<f64, NX>], value: &ValueExpansion<NX>, x_bar: &[SVector<f64, NX>], x_new: &[SVector<f64, NX>]) -> f64 {
    let mut c = 0.0;
    for t in 0..gaps.len() {
        c -= gaps[t].dot(&(value.v_xx[t] * (x_new[t] - x_bar[t])));
    }
    c
}

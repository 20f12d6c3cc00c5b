//! Rollouts: open loop for the initial guess, closed loop for the line search
//! (`u = clamp(u_bar + s k + K (x - x_bar))`, Tassa et al. 2012, 2014).

use nalgebra::SVector;

use crate::cost::{Cost, CostExpansion, TerminalExpansion};
use crate::dynamics::{ControlBounds, Dynamics, Linearization};
use crate::solution::Gains;

/// The model's and the cost's expansions along a trajectory (what the backward pass reads).
#[derive(Debug, Clone)]
pub struct Expansions<const NX: usize, const NU: usize> {
    pub lin: Vec<Linearization<NX, NU>>,
    pub exp: Vec<CostExpansion<NX, NU>>,
    pub terminal: TerminalExpansion<NX>,
}

impl<const NX: usize, const NU: usize> Expansions<NX, NU> {
    pub fn with_horizon(horizon: usize) -> Self {
        Self { lin: vec![Linearization::default(); horizon], exp: vec![CostExpansion::default(); horizon], terminal: TerminalExpansion::default() }
    }
}

/// Running cost at knot `t` and the next state; with `ex`, also the expansions there, from
/// the same evaluations ([`Dynamics::linearize`] gives the step, the cost's expansion its
/// value), so a pass that writes them spares the later linearisation a second model step.
#[inline(always)]
fn advance<M, C, const NX: usize, const NU: usize>(
    model: &M,
    cost: &C,
    dt: f64,
    x: &SVector<f64, NX>,
    u: &SVector<f64, NU>,
    t: usize,
    ex: &mut Option<&mut Expansions<NX, NU>>,
) -> (f64, SVector<f64, NX>)
where
    M: Dynamics<NX, NU>,
    C: Cost<NX, NU>,
{
    match ex {
        Some(ex) => {
            // Slots first: the callees then write into them, not into a copied temporary.
            let (lin, exp) = (&mut ex.lin[t], &mut ex.exp[t]);
            *lin = model.linearize(x, u, dt);
            let l = cost.running_with_expansion(x, u, dt, exp);
            (l, lin.x_next)
        }
        None => (cost.running(x, u, dt), model.step(x, u, dt)),
    }
}

/// Terminal cost at `x`; with `ex`, also its expansion.
#[inline(always)]
fn finish<C, const NX: usize, const NU: usize>(cost: &C, x: &SVector<f64, NX>, ex: Option<&mut Expansions<NX, NU>>) -> f64
where
    C: Cost<NX, NU>,
{
    match ex {
        Some(ex) => {
            ex.terminal = cost.terminal_expansion(x);
            ex.terminal.l
        }
        None => cost.terminal(x),
    }
}

/// Open-loop rollout of `u` from `x[0]`, writing `x[1..]` (and, with `ex`, the expansions
/// along it); returns the total cost.
pub fn rollout<M, C, const NX: usize, const NU: usize>(
    model: &M,
    cost: &C,
    dt: f64,
    u: &[SVector<f64, NU>],
    x: &mut [SVector<f64, NX>],
    mut ex: Option<&mut Expansions<NX, NU>>,
) -> f64
where
    M: Dynamics<NX, NU>,
    C: Cost<NX, NU>,
{
    let mut total = 0.0;
    for t in 0..u.len() {
        let (l, next) = advance(model, cost, dt, &x[t], &u[t], t, &mut ex);
        total += l;
        x[t + 1] = next;
    }
    total + finish(cost, &x[u.len()], ex)
}

/// Closed-loop rollout around the nominal `(x_bar, u_bar)` with step length `s` from `x0`,
/// writing `(x_new, u_new)`, `u_new,t = clamp(u_bar,t + s k_t + K_t (x_new,t - x_bar,t))`;
/// returns the total cost (possibly non-finite). Without gaps `x0` is `x_bar[0]` and each
/// knot is where the dynamics take it. With the gaps `f_t` of a multiple-shooting nominal
/// (FDDP's nonlinear rollout, Mastalli et al. 2020) each knot lands `(1 - s) f_t` short of
/// it, `x_new,t = f(x_new,t-1, u_new,t-1) - (1 - s) f_t`, `x_new,0 = x0 - (1 - s) f_0`: a
/// step of length `s` closes the gaps by the fraction `s`, and `s = 1` is the gap-free pass.
/// With `ex` the expansions along the new trajectory are written too (see [`rollout`]).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn forward_pass<M, C, const NX: usize, const NU: usize>(
    model: &M,
    cost: &C,
    dt: f64,
    bounds: &ControlBounds<NU>,
    x0: &SVector<f64, NX>,
    gaps: Option<&[SVector<f64, NX>]>,
    x_bar: &[SVector<f64, NX>],
    u_bar: &[SVector<f64, NU>],
    gains: &Gains<NX, NU>,
    s: f64,
    x_new: &mut [SVector<f64, NX>],
    u_new: &mut [SVector<f64, NU>],
    mut ex: Option<&mut Expansions<NX, NU>>,
) -> f64
where
    M: Dynamics<NX, NU>,
    C: Cost<NX, NU>,
{
    let open = 1.0 - s;
    let land = |next: SVector<f64, NX>, t: usize| match gaps {
        Some(f) => next - f[t] * open,
        None => next,
    };
    let n = u_bar.len();
    let mut next = *x0;
    let mut total = 0.0;
    for t in 0..n {
        x_new[t] = land(next, t);
        let u = u_bar[t] + gains.feedforward[t] * s + gains.feedback[t] * (x_new[t] - x_bar[t]);
        u_new[t] = bounds.clamp(&u);
        let (l, x_next) = advance(model, cost, dt, &x_new[t], &u_new[t], t, &mut ex);
        total += l;
        next = x_next;
    }
    x_new[n] = land(next, n);
    total + finish(cost, &x_new[n], ex)
}

/// Total cost of the given states and controls, whether or not they are a rollout.
pub fn trajectory_cost<C, const NX: usize, const NU: usize>(cost: &C, dt: f64, x: &[SVector<f64, NX>], u: &[SVector<f64, NU>]) -> f64
where
    C: Cost<NX, NU>,
{
    let mut total = 0.0;
    for t in 0..u.len() {
        total += cost.running(&x[t], &u[t], dt);
    }
    total + cost.terminal(&x[u.len()])
}

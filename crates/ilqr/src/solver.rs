//! Control-limited iLQR: orchestration of the backward pass, box-QP, line search and the
//! regularisation schedule (Li & Todorov 2004; Tassa et al. 2012, 2014).
//!
//! [`Ilqr::new`] validates once and allocates every per-knot buffer; an iteration of
//! [`Ilqr::solve`] allocates nothing. While full steps are being accepted, the full-step
//! trial of each line search evaluates the model's linearisation and the cost's expansion
//! along its trajectory (rather than the plain step and cost): when it is accepted the next
//! backward pass needs no separate linearisation, so the model runs once per knot and
//! iteration. After a shortened step the trials are plain rollouts and the accepted one is
//! linearised afterwards (the same numbers either way).
//!
//! # Starts
//!
//! [`Ilqr::solve`] starts from a control guess and its rollout: every iterate is a
//! trajectory of the model (single shooting). [`Ilqr::solve_from`] also takes a state guess
//! `x_init` (multiple shooting, crocoddyl's FDDP, Mastalli et al. 2020): the nominal is then
//! `(x_init, u_init)` with gaps `f_0 = x0 - x_0`, `f_t = f(x_{t-1}, u_{t-1}) - x_t`. The
//! backward pass carries the gaps in the value model (see [`crate::backward_pass`]), the
//! forward pass ([`crate::forward_pass::forward_pass`]) closes them by the step
//! length, and the line search tests the FDDP model of the expected reduction, accepting a
//! step the model predicts to raise the cost (closing gaps can cost) when the rise stays
//! below [`Settings::closing_rise`] times the prediction. While gaps remain the feedforward
//! is the unconstrained Newton step (the rollout clamps to the bounds, as crocoddyl's
//! BoxFDDP); the first accepted full step closes every gap, and from there the solve is the
//! single-shooting iLQR with its box-QP. Convergence is only declared once the gaps are
//! closed; a solve that ends with gaps still open (iteration cap, divergence) returns the
//! closed-loop rollout of its last nominal, so `x` and `u` always agree with the model. [`Ilqr::with_motor_noise`] makes it the generalised
//! iLQG of Todorov & Li (2005): the backward pass then minimises the second-order expected
//! cost under signal-dependent motor noise and the line search tests the merit of
//! [`crate::noise`] (deterministic cost plus the frozen noise penalty).

use nalgebra::SVector;

use crate::backward_pass::{backward_pass, gap_correction, ExpectedReduction};
use crate::cost::Cost;
use crate::dynamics::{ControlBounds, Dynamics};
use crate::forward_pass::{forward_pass, rollout, trajectory_cost, Expansions};
use crate::noise::MotorNoise;
use crate::solution::{Solution, Status, TraceEntry};
use crate::Error;

/// Solver settings; `Default` is the only home of the defaults.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// Cap on outer iterations (backward pass + line search).
    pub max_iter: usize,
    /// Converged when a full step, or the full step the quadratic model predicts, changes the
    /// cost by less than `tol_cost * max(1, |J|)`.
    pub tol_cost: f64,
    /// Converged when `max_t |k_t|_inf / (|u_t|_inf + 1)` falls below this.
    pub tol_feedforward: f64,
    /// Regularisation at the start; 0 gives the exact Newton step on LQ problems.
    pub mu_init: f64,
    pub mu_min: f64,
    /// Past this the solve reports `Diverged`.
    pub mu_max: f64,
    /// Growth factor of the quadratic mu schedule (Tassa 2012's Delta_0).
    pub mu_factor: f64,
    /// A line search halves its step down to `2^-(n-1)`. It starts from 1, or, after an
    /// accepted step `s` along a rollout, from `min(1, 2 s)`: the wearer's muscle plans
    /// accept steps of `2^-6` to `2^-10`, and a search from 1 paid 7-11 rollouts per
    /// iteration for them (on 102 of the study's plans: 22 % less solve time, final costs
    /// unchanged at the median, `benches/wearer_plans.py`).
    pub line_search_steps: usize,
    /// Accept a step when actual / expected reduction exceeds this.
    pub armijo: f64,
    /// With gaps open (state warm start), a step the model predicts to raise the cost by `r`
    /// is accepted when the cost rises by less than `closing_rise * r` (crocoddyl's
    /// `th_acceptnegstep`, 2).
    pub closing_rise: f64,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            max_iter: 200,
            tol_cost: crate::DEFAULT_TOL,
            tol_feedforward: crate::DEFAULT_TOL,
            mu_init: 0.0,
            mu_min: 1e-6,
            mu_max: 1e10,
            mu_factor: 1.6,
            line_search_steps: 12,
            armijo: 1e-4,
            closing_rise: 2.0,
        }
    }
}

impl Settings {
    /// The defaults with an iteration cap and one tolerance `tol` for both stopping tests
    /// (the relative cost change and the relative feedforward size), as the one-call
    /// interfaces take them. Checked by [`Settings::validate`] (and so by [`Ilqr::new`]).
    pub fn with_tolerance(max_iter: usize, tol: f64) -> Self {
        Self { max_iter, tol_cost: tol, tol_feedforward: tol, ..Self::default() }
    }

    pub fn validate(&self) -> Result<(), Error> {
        if self.max_iter == 0 {
            return Err(Error::Invalid { name: "max_iter", reason: "must be >= 1".into() });
        }
        for (name, v) in [("tol", self.tol_cost), ("tol_feedforward", self.tol_feedforward), ("mu_init", self.mu_init)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::Invalid { name, reason: format!("must be finite and >= 0, got {v}") });
            }
        }
        if !(self.mu_min > 0.0 && self.mu_max > self.mu_min && self.mu_max.is_finite()) {
            return Err(Error::Invalid { name: "mu_min/mu_max", reason: "need 0 < mu_min < mu_max < inf".into() });
        }
        if !(self.mu_factor > 1.0 && self.mu_factor.is_finite()) {
            return Err(Error::Invalid { name: "mu_factor", reason: "must be > 1".into() });
        }
        if self.line_search_steps == 0 {
            return Err(Error::Invalid { name: "line_search_steps", reason: "must be >= 1".into() });
        }
        if !(self.armijo > 0.0 && self.armijo < 1.0) {
            return Err(Error::Invalid { name: "armijo", reason: "must be in (0, 1)".into() });
        }
        if !(self.closing_rise.is_finite() && self.closing_rise >= 1.0) {
            return Err(Error::Invalid { name: "closing_rise", reason: format!("must be finite and >= 1, got {}", self.closing_rise) });
        }
        Ok(())
    }
}

/// Predicted relative improvement below which a failed line search means the solve sits at
/// a stationary point to machine precision (about 500 ulp of the cost).
const STATIONARY: f64 = 1e-13;

/// Tassa 2012's quadratic regularisation schedule.
#[derive(Debug, Clone, Copy)]
struct Regularization {
    mu: f64,
    delta: f64,
}

impl Regularization {
    fn increase(&mut self, s: &Settings) {
        self.delta = s.mu_factor.max(self.delta * s.mu_factor);
        self.mu = s.mu_min.max(self.mu * self.delta);
    }

    fn decrease(&mut self, s: &Settings) {
        self.delta = (1.0 / s.mu_factor).min(self.delta / s.mu_factor);
        self.mu *= self.delta;
        if self.mu < s.mu_min {
            self.mu = 0.0;
        }
    }
}

/// iLQR over a model and a cost, with its workspace.
pub struct Ilqr<M, C, const NX: usize, const NU: usize> {
    model: M,
    cost: C,
    dt: f64,
    bounds: ControlBounds<NU>,
    settings: Settings,
    sol: Solution<NX, NU>,
    /// Expansions at the nominal, current when `expanded`.
    ex: Expansions<NX, NU>,
    /// Expansions along the latest full-step trial: the next nominal's when it is accepted,
    /// which is most iterations, so the model is evaluated once per knot and iteration.
    trial: Expansions<NX, NU>,
    expanded: bool,
    /// The next full-step trial expands along its trajectory: the latest line search took
    /// its full step (or none has run yet). After a shortened step a full step is usually
    /// rejected too, and an expansion the solver then throws away costs as much as a plain
    /// rollout; whichever
    /// trial expands, the expansions are the same functions of the same trajectory, so the
    /// iterates do not change by a bit.
    expand_trial: bool,
    x_new: Vec<SVector<f64, NX>>,
    u_new: Vec<SVector<f64, NU>>,
    noise: MotorNoise<NU>,
    /// `diag(f_u' V'_xx f_u)` per knot from the latest backward pass (noise only).
    noise_g: Vec<SVector<f64, NU>>,
    /// Start of the current solve.
    x0: SVector<f64, NX>,
    /// Gaps `f_t` of a multiple-shooting nominal (`N + 1`), valid while `!feasible`.
    gaps: Vec<SVector<f64, NX>>,
    /// The nominal is a rollout from `x0` (no gaps).
    feasible: bool,
}

impl<M, C, const NX: usize, const NU: usize> Ilqr<M, C, NX, NU>
where
    M: Dynamics<NX, NU>,
    C: Cost<NX, NU>,
{
    pub fn new(model: M, cost: C, horizon: usize, dt: f64, bounds: ControlBounds<NU>, settings: Settings) -> Result<Self, Error> {
        if horizon == 0 {
            return Err(Error::Invalid { name: "horizon", reason: "must be >= 1".into() });
        }
        if !(dt.is_finite() && dt > 0.0) {
            return Err(Error::NotPositive { name: "dt", value: dt });
        }
        settings.validate()?;
        crate::limits::check_solve_sizes(horizon, settings.max_iter, NX, NU)?;
        let bounds = ControlBounds::new(bounds.lo, bounds.hi)?;
        Ok(Self {
            model,
            cost,
            dt,
            bounds,
            settings,
            sol: Solution::with_horizon(horizon, settings.max_iter),
            ex: Expansions::with_horizon(horizon),
            trial: Expansions::with_horizon(horizon),
            expanded: false,
            expand_trial: true,
            x_new: vec![SVector::zeros(); horizon + 1],
            u_new: vec![SVector::zeros(); horizon],
            noise: MotorNoise::none(),
            noise_g: vec![SVector::zeros(); horizon],
            x0: SVector::zeros(),
            gaps: vec![SVector::zeros(); horizon + 1],
            feasible: true,
        })
    }

    /// Replace the model, the cost and the control bounds of later solves, keeping the
    /// workspace (and the last solution, which [`Ilqr::solve_warm`] starts from): repeated
    /// plans whose model or target change between solves (a learner's beliefs, an aim)
    /// reuse one solver. The next solve is the one a new solver would run.
    pub fn set_problem(&mut self, model: M, cost: C, bounds: ControlBounds<NU>) -> Result<(), Error> {
        self.bounds = ControlBounds::new(bounds.lo, bounds.hi)?;
        self.model = model;
        self.cost = cost;
        self.expanded = false;
        Ok(())
    }

    /// Optimise the expected cost under signal-dependent motor noise (iLQG); zero noise, the
    /// default, is plain iLQR.
    pub fn with_motor_noise(mut self, noise: MotorNoise<NU>) -> Result<Self, Error> {
        self.set_motor_noise(noise)?;
        Ok(self)
    }

    /// Replace the motor noise of later solves.
    pub fn set_motor_noise(&mut self, noise: MotorNoise<NU>) -> Result<(), Error> {
        noise.validate()?;
        self.noise = noise;
        Ok(())
    }

    pub fn motor_noise(&self) -> &MotorNoise<NU> {
        &self.noise
    }

    pub fn horizon(&self) -> usize {
        self.sol.u.len()
    }

    pub fn model(&self) -> &M {
        &self.model
    }

    pub fn cost(&self) -> &C {
        &self.cost
    }

    pub fn solution(&self) -> &Solution<NX, NU> {
        &self.sol
    }

    /// Solve from `x0`, warm-started from `u_init` (zeros if `None`; clamped to the bounds).
    /// `Err` only for bad input; how the solve ended is `solution.status`.
    pub fn solve(&mut self, x0: &SVector<f64, NX>, u_init: Option<&[SVector<f64, NU>]>) -> Result<&Solution<NX, NU>, Error> {
        self.solve_from(x0, u_init, None)
    }

    /// Solve from `x0`, started from the controls `u_init` (as [`Ilqr::solve`]) and, when
    /// given, the state guess `x_init` (`N + 1` knots; multiple shooting, see the module
    /// documentation). `x_init = None` is exactly [`Ilqr::solve`]. Allocates nothing.
    pub fn solve_from(&mut self, x0: &SVector<f64, NX>, u_init: Option<&[SVector<f64, NU>]>, x_init: Option<&[SVector<f64, NX>]>) -> Result<&Solution<NX, NU>, Error> {
        if !x0.iter().all(|v| v.is_finite()) {
            return Err(Error::NonFinite { name: "x0" });
        }
        let n = self.horizon();
        match x_init {
            Some(xs) if xs.len() != n + 1 => return Err(Error::Length { name: "x_init", expected: n + 1, found: xs.len() }),
            Some(xs) if !xs.iter().all(|x| x.iter().all(|v| v.is_finite())) => return Err(Error::NonFinite { name: "x_init" }),
            _ => {}
        }
        match u_init {
            Some(us) if us.len() != n => return Err(Error::Length { name: "u_init", expected: n, found: us.len() }),
            Some(us) if !us.iter().all(|u| u.iter().all(|v| v.is_finite())) => return Err(Error::NonFinite { name: "u_init" }),
            Some(us) => {
                for (dst, src) in self.sol.u.iter_mut().zip(us) {
                    *dst = self.bounds.clamp(src);
                }
            }
            None => {
                for u in self.sol.u.iter_mut() {
                    *u = self.bounds.clamp(&SVector::zeros());
                }
            }
        }
        match x_init {
            Some(xs) => {
                self.sol.x.copy_from_slice(xs);
                self.run_with_gaps(x0)
            }
            None => self.run(x0),
        }
    }

    /// Re-solve from `x0` warm-started from the previous solution's controls shifted by
    /// `shift` knots (`u[t] <- u[t + shift]`, the last control repeated): `shift = 0` re-plans
    /// the same window, `shift = 1` is the receding-horizon step after one `dt`. Allocates
    /// nothing. Before any solve the stored controls are zeros.
    ///
    /// Only the controls are shifted: the start is their rollout from the measured `x0`. A
    /// multiple-shooting start from the shifted states as well ([`Ilqr::solve_from`] with
    /// `x_init`, a gap at knot 0) was measured in `benches/solve_many.py`: the same 3
    /// iterations at the median on a re-planned reach, fewer in the worst case only under
    /// large disturbances (4 against 7), a little more work per call (the gaps' bookkeeping).
    /// Callers who expect large pushes can pass the shifted plan to `solve_from` themselves.
    pub fn solve_warm(&mut self, x0: &SVector<f64, NX>, shift: usize) -> Result<&Solution<NX, NU>, Error> {
        if !x0.iter().all(|v| v.is_finite()) {
            return Err(Error::NonFinite { name: "x0" });
        }
        let n = self.horizon();
        let shift = shift.min(n - 1);
        if shift > 0 {
            let u = &mut self.sol.u;
            u.rotate_left(shift);
            let last = u[n - 1 - shift];
            u[n - shift..].iter_mut().for_each(|v| *v = last);
        }
        if !self.sol.u.iter().all(|u| u.iter().all(|v| v.is_finite())) {
            self.sol.u.iter_mut().for_each(|u| *u = self.bounds.clamp(&SVector::zeros()));
        }
        self.run(x0)
    }

    fn reset(&mut self, x0: &SVector<f64, NX>) {
        self.x0 = *x0;
        self.sol.gains.feedforward.iter_mut().for_each(|k| k.fill(0.0));
        self.sol.trace.clear();
        self.sol.iterations = 0;
        self.sol.noise_cost = 0.0;
        self.expand_trial = true;
    }

    /// The solve proper, from `x0` and the controls already in `sol.u`.
    fn run(&mut self, x0: &SVector<f64, NX>) -> Result<&Solution<NX, NU>, Error> {
        self.reset(x0);
        self.feasible = true;
        self.sol.x[0] = *x0;
        self.sol.cost = rollout(&self.model, &self.cost, self.dt, &self.sol.u, &mut self.sol.x, Some(&mut self.ex));
        self.expanded = true;
        self.iterate_and_finalize()
    }

    /// The multiple-shooting solve from `x0` and the nominal `(sol.x, sol.u)` with its gaps.
    fn run_with_gaps(&mut self, x0: &SVector<f64, NX>) -> Result<&Solution<NX, NU>, Error> {
        self.reset(x0);
        self.feasible = false;
        self.expanded = false;
        self.sol.cost = trajectory_cost(&self.cost, self.dt, &self.sol.x, &self.sol.u);
        self.iterate_and_finalize()
    }

    fn iterate_and_finalize(&mut self) -> Result<&Solution<NX, NU>, Error> {
        if !self.sol.cost.is_finite() {
            self.sol.status = Status::NonFinite;
            if !self.feasible {
                // The guess itself is not priced finitely: report the rollout of its controls.
                self.feasible = true;
                self.sol.x[0] = self.x0;
                self.sol.cost = rollout(&self.model, &self.cost, self.dt, &self.sol.u, &mut self.sol.x, Some(&mut self.ex));
                self.expanded = true;
            }
            return Ok(&self.sol);
        }
        self.sol.status = self.optimize();
        Ok(&self.sol)
    }

    /// [`Ilqr::iterate`] and [`Ilqr::finalize`]; on a CPU with AVX2 the same code compiled for
    /// it (runtime dispatch), where the passes' small dense products run on 4-wide vectors.
    /// Same IEEE operations in the same order (Rust never contracts to FMA, and SIMD width
    /// does not reassociate), so the results are bit for bit the baseline build's.
    fn optimize(&mut self) -> Status {
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") && !baseline_only() {
            // SAFETY: `optimize_avx2` needs AVX2 only, which the running CPU has (checked).
            return unsafe { self.optimize_avx2() };
        }
        self.optimize_here()
    }

    /// # Safety
    /// The CPU must support AVX2. (An `unsafe fn`: safe `#[target_feature]` functions need
    /// Rust 1.86, the crate supports 1.80.)
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn optimize_avx2(&mut self) -> Status {
        self.optimize_here()
    }

    /// Inlined into each dispatch target, so that its callees compile for that target.
    #[inline(always)]
    fn optimize_here(&mut self) -> Status {
        let status = self.iterate();
        self.finalize();
        if status == Status::Converged && self.sol.iterations == 0 && self.flat_at_a_bound() {
            return Status::StationaryStart;
        }
        status
    }

    /// Every control of the nominal sits on a bound and the gradient `Q_u` vanishes at some
    /// of them (after [`Ilqr::finalize`]: the expansions and value model are the nominal's).
    /// A minimum on a bound is held there by a gradient pushing outwards; a zero one means
    /// the optimality test passed only because the model is flat there (see
    /// [`Status::StationaryStart`]). A re-solve from an optimum has interior controls.
    #[inline(always)]
    fn flat_at_a_bound(&self) -> bool {
        let (sol, ex, b) = (&self.sol, &self.ex, &self.bounds);
        let on_bound = |u: &SVector<f64, NU>, i: usize| u[i] == b.lo[i] || u[i] == b.hi[i];
        if !sol.u.iter().all(|u| (0..NU).all(|i| on_bound(u, i))) {
            return false;
        }
        let tiny = STATIONARY * sol.cost.abs().max(1.0);
        (0..sol.u.len()).any(|t| {
            let u = &sol.u[t];
            let mut q_u = ex.exp[t].l_u + ex.lin[t].f_u.tr_mul(&sol.value.v_x[t + 1]);
            if !self.noise.is_zero() {
                q_u += self.noise.penalty_derivatives(u, &self.noise_g[t]).0;
            }
            q_u.iter().any(|g| g.abs() <= tiny)
        })
    }

    /// Linearise along the nominal (unless the pass that made it already did); with gaps
    /// open, also measure them.
    #[inline(always)]
    fn linearize(&mut self) {
        let Self { model, cost, dt, sol, ex, expanded, x0, gaps, feasible, .. } = self;
        let Expansions { lin, exp, terminal } = ex;
        if !*expanded {
            for t in 0..sol.u.len() {
                lin[t] = model.linearize(&sol.x[t], &sol.u[t], *dt);
                exp[t] = cost.running_expansion(&sol.x[t], &sol.u[t], *dt);
            }
            *terminal = cost.terminal_expansion(&sol.x[sol.u.len()]);
            *expanded = true;
        }
        if !*feasible {
            gaps[0] = *x0 - sol.x[0];
            for t in 0..sol.u.len() {
                gaps[t + 1] = lin[t].x_next - sol.x[t + 1];
            }
        }
    }

    #[inline(always)]
    fn backward(&mut self, mu: f64) -> Option<ExpectedReduction> {
        let Self { bounds, sol, ex: Expansions { lin, exp, terminal }, noise, noise_g, gaps, feasible, .. } = self;
        if *feasible {
            backward_pass(lin, exp, terminal, &sol.u, bounds, mu, &mut sol.gains, &mut sol.value, noise, noise_g, None)
        } else {
            // Unconstrained Newton steps while gaps are open; the rollout clamps (BoxFDDP).
            let free = ControlBounds::unbounded();
            backward_pass(lin, exp, terminal, &sol.u, &free, mu, &mut sol.gains, &mut sol.value, noise, noise_g, Some(gaps))
        }
    }

    /// Trial step of length `step` into `(x_new, u_new)`; its deterministic cost and the
    /// reduction the model predicts for it. A full step also expands along its trajectory
    /// (into `trial`) while full steps are being accepted (see `expand_trial`).
    #[inline(always)]
    fn try_step(&mut self, step: f64, dv: &ExpectedReduction) -> (f64, f64) {
        let Self { model, cost: c, dt, bounds, sol, x_new, u_new, x0, gaps, feasible, trial, expand_trial, .. } = self;
        let trial = (step == 1.0 && *expand_trial).then_some(trial);
        if *feasible {
            let new_det = forward_pass(model, c, *dt, bounds, &sol.x[0], None, &sol.x, &sol.u, &sol.gains, step, x_new, u_new, trial);
            (new_det, dv.decrease(step))
        } else {
            let new_det = forward_pass(model, c, *dt, bounds, x0, Some(gaps), &sol.x, &sol.u, &sol.gains, step, x_new, u_new, trial);
            let correction = gap_correction(gaps, &sol.value, &sol.x, x_new);
            (new_det, dv.decrease(step) + (step - step * step) * correction)
        }
    }

    /// `sum_t P_t(u_t)` with the `g_t` of the latest backward pass (0 without noise).
    #[inline(always)]
    fn noise_penalty(&self, u: &[SVector<f64, NU>]) -> f64 {
        self.noise.total_penalty(u, &self.noise_g)
    }

    /// Largest feedforward relative to the control it changes.
    #[inline(always)]
    fn feedforward_size(&self) -> f64 {
        self.sol
            .gains
            .feedforward
            .iter()
            .zip(&self.sol.u)
            .map(|(k, u)| k.amax() / (u.amax() + 1.0))
            .fold(0.0, f64::max)
    }

    #[inline(always)]
    fn iterate(&mut self) -> Status {
        let s = self.settings;
        let mut reg = Regularization { mu: s.mu_init, delta: 1.0 };
        let mut relinearize = true;
        let shortest = 0.5f64.powi(s.line_search_steps as i32 - 1);
        let mut first_step = 1.0;
        for _ in 0..s.max_iter {
            if relinearize {
                self.linearize();
                relinearize = false;
            }
            let dv = loop {
                match self.backward(reg.mu) {
                    Some(dv) => break dv,
                    None => {
                        reg.increase(&s);
                        if reg.mu > s.mu_max {
                            return Status::Diverged;
                        }
                    }
                }
            };
            // The merit of the nominal under this pass's g (the cost itself without noise).
            let cost = self.sol.cost + self.noise_penalty(&self.sol.u);
            let scale = cost.abs().max(1.0);
            // With gaps open the nominal is not a trajectory: nothing says it is optimal.
            let feasible = self.feasible;
            if feasible && (self.feedforward_size() < s.tol_feedforward || dv.decrease(1.0) <= s.tol_cost * scale) {
                return Status::Converged;
            }
            let mut accepted = None;
            let mut step = first_step;
            while step >= shortest {
                let (new_det, expected) = self.try_step(step, &dv);
                let new_cost = new_det + self.noise_penalty(&self.u_new);
                let actual = cost - new_cost;
                let ok = if feasible {
                    let ratio = if expected > 0.0 { actual / expected } else { actual.signum() };
                    ratio > s.armijo
                } else if step == 1.0 && actual.abs().max(expected.abs()) <= s.tol_cost * scale {
                    // Nothing to gain or lose (a guess that is already an optimal trajectory):
                    // take the full step, which closes what is left of the gaps.
                    true
                } else if expected >= 0.0 {
                    actual > s.armijo * expected
                } else {
                    // Closing the gaps is predicted to cost: allow a bounded rise.
                    actual > s.closing_rise * expected
                };
                if new_cost.is_finite() && ok {
                    accepted = Some((new_det, new_cost, expected));
                    break;
                }
                step *= 0.5;
            }
            match accepted {
                Some((new_det, new_cost, expected)) => {
                    self.accept_trial(step == 1.0 && self.expand_trial);
                    self.expand_trial = step == 1.0;
                    self.sol.cost = new_det;
                    self.sol.iterations += 1;
                    self.sol.trace.push(TraceEntry { cost: new_cost, mu: reg.mu, step_length: step, expected_reduction: expected });
                    relinearize = true;
                    reg.decrease(&s);
                    // The next search starts at twice this step: the model of the next
                    // nominal is trusted about as far as this one's was.
                    first_step = if feasible { (2.0 * step).min(1.0) } else { 1.0 };
                    if step == 1.0 && !feasible {
                        // A full step lands on a rollout from x0: every gap is closed. The
                        // regularisation starts afresh, in single shooting's own units.
                        self.feasible = true;
                        reg = Regularization { mu: s.mu_init, delta: 1.0 };
                    }
                    // A shortened step says the local model is still poor: its small cost
                    // change is no evidence of convergence (nor is the step that closed the gaps).
                    if feasible && step == 1.0 && cost - new_cost <= s.tol_cost * scale {
                        return Status::Converged;
                    }
                }
                None => {
                    first_step = 1.0;
                    self.sol.trace.push(TraceEntry { cost, mu: reg.mu, step_length: 0.0, expected_reduction: dv.decrease(1.0) });
                    // No step helps and the model promises less than rounding can resolve:
                    // stationary to machine precision (reached when tol is below it).
                    if feasible && dv.decrease(1.0) <= STATIONARY * scale {
                        return Status::Converged;
                    }
                    reg.increase(&s);
                    if reg.mu > s.mu_max {
                        return Status::Diverged;
                    }
                }
            }
        }
        Status::MaxIterations
    }

    /// The trial `(x_new, u_new)` becomes the nominal; `expanded`: the trial wrote its
    /// expansions (a full step), which then are the nominal's.
    #[inline(always)]
    fn accept_trial(&mut self, expanded: bool) {
        std::mem::swap(&mut self.sol.x, &mut self.x_new);
        std::mem::swap(&mut self.sol.u, &mut self.u_new);
        if expanded {
            std::mem::swap(&mut self.ex, &mut self.trial);
        }
        self.expanded = expanded;
    }

    /// Gains and value expansion at the final nominal with mu = 0 (or the smallest mu that
    /// factorises), and the cost-to-go of the returned trajectory.
    #[inline(always)]
    fn finalize(&mut self) {
        if !self.feasible {
            // Gaps still open: track the nominal in closed loop from x0 (no feedforward).
            self.linearize(); // the gaps of the last accepted nominal
            self.sol.gains.feedforward.iter_mut().for_each(|k| k.fill(0.0));
            let Self { model, cost: c, dt, bounds, sol, x_new, u_new, x0, gaps, trial, .. } = self;
            forward_pass(model, c, *dt, bounds, x0, Some(gaps), &sol.x, &sol.u, &sol.gains, 1.0, x_new, u_new, Some(trial));
            self.accept_trial(true);
            self.feasible = true;
        }
        self.linearize();
        let mut mu = 0.0;
        while self.backward(mu).is_none() {
            mu = if mu == 0.0 { self.settings.mu_min } else { mu * 10.0 };
            if mu > self.settings.mu_max {
                break;
            }
        }
        let n = self.horizon();
        let Self { cost, dt, sol, noise, noise_g, .. } = self;
        sol.v[n] = cost.terminal(&sol.x[n]);
        for t in (0..n).rev() {
            sol.v[t] = sol.v[t + 1] + cost.running(&sol.x[t], &sol.u[t], *dt);
        }
        sol.cost = sol.v[0];
        sol.noise_cost = noise.total_penalty(&sol.u, noise_g);
    }
}

/// Whether this thread must skip the AVX2 build: tests pin it to compare the two builds;
/// elsewhere the dispatch always takes the fastest build the CPU runs.
#[cfg(all(not(test), target_arch = "x86_64"))]
#[inline(always)]
fn baseline_only() -> bool {
    false
}
#[cfg(all(test, target_arch = "x86_64"))]
use tests::baseline_only;

#[cfg(test)]
mod tests {
    use std::cell::Cell;

    use nalgebra::{Matrix2, SMatrix, SVector, Vector2, Vector4};

    use super::*;
    use crate::{testing, CostWeights, QuadraticCost};

    thread_local! {
        static BASELINE_ONLY: Cell<bool> = const { Cell::new(false) };
    }

    /// Set per test thread: solves on this thread skip the AVX2 build (only x86-64 has one).
    #[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
    pub fn baseline_only() -> bool {
        BASELINE_ONLY.with(Cell::get)
    }

    /// Every solve twice, once per build: the two must agree bit for bit (the AVX2 build is
    /// the same IEEE arithmetic in the same order; a fused multiply-add would break this).
    fn both_builds<M: Dynamics<NX, NU>, C: Cost<NX, NU>, const NX: usize, const NU: usize>(
        s: &mut Ilqr<M, C, NX, NU>,
        x0: &SVector<f64, NX>,
        u_init: &[SVector<f64, NU>],
        x_init: Option<&[SVector<f64, NX>]>,
    ) -> Status {
        let mut out = Vec::new();
        for baseline in [false, true] {
            BASELINE_ONLY.with(|b| b.set(baseline));
            let sol = s.solve_from(x0, Some(u_init), x_init).unwrap();
            out.push((format!("{sol:?}"), sol.status, sol.iterations));
        }
        BASELINE_ONLY.with(|b| b.set(false));
        assert!(out[0].2 > 3, "too short a solve to compare: {} iterations", out[0].2);
        assert_eq!(out[0].0, out[1].0);
        out[0].1
    }

    #[test]
    fn a_solver_given_a_new_problem_solves_it_as_a_new_solver_would() {
        let (plant, cost, x0) = testing::throw_problem(testing::RELEASE_TARGETS[0].1);
        let (_, far, _) = testing::throw_problem(testing::RELEASE_TARGETS[2].1);
        let burdened = testing::burdened_arm_pam();
        let (n, settings) = (200, Settings::with_tolerance(60, 1e-8));
        let u0 = testing::throw_warm_start(n);
        let mut reused = Ilqr::new(plant, cost, n, 1e-3, plant.control_limits(), settings).unwrap();
        reused.solve(&x0, Some(&u0)).unwrap();
        reused.set_problem(burdened, far, burdened.control_limits()).unwrap();
        let again = format!("{:?}", reused.solve(&x0, Some(&u0)).unwrap());
        let mut fresh = Ilqr::new(burdened, far, n, 1e-3, burdened.control_limits(), settings).unwrap();
        assert_eq!(again, format!("{:?}", fresh.solve(&x0, Some(&u0)).unwrap()));
        let nan = ControlBounds { lo: SVector::repeat(f64::NAN), hi: SVector::repeat(1.0) };
        assert!(reused.set_problem(plant, cost, nan).is_err());
    }

    #[test]
    fn the_avx2_build_gives_the_baseline_bits() {
        let arm = testing::default_subject_arm();
        let mut w = CostWeights::<4, 2>::default();
        w.r = Matrix2::identity() * 0.1;
        w.qf = SMatrix::from_diagonal(&Vector4::new(2e4, 2e4, 2e3, 2e3));
        w.x_target = Vector4::new(1.2, 1.0, 3.0, 2.0);
        w.x_max[1] = 1.1; // a joint-range term
        let cost = QuadraticCost::new(w, None).unwrap();
        let bounds = ControlBounds::new(Vector2::new(-20.0, -4.0), Vector2::new(20.0, 4.0)).unwrap();
        let (n, x0) = (100, Vector4::new(0.0, 0.1, 0.0, 0.0));
        let mut s = Ilqr::new(arm, cost, n, 5e-3, bounds, Settings::with_tolerance(300, 1e-12)).unwrap();
        let u0 = vec![Vector2::zeros(); n];
        // Single shooting with the box-QP, then multiple shooting from the held state.
        assert_eq!(both_builds(&mut s, &x0, &u0, None), Status::Converged);
        assert_eq!(both_builds(&mut s, &x0, &u0, Some(&vec![x0; n + 1])), Status::Converged);

        // The PAM plant: pressure bounds, command-rate cost, joint-range terms, 8 states.
        let (plant, cost, x0) = testing::throw_problem(testing::RELEASE_TARGETS[1].1);
        let mut s = Ilqr::new(plant, cost, 200, 1e-3, plant.control_limits(), Settings::with_tolerance(100, 1e-10)).unwrap();
        both_builds(&mut s, &x0, &testing::throw_warm_start(200), None);
    }
}

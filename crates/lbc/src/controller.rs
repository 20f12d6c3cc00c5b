//! The online assist loop: onset detection, goal estimate from the pre-onset
//! feature window, weights, LBC blend, safe command. One `tick` per control period.
//!
//! Features `psi` (12) = 8 EMG envelopes (fraction of MVC) + `q1, q2, qd1, qd2`, averaged over
//! the `window` samples that end `latency` samples before the onset sample (the onset being
//! the first tick with `qd1 > 0.2 rad/s`). Before the onset and past the horizon the command is
//! 0 MPa (vent: the exoskeleton is passive and the wearer moves alone); from the onset on it
//! is the blend at step `k = round((t - t_onset) / dt)`. Any non-finite input, or time going
//! backwards, or a finite state outside the physical envelope of [`crate::limits`] (joint
//! angles past the range by a margin, speeds above the limit, pressures outside 0-0.8 MPa
//! beyond the sensor tolerance), or an angle that moved between two samples further than
//! their velocities allow ([`crate::limits::joint_jump`]), latches a fault with its reason:
//! 0 MPa until `reset`.
//!
//! The release (the ball has left the hand: [`AssistController::release`], from a fingertip
//! sensor's marker) ends the assistance: from the first tick at or after the release time
//! the command ramps linearly from the one in force (capped at the bank's largest planned
//! command, per channel: feedback on a state off the plan can ask for more, and nothing
//! after the release justifies it) to 0 MPa over [`RELEASE_RAMP_MS`] and stays there until
//! `reset` ([`Phase::Released`]). The policy's tail after the release
//! was planned for a hand still holding the ball and is never commanded. A ramp rather than
//! a step: the reference stays continuous (a valve told to dump at once jolts the arm while
//! the wearer brakes it), and 50 ms is short beside the PAM's 0.4 s deflation lag, so the
//! robot lets go about as fast as its air can leave.
//!
//! With a [`Refinement`] ([`AssistController::with_refinement`]) the blending modes keep
//! estimating the goal after the onset and move the weights toward each new estimate at a
//! capped speed ([`crate::refinement`]); `goal_estimate` is then the latest estimate.
//!
//! Assist modes ([`AssistMode`], [`AssistController::with_mode`]); every mode keeps the same
//! safety contract (faults vent, the release ramps, every command inside the actuator box):
//! - `LbcClock` (the default, the paper's scheme): the blend at the clock step `k` above.
//! - `LbcPhase`: the same blend read at the movement phase estimated from the measured angles
//!   against the weights' nominal path ([`crate::phase`]: online time warping, then a
//!   constant-rate Kalman filter; the values and local laws of the two neighbouring knots mixed,
//!   [`BlendedPolicy::control_at_phase`]), so a wearer faster or slower than the plan, or one who
//!   pauses and hurries, is followed; it vents once the phase reaches the horizon. The reference
//!   path is `r_k = sum_i w_i q_i[k] / sum_i w_i` (the policies' nominal angles, `w` the onset's
//!   weights).
//! - `Transparent`: from the first tick to the release the robot carries its own links
//!   (gravity and inertia compensation, [`crate::transparent`]); no onset, goal or policy.
//! - `EmgProportional`: from the first tick to the release each PAM's pressure follows its
//!   agonists' EMG envelopes (proportional myoelectric control, [`crate::myoelectric`]); no
//!   onset, goal or policy.

use ilqr::models::{ArmPam, MeasuredState, StateLayout};
use ilqr::ControlBounds;
use nalgebra::{SVector, Vector2};

use crate::blend::{BlendedPolicy, MAX_POLICIES};
use crate::command::Command;
use crate::error::{invalid, Error};
use crate::limits::{check_durations, envelope_violation, joint_jump, Violation};
use crate::mode_name::ModeName;
use crate::myoelectric::EmgProportional;
use crate::onset::{is_onset, DEFAULT_ONSET_THRESHOLD};
use crate::phase::PhaseEstimator;
use crate::refinement::{Drift, Refinement};
use crate::transparent::{AccelerationEstimate, ExoCompensation};
use crate::weights::WeightMap;

pub const N_EMG: usize = 8;
pub const N_FEATURES: usize = 12;
/// How long the command takes to ramp from its value at the release to 0 MPa (ms).
pub const RELEASE_RAMP_MS: f64 = 50.0;

/// What the controller commands (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AssistMode {
    /// The blend at the clock step since the onset (the paper's scheme).
    LbcClock,
    /// The blend at the estimated movement phase.
    LbcPhase,
    /// Gravity and inertia compensation of the exoskeleton's own links.
    Transparent(ExoCompensation),
    /// Each PAM's pressure proportional to its agonists' EMG.
    EmgProportional(EmgProportional),
}

impl AssistMode {
    /// The mode's name: "lbc-clock", "lbc-phase", "transparent", "emg-proportional".
    pub fn as_str(&self) -> &'static str {
        self.name().as_str()
    }

    pub fn name(&self) -> ModeName {
        match self {
            AssistMode::LbcClock => ModeName::LbcClock,
            AssistMode::LbcPhase => ModeName::LbcPhase,
            AssistMode::Transparent(_) => ModeName::Transparent,
            AssistMode::EmgProportional(_) => ModeName::EmgProportional,
        }
    }

    /// Whether the mode follows the wearer from the first tick, with no onset or policy.
    fn from_first_tick(&self) -> bool {
        matches!(self, AssistMode::Transparent(_) | AssistMode::EmgProportional(_))
    }
}

/// The goal estimator as a linear map on the raw features: `y = coef . psi + intercept` (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GoalModel {
    pub coef: SVector<f64, N_FEATURES>,
    pub intercept: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fault {
    NonFiniteInput,
    TimeWentBackwards,
    /// A finite measurement no arm can produce (see [`crate::limits`]).
    OutsideEnvelope(Violation),
    /// A joint angle (0 = shoulder, 1 = elbow) moved between two samples further than its
    /// reported velocities and the acceleration limit allow ([`crate::limits::jump_bound`]).
    JointJump(usize),
    /// The blend refused its weights (cannot happen with a validated weight map).
    InvalidWeights,
}

impl Fault {
    /// The reason, for logs and the Python `fault_reason`.
    pub fn as_str(&self) -> &'static str {
        match self {
            Fault::NonFiniteInput => "non-finite input",
            Fault::TimeWentBackwards => "time went backwards",
            Fault::OutsideEnvelope(v) => v.as_str(),
            Fault::JointJump(0) => "q1 jumped between two samples (inconsistent with the reported velocities)",
            Fault::JointJump(_) => "q2 jumped between two samples (inconsistent with the reported velocities)",
            Fault::InvalidWeights => "invalid blend weights",
        }
    }
}

/// Why [`AssistController::revise_emg`] could not fill in a tick's EMG.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LateEmg {
    /// The tick is older than the feature history, or from before the last reset.
    NotInHistory,
    /// The onset's goal estimate has already averaged that tick's features.
    AlreadyUsed,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    WaitingForOnset,
    Assisting { step: usize },
    PastHorizon,
    /// Transparent mode before the release: compensating the robot's own links.
    Compensating,
    /// Emg-proportional mode before the release: following the agonists' EMG.
    FollowingEmg,
    /// The ball has left the hand: ramping to 0 MPa, then venting until `reset`.
    Released,
    Fault(Fault),
}

impl Phase {
    pub fn as_str(&self) -> &'static str {
        match self {
            Phase::WaitingForOnset => "waiting-for-onset",
            Phase::Assisting { .. } => "assisting",
            Phase::PastHorizon => "past-horizon",
            Phase::Compensating => "compensating",
            Phase::FollowingEmg => "following-emg",
            Phase::Released => "released",
            Phase::Fault(Fault::NonFiniteInput) => "fault: non-finite input",
            Phase::Fault(Fault::TimeWentBackwards) => "fault: time went backwards",
            Phase::Fault(Fault::OutsideEnvelope(_)) => "fault: outside the physical envelope",
            Phase::Fault(Fault::JointJump(_)) => "fault: a joint jumped",
            Phase::Fault(Fault::InvalidWeights) => "fault: invalid blend weights",
        }
    }
}

/// One tick's measurements: EMG envelopes (fraction of MVC), joint angles (rad) and
/// velocities (rad/s), PAM pressures (MPa).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement {
    pub emg: SVector<f64, N_EMG>,
    pub q: Vector2<f64>,
    pub qd: Vector2<f64>,
    pub pressure: Vector2<f64>,
}

impl Measurement {
    fn is_finite(&self) -> bool {
        self.emg.iter().chain(self.q.iter()).chain(self.qd.iter()).chain(self.pressure.iter()).all(|v| v.is_finite())
    }

    fn features(&self) -> SVector<f64, N_FEATURES> {
        let mut psi = SVector::<f64, N_FEATURES>::zeros();
        psi.fixed_rows_mut::<N_EMG>(0).copy_from(&self.emg);
        psi.fixed_rows_mut::<2>(N_EMG).copy_from(&self.q);
        psi.fixed_rows_mut::<2>(N_EMG + 2).copy_from(&self.qd);
        psi
    }
}

/// The assist loop on a bank of `(NX, NU)` policies (ArmPam's 8 and 2 by default); the state
/// the blend sees is filled from the measurements at the model's [`StateLayout`].
#[derive(Debug, Clone)]
pub struct AssistController<const NX: usize = 8, const NU: usize = 2> {
    blend: BlendedPolicy<NX, NU>,
    layout: StateLayout,
    /// The blend's state, filled from each tick's measurements at `layout`.
    state: SVector<f64, NX>,
    goal_model: GoalModel,
    weight_map: WeightMap,
    latency: usize,
    window: usize,
    onset_threshold: f64,
    /// Ring buffer of the last `latency + window` feature samples.
    history: Vec<SVector<f64, N_FEATURES>>,
    head: usize,
    filled: usize,
    /// Ticks pushed since the last reset.
    ticks: usize,
    /// Ticks (counted as `ticks`) whose features the onset averaged, oldest and newest.
    onset_read: Option<(usize, usize)>,
    phase: Phase,
    goal_estimate: Option<f64>,
    weights: [f64; MAX_POLICIES],
    alphas: [f64; MAX_POLICIES],
    onset_time: f64,
    last_time: f64,
    last_command: SVector<f64, NU>,
    /// The previous tick's angles and velocities, for the continuity check.
    previous: Option<(Vector2<f64>, Vector2<f64>)>,
    /// When the ball left the hand (s; NaN: not yet), and the command the ramp starts from.
    release_time: f64,
    ramp_from: SVector<f64, NU>,
    /// The bank's largest nominal command per channel: the ramp never starts above it.
    planned_max: SVector<f64, NU>,
    mode: AssistMode,
    /// The phase filter of the trial (`LbcPhase`), and the sum of the onset's weights.
    phase_estimator: PhaseEstimator,
    weight_sum: f64,
    /// Joint accelerations from the measured velocities (`Transparent`, before the release).
    acceleration: AccelerationEstimate,
    /// The refined estimator ([`crate::refinement`]) and its update period in ticks; the
    /// onset's features and the weights' position of the trial.
    refinement: Option<(Refinement, usize)>,
    /// Ticks by which the refinement's latest window ends before the current one.
    refinement_lag: usize,
    onset_psi: SVector<f64, N_FEATURES>,
    drift: Drift,
}

/// Largest nominal command of any policy of `blend`, per channel.
fn planned_max<const NX: usize, const NU: usize>(blend: &BlendedPolicy<NX, NU>) -> SVector<f64, NU> {
    let mut top = SVector::<f64, NU>::repeat(f64::NEG_INFINITY);
    for p in blend.policies() {
        for k in 0..p.horizon() {
            top = top.sup(p.nominal_control(k));
        }
    }
    top.map(|v| v.max(0.0))
}

impl AssistController<8, 2> {
    /// A controller on a bank of [`ArmPam`] policies (its [`ArmPam::STATE_LAYOUT`]); see
    /// [`AssistController::for_layout`].
    pub fn new(blend: BlendedPolicy<8, 2>, goal_model: GoalModel, weight_map: WeightMap, latency_ms: f64, window_ms: f64) -> Result<Self, Error> {
        Self::for_layout(blend, ArmPam::STATE_LAYOUT, goal_model, weight_map, latency_ms, window_ms)
    }
}

impl<const NX: usize, const NU: usize> AssistController<NX, NU> {
    /// A controller on a bank planned for `model`, whose state layout it reads.
    pub fn for_model<M: MeasuredState>(blend: BlendedPolicy<NX, NU>, model: &M, goal_model: GoalModel, weight_map: WeightMap, latency_ms: f64, window_ms: f64) -> Result<Self, Error> {
        Self::for_layout(blend, model.state_layout(), goal_model, weight_map, latency_ms, window_ms)
    }

    /// `layout` says where the measurements go in the state; `latency_ms`, `window_ms` are
    /// converted to ticks of the blend's dt (rounded).
    pub fn for_layout(blend: BlendedPolicy<NX, NU>, layout: StateLayout, goal_model: GoalModel, weight_map: WeightMap, latency_ms: f64, window_ms: f64) -> Result<Self, Error> {
        if !layout.fits(NX, NU) {
            return invalid("blend", format!("the state layout {layout:?} does not fit a state of {NX} and a command of {NU}"));
        }
        if weight_map.n_policies() != blend.len() {
            return invalid("weights", format!("the weight map is for {} policies but the bank has {}", weight_map.n_policies(), blend.len()));
        }
        if !(goal_model.coef.iter().all(|v| v.is_finite()) && goal_model.intercept.is_finite()) {
            return Err(Error::NonFinite { name: "goal_model" });
        }
        let (latency, window) = check_durations(latency_ms, window_ms, blend.dt())?;
        let planned_max = planned_max(&blend);
        let phase_estimator = PhaseEstimator::new(blend.horizon());
        Ok(Self {
            blend,
            layout,
            state: SVector::zeros(),
            goal_model,
            weight_map,
            latency,
            window,
            onset_threshold: DEFAULT_ONSET_THRESHOLD,
            history: vec![SVector::zeros(); latency + window + 1],
            head: 0,
            filled: 0,
            ticks: 0,
            onset_read: None,
            phase: Phase::WaitingForOnset,
            goal_estimate: None,
            weights: [0.0; MAX_POLICIES],
            alphas: [0.0; MAX_POLICIES],
            onset_time: f64::NAN,
            last_time: f64::NEG_INFINITY,
            last_command: SVector::zeros(),
            previous: None,
            release_time: f64::NAN,
            ramp_from: SVector::zeros(),
            planned_max,
            mode: AssistMode::LbcClock,
            phase_estimator,
            weight_sum: 0.0,
            acceleration: AccelerationEstimate::default(),
            refinement: None,
            refinement_lag: 0,
            onset_psi: SVector::zeros(),
            drift: Drift::start(0.0, f64::NAN),
        })
    }

    /// This controller refining its goal estimate during the movement ([`crate::refinement`]);
    /// only the blending modes estimate a goal.
    pub fn with_refinement(mut self, refinement: Refinement) -> Result<Self, Error> {
        if self.mode.from_first_tick() {
            return invalid("refinement", format!("mode {} estimates no goal to refine", self.mode.as_str()));
        }
        let every = refinement.every_ticks(self.blend.dt());
        self.refinement_lag = (crate::refinement::LAG_MS * 1e-3 / self.blend.dt()).round() as usize;
        let needed = self.refinement_lag.max(self.latency) + self.window + 1;
        if self.history.len() < needed {
            self.history = vec![SVector::zeros(); needed];
        }
        self.refinement = Some((refinement, every));
        self.reset();
        Ok(self)
    }

    pub fn refinement(&self) -> Option<&Refinement> {
        self.refinement.as_ref().map(|(r, _)| r)
    }

    /// Refined estimates made since the onset.
    pub fn refinements_applied(&self) -> usize {
        self.drift.applied
    }

    /// This controller in `mode`. `Transparent` and `EmgProportional` need a command of the two
    /// PAMs (`NU = 2`); their release ramp starts at most at the actuator's upper limit (they
    /// follow no plan).
    pub fn with_mode(mut self, mode: AssistMode) -> Result<Self, Error> {
        let unplanned = mode.from_first_tick();
        if unplanned && self.refinement.is_some() {
            return invalid("mode", format!("{} estimates no goal, but the controller refines one", mode.as_str()));
        }
        if unplanned && NU != 2 {
            return invalid("mode", format!("{} drives two PAMs, but the bank's command has {NU} entries", mode.as_str()));
        }
        self.planned_max = if unplanned { self.blend.bounds().hi.map(|v| v.max(0.0)) } else { planned_max(&self.blend) };
        self.mode = mode;
        self.reset();
        Ok(self)
    }

    pub fn mode(&self) -> &AssistMode {
        &self.mode
    }

    /// The joint accelerations (rad/s^2) estimated from the measured velocities (updated by
    /// the transparent mode only, which is the one that needs them).
    pub fn acceleration_estimate(&self) -> &Vector2<f64> {
        self.acceleration.value()
    }

    /// The estimated movement phase (knots) and rate of the trial (`LbcPhase`, once the onset
    /// is past).
    pub fn phase_estimate(&self) -> Option<(f64, f64)> {
        let assisting = matches!(self.phase, Phase::Assisting { .. } | Phase::PastHorizon | Phase::Released) && !self.onset_time.is_nan();
        (matches!(self.mode, AssistMode::LbcPhase) && assisting).then(|| (self.phase_estimator.phase(), self.phase_estimator.rate()))
    }

    /// Forget the trial: back to waiting for an onset, fault cleared.
    pub fn reset(&mut self) {
        self.head = 0;
        self.filled = 0;
        self.ticks = 0;
        self.onset_read = None;
        self.phase = Phase::WaitingForOnset;
        self.goal_estimate = None;
        self.weights = [0.0; MAX_POLICIES];
        self.alphas = [0.0; MAX_POLICIES];
        self.onset_time = f64::NAN;
        self.last_time = f64::NEG_INFINITY;
        self.last_command = SVector::zeros();
        self.previous = None;
        self.release_time = f64::NAN;
        self.ramp_from = SVector::zeros();
        self.phase_estimator.restart();
        self.weight_sum = 0.0;
        self.acceleration = AccelerationEstimate::default();
        self.onset_psi = SVector::zeros();
        self.drift = Drift::start(0.0, f64::NAN);
    }

    /// The ball left the hand at `t` (s, the clock of `tick`): from the first tick at or after
    /// `t` the command ramps to 0 MPa and the policy is done until `reset` (see the module
    /// docs). A later call keeps the first release; a non-finite `t` latches a fault; a
    /// faulted controller ignores the call.
    pub fn release(&mut self, t: f64) {
        if let Phase::Fault(_) = self.phase {
            return;
        }
        if !t.is_finite() {
            self.fault_with(Fault::NonFiniteInput);
        } else if self.release_time.is_nan() {
            self.release_time = t;
        }
    }

    /// The bank's largest nominal command per channel, where a release ramp starts at most.
    pub fn planned_max(&self) -> &SVector<f64, NU> {
        &self.planned_max
    }

    /// When the ball left the hand (s), once `release` was called.
    pub fn release_time(&self) -> Option<f64> {
        Some(self.release_time).filter(|t| !t.is_nan())
    }

    pub fn phase(&self) -> Phase {
        self.phase
    }
    pub fn goal_estimate(&self) -> Option<f64> {
        self.goal_estimate
    }
    pub fn fault(&self) -> Option<Fault> {
        match self.phase {
            Phase::Fault(f) => Some(f),
            _ => None,
        }
    }
    /// Blend weights in use (after the onset).
    pub fn weights(&self) -> &[f64] {
        &self.weights[..self.blend.len()]
    }
    /// Mixing coefficients of the last blended tick.
    pub fn alphas(&self) -> &[f64] {
        &self.alphas[..self.blend.len()]
    }
    pub fn latency_ticks(&self) -> usize {
        self.latency
    }
    pub fn window_ticks(&self) -> usize {
        self.window
    }
    pub fn blend(&self) -> &BlendedPolicy<NX, NU> {
        &self.blend
    }
    pub fn layout(&self) -> &StateLayout {
        &self.layout
    }
    pub fn bounds(&self) -> &ControlBounds<NU> {
        self.blend.bounds()
    }

    fn push(&mut self, psi: SVector<f64, N_FEATURES>) {
        self.history[self.head] = psi;
        self.head = (self.head + 1) % self.history.len();
        self.filled = (self.filled + 1).min(self.history.len());
        self.ticks += 1;
    }

    /// Fill in the EMG envelopes of the tick `ticks_ago` ticks before the newest (0 = the
    /// newest), for EMG that arrives after the robot sample it belongs to. A tick's command
    /// never depends on its own EMG: the goal is estimated from features `latency` ticks old,
    /// so a late sample can be written into the feature history until the onset has averaged
    /// it (`Err(AlreadyUsed)` after). Non-finite envelopes latch a fault, as in a tick; a
    /// faulted controller ignores the call.
    pub fn revise_emg(&mut self, ticks_ago: usize, emg: &SVector<f64, N_EMG>) -> Result<(), LateEmg> {
        if let Phase::Fault(_) = self.phase {
            return Ok(());
        }
        if ticks_ago >= self.filled {
            return Err(LateEmg::NotInHistory);
        }
        let tick = self.ticks - 1 - ticks_ago;
        if let Some((oldest, newest)) = self.onset_read {
            if (oldest..=newest).contains(&tick) {
                return Err(LateEmg::AlreadyUsed);
            }
        }
        if !emg.iter().all(|v| v.is_finite()) {
            self.fault_with(Fault::NonFiniteInput);
            return Ok(());
        }
        let len = self.history.len();
        self.history[(self.head + len - 1 - ticks_ago) % len].fixed_rows_mut::<N_EMG>(0).copy_from(emg);
        Ok(())
    }

    /// Sample `lag` ticks before the newest.
    fn lagged(&self, lag: usize) -> &SVector<f64, N_FEATURES> {
        let len = self.history.len();
        &self.history[(self.head + len - 1 - lag) % len]
    }

    /// Average of the window ending `latency` ticks before the newest sample (the onset).
    /// A trial shorter than `latency + window` averages what exists; with no sample that old,
    /// the oldest sample stands in.
    fn onset_features(&mut self) -> SVector<f64, N_FEATURES> {
        let newest_lag = self.latency.min(self.filled - 1);
        let oldest_lag = (self.latency + self.window - 1).min(self.filled - 1);
        self.onset_read = Some((self.ticks - 1 - oldest_lag, self.ticks - 1 - newest_lag));
        self.window_mean(newest_lag, oldest_lag)
    }

    /// Average of the samples `newest_lag ..= oldest_lag` ticks before the newest.
    fn window_mean(&self, newest_lag: usize, oldest_lag: usize) -> SVector<f64, N_FEATURES> {
        let mut sum = SVector::<f64, N_FEATURES>::zeros();
        for lag in newest_lag..=oldest_lag {
            sum += self.lagged(lag);
        }
        sum / (oldest_lag - newest_lag + 1) as f64
    }

    /// The refined estimate due at clock step `k`, if any, as the weights' new target, and the
    /// weights at the position the speed cap allows at time `t`. `Err` on a non-finite estimate.
    fn refine(&mut self, t: f64, k: usize) -> Result<(), Fault> {
        let Some((r, every)) = &self.refinement else { return Ok(()) };
        if let Some(j) = r.due(k, *every, self.drift.applied) {
            let lag = self.refinement_lag;
            let recent = self.window_mean(lag.min(self.filled - 1), (lag + self.window - 1).min(self.filled - 1));
            let y = r.models()[j].goal(&self.onset_psi, &recent);
            if !y.is_finite() {
                return Err(Fault::NonFiniteInput);
            }
            self.goal_estimate = Some(y);
            self.drift.target = self.weight_map.position(y);
            self.drift.applied = j + 1;
        }
        let s = self.drift.advance(t, r.max_rate());
        self.weight_map.weights_at(s, &mut self.weights);
        self.weight_sum = self.weights[..self.blend.len()].iter().sum();
        Ok(())
    }

    fn fault_with(&mut self, f: Fault) -> Command<NU> {
        self.phase = Phase::Fault(f);
        self.finish(Command::vent(self.blend.bounds()))
    }

    fn finish(&mut self, c: Command<NU>) -> Command<NU> {
        self.last_command = *c.value();
        c
    }

    /// The blend's state from the measurements and the last command, at the model's layout.
    #[inline(always)]
    /// Entries the layout does not name stay 0 (the buffer is only ever written here).
    fn fill_state(&mut self, m: &Measurement) {
        let (l, x) = (&self.layout, &mut self.state);
        x.fixed_rows_mut::<2>(l.angles).copy_from(&m.q);
        x.fixed_rows_mut::<2>(l.velocities).copy_from(&m.qd);
        if let Some(p) = l.pressures {
            x.fixed_rows_mut::<2>(p).copy_from(&m.pressure);
        }
        if let Some(c) = l.previous_command {
            x.fixed_rows_mut::<NU>(c).copy_from(&self.last_command);
        }
    }

    /// One control tick at time `t` (s). Never fails; never leaves the actuator limits.
    pub fn tick(&mut self, t: f64, m: &Measurement) -> Command<NU> {
        if let Phase::Fault(_) = self.phase {
            return self.finish(Command::vent(self.blend.bounds()));
        }
        if !(t.is_finite() && m.is_finite()) {
            return self.fault_with(Fault::NonFiniteInput);
        }
        if t < self.last_time {
            return self.fault_with(Fault::TimeWentBackwards);
        }
        if let Some(v) = envelope_violation(&[m.q[0], m.q[1]], &[m.qd[0], m.qd[1]], &[m.pressure[0], m.pressure[1]]) {
            return self.fault_with(Fault::OutsideEnvelope(v));
        }
        if let Some((q0, qd0)) = self.previous {
            if let Some(j) = joint_jump(t - self.last_time, &[q0[0], q0[1]], &[qd0[0], qd0[1]], &[m.q[0], m.q[1]], &[m.qd[0], m.qd[1]]) {
                return self.fault_with(Fault::JointJump(j));
            }
        }
        self.previous = Some((m.q, m.qd));
        self.last_time = t;
        self.push(m.features());
        if t >= self.release_time && self.phase != Phase::Released {
            self.phase = Phase::Released;
            self.ramp_from = self.last_command.inf(&self.planned_max);
        }
        if self.phase != Phase::Released {
            let unplanned = match &self.mode {
                AssistMode::Transparent(exo) => Some((exo.pressures(&m.q, &m.qd, &self.acceleration.update(t, &m.qd)), Phase::Compensating)),
                AssistMode::EmgProportional(law) => Some((Vector2::from(law.pressures(&m.emg)), Phase::FollowingEmg)),
                AssistMode::LbcClock | AssistMode::LbcPhase => None,
            };
            if let Some((p, phase)) = unplanned {
                self.phase = phase;
                return self.finish(Command::new(&SVector::<f64, NU>::from_fn(|i, _| p[i]), self.blend.bounds()));
            }
        }
        if self.phase == Phase::WaitingForOnset && is_onset(m.qd[0], self.onset_threshold) {
            let psi = self.onset_features();
            let y = self.goal_model.coef.dot(&psi) + self.goal_model.intercept;
            if !y.is_finite() {
                return self.fault_with(Fault::NonFiniteInput);
            }
            self.goal_estimate = Some(y);
            self.weight_map.weights(y, &mut self.weights);
            self.weight_sum = self.weights[..self.blend.len()].iter().sum();
            self.phase_estimator.restart();
            self.onset_time = t;
            self.onset_psi = psi;
            self.drift = Drift::start(self.weight_map.position(y), t);
            self.phase = Phase::Assisting { step: 0 };
        }
        match self.phase {
            Phase::Assisting { .. } => {
                let k = ((t - self.onset_time) / self.blend.dt()).round() as usize;
                if let Err(f) = self.refine(t, k) {
                    return self.fault_with(f);
                }
                match self.mode {
                    AssistMode::LbcPhase => self.phase_tick(k, m),
                    _ => self.clock_tick(k, m),
                }
            }
            Phase::Released => {
                let left = 1.0 - (t - self.release_time) / (RELEASE_RAMP_MS * 1e-3);
                self.finish(Command::new(&(self.ramp_from * left.clamp(0.0, 1.0)), self.blend.bounds()))
            }
            _ => self.finish(Command::vent(self.blend.bounds())),
        }
    }

    /// The blend at clock step `k` (the paper's scheme).
    fn clock_tick(&mut self, k: usize, m: &Measurement) -> Command<NU> {
        if k >= self.blend.horizon() {
            self.phase = Phase::PastHorizon;
            return self.finish(Command::vent(self.blend.bounds()));
        }
        self.phase = Phase::Assisting { step: k };
        self.fill_state(m);
        let n = self.blend.len();
        let Ok(u) = self.blend.control(&self.state, k, &self.weights[..n], &mut self.alphas[..n]) else {
            return self.fault_with(Fault::InvalidWeights);
        };
        let c = Command::new(&u, self.blend.bounds());
        self.finish(c)
    }

    /// The blend at the phase the filter estimates at clock step `k` ([`crate::phase`]).
    fn phase_tick(&mut self, k: usize, m: &Measurement) -> Command<NU> {
        let horizon = self.blend.horizon();
        let (blend, layout, sum) = (&self.blend, &self.layout, self.weight_sum);
        let weights = &self.weights[..blend.len()];
        let s = self.phase_estimator.update(k, &m.q, |j| reference_angles(blend, layout, weights, sum, j));
        if s >= horizon as f64 {
            self.phase = Phase::PastHorizon;
            return self.finish(Command::vent(self.blend.bounds()));
        }
        self.phase = Phase::Assisting { step: s as usize };
        self.fill_state(m);
        let n = self.blend.len();
        let Ok(u) = self.blend.control_at_phase(&self.state, s, &self.weights[..n], &mut self.alphas[..n]) else {
            return self.fault_with(Fault::InvalidWeights);
        };
        let c = Command::new(&u, self.blend.bounds());
        self.finish(c)
    }

    /// The angles of knot `k` of the reference path: the policies' nominal angles averaged with
    /// the onset's weights.
    pub fn reference_angles(&self, k: usize) -> Vector2<f64> {
        let weights = &self.weights[..self.blend.len()];
        reference_angles(&self.blend, &self.layout, weights, self.weight_sum, k.min(self.blend.horizon()))
    }
}

/// `sum_i w_i q_i[k] / sum_i w_i`, the angles at `layout` (policies of zero weight are skipped,
/// so a single policy's path is its own exactly).
fn reference_angles<const NX: usize, const NU: usize>(blend: &BlendedPolicy<NX, NU>, layout: &StateLayout, weights: &[f64], sum: f64, k: usize) -> Vector2<f64> {
    let mut q = Vector2::zeros();
    for (p, &w) in blend.policies().iter().zip(weights) {
        if w != 0.0 {
            q += p.nominal_state(k).fixed_rows::<2>(layout.angles) * w;
        }
    }
    q / sum
}

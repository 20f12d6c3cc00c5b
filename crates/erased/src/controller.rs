//! `Controller`: the assist controller on a bank whose model has joints to measure.

use ilqr::models::MeasuredState;
use ilqr::{Dynamics, TwoLinkArm};
use lbc::{AssistController, BlendedPolicy, GoalModel, ModeName, PamJoints, RefinedModel, Refinement, WeightMap};

use crate::array::Array;
use crate::error::{argument, Result};
use crate::Bank;

#[derive(Clone)]
pub enum Controller {
    Arm(AssistController<4, 2>),
    ArmPam(AssistController<8, 2>),
}

/// Run `$body` with `$c` bound to the concrete controller inside a [`Controller`].
#[macro_export]
macro_rules! with_controller {
    ($c:expr, $ctl:ident => $body:expr) => {
        match $c {
            $crate::Controller::Arm($ctl) => $body,
            $crate::Controller::ArmPam($ctl) => $body,
        }
    };
}

/// The controller's settings, as its constructor takes them.
pub struct Settings<'a> {
    pub goal: GoalModel,
    pub weights: &'a WeightMap,
    pub latency_ms: f64,
    pub window_ms: f64,
    pub mode: ModeName,
    /// The robot's links alone (mode "transparent").
    pub exoskeleton: Option<TwoLinkArm>,
    pub emg_gain: f64,
    /// The goal estimate refined during the movement ([`lbc::refinement`]).
    pub refinement: Option<Refinement>,
}

/// A refinement from its arrays: `coef` `(J, 24)` (the onset's 12 features, then the latest
/// window's), `intercept` `(J,)`, one row per update `every_ms` apart.
pub fn refinement(coef: &Array, intercept: &Array, every_ms: f64, max_rate: f64) -> Result<Refinement> {
    let rows = coef.rows::<24>()?;
    let d = intercept.values(&[rows.len()])?;
    let models = rows.iter().zip(d).map(|(c, &intercept)| RefinedModel { onset: c.fixed_rows::<12>(0).into(), recent: c.fixed_rows::<12>(12).into(), intercept }).collect();
    Ok(Refinement::new(models, every_ms, max_rate)?)
}

impl<'a> Settings<'a> {
    /// The settings from the constructor's arguments: `coef` `(12,)` and `intercept` map the
    /// features to the goal; `exoskeleton` and `emg_gain` only for the modes that take them.
    #[allow(clippy::too_many_arguments)]
    pub fn new(coef: &Array, intercept: f64, weights: &'a WeightMap, latency_ms: f64, window_ms: f64, mode: &str, exoskeleton: Option<TwoLinkArm>, emg_gain: Option<f64>, refinement: Option<Refinement>) -> Result<Self> {
        let goal = GoalModel { coef: coef.vector()?, intercept };
        let mode = ModeName::parse(mode)?;
        if exoskeleton.is_some() {
            mode.takes("exoskeleton")?;
        }
        let emg_gain = emg_gain.map(|g| mode.takes("emg_gain").map(|()| g)).transpose()?.unwrap_or(lbc::myoelectric::DEFAULT_GAIN);
        Ok(Settings { goal, weights, latency_ms, window_ms, mode, exoskeleton, emg_gain, refinement })
    }

    fn make<M: Dynamics<NX, NU> + MeasuredState + PamJoints, const NX: usize, const NU: usize>(&self, bank: &BlendedPolicy<NX, NU>, model: &M) -> Result<AssistController<NX, NU>> {
        let mode = self.mode.mode(model, self.exoskeleton, self.emg_gain)?;
        let c = AssistController::for_model(bank.clone(), model, self.goal, self.weights.clone(), self.latency_ms, self.window_ms)?.with_mode(mode)?;
        Ok(match &self.refinement {
            Some(r) => c.with_refinement(r.clone())?,
            None => c,
        })
    }
}

impl Controller {
    pub fn build(bank: &Bank, settings: &Settings<'_>) -> Result<Controller> {
        match bank {
            Bank::Arm(b, m) => Ok(Controller::Arm(settings.make(b, m)?)),
            Bank::ArmPam(b, m) => Ok(Controller::ArmPam(settings.make(b, m)?)),
            _ => argument("blend must be a bank of TwoLinkArm, ArmPam policies (a linear model has no joints to measure)"),
        }
    }
}

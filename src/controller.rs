//! `AssistController`: the online loop of the Rust core, one `tick` per control period.

use erased::controller::Settings;
use erased::{with_controller, Array, Controller};
use lbc::Measurement;
use numpy::PyArray1;
use pyo3::prelude::*;

use crate::blend::{PyBlendedPolicy, PyWeightMap};
use crate::convert::{array, out};
use crate::errors::{value_error, PyResultExt};
use crate::models::PyTwoLinkArm;

/// An `(N,)` vector of any values (the controller judges NaN and inf).
fn raw<const N: usize>(obj: &Bound<'_, PyAny>, name: &'static str) -> PyResult<nalgebra::SVector<f64, N>> {
    array(obj, name)?.raw_vector().py()
}

/// The online assist loop (onset, goal estimate, weights, blend, safe command), one `tick` per control period of the bank's dt.
///
/// Waits for the motion onset (shoulder velocity > 0.2 rad/s), averages the 12 features
/// (8 EMG envelopes as a fraction of MVC, q1, q2, qd1, qd2) over the `window_ms` ending
/// `latency_ms` before the onset, estimates the goal with `goal_model = (coef, intercept)`
/// (e.g. `GoalEstimator.to_linear()`), turns it into blend weights with `weights` and blends
/// the bank from the onset on (step 0 at the onset). Before the onset and past the horizon
/// it commands 0 MPa (vent: the exoskeleton is passive). Any non-finite input, or time going
/// backwards, or a finite state outside the physical envelope (joint angles more than 0.5 rad
/// past the joint range, joint speeds above 30 rad/s, pressures outside 0-0.8 MPa by more than
/// the 0.1 MPa sensor tolerance), or a joint angle that moved between two samples further than
/// the trapezoid of its reported velocities allows (by more than `3000 rad/s^2 h^2 / 4 + 0.05`
/// rad for samples `h` s apart), latches a fault (reason in `fault_reason`) and 0 MPa until
/// `reset()`. `release(t)` (the ball left the hand at `t`) ends the assistance: the command
/// ramps to 0 MPa over 50 ms and the phase is "released" until `reset()`. `latency_ms` and `window_ms` are at most 2000 ms. Every command is finite and
/// inside 0-0.8 MPa.
///
/// `mode`: "lbc-clock" (default, the paper's scheme: the blend at the clock step since the
/// onset), "lbc-phase" (the blend read at the movement phase: the measured angles time-warped
/// online against the weights' nominal path, smoothed by a constant-rate Kalman filter;
/// `phase_estimate`, `phase_rate`) or "transparent" (the PAMs carry the
/// robot's own links, gravity and inertia, from the first tick to the release; needs
/// `exoskeleton`, the robot's links alone as a `TwoLinkArm`, and a bank planned on `ArmPam`,
/// whose PAM joints it inverts; phase "compensating") or "emg-proportional" (from the first
/// tick each PAM's pressure is `emg_gain * p_max * (e - 0.05) / 0.95`, clamped to 0-p_max, with
/// `e` the mean envelope of its agonists, AD and PMC at the shoulder, BBL, BRA and BRD at the
/// elbow, as a fraction of MVC; `emg_gain` defaults to 1, full pressure at MVC; needs a bank
/// planned on ArmPam; phase "following-emg"). Every mode keeps the safety contract.
#[pyclass(name = "AssistController", module = "goalassist._core")]
pub struct PyAssistController {
    inner: Controller,
}

/// `AssistController`'s methods, with the crate's defaults in the constructor's signature.
macro_rules! controller_methods {
    (() latency_ms = $latency_ms:tt, window_ms = $window_ms:tt, mode = $mode:tt) => {
        #[pymethods]
        impl PyAssistController {
            /// `goal_model = (coef (12,), intercept)` maps the raw features to the goal (m);
            /// `weights` maps the goal to the blend weights. `refinement = (coef (J, 24),
            /// intercept (J,), every_ms, max_weight_rate)`: after the onset, every `every_ms` the
            /// next row maps the onset's features and the latest window's to a new estimate, and
            /// the weights move toward it at most `max_weight_rate` bank positions per second.
            #[new]
            #[pyo3(signature = (blend, goal_model, weights, latency_ms = $latency_ms, window_ms = $window_ms, mode = $mode, exoskeleton = None, emg_gain = None, refinement = None))]
            #[allow(clippy::too_many_arguments)]
            fn new(
                blend: &Bound<'_, PyBlendedPolicy>,
                goal_model: &Bound<'_, PyAny>,
                weights: &Bound<'_, PyWeightMap>,
                latency_ms: f64,
                window_ms: f64,
                mode: &str,
                exoskeleton: Option<&Bound<'_, PyAny>>,
                emg_gain: Option<f64>,
                refinement: Option<(Bound<'_, PyAny>, Bound<'_, PyAny>, f64, f64)>,
            ) -> PyResult<Self> {
                let (coef, intercept): (Bound<'_, PyAny>, f64) = goal_model.extract().or_else(|_| value_error("goal_model must be a (coef, intercept) pair"))?;
                let exoskeleton = exoskeleton.map(|e| e.cast::<PyTwoLinkArm>().map(|e| e.get().inner).or_else(|_| value_error("exoskeleton must be a TwoLinkArm (the robot's links alone)"))).transpose()?;
                let coef = array(&coef, "goal_model coef")?;
                let refinement = refinement.map(|(c, d, every, rate)| erased::controller::refinement(&array(&c, "refinement coef")?, &array(&d, "refinement intercept")?, every, rate).py()).transpose()?;
                let settings = Settings::new(&coef, intercept, &weights.get().inner, latency_ms, window_ms, mode, exoskeleton, emg_gain, refinement).py()?;
                Ok(Self { inner: Controller::build(&blend.get().inner, &settings).py()? })
            }

            /// One tick at time `t` (s): EMG envelopes (8, fraction of MVC), joint angles and
            /// velocities (2), pressures (2, MPa). Returns the command (2, MPa), always in 0-0.8.
            fn tick<'py>(
                &mut self,
                py: Python<'py>,
                t: f64,
                emg: &Bound<'py, PyAny>,
                q: &Bound<'py, PyAny>,
                qd: &Bound<'py, PyAny>,
                pressure: &Bound<'py, PyAny>,
            ) -> PyResult<Bound<'py, PyAny>> {
                let m = Measurement { emg: raw(emg, "emg")?, q: raw(q, "q")?, qd: raw(qd, "qd")?, pressure: raw(pressure, "pressure")? };
                with_controller!(&mut self.inner, c => {
                    let command = crate::errors::no_panic("AssistController.tick", || *c.tick(t, &m).value())?;
                    out(py, Array::from_vector(&command))
                })
            }

            /// Fill in the EMG envelopes (8, fraction of MVC) of the tick `ticks_ago` ticks before
            /// the newest (0 = the newest), for EMG that arrived after its robot sample: a tick's
            /// command never depends on its own EMG, so the live loop ticks on and fills it in before
            /// the onset averages it. Returns False if that tick is no longer in the feature history
            /// (or is from before a `reset`); a `ValueError` if the onset already averaged it.
            /// Non-finite envelopes latch a fault, as in `tick`.
            fn revise_emg(&mut self, ticks_ago: &Bound<'_, PyAny>, emg: &Bound<'_, PyAny>) -> PyResult<bool> {
                let ticks_ago = crate::errors::count_arg(ticks_ago, "ticks_ago", usize::MAX / 2)?;
                let emg = raw(emg, "emg")?;
                match with_controller!(&mut self.inner, c => c.revise_emg(ticks_ago, &emg)) {
                    Ok(()) => Ok(true),
                    Err(lbc::LateEmg::NotInHistory) => Ok(false),
                    Err(lbc::LateEmg::AlreadyUsed) => value_error(format!("ticks_ago = {ticks_ago}: the onset's goal estimate has already averaged that tick's EMG")),
                }
            }

            /// The ball left the hand at `t` (s, the clock of `tick`; e.g. a fingertip sensor's
            /// marker): from the first tick at or after `t` the command ramps linearly from the one in
            /// force (at most the bank's largest planned command, per channel) to 0 MPa over 50 ms and
            /// stays there until `reset()`; the policy's tail is never commanded. A second call keeps the first time; a non-finite `t` latches a fault.
            fn release(&mut self, t: f64) {
                with_controller!(&mut self.inner, c => c.release(t))
            }

            /// Back to waiting for an onset; clears a fault.
            fn reset(&mut self) {
                with_controller!(&mut self.inner, c => c.reset())
            }

            /// The blend weights from the goal estimate.
            #[getter]
            fn weights<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
                PyArray1::from_slice(py, with_controller!(&self.inner, c => c.weights()))
            }

            /// The mixing coefficients of the last tick.
            #[getter]
            fn alphas<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
                PyArray1::from_slice(py, with_controller!(&self.inner, c => c.alphas()))
            }
        }
    };
}

lbc::signature_defaults!(controller_methods!());

/// The controller's read-only state: one getter per line, each an expression of the concrete
/// controller `c` (a second `#[pymethods]` block).
macro_rules! getters {
    ($($(#[$doc:meta])* $name:ident -> $ty:ty = $c:ident => $e:expr;)*) => {
        #[pymethods]
        impl PyAssistController {
            $($(#[$doc])* #[getter] fn $name(&self) -> $ty { with_controller!(&self.inner, $c => $e) })*
        }
    };
}

getters! {
    /// When the ball left the hand (s), once `release` was called since the last `reset`.
    release_time -> Option<f64> = c => c.release_time();
    phase -> &'static str = c => c.phase().as_str();
    step -> Option<usize> = c => match c.phase() { lbc::Phase::Assisting { step } => Some(step), _ => None };
    /// The latest goal estimate (m): the onset's, or the newest refined one.
    goal_estimate -> Option<f64> = c => c.goal_estimate();
    /// Refined estimates made since the onset (0 without `refinement`).
    refinements_applied -> usize = c => c.refinements_applied();
    fault -> bool = c => c.fault().is_some();
    /// Why the controller faulted (e.g. "qd1 above the joint speed limit"), or `None`.
    fault_reason -> Option<&'static str> = c => c.fault().map(|f| f.as_str());
    /// The assist mode: "lbc-clock", "lbc-phase", "transparent" or "emg-proportional".
    mode -> &'static str = c => c.mode().as_str();
    /// The estimated movement phase (knots of the bank, real) in mode "lbc-phase" once the
    /// onset is past, else `None`.
    phase_estimate -> Option<f64> = c => c.phase_estimate().map(|(s, _)| s);
    /// The estimated speed relative to the plan (1 = on time) in mode "lbc-phase", else `None`.
    phase_rate -> Option<f64> = c => c.phase_estimate().map(|(_, r)| r);
    latency_ticks -> usize = c => c.latency_ticks();
    window_ticks -> usize = c => c.window_ticks();
}


/// Index of the first sample with shoulder velocity `qd_shoulder[i] > threshold` (rad/s), or
/// `None`: the onset test the controller applies every tick (`lbc::onset`). `threshold`
/// `None` is `ONSET_THRESHOLD`.
#[pyfunction]
#[pyo3(signature = (qd_shoulder, threshold = None))]
pub fn motion_onset(qd_shoulder: &Bound<'_, PyAny>, threshold: Option<f64>) -> PyResult<Option<usize>> {
    let threshold = threshold.unwrap_or(lbc::onset::DEFAULT_ONSET_THRESHOLD);
    Ok(lbc::onset::motion_onset(array(qd_shoulder, "qd_shoulder")?.raw_free_vector().py()?, threshold))
}

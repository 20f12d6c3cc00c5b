//! `AssistController`: the online loop of the Rust core, one `tick` per control period.

use lbc::{AssistController, BlendedPolicy, GoalModel, Measurement, ModeName, PamJoints, WeightMap};
use numpy::PyArray1;
use pyo3::prelude::*;

use crate::blend::{PyBlendedPolicy, PyWeightMap};
use crate::convert::{raw_vector, values, vector_out};
use crate::dispatch::{AnyController, MakeController};
use crate::errors::{value_error, PyResultExt};
use crate::models::PyTwoLinkArm;
use crate::with_controller;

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
    inner: AnyController,
}

/// The controller's settings, applied once the bank's model type is known.
struct Settings<'a> {
    goal: GoalModel,
    weights: &'a WeightMap,
    latency_ms: f64,
    window_ms: f64,
    mode: ModeName,
    exoskeleton: Option<ilqr::TwoLinkArm>,
    emg_gain: f64,
}

impl MakeController for Settings<'_> {
    fn make<M: ilqr::Dynamics<NX, NU> + ilqr::models::MeasuredState + PamJoints, const NX: usize, const NU: usize>(&self, bank: &BlendedPolicy<NX, NU>, model: &M) -> PyResult<AssistController<NX, NU>> {
        let mode = self.mode.mode(model, self.exoskeleton, self.emg_gain).py()?;
        AssistController::for_model(bank.clone(), model, self.goal, self.weights.clone(), self.latency_ms, self.window_ms).and_then(|c| c.with_mode(mode)).py()
    }
}

/// `AssistController`'s methods, with the crate's defaults in the constructor's signature.
macro_rules! controller_methods {
    (() latency_ms = $latency_ms:tt, window_ms = $window_ms:tt, mode = $mode:tt) => {
        #[pymethods]
        impl PyAssistController {
            /// `goal_model = (coef (12,), intercept)` maps the raw features to the goal (m);
            /// `weights` maps the goal to the blend weights.
            #[new]
            #[pyo3(signature = (blend, goal_model, weights, latency_ms = $latency_ms, window_ms = $window_ms, mode = $mode, exoskeleton = None, emg_gain = None))]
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
            ) -> PyResult<Self> {
                let (coef, intercept): (Bound<'_, PyAny>, f64) = goal_model.extract().or_else(|_| value_error("goal_model must be a (coef, intercept) pair"))?;
                let coef = nalgebra::SVector::<f64, 12>::from_row_slice(&values(&coef, "goal_model coef", &[12])?);
                let mode = ModeName::parse(mode).py()?;
                let exoskeleton = match exoskeleton {
                    None => None,
                    Some(e) => {
                        mode.takes("exoskeleton").py()?;
                        Some(e.cast::<PyTwoLinkArm>().map_err(|_| pyo3::exceptions::PyValueError::new_err("exoskeleton must be a TwoLinkArm (the robot's links alone)"))?.get().inner)
                    }
                };
                let emg_gain = emg_gain.map(|g| mode.takes("emg_gain").map(|()| g)).transpose().py()?.unwrap_or(lbc::myoelectric::DEFAULT_GAIN);
                let settings = Settings { goal: GoalModel { coef, intercept }, weights: &weights.get().inner, latency_ms, window_ms, mode, exoskeleton, emg_gain };
                Ok(Self { inner: AnyController::build(&blend.get().inner, &settings)? })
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
            ) -> PyResult<Bound<'py, PyArray1<f64>>> {
                let m = Measurement { emg: raw_vector(emg, "emg")?, q: raw_vector(q, "q")?, qd: raw_vector(qd, "qd")?, pressure: raw_vector(pressure, "pressure")? };
                with_controller!(&mut self.inner, c => {
                    let command = crate::errors::no_panic("AssistController.tick", || *c.tick(t, &m).value())?;
                    Ok(vector_out(py, &command))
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
                let emg = raw_vector(emg, "emg")?;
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

            /// When the ball left the hand (s), once `release` was called since the last `reset`.
            #[getter]
            fn release_time(&self) -> Option<f64> {
                with_controller!(&self.inner, c => c.release_time())
            }

            /// Back to waiting for an onset; clears a fault.
            fn reset(&mut self) {
                with_controller!(&mut self.inner, c => c.reset())
            }

            #[getter]
            fn phase(&self) -> &'static str {
                with_controller!(&self.inner, c => c.phase()).as_str()
            }
            #[getter]
            fn step(&self) -> Option<usize> {
                match with_controller!(&self.inner, c => c.phase()) {
                    lbc::Phase::Assisting { step } => Some(step),
                    _ => None,
                }
            }
            #[getter]
            fn goal_estimate(&self) -> Option<f64> {
                with_controller!(&self.inner, c => c.goal_estimate())
            }
            #[getter]
            fn fault(&self) -> bool {
                with_controller!(&self.inner, c => c.fault()).is_some()
            }
            /// Why the controller faulted (e.g. "qd1 above the joint speed limit"), or `None`.
            #[getter]
            fn fault_reason(&self) -> Option<&'static str> {
                with_controller!(&self.inner, c => c.fault()).map(|f| f.as_str())
            }
            #[getter]
            fn weights<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
                PyArray1::from_slice(py, with_controller!(&self.inner, c => c.weights()))
            }
            #[getter]
            fn alphas<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
                PyArray1::from_slice(py, with_controller!(&self.inner, c => c.alphas()))
            }
            /// The assist mode: "lbc-clock", "lbc-phase" or "transparent".
            #[getter]
            fn mode(&self) -> &'static str {
                with_controller!(&self.inner, c => c.mode().as_str())
            }
            /// The estimated movement phase (knots of the bank, real) in mode "lbc-phase" once the
            /// onset is past, else `None`.
            #[getter]
            fn phase_estimate(&self) -> Option<f64> {
                with_controller!(&self.inner, c => c.phase_estimate()).map(|(s, _)| s)
            }
            /// The estimated speed relative to the plan (1 = on time) in mode "lbc-phase", else `None`.
            #[getter]
            fn phase_rate(&self) -> Option<f64> {
                with_controller!(&self.inner, c => c.phase_estimate()).map(|(_, r)| r)
            }
            #[getter]
            fn latency_ticks(&self) -> usize {
                with_controller!(&self.inner, c => c.latency_ticks())
            }
            #[getter]
            fn window_ticks(&self) -> usize {
                with_controller!(&self.inner, c => c.window_ticks())
            }
        }
    };
}

lbc::signature_defaults!(controller_methods!());


/// Index of the first sample with shoulder velocity `qd_shoulder[i] > threshold` (rad/s), or
/// `None`: the onset test the controller applies every tick (`lbc::onset`). `threshold`
/// `None` is `ONSET_THRESHOLD`.
#[pyfunction]
#[pyo3(signature = (qd_shoulder, threshold = None))]
pub fn motion_onset(qd_shoulder: &Bound<'_, PyAny>, threshold: Option<f64>) -> PyResult<Option<usize>> {
    let threshold = threshold.unwrap_or(lbc::onset::DEFAULT_ONSET_THRESHOLD);
    Ok(lbc::onset::motion_onset(&crate::convert::raw_free_vector(qd_shoulder, "qd_shoulder")?, threshold))
}

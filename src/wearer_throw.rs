//! `WearerThrow`: the simulated wearer's tick (`wearer::ThrowRun`), set up from arrays.

use ilqr::MuscleArm;
use nalgebra::{SVector, Vector2};
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use wearer::{Draws, Electrodes, FeedbackPlan, InternalModel, MotorNoise, Plant, ReleasePlane, ReleaseRule, SensorNoise, Slack, ThrowRun, ThrowSetup};

use crate::convert::{any_matrices, free_vector, matrix, raw_vector, rows, trajectory_out, values, vector, vector_out};
use crate::errors::{no_panic, value_error, PyResultExt};
use crate::models::{PyMuscleArm, PyMuscleArmPam};

fn muscle_arm(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<MuscleArm> {
    match obj.cast::<PyMuscleArm>() {
        Ok(m) => Ok(m.get().inner),
        Err(_) => value_error(format!("{name} must be a MuscleArm")),
    }
}

fn plant(obj: &Bound<'_, PyAny>) -> PyResult<Plant> {
    if let Ok(m) = obj.cast::<PyMuscleArmPam>() {
        return Ok(Plant::Worn(m.get().inner));
    }
    muscle_arm(obj, "plant").map(Plant::Alone).or_else(|_| value_error("plant must be a MuscleArm or a MuscleArmPam"))
}

fn count(v: i64, name: &str) -> PyResult<usize> {
    usize::try_from(v).or_else(|_| value_error(format!("{name} must be >= 0, got {v}")))
}

fn plant_state(obj: &Bound<'_, PyAny>, name: &str, nx: usize) -> PyResult<SVector<f64, 14>> {
    let v = values(obj, name, &[nx])?;
    let mut x = SVector::<f64, 14>::zeros();
    x.as_mut_slice()[..nx].copy_from_slice(&v);
    Ok(x)
}

/// What a tick shows the robot: raw EMG new at this tick (n, 8), q (2), qd (2), sensed pressures (2).
type Sample<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// One throw of the simulated wearer, stepped one 1 ms tick at a time: delayed noisy senses,
/// an extended Kalman filter on its internal model at the lag of its proprioception, the
/// plan's feedback on the estimate rolled forward to the tick the command acts at, signal-
/// dependent motor noise, EMG, and the release rule. Every random draw is an argument.
#[pyclass(name = "WearerThrow", module = "goalassist._core")]
pub struct PyWearerThrow {
    inner: ThrowRun,
}

#[pymethods]
impl PyWearerThrow {
    #[new]
    #[pyo3(signature = (
        plant, rest_model, moving_model, *, onset, x0, u_hold, dt, emd, proprio_delay, vision_delay,
        angle_noise, velocity_noise, vision_noise, noise_scale, noise_constant, lengths,
        release_point, release_direction, jitter, latest, u_ref, x_ref, gains, extra, slack_tone,
        mixing, emg_gain, emg_shape, xi, proprio_noise, vision_draws, carrier, sensor, pressure_noise,
    ))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        plant: &Bound<'_, PyAny>,
        rest_model: &Bound<'_, PyAny>,
        moving_model: &Bound<'_, PyAny>,
        onset: i64,
        x0: &Bound<'_, PyAny>,
        u_hold: &Bound<'_, PyAny>,
        dt: f64,
        emd: i64,
        proprio_delay: i64,
        vision_delay: i64,
        angle_noise: f64,
        velocity_noise: f64,
        vision_noise: f64,
        noise_scale: f64,
        noise_constant: f64,
        lengths: (f64, f64),
        release_point: Option<&Bound<'_, PyAny>>,
        release_direction: Option<&Bound<'_, PyAny>>,
        jitter: i64,
        latest: i64,
        u_ref: &Bound<'_, PyAny>,
        x_ref: &Bound<'_, PyAny>,
        gains: &Bound<'_, PyAny>,
        extra: &Bound<'_, PyAny>,
        slack_tone: Option<f64>,
        mixing: &Bound<'_, PyAny>,
        emg_gain: &Bound<'_, PyAny>,
        emg_shape: f64,
        xi: &Bound<'_, PyAny>,
        proprio_noise: &Bound<'_, PyAny>,
        vision_draws: &Bound<'_, PyAny>,
        carrier: &Bound<'_, PyAny>,
        sensor: &Bound<'_, PyAny>,
        pressure_noise: &Bound<'_, PyAny>,
    ) -> PyResult<Self> {
        let plant = self::plant(plant)?;
        let onset = count(onset, "onset")?;
        let release = match (release_point, release_direction) {
            (Some(p), Some(d)) => ReleaseRule::Sensed { plane: ReleasePlane { point: vector(p, "release_point")?, direction: vector(d, "release_direction")?, lengths: [lengths.0, lengths.1] }, jitter },
            (None, None) => ReleaseRule::Clock,
            _ => return value_error("release_point and release_direction must both be given (sensed release) or both be None (clock)"),
        };
        let extra = free_vector(extra, "extra")?;
        let feedback = FeedbackPlan::new(rows(u_ref, "u_ref")?, rows(x_ref, "x_ref")?, any_matrices(gains, "gains")?, extra, slack_tone.map(|tone| Slack { from: onset, tone })).py()?;
        let setup = ThrowSetup {
            x0: plant_state(x0, "x0", plant.nx())?,
            plant,
            u_hold: vector(u_hold, "u_hold")?,
            model: InternalModel { rest: muscle_arm(rest_model, "rest_model")?, moving: muscle_arm(moving_model, "moving_model")?, onset: onset as i64 },
            dt,
            emd: count(emd, "emd")?,
            proprio_delay: count(proprio_delay, "proprio_delay")?,
            vision_delay: count(vision_delay, "vision_delay")?,
            sensor_noise: SensorNoise { angle: angle_noise, velocity: velocity_noise, motor: MotorNoise::new(noise_scale, noise_constant).py()? },
            vision_noise,
            lengths: [lengths.0, lengths.1],
            release,
            onset,
            latest: count(latest, "latest")?,
            feedback,
            electrodes: Electrodes::new(matrix::<8, 6>(mixing, "mixing")?, vector(emg_gain, "emg_gain")?, emg_shape).py()?,
            draws: Draws {
                motor: rows(xi, "xi")?,
                proprio: rows(proprio_noise, "proprio_noise")?,
                vision: rows(vision_draws, "vision_draws")?,
                carrier: rows(carrier, "carrier")?,
                sensor: rows(sensor, "sensor")?,
                pressure: rows(pressure_noise, "pressure_noise")?,
            },
        };
        Ok(Self { inner: no_panic("WearerThrow", || ThrowRun::new(setup))?.py()? })
    }

    /// Apply the PAM `command` (2, MPa; non-finite entries vent, the rest are clamped to the
    /// PAMs' limits; ignored without the robot) for one tick; return the next tick's sample.
    fn tick<'py>(&mut self, py: Python<'py>, command: &Bound<'py, PyAny>) -> PyResult<Sample<'py>> {
        let u: Vector2<f64> = raw_vector(command, "command")?;
        no_panic("WearerThrow.tick", || self.inner.tick(&u))?.py()?;
        self.sample(py)
    }

    /// Tick with the PAMs vented until the release (without the GIL).
    fn run_vented(&mut self, py: Python<'_>) -> PyResult<()> {
        let inner = &mut self.inner;
        py.detach(|| no_panic("WearerThrow.run_vented", || inner.run_vented()))
    }

    /// The current tick's sample: raw EMG new at this tick (n, 8), q, qd, sensed pressures.
    fn sample<'py>(&self, py: Python<'py>) -> PyResult<Sample<'py>> {
        let x = self.inner.state();
        let (q, qd) = (Vector2::new(x[0], x[1]), Vector2::new(x[2], x[3]));
        Ok((trajectory_out(py, self.inner.emg_now())?, vector_out(py, &q), vector_out(py, &qd), vector_out(py, &self.inner.sensed_pressure())))
    }

    #[getter]
    fn done(&self) -> bool {
        self.inner.done()
    }

    /// The current tick.
    #[getter]
    fn i(&self) -> usize {
        self.inner.tick_index()
    }

    #[getter]
    fn release_tick(&self) -> usize {
        self.inner.release().tick()
    }

    #[getter]
    fn trigger_tick(&self) -> Option<usize> {
        self.inner.release().trigger()
    }

    /// ``"trigger"``, ``"latest"`` (the guard) or ``"clock"``.
    #[getter]
    fn release_by(&self) -> &'static str {
        self.inner.release_by().as_str()
    }

    /// The true plant state now (nx,).
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.state().as_slice()[..self.inner.plant().nx()])
    }

    /// Replace the true state (an outside push on the arm), shape (nx,).
    #[setter]
    fn set_state(&mut self, x: &Bound<'_, PyAny>) -> PyResult<()> {
        let x = plant_state(x, "state", self.inner.plant().nx())?;
        self.inner.set_state(x).py()
    }

    /// Records, one row per tick (EMG: per 2 kHz sample; commands: per tick they act at):
    /// ``states`` (nx), ``sensed`` (4), ``estimates`` (10), ``emg`` (8), ``pressure_ref`` (2),
    /// ``intended``, ``expected``, ``actual`` (6).
    fn records<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let r = self.inner.records();
        let nx = self.inner.plant().nx();
        let states: Vec<f64> = r.states.iter().flat_map(|x| x.as_slice()[..nx].to_vec()).collect();
        let states = PyArray1::from_vec(py, states).reshape([r.states.len(), nx])?;
        let items = (
            states,
            trajectory_out(py, &r.sensed)?,
            trajectory_out(py, &r.estimates)?,
            trajectory_out(py, &r.emg)?,
            trajectory_out(py, &r.pressure_ref)?,
            trajectory_out(py, &r.intended)?,
            trajectory_out(py, &r.expected)?,
            trajectory_out(py, &r.actual)?,
        );
        items.into_pyobject(py)
    }
}

//! The problem's parts from Python (the quadratic cost, the bounds, the motor noise) and the
//! solution as a dict: what `_core.solve`, `Solver` and `solve_many` share.

use ilqr::{ControlBounds, CostWeights, Dynamics, MotorNoise, QuadraticCost, Solution};
use nalgebra::SVector;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{bound_vector, matrices_out, trajectory_out, vector, weight};
use crate::errors::{value_error, PyResultExt};

fn item<'py>(d: &Bound<'py, PyDict>, key: &str) -> PyResult<Option<Bound<'py, PyAny>>> {
    Ok(d.get_item(key)?.filter(|v| !v.is_none()))
}

/// Build the quadratic cost for a model from the cost dictionary (`R`, `Rd`, `Q`, `Qf`, ...).
pub fn cost_for<M: Dynamics<NX, NU>, const NX: usize, const NU: usize>(m: &M, d: &Bound<'_, PyDict>) -> PyResult<QuadraticCost<NX, NU>> {
    let known = ["R", "Rd", "Q", "Qf", "x_target", "x_ref", "u_ref", "x_min", "x_max", "limit_weight", "limit_width"];
    for key in d.keys() {
        let k: String = key.extract()?;
        if !known.contains(&k.as_str()) {
            return value_error(format!("unknown cost term {k:?}; known: {}", known.join(", ")));
        }
    }
    let vec_or_zero = |key: &str| -> PyResult<SVector<f64, NX>> {
        match item(d, key)? {
            Some(v) => vector::<NX>(&v, key),
            None => Ok(SVector::zeros()),
        }
    };
    let defaults = CostWeights::<NX, NU>::default();
    let w = CostWeights {
        r: weight::<NU>(item(d, "R")?.as_ref(), "R")?,
        rd: weight::<NU>(item(d, "Rd")?.as_ref(), "Rd")?,
        q: weight::<NX>(item(d, "Q")?.as_ref(), "Q")?,
        qf: weight::<NX>(item(d, "Qf")?.as_ref(), "Qf")?,
        x_target: vec_or_zero("x_target")?,
        x_ref: vec_or_zero("x_ref")?,
        u_ref: match item(d, "u_ref")? {
            Some(v) => vector::<NU>(&v, "u_ref")?,
            None => SVector::zeros(),
        },
        x_min: bound_vector::<NX>(item(d, "x_min")?.as_ref(), "x_min", f64::NEG_INFINITY)?,
        x_max: bound_vector::<NX>(item(d, "x_max")?.as_ref(), "x_max", f64::INFINITY)?,
        limit_weight: item(d, "limit_weight")?.map(|v| v.extract()).transpose()?.unwrap_or(defaults.limit_weight),
        limit_width: item(d, "limit_width")?.map(|v| v.extract()).transpose()?.unwrap_or(defaults.limit_width),
    };
    QuadraticCost::new(w, m.previous_control_offset()).py()
}

/// The user's bounds (`None`: unbounded).
pub fn user_bounds<const NU: usize>(u_min: Option<&Bound<'_, PyAny>>, u_max: Option<&Bound<'_, PyAny>>) -> PyResult<ControlBounds<NU>> {
    let lo = bound_vector::<NU>(u_min, "u_min", f64::NEG_INFINITY)?;
    let hi = bound_vector::<NU>(u_max, "u_max", f64::INFINITY)?;
    ControlBounds::new(lo, hi).py()
}

/// Signal-dependent motor noise from its two parts; both absent is no noise.
pub fn noise_for<const NU: usize>(scale: Option<&Bound<'_, PyAny>>, constant: Option<&Bound<'_, PyAny>>) -> PyResult<MotorNoise<NU>> {
    let scale = bound_vector::<NU>(scale, "noise.scale", 0.0)?;
    let constant = bound_vector::<NU>(constant, "noise.constant", 0.0)?;
    MotorNoise::new(scale, constant).py()
}

pub fn solution_dict<'py, const NX: usize, const NU: usize>(py: Python<'py>, s: &Solution<NX, NU>) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("x", trajectory_out(py, &s.x)?)?;
    d.set_item("u", trajectory_out(py, &s.u)?)?;
    d.set_item("k", trajectory_out(py, &s.gains.feedforward)?)?;
    d.set_item("K", matrices_out(py, &s.gains.feedback)?)?;
    d.set_item("v", numpy::PyArray1::from_slice(py, &s.v))?;
    d.set_item("vx", trajectory_out(py, &s.value.v_x)?)?;
    d.set_item("vxx", matrices_out(py, &s.value.v_xx)?)?;
    d.set_item("cost", s.cost)?;
    d.set_item("noise_cost", s.noise_cost)?;
    d.set_item("iterations", s.iterations)?;
    d.set_item("status", s.status.as_str())?;
    let trace = PyDict::new(py);
    trace.set_item("cost", s.trace.iter().map(|t| t.cost).collect::<Vec<_>>())?;
    trace.set_item("mu", s.trace.iter().map(|t| t.mu).collect::<Vec<_>>())?;
    trace.set_item("step_length", s.trace.iter().map(|t| t.step_length).collect::<Vec<_>>())?;
    d.set_item("trace", trace)?;
    Ok(d)
}

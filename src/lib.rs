//! `goalassist._core`: thin pyo3 bindings over the pure crates `ilqr`, `lbc` and `wearer`, reached
//! through `erased` (the crates at run-time sizes). Each file converts one concept; logic lives in the crates.

mod blend;
mod controller;
mod convert;
mod envelope;
mod errors;
mod fields;
mod models;
mod solver;
mod wearer_throw;

use pyo3::prelude::*;

#[pymodule]
mod _core {
    use pyo3::types::PyModuleMethods;
    #[pymodule_export]
    use crate::blend::{bank_metadata, PyBankFile, PyBlendedPolicy, PyWeightMap};
    #[pymodule_export]
    use crate::controller::{motion_onset, PyAssistController};
    #[pymodule_export]
    use crate::envelope::PyEmgEnvelope;
    #[pymodule_export]
    use crate::errors::PolicyFileError;
    #[pymodule_export]
    use crate::models::{hand_jacobian, hand_position, PyArmPam, PyLinearModel, PyMuscleArm, PyMuscleArmPam, PyPamParams, PyTwoLinkArm};
    #[pymodule_export]
    use crate::solver::{solve, solve_many, PySolver};
    #[pymodule_export]
    use crate::wearer_throw::PyWearerThrow;

    /// The documented size and duration limits, for callers that check before calling.
    #[pymodule_init]
    fn init(m: &pyo3::Bound<'_, pyo3::types::PyModule>) -> pyo3::PyResult<()> {
        crate::models::add_parameter_properties(m.py())?;
        m.add("MAX_HORIZON", ilqr::limits::MAX_HORIZON)?;
        m.add("MAX_ITER", ilqr::limits::MAX_ITER)?;
        m.add("MAX_POLICIES", lbc::MAX_POLICIES)?;
        m.add("MAX_LATENCY_MS", lbc::limits::MAX_LATENCY_MS)?;
        m.add("MAX_WINDOW_MS", lbc::limits::MAX_WINDOW_MS)?;
        // The defaults, from their one home in the crates (Python shows these).
        let (settings, weights) = (ilqr::Settings::default(), ilqr::CostWeights::<1, 1>::default());
        m.add("DEFAULT_MAX_ITER", settings.max_iter)?;
        m.add("DEFAULT_TOL", ilqr::DEFAULT_TOL)?;
        m.add("DEFAULT_LIMIT_WEIGHT", weights.limit_weight)?;
        m.add("DEFAULT_LIMIT_WIDTH", weights.limit_width)?;
        m.add("DEFAULT_TEMPERATURE", lbc::DEFAULT_TEMPERATURE)?;
        m.add("ONSET_THRESHOLD", lbc::onset::DEFAULT_ONSET_THRESHOLD)?;
        m.add("DEFAULT_LATENCY_MS", lbc::limits::DEFAULT_LATENCY_MS)?;
        m.add("DEFAULT_WINDOW_MS", lbc::limits::DEFAULT_WINDOW_MS)?;
        m.add("DEFAULT_MODE", lbc::limits::DEFAULT_MODE)?;
        m.add("DEFAULT_REFINE_EVERY_MS", lbc::refinement::DEFAULT_EVERY_MS)?;
        m.add("DEFAULT_MAX_WEIGHT_RATE", lbc::refinement::DEFAULT_MAX_RATE)?;
        m.add("REFINE_LAG_MS", lbc::refinement::LAG_MS)?;
        m.add("ASSIST_MODES", pyo3::types::PyTuple::new(m.py(), lbc::ModeName::ALL.map(|mode| mode.as_str()))?)?;
        m.add("GRAVITY", ilqr::GRAVITY)?;
        m.add("PRESSURE_MAX", lbc::limits::PRESSURE_MAX)?;
        m.add("PRESSURE_TOLERANCE", lbc::limits::PRESSURE_TOLERANCE)?;
        Ok(())
    }
}

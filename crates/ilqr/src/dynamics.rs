//! The model trait: a discrete-time system `x' = f(x, u)` with analytic Jacobians.

use nalgebra::{SMatrix, SVector};

/// Next state and the Jacobians of the discrete step at one `(x, u)`, from one evaluation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Linearization<const NX: usize, const NU: usize> {
    pub x_next: SVector<f64, NX>,
    pub f_x: SMatrix<f64, NX, NX>,
    pub f_u: SMatrix<f64, NX, NU>,
}

impl<const NX: usize, const NU: usize> Default for Linearization<NX, NU> {
    fn default() -> Self {
        Self { x_next: SVector::zeros(), f_x: SMatrix::zeros(), f_u: SMatrix::zeros() }
    }
}

/// A discrete-time model. Sizes are const parameters: stable Rust cannot use an associated
/// constant as an array length in generic code.
pub trait Dynamics<const NX: usize, const NU: usize>: Send + Sync {
    /// One step of length `dt` (s).
    fn step(&self, x: &SVector<f64, NX>, u: &SVector<f64, NU>, dt: f64) -> SVector<f64, NX>;

    /// Next state and Jacobians of [`Dynamics::step`], sharing one evaluation.
    fn linearize(&self, x: &SVector<f64, NX>, u: &SVector<f64, NU>, dt: f64) -> Linearization<NX, NU>;

    /// Physical limits of the control (the actuator's); unbounded unless the model says.
    fn control_limits(&self) -> ControlBounds<NU> {
        ControlBounds::unbounded()
    }

    /// Index of the first state entry that carries the previous control, if the state
    /// carries it (so a command-rate cost is an ordinary function of `(x, u)`).
    fn previous_control_offset(&self) -> Option<usize> {
        None
    }
}

/// Box limits on the control, `lo <= u <= hi`; infinite entries mean unbounded.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlBounds<const NU: usize> {
    pub lo: SVector<f64, NU>,
    pub hi: SVector<f64, NU>,
}

impl<const NU: usize> ControlBounds<NU> {
    pub fn unbounded() -> Self {
        Self {
            lo: SVector::repeat(f64::NEG_INFINITY),
            hi: SVector::repeat(f64::INFINITY),
        }
    }

    /// Checked construction: no NaN, `lo <= hi` component-wise.
    pub fn new(lo: SVector<f64, NU>, hi: SVector<f64, NU>) -> Result<Self, crate::Error> {
        if lo.iter().chain(hi.iter()).any(|v| v.is_nan()) {
            return Err(crate::Error::Invalid { name: "u_min/u_max", reason: "must not contain NaN".into() });
        }
        if let Some(i) = (0..NU).find(|&i| lo[i] > hi[i]) {
            return Err(crate::Error::Invalid {
                name: "u_min/u_max",
                reason: format!("u_min[{i}] = {} exceeds u_max[{i}] = {}", lo[i], hi[i]),
            });
        }
        Ok(Self { lo, hi })
    }

    /// The tighter of two boxes (e.g. a user's bounds inside the actuator's).
    pub fn intersect(&self, other: &Self) -> Result<Self, crate::Error> {
        Self::new(self.lo.sup(&other.lo), self.hi.inf(&other.hi))
    }

    pub fn clamp(&self, u: &SVector<f64, NU>) -> SVector<f64, NU> {
        u.zip_zip_map(&self.lo, &self.hi, |v, lo, hi| v.clamp(lo, hi))
    }
}

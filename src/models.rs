//! Python classes for the plant models: `TwoLinkArm`, `PamParams`, `ArmPam`, `LinearModel`,
//! `MuscleArm`, `MuscleArmPam`. Which models exist is listed once, in `crate::dispatch`.

use ilqr::models::muscle::ActivationDynamics;
use ilqr::models::rollout::rollout;
use ilqr::{ArmPam, Dynamics, LinearModel, MuscleArm, MuscleArmPam, MuscleParams, PamParams, TwoLinkArm, TwoLinkArmParams};
use nalgebra::{SVector, Vector2};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

pub use crate::dispatch::{AnyLinear, AnyModel};
use crate::convert::{fixed, fixed_or, leading_len, matrix, matrix_out, positive_dt, raw_vector, trajectory, trajectory_out, values, vector, vector_out};
use crate::errors::{value_error, PyResultExt};
use crate::fields::{add_properties, arguments};
use ilqr::params::Fields;
use numpy::PyUntypedArrayMethods;
use pyo3::IntoPyObjectExt;

fn sizes<M: Dynamics<NX, NU>, const NX: usize, const NU: usize>(_: &M) -> (usize, usize) {
    (NX, NU)
}

fn step_impl<'py, M: Dynamics<NX, NU>, const NX: usize, const NU: usize>(py: Python<'py>, m: &M, x: &Bound<'py, PyAny>, u: &Bound<'py, PyAny>, dt: f64) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let (x, u, dt) = (vector::<NX>(x, "x")?, vector::<NU>(u, "u")?, positive_dt(dt)?);
    Ok(vector_out(py, &m.step(&x, &u, dt)))
}

type Jacobians<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>);

fn jacobians_impl<'py, M: Dynamics<NX, NU>, const NX: usize, const NU: usize>(py: Python<'py>, m: &M, x: &Bound<'py, PyAny>, u: &Bound<'py, PyAny>, dt: f64) -> PyResult<Jacobians<'py>> {
    let (x, u, dt) = (vector::<NX>(x, "x")?, vector::<NU>(u, "u")?, positive_dt(dt)?);
    let lin = m.linearize(&x, &u, dt);
    Ok((matrix_out(py, &lin.f_x)?, matrix_out(py, &lin.f_u)?))
}

/// `us` as `N >= 1` controls.
fn controls<const NU: usize>(us: &Bound<'_, PyAny>) -> PyResult<Vec<SVector<f64, NU>>> {
    let n = leading_len(us, "us")?;
    if n == 0 {
        return value_error(format!("us must have shape (N, {NU}) with N >= 1"));
    }
    trajectory::<NU>(us, "us", n)
}

fn rollout_impl<'py, M: Dynamics<NX, NU>, const NX: usize, const NU: usize>(py: Python<'py>, m: &M, x0: &Bound<'py, PyAny>, us: &Bound<'py, PyAny>, dt: f64) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let (x0, us, dt) = (vector::<NX>(x0, "x0")?, controls::<NU>(us)?, positive_dt(dt)?);
    trajectory_out(py, &rollout(m, &x0, &us, dt))
}

/// The model inside a class whose `inner` is the Rust model.
macro_rules! inner {
    ($s:expr, $m:ident => $body:expr) => {{
        let $m = &$s.inner;
        $body
    }};
}

/// The model inside `PyLinearModel` (one variant per size).
macro_rules! linear_inner {
    ($s:expr, $m:ident => $body:expr) => {
        $crate::with_linear!(&$s.inner, $m => $body)
    };
}

/// The `#[pymethods]` of a model class: the methods every model has, generated from its
/// `Dynamics` impl (reached through `$with`), then the class's own. Parts: `sizes` (`nx`,
/// `nu`), `dynamics` (`step`, `jacobians`, `rollout`), `limits` (`u_min`, `u_max`),
/// `muscles` (`muscle_forces`, `muscle_torques`), `pams` (`pam_torques`, `pams`).
/// (One `#[pymethods]` block per class: the tokens are gathered before it is written.)
macro_rules! model_pymethods {
    ($ty:ident via $with:ident [$($part:ident)*] { $($own:tt)* }) => {
        model_pymethods!(@gather $ty $with [$($part)*] [] { $($own)* });
    };
    (@gather $ty:ident $with:ident [sizes $($rest:ident)*] [$($acc:tt)*] $own:tt) => {
        model_pymethods!(@gather $ty $with [$($rest)*] [$($acc)*
            /// State dimension.
            #[getter]
            fn nx(&self) -> usize {
                $with!(self, m => sizes(m).0)
            }
            /// Control dimension.
            #[getter]
            fn nu(&self) -> usize {
                $with!(self, m => sizes(m).1)
            }
        ] $own);
    };
    (@gather $ty:ident $with:ident [dynamics $($rest:ident)*] [$($acc:tt)*] $own:tt) => {
        model_pymethods!(@gather $ty $with [$($rest)*] [$($acc)*
            /// One step of length `dt` (s): the next state.
            fn step<'py>(&self, py: Python<'py>, x: &Bound<'py, PyAny>, u: &Bound<'py, PyAny>, dt: f64) -> PyResult<Bound<'py, PyArray1<f64>>> {
                $with!(self, m => step_impl(py, m, x, u, dt))
            }
            /// Jacobians `(df/dx, df/du)` of the step.
            fn jacobians<'py>(&self, py: Python<'py>, x: &Bound<'py, PyAny>, u: &Bound<'py, PyAny>, dt: f64) -> PyResult<Jacobians<'py>> {
                $with!(self, m => jacobians_impl(py, m, x, u, dt))
            }
            /// Open-loop rollout of `us` `(N, nu)` from `x0`: `(N + 1, nx)` states.
            fn rollout<'py>(&self, py: Python<'py>, x0: &Bound<'py, PyAny>, us: &Bound<'py, PyAny>, dt: f64) -> PyResult<Bound<'py, PyArray2<f64>>> {
                $with!(self, m => rollout_impl(py, m, x0, us, dt))
            }
        ] $own);
    };
    (@gather $ty:ident $with:ident [limits $($rest:ident)*] [$($acc:tt)*] $own:tt) => {
        model_pymethods!(@gather $ty $with [$($rest)*] [$($acc)*
            /// Actuator limits of the command (lower).
            #[getter]
            fn u_min<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
                $with!(self, m => vector_out(py, &m.control_limits().lo))
            }
            /// Actuator limits of the command (upper).
            #[getter]
            fn u_max<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
                $with!(self, m => vector_out(py, &m.control_limits().hi))
            }
        ] $own);
    };
    (@gather $ty:ident $with:ident [muscles $($rest:ident)*] [$($acc:tt)*] $own:tt) => {
        model_pymethods!(@gather $ty $with [$($rest)*] [$($acc)*
            /// Muscle forces (N) at the state `x` (nx,).
            fn muscle_forces<'py>(&self, py: Python<'py>, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
                $with!(self, m => Ok(vector_out(py, &m.muscle_forces(&vector(x, "x")?))))
            }
            /// Muscle joint torques (N m, torque gain applied) at the state `x` (nx,).
            fn muscle_torques<'py>(&self, py: Python<'py>, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
                $with!(self, m => Ok(vector_out(py, &m.muscle_torques(&vector(x, "x")?))))
            }
        ] $own);
    };
    (@gather $ty:ident $with:ident [pams $($rest:ident)*] [$($acc:tt)*] $own:tt) => {
        model_pymethods!(@gather $ty $with [$($rest)*] [$($acc)*
            /// PAM joint torques (N m) at the state: each PAM at its measured pressure, its bladder and the joint's friction.
            fn pam_torques<'py>(&self, py: Python<'py>, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
                $with!(self, m => Ok(vector_out(py, &m.pam_torques(&vector(x, "x")?))))
            }
            #[getter]
            fn pams(&self) -> (PyPamParams, PyPamParams) {
                $with!(self, m => {
                    let [a, b] = *m.pams();
                    (PyPamParams { inner: a }, PyPamParams { inner: b })
                })
            }
        ] $own);
    };
    (@gather $ty:ident $with:ident [] [$($acc:tt)*] { $($own:tt)* }) => {
        #[pymethods]
        impl $ty {
            $($acc)*
            $($own)*
        }
    };
}

/// Hand position (m) relative to the shoulder of an arm with link `lengths` (m) at joint
/// angles `q` (rad): `l1 (sin q1, -cos q1) + l2 (sin(q1+q2), -cos(q1+q2))`.
#[pyfunction]
pub fn hand_position<'py>(py: Python<'py>, lengths: (f64, f64), q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
    Ok(vector_out(py, &ilqr::models::two_link_arm::hand_position([lengths.0, lengths.1], &raw_vector::<2>(q, "q")?)))
}

/// `d hand / d q` (2, 2) of `hand_position`.
#[pyfunction]
pub fn hand_jacobian<'py>(py: Python<'py>, lengths: (f64, f64), q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    matrix_out(py, &ilqr::models::two_link_arm::hand_jacobian([lengths.0, lengths.1], &raw_vector::<2>(q, "q")?))
}

/// Rigid two-link arm, `M(q) qdd + C qd + G + B qd = tau`, semi-implicit Euler. State `[q1, q2, qd1, qd2]`, control `[tau1, tau2]` (N m).
#[pyclass(name = "TwoLinkArm", module = "goalassist._core", frozen, eq)]
#[derive(Clone, PartialEq)]
pub struct PyTwoLinkArm {
    pub inner: TwoLinkArm,
}

/// `TwoLinkArm`'s methods, with the crate's default gravity in the signature.
macro_rules! two_link_arm_methods {
    (() tol = $tol:tt, gravity = $gravity:tt) => {
        model_pymethods!(PyTwoLinkArm via inner [sizes dynamics] {
            #[new]
            #[pyo3(signature = (masses, lengths, coms, inertias, gravity = $gravity, damping = None))]
            fn new(
                masses: &Bound<'_, PyAny>,
                lengths: &Bound<'_, PyAny>,
                coms: &Bound<'_, PyAny>,
                inertias: &Bound<'_, PyAny>,
                gravity: f64,
                damping: Option<&Bound<'_, PyAny>>,
            ) -> PyResult<Self> {
                let damping = fixed_or(damping, "damping", [0.0, 0.0])?;
                let p = TwoLinkArmParams {
                    masses: fixed(masses, "masses")?,
                    lengths: fixed(lengths, "lengths")?,
                    coms: fixed(coms, "coms")?,
                    inertias: fixed(inertias, "inertias")?,
                    gravity,
                    damping,
                };
                Ok(Self { inner: TwoLinkArm::new(p).py()? })
            }

            fn forward_dynamics<'py>(
                &self,
                py: Python<'py>,
                q: &Bound<'py, PyAny>,
                qd: &Bound<'py, PyAny>,
                tau: &Bound<'py, PyAny>,
            ) -> PyResult<Bound<'py, PyArray1<f64>>> {
                let (q, qd, tau) = (vector::<2>(q, "q")?, vector::<2>(qd, "qd")?, vector::<2>(tau, "tau")?);
                Ok(vector_out(py, &self.inner.forward_dynamics(&q, &qd, &tau)))
            }

            fn mass_matrix<'py>(&self, py: Python<'py>, q2: f64) -> PyResult<Bound<'py, PyArray2<f64>>> {
                if !q2.is_finite() {
                    return value_error("q2 must be finite");
                }
                matrix_out(py, &self.inner.mass_matrix(q2))
            }

            fn hand_position<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
                Ok(vector_out(py, &self.inner.hand_position(&vector::<2>(q, "q")?)))
            }

            fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
                Ok((slf.get_type().into_any(), arguments(slf.py(), None, &slf.get().inner)?))
            }

            fn __repr__(&self) -> String {
                format!("TwoLinkArm({})", self.inner.keywords())
            }
        });
    };
}

ilqr::signature_defaults!(two_link_arm_methods!());

/// One McKibben PAM on a pulley: Tondu-Lopez force, first-order pressure lag. Angles in rad, lengths in m, pressure in MPa.
#[pyclass(name = "PamParams", module = "goalassist._core", frozen, eq)]
#[derive(Clone, PartialEq)]
pub struct PyPamParams {
    pub inner: PamParams,
}

#[pymethods]
impl PyPamParams {
    #[new]
    #[pyo3(signature = (alpha0 = None, k = None, l0 = None, r0 = None, rp = None, q0 = None, eps0 = None,
                        eps_max = None, p_max = None, tc_rise = None, tc_fall = None, kappa = None, slack_width = None,
                        force_gain = None, passive_stiffness = None, passive_contraction = None, passive_width = None,
                        braid_friction = None, joint_coulomb = None, joint_viscous = None, friction_velocity = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        alpha0: Option<f64>,
        k: Option<f64>,
        l0: Option<f64>,
        r0: Option<f64>,
        rp: Option<f64>,
        q0: Option<f64>,
        eps0: Option<f64>,
        eps_max: Option<f64>,
        p_max: Option<f64>,
        tc_rise: Option<f64>,
        tc_fall: Option<f64>,
        kappa: Option<f64>,
        slack_width: Option<f64>,
        force_gain: Option<f64>,
        passive_stiffness: Option<f64>,
        passive_contraction: Option<f64>,
        passive_width: Option<f64>,
        braid_friction: Option<f64>,
        joint_coulomb: Option<f64>,
        joint_viscous: Option<f64>,
        friction_velocity: Option<f64>,
    ) -> PyResult<Self> {
        let d = PamParams::default();
        let p = PamParams {
            alpha0: alpha0.unwrap_or(d.alpha0),
            k: k.unwrap_or(d.k),
            l0: l0.unwrap_or(d.l0),
            r0: r0.unwrap_or(d.r0),
            rp: rp.unwrap_or(d.rp),
            q0: q0.unwrap_or(d.q0),
            eps0: eps0.unwrap_or(d.eps0),
            eps_max: eps_max.unwrap_or(d.eps_max),
            p_max: p_max.unwrap_or(d.p_max),
            tc_rise: tc_rise.unwrap_or(d.tc_rise),
            tc_fall: tc_fall.unwrap_or(d.tc_fall),
            kappa: kappa.unwrap_or(d.kappa),
            slack_width: slack_width.unwrap_or(d.slack_width),
            force_gain: force_gain.unwrap_or(d.force_gain),
            passive_stiffness: passive_stiffness.unwrap_or(d.passive_stiffness),
            passive_contraction: passive_contraction.unwrap_or(d.passive_contraction),
            passive_width: passive_width.unwrap_or(d.passive_width),
            braid_friction: braid_friction.unwrap_or(d.braid_friction),
            joint_coulomb: joint_coulomb.unwrap_or(d.joint_coulomb),
            joint_viscous: joint_viscous.unwrap_or(d.joint_viscous),
            friction_velocity: friction_velocity.unwrap_or(d.friction_velocity),
        };
        p.validate().py()?;
        Ok(Self { inner: p })
    }

    /// Contraction at joint angle `q` (clamped) and its derivative.
    fn contraction(&self, q: f64) -> (f64, f64) {
        self.inner.contraction(q)
    }

    /// Tondu-Lopez force (N) at pressure `p` (MPa) and contraction `eps`: `(F, dF/dp, dF/deps)`.
    fn force(&self, p: f64, eps: f64) -> (f64, f64, f64) {
        self.inner.force(p, eps)
    }

    /// Joint torque (N m) of the PAM and its bladder at measured pressure `p` and angle `q`:
    /// `(tau, dtau/dp, dtau/dq)` (the friction is `friction`).
    fn torque(&self, p: f64, q: f64) -> (f64, f64, f64) {
        let t = self.inner.torque(p, q);
        (t.torque, t.d_pressure, t.d_angle)
    }

    /// Friction torque (N m) at measured pressure `p` and joint speed `qd`:
    /// `(tau_f, dtau_f/dp, dtau_f/dqd)` (joint Coulomb + viscous, braid dry friction).
    fn friction(&self, p: f64, qd: f64) -> (f64, f64, f64) {
        let f = self.inner.friction(p, qd);
        (f.torque, f.d_pressure, f.d_velocity)
    }

    /// One pressure-lag step: `(P', dP'/dP, dP'/dPref)`, always within `[0, p_max]`.
    fn pressure_step(&self, p: f64, p_ref: f64, dt: f64) -> PyResult<(f64, f64, f64)> {
        let s = self.inner.pressure_step(p, p_ref, positive_dt(dt)?);
        Ok((s.pressure, s.d_pressure, s.d_pressure_ref))
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        Ok((slf.get_type().into_any(), arguments(slf.py(), None, &slf.get().inner)?))
    }

    fn __repr__(&self) -> String {
        format!("PamParams({})", self.inner.keywords())
    }
}

/// Two-link arm with one flexor PAM per joint, the plant the policies are
/// optimised for. State (8) `[q1, q2, qd1, qd2, P1, P2, Pref1_prev, Pref2_prev]`, control
/// `[Pref1, Pref2]` (MPa, limited to 0-0.8). `arm` is a `TwoLinkArm` or a `Subject`;
/// `pam` one `PamParams` for both joints or a (shoulder, elbow) pair.
#[pyclass(name = "ArmPam", module = "goalassist._core", frozen, eq)]
#[derive(Clone, PartialEq)]
pub struct PyArmPam {
    pub inner: ArmPam,
}

fn extract_arm(obj: &Bound<'_, PyAny>) -> PyResult<TwoLinkArm> {
    if let Ok(arm) = obj.cast::<PyTwoLinkArm>() {
        return Ok(arm.get().inner);
    }
    // A Subject (or anything with .arm() returning a TwoLinkArm).
    if let Ok(made) = obj.call_method0("arm") {
        if let Ok(arm) = made.cast::<PyTwoLinkArm>() {
            return Ok(arm.get().inner);
        }
    }
    value_error("arm must be a TwoLinkArm or a Subject")
}

fn extract_pams(obj: Option<&Bound<'_, PyAny>>) -> PyResult<[PamParams; 2]> {
    let Some(obj) = obj else { return Ok([PamParams::default(); 2]) };
    if let Ok(p) = obj.cast::<PyPamParams>() {
        return Ok([p.get().inner; 2]);
    }
    if let Ok((a, b)) = obj.extract::<(Bound<'_, PyPamParams>, Bound<'_, PyPamParams>)>() {
        return Ok([a.get().inner, b.get().inner]);
    }
    value_error("pam must be a PamParams or a (shoulder, elbow) pair of them")
}

fn torque_ext(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Vector2<f64>> {
    match obj {
        Some(t) => vector::<2>(t, "tau_ext"),
        None => Ok(Vector2::zeros()),
    }
}

model_pymethods!(PyArmPam via inner [sizes limits pams] {
    #[new]
    #[pyo3(signature = (arm, pam = None))]
    fn new(arm: &Bound<'_, PyAny>, pam: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        Ok(Self { inner: ArmPam::new(extract_arm(arm)?, extract_pams(pam)?).py()? })
    }

    #[getter]
    fn arm(&self) -> PyTwoLinkArm {
        PyTwoLinkArm { inner: *self.inner.arm() }
    }
    /// One step; `tau_ext` (N m) is an extra joint torque such as the wearer's own.
    #[pyo3(signature = (x, u, dt, tau_ext = None))]
    fn step<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        u: &Bound<'py, PyAny>,
        dt: f64,
        tau_ext: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (x, u, dt, t) = (vector::<8>(x, "x")?, vector::<2>(u, "u")?, positive_dt(dt)?, torque_ext(tau_ext)?);
        Ok(vector_out(py, &self.inner.step_with_torque(&x, &u, &t, dt)))
    }

    #[pyo3(signature = (x, u, dt, tau_ext = None))]
    fn jacobians<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        u: &Bound<'py, PyAny>,
        dt: f64,
        tau_ext: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Jacobians<'py>> {
        let (x, u, dt, t) = (vector::<8>(x, "x")?, vector::<2>(u, "u")?, positive_dt(dt)?, torque_ext(tau_ext)?);
        let lin = self.inner.linearize_with_torque(&x, &u, &t, dt);
        Ok((matrix_out(py, &lin.f_x)?, matrix_out(py, &lin.f_u)?))
    }

    /// Open-loop rollout; `tau_ext` is an optional `(N, 2)` torque sequence.
    #[pyo3(signature = (x0, us, dt, tau_ext = None))]
    fn rollout<'py>(
        &self,
        py: Python<'py>,
        x0: &Bound<'py, PyAny>,
        us: &Bound<'py, PyAny>,
        dt: f64,
        tau_ext: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (x0, us, dt) = (vector::<8>(x0, "x0")?, controls::<2>(us)?, positive_dt(dt)?);
        let taus = tau_ext.map(|t| trajectory::<2>(t, "tau_ext", us.len())).transpose()?;
        trajectory_out(py, &self.inner.rollout_with_torque(&x0, &us, taus.as_deref(), dt).py()?)
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let s = slf.get();
        Ok((slf.get_type().into_any(), (s.arm(), s.pams()).into_pyobject(slf.py())?))
    }

    fn __repr__(&self) -> String {
        let [a, b] = self.inner.pams();
        let arm = PyTwoLinkArm { inner: *self.inner.arm() }.__repr__();
        if a == b {
            format!("ArmPam({arm}, pam={})", PyPamParams { inner: *a }.__repr__())
        } else {
            format!("ArmPam({arm}, pam=({}, {}))", PyPamParams { inner: *a }.__repr__(), PyPamParams { inner: *b }.__repr__())
        }
    }
});

/// Discrete linear model `x' = A x + B u`; `dt` is bookkeeping only.
/// Sizes `(nx, nu)`: those of `crate::dispatch::linear_sizes!`.
#[pyclass(name = "LinearModel", module = "goalassist._core", frozen, eq)]
#[derive(Clone, PartialEq)]
pub struct PyLinearModel {
    pub inner: AnyLinear,
}

/// `A`, `B` as a `LinearModel` once its size is known.
struct FromArrays<'a, 'py>(&'a Bound<'py, PyAny>, &'a Bound<'py, PyAny>);

impl crate::dispatch::MakeLinear for FromArrays<'_, '_> {
    fn make<const NX: usize, const NU: usize>(&self) -> PyResult<LinearModel<NX, NU>> {
        LinearModel::new(matrix::<NX, NX>(self.0, "A")?, matrix::<NX, NU>(self.1, "B")?).py()
    }
}

model_pymethods!(PyLinearModel via linear_inner [sizes dynamics] {
    #[new]
    #[allow(non_snake_case)]
    fn new(A: &Bound<'_, PyAny>, B: &Bound<'_, PyAny>) -> PyResult<Self> {
        let sa = crate::convert::array(A, "A")?.shape().to_vec();
        let sb = crate::convert::array(B, "B")?.shape().to_vec();
        if sa.len() != 2 || sa[0] != sa[1] {
            return value_error(format!("A must be square (nx, nx), got shape {sa:?}"));
        }
        if sb.len() != 2 || sb[0] != sa[0] {
            return value_error(format!("B must have shape ({}, nu), got {sb:?}", sa[0]));
        }
        let (nx, nu) = (sa[0], sb[1]);
        match AnyLinear::of_size(nx, nu, &FromArrays(A, B)) {
            Some(inner) => Ok(Self { inner: inner? }),
            None => value_error(format!("LinearModel of size (nx, nu) = ({nx}, {nu}) is not supported; supported: {}", crate::dispatch::linear_size_names())),
        }
    }

    #[getter(A)]
    fn a<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        crate::with_linear!(&self.inner, m => matrix_out(py, &m.a))
    }
    #[getter(B)]
    fn b<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        crate::with_linear!(&self.inner, m => matrix_out(py, &m.b))
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let s = slf.get();
        let py = slf.py();
        Ok((slf.get_type().into_any(), (s.a(py)?, s.b(py)?).into_pyobject(py)?))
    }

    fn __repr__(&self) -> String {
        crate::with_linear!(&self.inner, m => format!("LinearModel(A={:?}, B={:?})", m.a.transpose().as_slice(), m.b.transpose().as_slice()))
    }
});

/// Two-link arm driven by six Hill-type muscles (Li & Todorov 2004). State (10)
/// `[q1, q2, qd1, qd2, a1..a6]`, control: excitations `[u1..u6]` in [0, 1]. Muscle order:
/// shoulder flexor, shoulder extensor, elbow flexor, elbow extensor, bi-articular flexor,
/// bi-articular extensor. Parameters left out take Li & Todorov's values.
#[pyclass(name = "MuscleArm", module = "goalassist._core", frozen, eq)]
#[derive(Clone, PartialEq)]
pub struct PyMuscleArm {
    pub inner: MuscleArm,
}

model_pymethods!(PyMuscleArm via inner [sizes dynamics limits muscles] {
    #[new]
    #[pyo3(signature = (arm, f_max = None, optimal_lengths = None, moment_arms = None, optimal_angles = None,
                        passive_stretch = None, t_act = None, t_deact = None, activation_steepness = None, torque_gain = None,
                        max_shortening_velocity = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        arm: &Bound<'_, PyAny>,
        f_max: Option<&Bound<'_, PyAny>>,
        optimal_lengths: Option<&Bound<'_, PyAny>>,
        moment_arms: Option<&Bound<'_, PyAny>>,
        optimal_angles: Option<&Bound<'_, PyAny>>,
        passive_stretch: Option<f64>,
        t_act: Option<f64>,
        t_deact: Option<f64>,
        activation_steepness: Option<f64>,
        torque_gain: Option<&Bound<'_, PyAny>>,
        max_shortening_velocity: Option<f64>,
    ) -> PyResult<Self> {
        let d = MuscleParams::li_todorov();
        let moment_arms = match moment_arms {
            Some(m) => {
                let v = values(m, "moment_arms", &[2, 6])?;
                [[v[0], v[1], v[2], v[3], v[4], v[5]], [v[6], v[7], v[8], v[9], v[10], v[11]]]
            }
            None => d.moment_arms,
        };
        let muscles = MuscleParams {
            f_max: fixed_or(f_max, "f_max", d.f_max)?,
            optimal_lengths: fixed_or(optimal_lengths, "optimal_lengths", d.optimal_lengths)?,
            moment_arms,
            optimal_angles: fixed_or(optimal_angles, "optimal_angles", d.optimal_angles)?,
            passive_stretch: passive_stretch.unwrap_or(d.passive_stretch),
            max_shortening_velocity: max_shortening_velocity.unwrap_or(d.max_shortening_velocity),
            activation: ActivationDynamics {
                t_act: t_act.unwrap_or(d.activation.t_act),
                t_deact: t_deact.unwrap_or(d.activation.t_deact),
                steepness: activation_steepness.unwrap_or(d.activation.steepness),
            },
        };
        let gain = fixed_or(torque_gain, "torque_gain", [1.0, 1.0])?;
        Ok(Self { inner: MuscleArm::new(extract_arm(arm)?, muscles, gain).py()? })
    }

    /// Li & Todorov's (2004) published arm and muscles in this project's angle convention.
    #[staticmethod]
    fn li_todorov() -> Self {
        Self { inner: MuscleArm::li_todorov() }
    }

    #[getter]
    fn arm(&self) -> PyTwoLinkArm {
        PyTwoLinkArm { inner: *self.inner.arm() }
    }
    /// Link lengths (m).
    #[getter]
    fn lengths(&self) -> (f64, f64) {
        let [a, b] = self.inner.arm().params().lengths;
        (a, b)
    }
    /// Normalised muscle lengths (fascicle length / optimal length) at joint angles `q`.
    fn muscle_lengths<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(vector_out(py, &self.inner.lengths(&vector::<2>(q, "q")?)))
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let s = slf.get();
        let arm = s.arm().into_bound_py_any(slf.py())?;
        Ok((slf.get_type().into_any(), arguments(slf.py(), Some(arm), &s.inner)?))
    }

    fn __repr__(&self) -> String {
        format!("MuscleArm({}, {})", self.arm().__repr__(), self.inner.keywords())
    }
});

/// The wearer inside the exoskeleton as one plant: a `MuscleArm`'s muscles and two flexor
/// PAMs on the same links. State (14) `[q1, q2, qd1, qd2, a1..a6, P1, P2, Pref1_prev,
/// Pref2_prev]`, control (8) `[u1..u6, Pref1, Pref2]` (excitations in [0, 1], MPa in 0-0.8).
#[pyclass(name = "MuscleArmPam", module = "goalassist._core", frozen, eq)]
#[derive(Clone, PartialEq)]
pub struct PyMuscleArmPam {
    pub inner: MuscleArmPam,
}

model_pymethods!(PyMuscleArmPam via inner [sizes dynamics limits muscles pams] {
    #[new]
    #[pyo3(signature = (muscle_arm, pam = None))]
    fn new(muscle_arm: &Bound<'_, PyAny>, pam: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let Ok(m) = muscle_arm.cast::<PyMuscleArm>() else {
            return value_error("muscle_arm must be a MuscleArm");
        };
        Ok(Self { inner: MuscleArmPam::new(m.get().inner, extract_pams(pam)?).py()? })
    }

    #[getter]
    fn muscle_arm(&self) -> PyMuscleArm {
        PyMuscleArm { inner: *self.inner.muscle_arm() }
    }
    #[getter]
    fn lengths(&self) -> (f64, f64) {
        self.muscle_arm().lengths()
    }
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let s = slf.get();
        Ok((slf.get_type().into_any(), (s.muscle_arm(), s.pams()).into_pyobject(slf.py())?))
    }

    fn __repr__(&self) -> String {
        let (a, b) = self.pams();
        format!("MuscleArmPam({}, pam=({}, {}))", self.muscle_arm().__repr__(), a.__repr__(), b.__repr__())
    }
});

/// The parameter classes' attributes, from the crates' tables.
pub fn add_parameter_properties(py: Python<'_>) -> PyResult<()> {
    add_properties::<PyTwoLinkArm, _>(py, |a| &a.inner)?;
    add_properties::<PyPamParams, _>(py, |p| &p.inner)?;
    add_properties::<PyMuscleArm, _>(py, |m| &m.inner)
}

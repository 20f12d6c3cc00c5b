//! The one list of the models and sizes the bindings support, and the dispatch built from it.
//!
//! Rust monomorphises every model size, so a Python object must be matched to a concrete
//! type once at the boundary. The two lists below are the only place that knows which types
//! exist: [`models!`] (the fixed-size plants, split into those that blend into policy banks
//! and those that only step and solve) and [`linear_sizes!`] (the `(nx, nu)` of `LinearModel`).
//! Everything else (`AnyModel`, `AnyLinear`, `AnyBank`, `with_model!`, `with_linear!`,
//! `with_bank!`, bank building and parsing) is generated from them. Adding a model is one
//! line in [`models!`] plus the model; adding a linear size is one entry in [`linear_sizes!`].
//!
//! Each list macro calls back `$crate::$cb! { (args) <list> }`, so a generator receives the
//! caller's arguments and the whole list.

/// Fixed-size plants: `Variant: (nx, nu) RustType = PyClass`.
#[macro_export]
macro_rules! models {
    ($cb:ident ! ($($args:tt)*)) => {
        $crate::$cb! { ($($args)*)
            blend: [
                Arm: (4, 2) ilqr::TwoLinkArm = PyTwoLinkArm,
                ArmPam: (8, 2) ilqr::ArmPam = PyArmPam,
            ]
            solve_only: [
                MuscleArm: (10, 6) ilqr::MuscleArm = PyMuscleArm,
                MuscleArmPam: (14, 8) ilqr::MuscleArmPam = PyMuscleArmPam,
            ]
        }
    };
}

/// The sizes `(nx, nu)` a `LinearModel` may have (all of them blend).
#[macro_export]
macro_rules! linear_sizes {
    ($cb:ident ! ($($args:tt)*)) => {
        $crate::$cb! { ($($args)*) L11 (1, 1), L21 (2, 1), L22 (2, 2), L42 (4, 2) }
    };
}

// ---- linear models -------------------------------------------------------------------

#[doc(hidden)]
#[macro_export]
macro_rules! __linear_items {
    (() $($v:ident ($nx:literal, $nu:literal)),*) => {
        /// `x' = A x + B u`, for the supported sizes `(nx, nu)`.
        #[derive(Clone, Copy, PartialEq)]
        pub enum AnyLinear {
            $($v(ilqr::LinearModel<$nx, $nu>)),*
        }

        const LINEAR_SIZE_LIST: &str = concat!($("(", $nx, ", ", $nu, "), "),*);

        impl AnyLinear {
            /// The model of size `(nx, nu)` with `A`, `B` converted by `make`, or `None` when
            /// that size is not in [`linear_sizes!`].
            pub fn of_size(nx: usize, nu: usize, make: &impl MakeLinear) -> Option<pyo3::PyResult<Self>> {
                match (nx, nu) {
                    $(($nx, $nu) => Some(make.make::<$nx, $nu>().map(AnyLinear::$v)),)*
                    _ => None,
                }
            }
        }

        $(impl From<ilqr::LinearModel<$nx, $nu>> for AnyLinear {
            fn from(m: ilqr::LinearModel<$nx, $nu>) -> Self {
                AnyLinear::$v(m)
            }
        })*
    };
    (($lin:expr, $m:ident => $body:expr) $($v:ident ($nx:literal, $nu:literal)),*) => {
        match $lin {
            $($crate::dispatch::AnyLinear::$v($m) => $body,)*
        }
    };
}

/// Build a `LinearModel<NX, NU>` once the sizes are known.
pub trait MakeLinear {
    fn make<const NX: usize, const NU: usize>(&self) -> pyo3::PyResult<ilqr::LinearModel<NX, NU>>;
}

linear_sizes!(__linear_items!());

/// Run `$body` with `$m` bound to the concrete `LinearModel` inside an `AnyLinear`.
#[macro_export]
macro_rules! with_linear {
    ($lin:expr, $m:ident => $body:expr) => {
        $crate::linear_sizes!(__linear_items!($lin, $m => $body))
    };
}

// ---- all models ----------------------------------------------------------------------

#[doc(hidden)]
#[macro_export]
macro_rules! __model_items {
    (() blend: [$($bv:ident: ($bnx:literal, $bnu:literal) $bt:ty = $bp:ident),* $(,)?] solve_only: [$($sv:ident: ($snx:literal, $snu:literal) $st:ty = $sp:ident),* $(,)?]) => {
        /// A Python model as a concrete Rust model.
        #[derive(Clone, Copy, PartialEq)]
        pub enum AnyModel {
            $($bv($bt),)*
            $($sv($st),)*
            Linear(AnyLinear),
        }

        /// The Python class names, for error messages.
        pub const MODEL_NAMES: &str = concat!($(stringify!($bp), ", ",)* $(stringify!($sp), ", ",)* "PyLinearModel");

        impl AnyModel {
            pub fn extract(obj: &pyo3::Bound<'_, pyo3::PyAny>) -> pyo3::PyResult<Self> {
                $(if let Ok(m) = obj.cast::<$crate::models::$bp>() {
                    return Ok(AnyModel::$bv(m.get().inner));
                })*
                $(if let Ok(m) = obj.cast::<$crate::models::$sp>() {
                    return Ok(AnyModel::$sv(m.get().inner));
                })*
                if let Ok(m) = obj.cast::<$crate::models::PyLinearModel>() {
                    return Ok(AnyModel::Linear(m.get().inner));
                }
                $crate::errors::value_error(format!("model must be one of {}", $crate::dispatch::model_names()))
            }
        }

        $(impl ToPyModel for $bt {
            fn to_py(&self, py: pyo3::Python<'_>) -> pyo3::PyResult<pyo3::Py<pyo3::PyAny>> {
                Ok(pyo3::Py::new(py, $crate::models::$bp { inner: *self })?.into_any())
            }
        })*
        $(impl ToPyModel for $st {
            fn to_py(&self, py: pyo3::Python<'_>) -> pyo3::PyResult<pyo3::Py<pyo3::PyAny>> {
                Ok(pyo3::Py::new(py, $crate::models::$sp { inner: *self })?.into_any())
            }
        })*

        /// A bank of policies on its model, one variant per model that blends.
        #[derive(Clone, PartialEq)]
        pub enum AnyBank {
            $($bv(lbc::BlendedPolicy<$bnx, $bnu>, $bt),)*
            Linear(AnyLinearBank),
        }

        /// The Python class names of the models that blend, for error messages.
        pub const BLEND_NAMES: &str = concat!($(stringify!($bp), ", ",)* "PyLinearModel");

        impl AnyBank {
            /// The bank `make` builds for `model`; an error for a model that does not blend.
            pub fn build(model: AnyModel, make: &impl MakeBank) -> pyo3::PyResult<Self> {
                match model {
                    $(AnyModel::$bv(m) => Ok(AnyBank::$bv(make.make(&m)?, m)),)*
                    AnyModel::Linear(l) => AnyLinearBank::build(l, make).map(AnyBank::Linear),
                    $(AnyModel::$sv(_))|* => $crate::errors::value_error(format!("blending supports {} policies", $crate::dispatch::blend_names())),
                }
            }
        }

        /// The assist controller on a bank, one variant per model that blends and whose state
        /// the controller can fill from its measurements (a linear model has no joints).
        #[derive(Clone)]
        pub enum AnyController {
            $($bv(lbc::AssistController<$bnx, $bnu>),)*
        }

        const CONTROLLER_NAMES: &str = concat!($(stringify!($bp), ", ",)*);

        impl AnyController {
            pub fn build(bank: &AnyBank, make: &impl MakeController) -> pyo3::PyResult<Self> {
                match bank {
                    $(AnyBank::$bv(b, m) => Ok(AnyController::$bv(make.make(b, m)?)),)*
                    AnyBank::Linear(_) => $crate::errors::value_error(format!(
                        "blend must be a bank of {} policies (a linear model has no joints to measure)",
                        CONTROLLER_NAMES.trim_end_matches(", ").replace("Py", "")
                    )),
                }
            }
        }

        /// `f` at the sizes `(nx, nu)` of a model that blends, `None` if no such model.
        pub fn at_bank_sizes<F: AtSizes>(nx: usize, nu: usize, f: &F) -> Option<F::Out> {
            $(if (nx, nu) == ($bnx, $bnu) {
                return Some(f.at::<$bnx, $bnu>());
            })*
            AnyLinearBank::at_sizes(nx, nu, f)
        }
    };
    (($e:expr, $m:ident => $body:expr) blend: [$($bv:ident: ($bnx:literal, $bnu:literal) $bt:ty = $bp:ident),* $(,)?] solve_only: [$($sv:ident: ($snx:literal, $snu:literal) $st:ty = $sp:ident),* $(,)?]) => {
        match $e {
            $($crate::dispatch::AnyModel::$bv($m) => $body,)*
            $($crate::dispatch::AnyModel::$sv($m) => $body,)*
            $crate::dispatch::AnyModel::Linear(l) => $crate::with_linear!(l, $m => $body),
        }
    };
    ((controller $e:expr, $c:ident => $body:expr) blend: [$($bv:ident: ($bnx:literal, $bnu:literal) $bt:ty = $bp:ident),* $(,)?] solve_only: [$($sv:ident: ($snx:literal, $snu:literal) $st:ty = $sp:ident),* $(,)?]) => {
        match $e {
            $($crate::dispatch::AnyController::$bv($c) => $body,)*
        }
    };
    ((bank $e:expr, $b:ident, $m:ident => $body:expr) blend: [$($bv:ident: ($bnx:literal, $bnu:literal) $bt:ty = $bp:ident),* $(,)?] solve_only: [$($sv:ident: ($snx:literal, $snu:literal) $st:ty = $sp:ident),* $(,)?]) => {
        match $e {
            $($crate::dispatch::AnyBank::$bv($b, $m) => $body,)*
            $crate::dispatch::AnyBank::Linear(l) => $crate::linear_sizes!(__linear_bank!(l, $b, $m => $body)),
        }
    };
}

#[doc(hidden)]
#[macro_export]
macro_rules! __linear_bank {
    (() $($v:ident ($nx:literal, $nu:literal)),*) => {
        /// A bank of linear-model policies, one variant per size.
        #[derive(Clone, PartialEq)]
        pub enum AnyLinearBank {
            $($v(lbc::BlendedPolicy<$nx, $nu>, ilqr::LinearModel<$nx, $nu>)),*
        }

        impl AnyLinearBank {
            fn at_sizes<F: AtSizes>(nx: usize, nu: usize, f: &F) -> Option<F::Out> {
                match (nx, nu) {
                    $(($nx, $nu) => Some(f.at::<$nx, $nu>()),)*
                    _ => None,
                }
            }

            fn build(l: AnyLinear, make: &impl MakeBank) -> pyo3::PyResult<Self> {
                match l {
                    $(AnyLinear::$v(m) => Ok(AnyLinearBank::$v(make.make(&m)?, m)),)*
                }
            }
        }

        $(impl ToPyModel for ilqr::LinearModel<$nx, $nu> {
            fn to_py(&self, py: pyo3::Python<'_>) -> pyo3::PyResult<pyo3::Py<pyo3::PyAny>> {
                Ok(pyo3::Py::new(py, $crate::models::PyLinearModel { inner: AnyLinear::$v(*self) })?.into_any())
            }
        })*
    };
    (($l:expr, $b:ident, $m:ident => $body:expr) $($v:ident ($nx:literal, $nu:literal)),*) => {
        match $l {
            $($crate::dispatch::AnyLinearBank::$v($b, $m) => $body,)*
        }
    };
}

/// Build a controller on a bank once its model's type is known.
pub trait MakeController {
    fn make<M: ilqr::Dynamics<NX, NU> + ilqr::models::MeasuredState + lbc::PamJoints, const NX: usize, const NU: usize>(
        &self,
        bank: &lbc::BlendedPolicy<NX, NU>,
        model: &M,
    ) -> pyo3::PyResult<lbc::AssistController<NX, NU>>;
}

/// Something to do once the sizes are known (parse a bank file of those sizes, say).
pub trait AtSizes {
    type Out;
    fn at<const NX: usize, const NU: usize>(&self) -> Self::Out;
}

/// A Rust model back as its Python class.
pub trait ToPyModel {
    fn to_py(&self, py: pyo3::Python<'_>) -> pyo3::PyResult<pyo3::Py<pyo3::PyAny>>;
}

/// Build a bank for a model once its type is known (from Python items, or from a file).
pub trait MakeBank {
    fn make<M: ilqr::Dynamics<NX, NU>, const NX: usize, const NU: usize>(&self, model: &M) -> pyo3::PyResult<lbc::BlendedPolicy<NX, NU>>;
}

models!(__model_items!());
linear_sizes!(__linear_bank!());

/// The supported linear sizes, `"(1, 1), (2, 1), ..."`, for error messages.
pub fn linear_size_names() -> &'static str {
    LINEAR_SIZE_LIST.trim_end_matches(", ")
}

/// `"TwoLinkArm, ArmPam, ..."`: the Python names of every model.
pub fn model_names() -> String {
    MODEL_NAMES.replace("Py", "")
}

/// The Python names of the models that blend.
pub fn blend_names() -> String {
    BLEND_NAMES.replace("Py", "")
}

/// Run `$body` with `$m` bound to the concrete model inside an `AnyModel`.
#[macro_export]
macro_rules! with_model {
    ($e:expr, $m:ident => $body:expr) => {
        $crate::models!(__model_items!($e, $m => $body))
    };
}

/// Run `$body` with `$b` bound to the concrete bank and `$m` to its model inside an `AnyBank`.
#[macro_export]
macro_rules! with_bank {
    ($e:expr, $b:ident, $m:ident => $body:expr) => {
        $crate::models!(__model_items!(bank $e, $b, $m => $body))
    };
}

/// Run `$body` with `$c` bound to the concrete controller inside an `AnyController`.
#[macro_export]
macro_rules! with_controller {
    ($e:expr, $c:ident => $body:expr) => {
        $crate::models!(__model_items!(controller $e, $c => $body))
    };
}

//! `_core.Solver`, an iLQR/iLQG workspace allocated once and solved many times, and
//! `_core.solve_many`, independent solves on all cores with the GIL released.

use ilqr::limits::{MAX_HORIZON, MAX_ITER};
use ilqr::{ControlBounds, Dynamics, Error, Ilqr, QuadraticCost, Settings};
use nalgebra::SVector;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{positive_dt, trajectory, vector};
use crate::errors::{count_arg, value_error, PyResultExt};
use crate::models::AnyModel;
use crate::solve::{cost_for, noise_for, solution_dict, user_bounds};

/// What a problem is, apart from its start: the arguments of `ga.solve` but `x0`, `u_init`
/// and `x_init`.
pub struct Spec<'py> {
    pub model: Bound<'py, PyAny>,
    pub horizon: usize,
    pub dt: f64,
    pub cost: Bound<'py, PyDict>,
    pub u_min: Option<Bound<'py, PyAny>>,
    pub u_max: Option<Bound<'py, PyAny>>,
    pub noise_scale: Option<Bound<'py, PyAny>>,
    pub noise_constant: Option<Bound<'py, PyAny>>,
    pub settings: Settings,
}

impl<'py> Spec<'py> {
    /// `solve`'s problem arguments, converted: `horizon` and `max_iter` are Python ints of any
    /// size checked against their documented maxima (a `ValueError` naming them, never an
    /// `OverflowError`), `max_iter = None` is the default, `tol` goes to the settings.
    pub fn new(model: Bound<'py, PyAny>, horizon: &Bound<'py, PyAny>, dt: f64, cost: Bound<'py, PyDict>, o: Options<'py>) -> PyResult<Self> {
        let horizon = count_arg(horizon, "horizon", MAX_HORIZON)?;
        let max_iter = o.max_iter.map(|m| count_arg(&m, "max_iter", MAX_ITER)).transpose()?.unwrap_or(Settings::default().max_iter);
        let settings = Settings::with_tolerance(max_iter, o.tol);
        let (u_min, u_max, noise_scale, noise_constant) = (o.u_min, o.u_max, o.noise_scale, o.noise_constant);
        Ok(Self { model, horizon, dt: positive_dt(dt)?, cost, u_min, u_max, noise_scale, noise_constant, settings })
    }
}

/// A solver of one model size, with its start loaded under the GIL and run without it.
pub trait Problem: Send + Sync {
    fn load(&mut self, x0: &Bound<'_, PyAny>, u_init: Option<&Bound<'_, PyAny>>, x_init: Option<&Bound<'_, PyAny>>) -> PyResult<()>;
    /// `warm`: start from the previous solution shifted by `shift` knots (allocates nothing).
    fn run(&mut self, warm: bool, shift: usize) -> Result<(), Error>;
    fn result<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>>;
    /// Replace the model (of the same kind) and/or the cost of later solves.
    fn update(&mut self, model: Option<&Bound<'_, PyAny>>, cost: Option<&Bound<'_, PyDict>>) -> PyResult<()>;
}

struct Typed<M, const NX: usize, const NU: usize> {
    solver: Ilqr<M, QuadraticCost<NX, NU>, NX, NU>,
    /// The caller's `u_min`/`u_max`, intersected with each model's actuator limits.
    user: ControlBounds<NU>,
    x0: SVector<f64, NX>,
    u_init: Option<Vec<SVector<f64, NU>>>,
    x_init: Option<Vec<SVector<f64, NX>>>,
}

impl<M: Dynamics<NX, NU> + Copy + 'static, const NX: usize, const NU: usize> Problem for Typed<M, NX, NU> {
    fn load(&mut self, x0: &Bound<'_, PyAny>, u_init: Option<&Bound<'_, PyAny>>, x_init: Option<&Bound<'_, PyAny>>) -> PyResult<()> {
        let n = self.solver.horizon();
        self.x0 = vector::<NX>(x0, "x0")?;
        self.u_init = u_init.map(|u| trajectory::<NU>(u, "u_init", n)).transpose()?;
        self.x_init = x_init.map(|x| trajectory::<NX>(x, "x_init", n + 1)).transpose()?;
        Ok(())
    }

    fn run(&mut self, warm: bool, shift: usize) -> Result<(), Error> {
        if warm {
            self.solver.solve_warm(&self.x0, shift)?;
        } else {
            self.solver.solve_from(&self.x0, self.u_init.as_deref(), self.x_init.as_deref())?;
        }
        Ok(())
    }

    fn result<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        solution_dict(py, self.solver.solution())
    }

    fn update(&mut self, model: Option<&Bound<'_, PyAny>>, cost: Option<&Bound<'_, PyDict>>) -> PyResult<()> {
        let model = match model {
            Some(m) => {
                let any = AnyModel::extract(m)?;
                let boxed: Box<dyn std::any::Any> = crate::with_model!(any, m => Box::new(m));
                match boxed.downcast::<M>() {
                    Ok(m) => *m,
                    Err(_) => return value_error(format!("model: this Solver was made for a {}; make a new Solver for another kind of model", std::any::type_name::<M>().rsplit("::").next().unwrap_or("model"))),
                }
            }
            None => *self.solver.model(),
        };
        // Everything is checked before anything is replaced: a failed update leaves the solver as it was.
        let cost = match cost {
            Some(c) => cost_for(&model, c)?,
            None => *self.solver.cost(),
        };
        let bounds = self.user.intersect(&model.control_limits()).py()?;
        self.solver.set_problem(model, cost, bounds).py()
    }
}

fn typed<M: Dynamics<NX, NU> + Copy + 'static, const NX: usize, const NU: usize>(model: M, s: &Spec<'_>) -> PyResult<Box<dyn Problem>> {
    let cost = cost_for(&model, &s.cost)?;
    let user = user_bounds::<NU>(s.u_min.as_ref(), s.u_max.as_ref())?;
    let bounds = user.intersect(&model.control_limits()).py()?;
    let noise = noise_for::<NU>(s.noise_scale.as_ref(), s.noise_constant.as_ref())?;
    let solver = Ilqr::new(model, cost, s.horizon, s.dt, bounds, s.settings).py()?.with_motor_noise(noise).py()?;
    Ok(Box::new(Typed { solver, user, x0: SVector::zeros(), u_init: None, x_init: None }))
}

/// The solver for the model's sizes (the one place models are dispatched for solving).
pub fn build(s: &Spec<'_>) -> PyResult<Box<dyn Problem>> {
    let model = AnyModel::extract(&s.model)?;
    crate::with_model!(model, m => typed(m, s))
}

/// A reusable solver: every buffer is allocated here, `solve` only fills them.
#[pyclass(name = "Solver", module = "goalassist._core")]
pub struct PySolver {
    inner: Box<dyn Problem>,
    solved: bool,
}

type Arg<'py> = Option<Bound<'py, PyAny>>;

/// `solve`, `Solver` and `solve_many`, which share the problem's options: one list of them
/// (`$a`, `tol`, `$b`, in their order), from which the signatures, `Options` and the keys of
/// `solve_many` are written, with the crate's default `tol`.
macro_rules! solve_items {
    (() tol = $tol:tt, gravity = $gravity:tt) => {
        solve_items!(@ [u_min, u_max, max_iter] tol = $tol [noise_scale, noise_constant]);
    };
    (@ [$($a:ident),*] tol = $tol:tt [$($b:ident),*]) => {
        /// The problem's options: `solve`'s arguments after `u_init` but `x_init`.
        pub struct Options<'py> {
            $($a: Arg<'py>,)*
            tol: f64,
            $($b: Arg<'py>,)*
        }

        /// Solve `min cost` (the expected cost under motor noise of standard deviation
        /// `noise_scale |u| + noise_constant`) from `x0` over `horizon` steps of `dt`, started from
        /// the controls `u_init` and, when given, the state guess `x_init` (multiple shooting);
        /// returns a dict of arrays.
        #[pyfunction]
        #[pyo3(signature = (model, x0, horizon, dt, cost, u_init = None, $($a = None,)* tol = $tol, $($b = None,)* x_init = None))]
        #[allow(clippy::too_many_arguments)]
        pub fn solve<'py>(
            py: Python<'py>,
            model: Bound<'py, PyAny>,
            x0: Bound<'py, PyAny>,
            horizon: Bound<'py, PyAny>,
            dt: f64,
            cost: Bound<'py, PyDict>,
            u_init: Arg<'py>,
            $($a: Arg<'py>,)*
            tol: f64,
            $($b: Arg<'py>,)*
            x_init: Arg<'py>,
        ) -> PyResult<Bound<'py, PyDict>> {
            let mut problem = build(&Spec::new(model, &horizon, dt, cost, Options { $($a,)* tol, $($b,)* })?)?;
            problem.load(&x0, u_init.as_ref(), x_init.as_ref())?;
            py.detach(|| crate::errors::no_panic("solve", || problem.run(false, 0)))?.py()?;
            problem.result(py)
        }

        #[pymethods]
        impl PySolver {
            #[new]
            #[pyo3(signature = (model, horizon, dt, cost, $($a = None,)* tol = $tol, $($b = None,)*))]
            #[allow(clippy::too_many_arguments)]
            fn new<'py>(model: Bound<'py, PyAny>, horizon: Bound<'py, PyAny>, dt: f64, cost: Bound<'py, PyDict>, $($a: Arg<'py>,)* tol: f64, $($b: Arg<'py>,)*) -> PyResult<Self> {
                Ok(Self { inner: build(&Spec::new(model, &horizon, dt, cost, Options { $($a,)* tol, $($b,)* })?)?, solved: false })
            }

            /// Solve from `x0` (with the state guess `x_init` when given); `warm=True` starts from the
            /// previous solution shifted by `shift` knots.
            #[pyo3(signature = (x0, u_init = None, warm = false, shift = None, x_init = None))]
            fn solve<'py>(&mut self, py: Python<'py>, x0: Bound<'py, PyAny>, u_init: Arg<'py>, warm: bool, shift: Arg<'py>, x_init: Arg<'py>) -> PyResult<Bound<'py, PyDict>> {
                if warm && u_init.is_some() {
                    return value_error("u_init: give u_init or warm=True, not both");
                }
                if warm && x_init.is_some() {
                    return value_error("x_init: give x_init or warm=True, not both");
                }
                if warm && !self.solved {
                    return value_error("warm: warm=True needs a previous solve of this Solver");
                }
                let shift = shift.map(|s| count_arg(&s, "shift", usize::MAX)).transpose()?.unwrap_or(0);
                self.inner.load(&x0, u_init.as_ref(), x_init.as_ref())?;
                let inner = &mut self.inner;
                py.detach(|| crate::errors::no_panic("Solver.solve", || inner.run(warm, shift)))?.py()?;
                self.solved = true;
                self.inner.result(py)
            }

            /// Replace the model (the same kind as the one the Solver was made for) and/or the cost of
            /// later solves; the workspace and the last solution (what `warm=True` starts from) are
            /// kept, the bounds are the given `u_min`/`u_max` inside the new model's limits.
            #[pyo3(signature = (model = None, cost = None))]
            fn update(&mut self, model: Arg<'_>, cost: Arg<'_>) -> PyResult<()> {
                let cost = cost.map(|c| c.cast_into::<PyDict>().map_err(|_| PyValueError::new_err("cost must be a dict of cost terms"))).transpose()?;
                self.inner.update(model.as_ref(), cost.as_ref())
            }
        }

        /// A solver built and loaded with its start, from a dict of `solve`'s arguments.
        fn problem<'py>(d: &Bound<'py, PyDict>) -> PyResult<Box<dyn Problem>> {
            let known = ["model", "x0", "cost", "horizon", "dt", "u_init", "x_init", $(stringify!($a),)* "tol", $(stringify!($b),)*];
            for key in d.keys() {
                let k: String = key.extract()?;
                if !known.contains(&k.as_str()) {
                    return value_error(format!("unknown key {k:?}; known: {}", known.join(", ")));
                }
            }
            let get = |k: &str| -> PyResult<Arg<'py>> { Ok(d.get_item(k)?.filter(|v| !v.is_none())) };
            let need = |k: &str| -> PyResult<Bound<'py, PyAny>> { get(k)?.ok_or_else(|| PyValueError::new_err(format!("{k} is required"))) };
            let real = |k: &str, v: Bound<'py, PyAny>| -> PyResult<f64> { v.extract::<f64>().or_else(|_| value_error(format!("{k} must be a real number"))) };
            let cost = need("cost")?.cast_into::<PyDict>().map_err(|_| PyValueError::new_err("cost must be a dict of cost terms"))?;
            let dt = real("dt", need("dt")?)?;
            let tol = get("tol")?.map(|v| real("tol", v)).transpose()?.unwrap_or(ilqr::DEFAULT_TOL);
            let options = Options { $($a: get(stringify!($a))?,)* tol, $($b: get(stringify!($b))?,)* };
            let mut p = build(&Spec::new(need("model")?, &need("horizon")?, dt, cost, options)?)?;
            p.load(&need("x0")?, get("u_init")?.as_ref(), get("x_init")?.as_ref())?;
            Ok(p)
        }
    };
}

ilqr::signature_defaults!(solve_items!());

fn at_index(i: usize, e: PyErr, py: Python<'_>) -> PyErr {
    PyValueError::new_err(format!("problems[{i}]: {}", e.value(py)))
}

/// Solve independent problems (dicts of `solve`'s arguments) on all cores, GIL released;
/// each result is the one `solve` gives for the same dict.
#[pyfunction]
#[pyo3(signature = (problems, threads = None))]
pub fn solve_many<'py>(py: Python<'py>, problems: Vec<Bound<'py, PyDict>>, threads: Option<Bound<'py, PyAny>>) -> PyResult<Vec<Bound<'py, PyDict>>> {
    let mut solvers = Vec::with_capacity(problems.len());
    for (i, d) in problems.iter().enumerate() {
        solvers.push(problem(d).map_err(|e| at_index(i, e, py))?);
    }
    let threads = threads.map(|t| count_arg(&t, "threads", usize::MAX)).transpose()?;
    if threads == Some(0) {
        return value_error("threads must be >= 1");
    }
    let workers = threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    // Each problem's panic (a bug: every input was validated above) is caught in its worker.
    let outcomes = py.detach(|| ilqr::parallel::run_each(&mut solvers, workers, |p| p.run(false, 0)));
    for (i, outcome) in outcomes.into_iter().enumerate() {
        match outcome {
            Ok(Ok(())) => {}
            Ok(Err(e)) => return Err(at_index(i, PyValueError::new_err(e.to_string()), py)),
            Err(panic) => return Err(PyRuntimeError::new_err(format!("problems[{i}]: internal error in solve_many (please report): {panic}"))),
        }
    }
    solvers.iter().map(|p| p.result(py)).collect()
}

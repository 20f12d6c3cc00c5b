//! Python classes for blending: `BlendedPolicy`, `BankFile`, `WeightMap`, and the bank file
//! functions. Which models blend is listed once, in `crate::dispatch`.

use std::any::Any;

use lbc::bank_io::{peek_sizes, read_bank, read_bank_for, read_header, write_bank, BankFileError};
use lbc::{BlendedPolicy, PolicyArrays, PolicyTable, WeightMap, MAX_POLICIES};
use numpy::{PyArray1, PyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList};

use crate::convert::{free_vector, matrices, matrices_out, trajectory, trajectory_out, vector, vector_out};
use crate::dispatch::{AnyBank, AnyModel, MakeBank, ToPyModel};
use crate::errors::{value_error, PolicyFileError, PyResultExt};
use crate::with_bank;

fn policy_from<const NX: usize, const NU: usize>(obj: &Bound<'_, PyAny>, i: usize) -> PyResult<PolicyTable<NX, NU>> {
    let get = |name: &str| obj.getattr(name).or_else(|_| value_error(format!("policies[{i}] has no attribute {name:?} (expected a Policy or Solution)")));
    let u_obj = get("u")?;
    let n = crate::convert::leading_len(&u_obj, "u")?;
    let arrays = PolicyArrays {
        x: trajectory::<NX>(&get("x")?, "x", n + 1)?,
        u: trajectory::<NU>(&u_obj, "u", n)?,
        feedback: matrices::<NU, NX>(&get("K")?, "K", n)?,
        v: crate::convert::values(&get("v")?, "v", &[n + 1])?,
        v_x: trajectory::<NX>(&get("vx")?, "vx", n + 1)?,
        v_xx: matrices::<NX, NX>(&get("vxx")?, "vxx", n + 1)?,
        dt: get("dt")?.extract()?,
    };
    PolicyTable::new(arrays).map_err(|e| pyo3::exceptions::PyValueError::new_err(format!("policies[{i}]: {e}")))
}

/// A bank from the solution arrays of Python items, at a temperature.
struct FromItems<'a, 'py> {
    items: &'a [Bound<'py, PyAny>],
    temperature: f64,
}

impl MakeBank for FromItems<'_, '_> {
    fn make<M: ilqr::Dynamics<NX, NU>, const NX: usize, const NU: usize>(&self, model: &M) -> PyResult<BlendedPolicy<NX, NU>> {
        let policies = self.items.iter().enumerate().map(|(i, p)| policy_from::<NX, NU>(p, i)).collect::<PyResult<Vec<_>>>()?;
        BlendedPolicy::new(policies, self.temperature, model.control_limits()).py()
    }
}

/// A bank parsed from file bytes for the model.
struct FromBytes<'a>(&'a [u8]);

impl MakeBank for FromBytes<'_> {
    fn make<M: ilqr::Dynamics<NX, NU>, const NX: usize, const NU: usize>(&self, model: &M) -> PyResult<BlendedPolicy<NX, NU>> {
        Ok(read_bank_for(self.0, model).py()?.0)
    }
}

fn step_index(k: &Bound<'_, PyAny>, name: &str) -> PyResult<usize> {
    crate::errors::count_arg(k, name, usize::MAX)
}

/// Policies sharing model, dt and horizon, blended by the linear Bellman combination at a temperature.
#[pyclass(name = "BlendedPolicy", module = "goalassist._core", frozen)]
pub struct PyBlendedPolicy {
    pub inner: AnyBank,
    /// The Policy / Solution objects the bank was built from, as given.
    items: Py<PyList>,
}

/// The solution arrays of an item (a Policy's `.solution`, or the item itself) and its model.
fn unpack<'py>(item: &Bound<'py, PyAny>) -> (Bound<'py, PyAny>, Option<Bound<'py, PyAny>>) {
    match (item.getattr("solution"), item.getattr("model")) {
        (Ok(sol), Ok(model)) => (sol, Some(model)),
        _ => (item.clone(), None),
    }
}

impl PyBlendedPolicy {
    fn build(py: Python<'_>, policies: &Bound<'_, PyAny>, temperature: Option<f64>, model: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let items = PyList::new(py, policies.try_iter().or_else(|_| value_error("policies must be a sequence of Policy or Solution"))?.collect::<PyResult<Vec<_>>>()?)?;
        if items.len() > MAX_POLICIES {
            return value_error(format!("policies: at most {MAX_POLICIES} per bank, got {}", items.len()));
        }
        let unpacked: Vec<_> = items.iter().map(|i| unpack(&i)).collect();
        let planned_for = unpacked.iter().map(|(_, m)| m.as_ref().map(AnyModel::extract).transpose()).collect::<PyResult<Vec<_>>>()?;
        let given = model.map(AnyModel::extract).transpose()?;
        let model = lbc::blend::bank_model(given.as_ref(), &planned_for).py()?;
        let sols: Vec<_> = unpacked.into_iter().map(|(s, _)| s).collect();
        let make = FromItems { items: &sols, temperature: temperature.unwrap_or(lbc::DEFAULT_TEMPERATURE) };
        Ok(Self { inner: AnyBank::build(model, &make)?, items: items.unbind() })
    }

    fn with_items(inner: AnyBank, items: &Bound<'_, PyList>) -> PyResult<Self> {
        let n = with_bank!(&inner, b, _m => b.len());
        if items.len() != n {
            return value_error(format!("items must have {n} entries, got {}", items.len()));
        }
        Ok(Self { inner, items: items.clone().unbind() })
    }
}

fn policy_arrays<'py, const NX: usize, const NU: usize>(py: Python<'py>, b: &BlendedPolicy<NX, NU>, i: usize) -> PyResult<Bound<'py, PyDict>> {
    let Some(p) = b.policies().get(i) else { return value_error(format!("i must be < {}", b.len())) };
    let d = PyDict::new(py);
    d.set_item("x", trajectory_out(py, p.states())?)?;
    d.set_item("u", trajectory_out(py, p.controls())?)?;
    d.set_item("K", matrices_out(py, p.feedback())?)?;
    d.set_item("v", PyArray1::from_slice(py, p.values()))?;
    d.set_item("vx", trajectory_out(py, p.value_gradients())?)?;
    d.set_item("vxx", matrices_out(py, p.value_hessians())?)?;
    d.set_item("dt", p.dt())?;
    Ok(d)
}

#[pymethods]
impl PyBlendedPolicy {
    /// `policies`: `Policy` items (which carry their model) or `Solution` items with `model`.
    /// `temperature` is lambda; `None` is the documented throw default.
    #[new]
    #[pyo3(signature = (policies, temperature = None, model = None))]
    fn new(py: Python<'_>, policies: &Bound<'_, PyAny>, temperature: Option<f64>, model: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        Self::build(py, policies, temperature, model)
    }

    /// The items the bank was built from.
    #[getter]
    fn policies<'py>(&self, py: Python<'py>) -> Bound<'py, PyList> {
        self.items.bind(py).clone()
    }

    /// Pickled as its bank file bytes (`from_bytes(model, to_bytes(""), policies)`), so an
    /// unpickled bank blends bit-identically (its stored `vxx` are not projected again).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, pyo3::types::PyTuple>)> {
        let py = slf.py();
        let s = slf.get();
        let args = (s.model(py)?, s.to_bytes(py, ""), s.items.bind(py).clone());
        Ok((slf.get_type().getattr("from_bytes")?, args.into_pyobject(py)?))
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other.cast::<PyBlendedPolicy>().map(|o| o.get().inner == self.inner).unwrap_or(false)
    }

    #[getter]
    fn n_policies(&self) -> usize {
        with_bank!(&self.inner, b, _m => b.len())
    }
    #[getter]
    fn horizon(&self) -> usize {
        with_bank!(&self.inner, b, _m => b.horizon())
    }
    #[getter]
    fn dt(&self) -> f64 {
        with_bank!(&self.inner, b, _m => b.dt())
    }
    #[getter]
    fn temperature(&self) -> f64 {
        with_bank!(&self.inner, b, _m => b.temperature())
    }
    #[getter]
    fn model(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        with_bank!(&self.inner, _b, m => m.to_py(py))
    }

    /// Mixing coefficients at state `x`, step `k` (0 at the onset).
    fn alphas<'py>(&self, py: Python<'py>, x: &Bound<'py, PyAny>, k: &Bound<'py, PyAny>, weights: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let k = step_index(k, "k")?;
        let w = free_vector(weights, "weights")?;
        with_bank!(&self.inner, b, _m => {
            let x = vector(x, "x")?;
            let mut a = [0.0; MAX_POLICIES];
            b.alphas(&x, k, &w, &mut a[..b.len()]).py()?;
            Ok(PyArray1::from_slice(py, &a[..b.len()]))
        })
    }

    /// Blended command at `x`, step `k`, clamped to the actuator limits.
    fn control<'py>(&self, py: Python<'py>, x: &Bound<'py, PyAny>, k: &Bound<'py, PyAny>, weights: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let k = step_index(k, "k")?;
        let w = free_vector(weights, "weights")?;
        with_bank!(&self.inner, b, _m => {
            let x = vector(x, "x")?;
            let mut a = [0.0; MAX_POLICIES];
            Ok(vector_out(py, &b.control(&x, k, &w, &mut a[..b.len()]).py()?))
        })
    }

    /// Closed loop of the blend on its model from `x0` (in Rust), `(N+1, nx)`.
    fn rollout<'py>(&self, py: Python<'py>, x0: &Bound<'py, PyAny>, weights: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let w = free_vector(weights, "weights")?;
        with_bank!(&self.inner, b, m => {
            let x0 = vector(x0, "x0")?;
            let xs = py.detach(|| crate::errors::no_panic("rollout", || b.rollout(m, &x0, &w)))?.py()?;
            trajectory_out(py, &xs)
        })
    }

    /// The arrays of policy `i` as stored (`vxx` PSD-projected).
    fn policy_arrays<'py>(&self, py: Python<'py>, i: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
        let i = crate::errors::count_arg(i, "i", usize::MAX)?;
        with_bank!(&self.inner, b, _m => policy_arrays(py, b, i))
    }

    /// The bank file bytes (see `lbc::bank_io`), with `meta` (UTF-8) stored alongside.
    fn to_bytes<'py>(&self, py: Python<'py>, meta: &str) -> Bound<'py, PyBytes> {
        let bytes = with_bank!(&self.inner, b, _m => write_bank(b, meta));
        PyBytes::new(py, &bytes)
    }

    /// Parse bank file bytes for `model`, attaching `items` (what `.policies` returns).
    /// Raises `PolicyFileError`.
    #[staticmethod]
    fn from_bytes(model: &Bound<'_, PyAny>, data: &[u8], items: &Bound<'_, PyList>) -> PyResult<Self> {
        let inner = AnyBank::build(AnyModel::extract(model)?, &FromBytes(data))?;
        Self::with_items(inner, items)
    }

    fn __repr__(&self) -> String {
        format!("BlendedPolicy(n_policies={}, horizon={}, dt={}, temperature={})", self.n_policies(), self.horizon(), self.dt(), self.temperature())
    }
}

type ArraysFn = for<'py> fn(&(dyn Any + Send + Sync), Python<'py>, usize) -> PyResult<Bound<'py, PyDict>>;

/// A bank file read and checked once (magic, version, sizes, checksum, contents), before its
/// model is known: the metadata names the model, `policy_arrays` give the items' arrays,
/// and `bank(model, items)` makes the `BlendedPolicy` without reading the bytes again.
#[pyclass(name = "BankFile", module = "goalassist._core", frozen)]
pub struct PyBankFile {
    /// A `BlendedPolicy<NX, NU>` of the file's sizes.
    blend: Box<dyn Any + Send + Sync>,
    sizes: (usize, usize),
    n_policies: usize,
    meta: String,
    arrays: ArraysFn,
}

fn arrays_of<'py, const NX: usize, const NU: usize>(blend: &(dyn Any + Send + Sync), py: Python<'py>, i: usize) -> PyResult<Bound<'py, PyDict>> {
    match blend.downcast_ref::<BlendedPolicy<NX, NU>>() {
        Some(b) => policy_arrays(py, b, i),
        None => Err(pyo3::exceptions::PyRuntimeError::new_err("internal error: bank file of other sizes")),
    }
}

/// Parse the bytes as a bank of the sizes, once.
struct Parse<'a>(&'a [u8]);

impl crate::dispatch::AtSizes for Parse<'_> {
    type Out = PyResult<PyBankFile>;
    fn at<const NX: usize, const NU: usize>(&self) -> PyResult<PyBankFile> {
        let (blend, meta) = read_bank::<NX, NU>(self.0).py()?;
        Ok(PyBankFile { n_policies: blend.len(), blend: Box::new(blend), sizes: (NX, NU), meta, arrays: arrays_of::<NX, NU> })
    }
}

/// The parsed bank for a model of its sizes and actuator limits.
struct FromParsed<'a>(&'a PyBankFile);

impl MakeBank for FromParsed<'_> {
    fn make<M: ilqr::Dynamics<NX, NU>, const NX: usize, const NU: usize>(&self, model: &M) -> PyResult<BlendedPolicy<NX, NU>> {
        let (found_nx, found_nu) = self.0.sizes;
        let Some(b) = self.0.blend.downcast_ref::<BlendedPolicy<NX, NU>>() else {
            return Err(BankFileError::Sizes { nx: NX, nu: NU, found_nx, found_nu }).py();
        };
        lbc::bank_io::check_model(b, model).py()?;
        Ok(b.clone())
    }
}

#[pymethods]
impl PyBankFile {
    /// Read and check `data` (the bytes of a bank file). Raises `PolicyFileError`.
    #[new]
    fn new(data: &[u8]) -> PyResult<Self> {
        let (nx, nu) = peek_sizes(data).py()?;
        match crate::dispatch::at_bank_sizes(nx, nu, &Parse(data)) {
            Some(parsed) => parsed,
            None => {
                read_header(data).py()?; // a corrupt header says so before the sizes do
                Err(PolicyFileError::new_err(format!("no model that blends has (nx, nu) = ({nx}, {nu}); supported: {}", crate::dispatch::blend_names())))
            }
        }
    }

    /// The metadata string stored with the bank.
    #[getter]
    fn metadata(&self) -> &str {
        &self.meta
    }
    #[getter]
    fn n_policies(&self) -> usize {
        self.n_policies
    }
    #[getter]
    fn nx(&self) -> usize {
        self.sizes.0
    }
    #[getter]
    fn nu(&self) -> usize {
        self.sizes.1
    }

    /// The arrays of policy `i` as stored (`vxx` PSD-projected).
    fn policy_arrays<'py>(&self, py: Python<'py>, i: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
        let i = crate::errors::count_arg(i, "i", usize::MAX)?;
        (self.arrays)(&*self.blend, py, i)
    }

    /// The bank for `model` (of the file's sizes and actuator limits, else `PolicyFileError`),
    /// with `items` as its `.policies`.
    fn bank(&self, model: &Bound<'_, PyAny>, items: &Bound<'_, PyList>) -> PyResult<PyBlendedPolicy> {
        PyBlendedPolicy::with_items(AnyBank::build(AnyModel::extract(model)?, &FromParsed(self))?, items)
    }

    fn __repr__(&self) -> String {
        format!("BankFile(nx={}, nu={}, n_policies={})", self.sizes.0, self.sizes.1, self.n_policies)
    }
}

/// The metadata string of a bank file, after every integrity check. Raises `PolicyFileError`.
#[pyfunction]
pub fn bank_metadata(data: &[u8]) -> PyResult<String> {
    Ok(read_header(data).py()?.1)
}

/// Goal estimate (m) -> blend weights: `monotone` table or the paper's `sigmoid`.
#[pyclass(name = "WeightMap", module = "goalassist._core", frozen, eq)]
#[derive(Clone, PartialEq)]
pub struct PyWeightMap {
    pub inner: WeightMap,
}

#[pymethods]
impl PyWeightMap {
    /// Non-decreasing piecewise-linear map from `goals` (m) to `positions` along a bank of
    /// `n_policies`; the two neighbouring policies share the weight.
    #[staticmethod]
    fn monotone(goals: &Bound<'_, PyAny>, positions: &Bound<'_, PyAny>, n_policies: &Bound<'_, PyAny>) -> PyResult<Self> {
        let n_policies = crate::errors::count_arg(n_policies, "n_policies", MAX_POLICIES)?;
        Ok(Self { inner: WeightMap::monotone(free_vector(goals, "goals")?, free_vector(positions, "positions")?, n_policies).py()? })
    }

    /// The paper's eq. 3: `w2 = 1 / (1 + exp(-a y - b))`, `w1 = 1 - w2` (two policies).
    #[staticmethod]
    fn sigmoid(a: f64, b: f64) -> PyResult<Self> {
        Ok(Self { inner: WeightMap::sigmoid(a, b).py()? })
    }

    /// Blend weights for goal `y_hat` (m). A goal outside a monotone map's calibrated range
    /// gets the weights of the nearest end, with an `OutOfRangeWarning` naming both.
    fn __call__<'py>(&self, py: Python<'py>, y_hat: f64) -> PyResult<Bound<'py, PyArray1<f64>>> {
        if let Some((lo, hi)) = self.inner.outside_range(y_hat) {
            let warning = py.import("goalassist._validation")?.getattr("OutOfRangeWarning")?;
            let msg = format!("goal {y_hat} m is outside the weight map's calibrated range [{lo:.2}, {hi:.2}] m; it gets the weights of {:.2} m", y_hat.clamp(lo, hi));
            PyErr::warn(py, &warning, &std::ffi::CString::new(msg)?, 1)?;
        }
        let mut w = [0.0; MAX_POLICIES];
        let n = self.inner.n_policies();
        self.inner.weights(y_hat, &mut w[..n]);
        Ok(PyArray1::from_slice(py, &w[..n]))
    }

    /// Position along the bank (0 .. n-1) for goal `y_hat`.
    fn position(&self, y_hat: f64) -> f64 {
        self.inner.position(y_hat)
    }

    #[getter]
    fn kind(&self) -> &'static str {
        match self.inner {
            WeightMap::Monotone { .. } => "monotone",
            WeightMap::Sigmoid { .. } => "sigmoid",
        }
    }
    #[getter]
    fn n_policies(&self) -> usize {
        self.inner.n_policies()
    }
    #[getter]
    fn a(&self) -> Option<f64> {
        match self.inner {
            WeightMap::Sigmoid { a, .. } => Some(a),
            _ => None,
        }
    }
    #[getter]
    fn b(&self) -> Option<f64> {
        match self.inner {
            WeightMap::Sigmoid { b, .. } => Some(b),
            _ => None,
        }
    }
    #[getter]
    fn goals<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        match &self.inner {
            WeightMap::Monotone { goals, .. } => Some(PyArray1::from_slice(py, goals)),
            _ => None,
        }
    }
    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        match &self.inner {
            WeightMap::Monotone { positions, .. } => Some(PyArray1::from_slice(py, positions)),
            _ => None,
        }
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, pyo3::types::PyTuple>)> {
        let py = slf.py();
        let cls = slf.get_type();
        let s = slf.get();
        match &s.inner {
            WeightMap::Monotone { goals, positions, n_policies } => {
                Ok((cls.getattr("monotone")?, (goals.clone(), positions.clone(), *n_policies).into_pyobject(py)?))
            }
            WeightMap::Sigmoid { a, b } => Ok((cls.getattr("sigmoid")?, (*a, *b).into_pyobject(py)?)),
        }
    }

    fn __repr__(&self) -> String {
        match &self.inner {
            WeightMap::Monotone { goals, positions, n_policies } => format!("WeightMap.monotone(goals={goals:?}, positions={positions:?}, n_policies={n_policies})"),
            WeightMap::Sigmoid { a, b } => format!("WeightMap.sigmoid(a={a:?}, b={b:?})"),
        }
    }
}

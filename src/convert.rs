//! numpy <-> nalgebra. The only module that knows both: inputs are checked for shape and
//! finiteness here and named in the error; outputs are C-ordered float64 arrays.

use nalgebra::{SMatrix, SVector};
use numpy::{AllowTypeChange, PyArray, PyArray1, PyArray2, PyArray3, PyArrayDescrMethods, PyArrayLikeDyn, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::prelude::*;

use crate::errors::value_error;

/// Any array-like as a float64 array, or a `ValueError` naming `name`.
pub fn array<'py>(obj: &Bound<'py, PyAny>, name: &str) -> PyResult<PyArrayLikeDyn<'py, f64, AllowTypeChange>> {
    // numpy would cast a complex array by dropping its imaginary part: refuse it instead.
    if let Ok(a) = obj.cast::<PyUntypedArray>() {
        if a.dtype().kind() == b'c' {
            return value_error(format!("{name} must be an array of floats, got a complex array"));
        }
    }
    obj.extract::<PyArrayLikeDyn<'py, f64, AllowTypeChange>>()
        .or_else(|_| value_error(format!("{name} must be an array of floats")))
}

fn shape_str(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        s => format!("({})", s.iter().map(|v| v.to_string()).collect::<Vec<_>>().join(", ")),
    }
}

/// The values in logical (C) order, any strides.
fn flat(a: &PyArrayLikeDyn<'_, f64, AllowTypeChange>) -> Vec<f64> {
    a.as_array().iter().copied().collect()
}

/// `v` if every value is finite, else a `ValueError` naming `name` (the one finite check).
fn finite(v: Vec<f64>, name: &str) -> PyResult<Vec<f64>> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(v)
    } else {
        value_error(format!("{name} must be finite (no NaN or inf)"))
    }
}

/// Row-major values of an array of exactly `shape`, all finite.
pub fn values(obj: &Bound<'_, PyAny>, name: &str, shape: &[usize]) -> PyResult<Vec<f64>> {
    let a = array(obj, name)?;
    if a.shape() != shape {
        return value_error(format!("{name} must have shape {}, got {}", shape_str(shape), shape_str(a.shape())));
    }
    finite(flat(&a), name)
}

/// An `(N,)` array, all finite.
pub fn fixed<const N: usize>(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<[f64; N]> {
    let v = values(obj, name, &[N])?;
    Ok(std::array::from_fn(|i| v[i]))
}

/// `fixed`, or `default` for `None`.
pub fn fixed_or<const N: usize>(obj: Option<&Bound<'_, PyAny>>, name: &str, default: [f64; N]) -> PyResult<[f64; N]> {
    Ok(obj.map(|o| fixed(o, name)).transpose()?.unwrap_or(default))
}

/// The length of the first axis (0 for a scalar).
pub fn leading_len(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<usize> {
    Ok(array(obj, name)?.shape().first().copied().unwrap_or(0))
}

pub fn vector<const N: usize>(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<SVector<f64, N>> {
    Ok(SVector::from_row_slice(&values(obj, name, &[N])?))
}

pub fn matrix<const R: usize, const C: usize>(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<SMatrix<f64, R, C>> {
    Ok(SMatrix::from_row_slice(&values(obj, name, &[R, C])?))
}

/// `N` rows of an `(N, D)` array.
pub fn trajectory<const D: usize>(obj: &Bound<'_, PyAny>, name: &str, rows: usize) -> PyResult<Vec<SVector<f64, D>>> {
    let v = values(obj, name, &[rows, D])?;
    Ok(v.chunks_exact(D).map(SVector::from_row_slice).collect())
}

/// The rows of a `(T, D)` array of any `T`, all finite.
pub fn rows<const D: usize>(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<SVector<f64, D>>> {
    trajectory::<D>(obj, name, leading_len(obj, name)?)
}

/// The matrices of a `(T, R, C)` array of any `T` (C order), all finite.
pub fn any_matrices<const R: usize, const C: usize>(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<SMatrix<f64, R, C>>> {
    matrices::<R, C>(obj, name, leading_len(obj, name)?)
}

/// A weight: `None` is zero, a scalar `s` is `s I`, a vector is a diagonal, a matrix is itself.
pub fn weight<const N: usize>(obj: Option<&Bound<'_, PyAny>>, name: &str) -> PyResult<SMatrix<f64, N, N>> {
    let Some(obj) = obj else { return Ok(SMatrix::zeros()) };
    let a = array(obj, name)?;
    let v = finite(flat(&a), name)?;
    match a.shape() {
        [] => Ok(SMatrix::identity() * v[0]),
        [n] if *n == N => Ok(SMatrix::from_diagonal(&SVector::from_row_slice(&v))),
        [r, c] if *r == N && *c == N => Ok(SMatrix::from_row_slice(&v)),
        s => value_error(format!("{name} must be a scalar, shape ({N},) or ({N}, {N}), got {}", shape_str(s))),
    }
}

/// An optional vector that may hold infinities (bounds): NaN is refused.
pub fn bound_vector<const N: usize>(obj: Option<&Bound<'_, PyAny>>, name: &str, default: f64) -> PyResult<SVector<f64, N>> {
    let Some(obj) = obj else { return Ok(SVector::repeat(default)) };
    let a = array(obj, name)?;
    let v = flat(&a);
    let v = match a.shape() {
        [] => vec![v[0]; N],
        [n] if *n == N => v,
        s => return value_error(format!("{name} must be a scalar or have shape ({N},), got {}", shape_str(s))),
    };
    if v.iter().any(|x| x.is_nan()) {
        return value_error(format!("{name} must not contain NaN"));
    }
    Ok(SVector::from_row_slice(&v))
}

pub fn vector_out<'py, const N: usize>(py: Python<'py>, v: &SVector<f64, N>) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v.as_slice())
}

/// `(R, C)` C-ordered (nalgebra stores column-major: the transpose's storage is C order).
pub fn matrix_out<'py, const R: usize, const C: usize>(py: Python<'py>, m: &SMatrix<f64, R, C>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    PyArray1::from_slice(py, m.transpose().as_slice()).reshape([R, C])
}

/// `(T, N)` from `T` vectors.
pub fn trajectory_out<'py, const N: usize>(py: Python<'py>, xs: &[SVector<f64, N>]) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let out: Vec<f64> = xs.iter().flat_map(|x| x.iter().copied()).collect();
    PyArray::from_vec(py, out).reshape([xs.len(), N])
}

/// `(T, R, C)` C-ordered from `T` matrices.
pub fn matrices_out<'py, const R: usize, const C: usize>(py: Python<'py>, ms: &[SMatrix<f64, R, C>]) -> PyResult<Bound<'py, PyArray3<f64>>> {
    let mut out = Vec::with_capacity(ms.len() * R * C);
    for m in ms {
        out.extend_from_slice(m.transpose().as_slice());
    }
    PyArray::from_vec(py, out).reshape([ms.len(), R, C])
}

pub fn positive_dt(dt: f64) -> PyResult<f64> {
    if dt.is_finite() && dt > 0.0 {
        Ok(dt)
    } else {
        value_error(format!("dt must be finite and > 0, got {dt}"))
    }
}

/// `T` matrices of a `(T, R, C)` array (C order).
pub fn matrices<const R: usize, const C: usize>(obj: &Bound<'_, PyAny>, name: &str, count: usize) -> PyResult<Vec<SMatrix<f64, R, C>>> {
    let v = values(obj, name, &[count, R, C])?;
    Ok(v.chunks_exact(R * C).map(SMatrix::from_row_slice).collect())
}

/// A 1-D array of any length, finite.
pub fn free_vector(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<f64>> {
    finite(raw_free_vector(obj, name)?, name)
}

/// An `(N,)` vector of any values, NaN and inf included (the controller judges them).
pub fn raw_vector<const N: usize>(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<SVector<f64, N>> {
    let a = array(obj, name)?;
    if a.shape() != [N] {
        return value_error(format!("{name} must have shape ({N},), got {}", shape_str(a.shape())));
    }
    Ok(SVector::from_iterator(a.as_array().iter().copied()))
}

/// A 1-D array of any length and any values, NaN and inf included (the caller judges them).
pub fn raw_free_vector(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<f64>> {
    let a = array(obj, name)?;
    if a.ndim() != 1 {
        return value_error(format!("{name} must be 1-D, got shape {}", shape_str(a.shape())));
    }
    Ok(flat(&a))
}

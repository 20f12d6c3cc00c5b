//! `EmgEnvelope`: the streaming EMG envelope chain (`lbc::envelope`).

use numpy::{PyArray, PyArray2, PyArray3, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;

use crate::convert::array;
use crate::errors::{count_arg, value_error, PyResultExt};

/// Streaming EMG envelope: band-pass sections, full-wave rectification, low-pass sections,
/// with the filter state carried between `process` calls (scipy's `sosfilt` recursion).
///
/// `sos_band`, `sos_lowpass`: `(n_sections, 6)` second-order sections `[b0, b1, b2, 1, a1, a2]`.
#[pyclass(name = "EmgEnvelope", module = "goalassist._core")]
pub struct PyEmgEnvelope {
    inner: lbc::envelope::Envelope,
}

fn sections(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<[f64; 6]>> {
    let a = array(obj, name)?;
    match a.shape() {
        [_, 6] => Ok(a.as_array().rows().into_iter().map(|r| std::array::from_fn(|i| r[i])).collect()),
        s => value_error(format!("{name} must have shape (n_sections, 6), got {s:?}")),
    }
}

/// One cascade's memory as a `(n_sections, 2, n_channels)` array.
type Zi<'py> = Bound<'py, PyArray3<f64>>;

fn state_out<'py>(py: Python<'py>, f: &lbc::envelope::SosCascade) -> PyResult<Zi<'py>> {
    // scipy's zi layout: (n_sections, 2, n_channels).
    let (n, c) = (f.sections().len(), f.channels());
    let mut out = vec![0.0; n * 2 * c];
    for (k, z) in f.state().iter().enumerate() {
        let (s, ch) = (k / c, k % c);
        out[s * 2 * c + ch] = z[0];
        out[s * 2 * c + c + ch] = z[1];
    }
    PyArray::from_vec(py, out).reshape([n, 2, c])
}

fn state_in(obj: &Bound<'_, PyAny>, name: &str, f: &lbc::envelope::SosCascade) -> PyResult<Vec<[f64; 2]>> {
    let (n, c) = (f.sections().len(), f.channels());
    let a = array(obj, name)?;
    if a.shape() != [n, 2, c] {
        return value_error(format!("{name} must have shape ({n}, 2, {c}), got {:?}", a.shape()));
    }
    let a = a.as_array();
    Ok((0..n * c).map(|k| [a[[k / c, 0, k % c]], a[[k / c, 1, k % c]]]).collect())
}

#[pymethods]
impl PyEmgEnvelope {
    #[new]
    fn new(sos_band: &Bound<'_, PyAny>, sos_lowpass: &Bound<'_, PyAny>, n_channels: &Bound<'_, PyAny>) -> PyResult<Self> {
        let n_channels = count_arg(n_channels, "n_channels", lbc::envelope::MAX_CHANNELS)?;
        let inner = lbc::envelope::Envelope::new(sections(sos_band, "sos_band")?, sections(sos_lowpass, "sos_lowpass")?, n_channels).py()?;
        Ok(Self { inner })
    }

    /// Envelope of the next raw samples `chunk` (n, n_channels), oldest first; any values
    /// (NaN stays in the state, as in any recursive filter).
    fn process<'py>(&mut self, py: Python<'py>, chunk: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let a = array(chunk, "chunk")?;
        let c = self.inner.channels();
        let rows = match a.shape() {
            [n, k] if *k == c => *n,
            s => return value_error(format!("chunk must have shape (n, {c}), got {s:?}")),
        };
        let mut v: Vec<f64> = a.as_array().iter().copied().collect();
        crate::errors::no_panic("EmgEnvelope.process", || self.inner.process(&mut v))?.py()?;
        PyArray::from_vec(py, v).reshape([rows, c])
    }

    /// Back to rest (zero state).
    fn reset(&mut self) {
        self.inner.reset()
    }

    #[getter]
    fn n_channels(&self) -> usize {
        self.inner.channels()
    }

    /// The band-pass and low-pass memory, each `(n_sections, 2, n_channels)` (scipy's `zi`).
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> PyResult<(Zi<'py>, Zi<'py>)> {
        Ok((state_out(py, self.inner.band())?, state_out(py, self.inner.lowpass())?))
    }

    #[setter]
    fn set_state(&mut self, value: (Bound<'_, PyAny>, Bound<'_, PyAny>)) -> PyResult<()> {
        let band = state_in(&value.0, "state[0]", self.inner.band())?;
        let lowpass = state_in(&value.1, "state[1]", self.inner.lowpass())?;
        self.inner.set_state(&band, &lowpass).py()
    }
}

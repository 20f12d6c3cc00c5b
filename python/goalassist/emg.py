r"""Surface-EMG envelopes, %MVC normalisation and motion onset (de Luca 2010, SENIAM).

The envelope chain is the one the online loop runs: a causal Butterworth band-pass
(20-450 Hz), full-wave rectification and a causal Butterworth low-pass (~6 Hz), all as
second-order sections with carried state. The sections are designed by
``scipy.signal.butter``; they run in the Rust core (``_core.EmgEnvelope``), which applies
``scipy.signal.sosfilt``'s own recursion per section,

.. math::

    y = b_0 x + z_0, \qquad z_0 \leftarrow b_1 x - a_1 y + z_1, \qquad z_1 \leftarrow b_2 x - a_2 y,

because the online loop filters two samples per millisecond and ``sosfilt``'s per-call
set-up (about 30 us per call) would take a large share of the 1 ms tick; the tests hold
the two to each other sample by sample. `CausalEnvelope` is the only filtering path;
`envelope` runs it once on a fresh object, so processing a recording in chunks of any size
gives the same samples as processing it whole. Zero-phase filtering (``filtfilt``) would
look ahead and is never used: the goal estimator is trained on exactly what the online
filter produces.
"""

from __future__ import annotations

import numpy as np
from scipy import signal

from . import _core
from . import _validation as v

#: Raw EMG sampling rate (Hz) of the simulated subjects and the default everywhere.
EMG_RATE = 2000.0
#: Band-pass corner frequencies (Hz): motion artefacts below, aliasing and noise above.
BAND = (20.0, 450.0)
#: Envelope low-pass cut-off (Hz).
LOWPASS = 6.0
#: Shoulder velocity (rad/s) whose first crossing marks the motion onset (the paper's value),
#: the controller's (``lbc::onset``).
ONSET_THRESHOLD = _core.ONSET_THRESHOLD


class CausalEnvelope:
    """Streaming EMG envelope: band-pass, full-wave rectification, low-pass.

    ``butter(band_order, band, btype="bandpass")`` and ``butter(lowpass_order, lowpass)``
    as second-order sections, filtered by ``sosfilt``'s recursion in the Rust core; the
    filter state is kept between calls, so ``process(a); process(b)`` equals
    ``process(concatenate([a, b]))``. The state starts at rest (zeros), as an amplifier
    switched on at the first sample. Pickling keeps the state.

    Parameters
    ----------
    fs : float
        Sampling rate of the raw EMG (Hz).
    n_channels : int
        Number of EMG channels filtered in parallel.
    band : (float, float)
        Band-pass corners (Hz), ``0 < low < high < fs / 2``.
    lowpass : float
        Envelope cut-off (Hz), below ``fs / 2``.
    band_order, lowpass_order : int
        Butterworth orders (the band-pass has twice ``band_order`` poles).

    Attributes
    ----------
    sos_band, sos_lowpass : ndarray, shape (n_sections, 6)
        The filters.
    """

    def __init__(self, fs: float = EMG_RATE, n_channels: int = 8, band=BAND, lowpass: float = LOWPASS, band_order: int = 4, lowpass_order: int = 2):
        self.fs = v.positive(fs, "fs")
        self.n_channels = v.positive_int(n_channels, "n_channels")
        low, high = v.pair(band, "band")
        nyquist = 0.5 * self.fs
        if not 0.0 < low < high < nyquist:
            raise ValueError(f"band must satisfy 0 < low < high < fs/2 = {nyquist:g} Hz, got ({low:g}, {high:g})")
        self.band = (low, high)
        self.lowpass = v.positive(lowpass, "lowpass")
        if not self.lowpass < nyquist:
            raise ValueError(f"lowpass must be below fs/2 = {nyquist:g} Hz, got {self.lowpass:g}")
        self.band_order = v.positive_int(band_order, "band_order")
        self.lowpass_order = v.positive_int(lowpass_order, "lowpass_order")
        self.sos_band = signal.butter(self.band_order, self.band, btype="bandpass", fs=self.fs, output="sos")
        self.sos_lowpass = signal.butter(self.lowpass_order, self.lowpass, btype="lowpass", fs=self.fs, output="sos")
        self._filter = _core.EmgEnvelope(self.sos_band, self.sos_lowpass, self.n_channels)

    def reset(self) -> None:
        """Return the filters to rest."""
        self._filter.reset()

    @property
    def zi(self) -> tuple[np.ndarray, np.ndarray]:
        """Filter memory of the band-pass and the low-pass, each ``(n_sections, 2, n_channels)``
        (``sosfilt``'s ``zi`` layout)."""
        return self._filter.state

    def __getstate__(self):
        state = self.__dict__.copy()
        state["_filter"] = self._filter.state
        return state

    def __setstate__(self, state):
        zi = state.pop("_filter")
        self.__dict__.update(state)
        self._filter = _core.EmgEnvelope(self.sos_band, self.sos_lowpass, self.n_channels)
        self._filter.state = zi

    def process(self, chunk) -> np.ndarray:
        """Filter the next raw samples.

        Parameters
        ----------
        chunk : array_like, shape (n, n_channels)
            Raw EMG (V), oldest first; ``n`` may be 0 or 1.

        Returns
        -------
        ndarray, shape (n, n_channels)
            Envelope (V), one sample per input sample.
        """
        x = v.float_array(chunk, "chunk")
        if x.ndim != 2 or x.shape[1] != self.n_channels:
            raise ValueError(f"chunk must have shape (n, {self.n_channels}), got {x.shape}")
        return self._filter.process(x)


def envelope(emg, fs: float = EMG_RATE, **filter_options) -> np.ndarray:
    """Envelope of a whole recording: one `CausalEnvelope.process` call from rest.

    Parameters
    ----------
    emg : array_like, shape (T, n_channels)
        Raw EMG (V).
    fs : float
        Sampling rate (Hz).
    **filter_options
        ``band``, ``lowpass``, ``band_order``, ``lowpass_order`` of `CausalEnvelope`.

    Returns
    -------
    ndarray, shape (T, n_channels)
        Envelope (V). NaN in the input stays in the filter state and poisons every later
        sample of its channel; check the input first when it may have gaps.
    """
    x = v.float_array(emg, "emg")
    if x.ndim != 2 or x.shape[1] < 1:
        raise ValueError(f"emg must have shape (T, n_channels), got {x.shape}")
    v.reject_unknown(filter_options, ("band", "lowpass", "band_order", "lowpass_order"), "envelope()")
    return CausalEnvelope(fs, x.shape[1], **filter_options).process(x)


def mvc_amplitude(calibration_emg, fs: float = EMG_RATE, **filter_options) -> np.ndarray:
    """Per-channel ``e_max``: the peak envelope of a maximal-voluntary-contraction trial.

    Parameters
    ----------
    calibration_emg : array_like, shape (T, n_channels)
        Raw EMG (V) of the calibration trial, finite.
    fs : float
        Sampling rate (Hz).

    Returns
    -------
    ndarray, shape (n_channels,)
        ``e_max`` (V), positive.
    """
    x = v.finite_array(calibration_emg, "calibration_emg")
    if x.ndim != 2 or x.shape[0] < 1:
        raise ValueError(f"calibration_emg must have shape (T, n_channels) with T >= 1, got {x.shape}")
    e_max = envelope(x, fs, **filter_options).max(axis=0)
    if not np.all(e_max > 0):
        raise ValueError(f"calibration_emg has no activity on channel(s) {np.flatnonzero(~(e_max > 0)).tolist()}")
    return e_max


def percent_mvc(env, e_max) -> np.ndarray:
    """``e / e_max`` per channel (a fraction: 1.0 = 100 %MVC).

    Parameters
    ----------
    env : array_like, shape (T, n_channels)
        Envelope (V).
    e_max : array_like, shape (n_channels,)
        From `mvc_amplitude`, positive.

    Returns
    -------
    ndarray, shape (T, n_channels)
    """
    e = v.float_array(env, "env")
    if e.ndim != 2:
        raise ValueError(f"env must have shape (T, n_channels), got {e.shape}")
    m = v.finite_array(e_max, "e_max", (e.shape[1],))
    if not np.all(m > 0):
        raise ValueError("e_max must be > 0 on every channel")
    return e / m


def motion_onset(qd_shoulder, threshold: float = ONSET_THRESHOLD) -> int:
    """Index of the first sample at which the shoulder flexion velocity exceeds `threshold`.

    The throw starts with shoulder flexion (the paper's observation), so the test is signed:
    ``qd_shoulder[i] > threshold``.

    Parameters
    ----------
    qd_shoulder : array_like, shape (T,)
        Shoulder angular velocity (rad/s).
    threshold : float
        rad/s, > 0.

    Returns
    -------
    int

    Raises
    ------
    ValueError
        If the velocity never exceeds the threshold, or a NaN comes before the crossing
        (the onset would be undefined).
    """
    qd = v.float_array(qd_shoulder, "qd_shoulder")
    if qd.ndim != 1 or qd.size == 0:
        raise ValueError(f"qd_shoulder must have shape (T,) with T >= 1, got {qd.shape}")
    threshold = v.positive(threshold, "threshold")
    onset = _core.motion_onset(qd, threshold)  # the controller's test
    first = qd.size if onset is None else onset
    if np.isnan(qd[:first]).any():
        raise ValueError(f"qd_shoulder has NaN at sample {int(np.flatnonzero(np.isnan(qd[:first]))[0])}, before any onset")
    if first == qd.size:
        raise ValueError(f"qd_shoulder never exceeds the onset threshold {threshold:g} rad/s")
    return first

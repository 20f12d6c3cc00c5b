"""EMG envelope chain: causal SOS filtering with carried state, %MVC, motion onset."""

import numpy as np
import pytest
from scipy import signal

from goalassist.emg import (
    BAND,
    EMG_RATE,
    LOWPASS,
    CausalEnvelope,
    envelope,
    motion_onset,
    mvc_amplitude,
    percent_mvc,
)


@pytest.fixture
def raw():
    """2 s of 8-channel amplitude-modulated noise at 2 kHz (V)."""
    rng = np.random.default_rng(7)
    t = np.arange(int(2 * EMG_RATE)) / EMG_RATE
    amplitude = 1e-3 * (1.0 + 0.5 * np.sin(2 * np.pi * 1.5 * t))[:, None] * np.linspace(0.5, 2.0, 8)
    return amplitude * rng.standard_normal((t.size, 8))


def test_sample_by_sample_equals_whole_signal(raw):
    whole = envelope(raw)
    stream = CausalEnvelope()
    one_by_one = np.vstack([stream.process(raw[j : j + 1]) for j in range(raw.shape[0])])
    np.testing.assert_allclose(one_by_one, whole, rtol=0, atol=1e-12 * np.abs(whole).max())


def test_random_chunks_equal_whole_signal(raw):
    rng = np.random.default_rng(1)
    cuts = np.sort(rng.choice(np.arange(1, raw.shape[0]), size=40, replace=False))
    stream = CausalEnvelope()
    chunked = np.vstack([stream.process(c) for c in np.split(raw, cuts)] + [stream.process(raw[:0])])
    np.testing.assert_allclose(chunked, envelope(raw), rtol=0, atol=1e-12 * np.abs(chunked).max())


def test_same_samples_as_scipy_sosfilt(raw):
    """The Rust recursion against scipy's ``sosfilt`` run on the same sections: the chain is
    band-pass, ``abs``, low-pass, and both carry the state. Both apply the same operations in
    the same order (bit-identical where neither fuses multiply-adds); the tolerance, 1e-13 of
    the signal's scale, allows a platform that does."""
    env = CausalEnvelope()
    zi_band = np.zeros((env.sos_band.shape[0], 2, 8))
    zi_low = np.zeros((env.sos_lowpass.shape[0], 2, 8))
    out = []
    for chunk in np.array_split(raw, 7):
        band, zi_band = signal.sosfilt(env.sos_band, chunk, axis=0, zi=zi_band)
        low, zi_low = signal.sosfilt(env.sos_lowpass, np.abs(band), axis=0, zi=zi_low)
        out.append(low)
        ours = env.process(chunk)
        np.testing.assert_allclose(ours, low, rtol=0, atol=1e-13 * np.abs(low).max())
        np.testing.assert_allclose(env.zi[0], zi_band, rtol=0, atol=1e-13 * np.abs(zi_band).max())
        np.testing.assert_allclose(env.zi[1], zi_low, rtol=0, atol=1e-13 * np.abs(zi_low).max())
    # A non-finite sample stays in its channel's state, as in sosfilt; the others are untouched.
    bad = raw[:50].copy()
    bad[10, 3] = np.nan
    fresh = CausalEnvelope().process(bad)
    assert np.isnan(fresh[10:, 3]).all() and np.isfinite(np.delete(fresh, 3, axis=1)).all()


def test_pickled_envelope_carries_its_state(raw):
    import pickle

    env = CausalEnvelope()
    env.process(raw[:1000])
    copy = pickle.loads(pickle.dumps(env))
    np.testing.assert_array_equal(copy.process(raw[1000:]), env.process(raw[1000:]))
    np.testing.assert_array_equal(copy.zi[0], env.zi[0])


def test_envelope_is_causal(raw):
    """Changing the future leaves the past untouched (a zero-phase filter would not)."""
    k = 1500
    changed = raw.copy()
    changed[k:] = 10.0 * np.random.default_rng(3).standard_normal(changed[k:].shape)
    a, b = envelope(raw), envelope(changed)
    np.testing.assert_array_equal(a[:k], b[:k])
    assert np.abs(a[k + 100 :] - b[k + 100 :]).min() > 0


def test_filters_match_the_documented_design():
    env = CausalEnvelope()
    np.testing.assert_allclose(env.sos_band, signal.butter(4, BAND, btype="bandpass", fs=EMG_RATE, output="sos"))
    np.testing.assert_allclose(env.sos_lowpass, signal.butter(2, LOWPASS, fs=EMG_RATE, output="sos"))
    # band-pass: -3 dB at the corners, strong rejection of motion artefacts (2 Hz)
    w, h = signal.sosfreqz(env.sos_band, worN=[2.0, BAND[0], 100.0, BAND[1]], fs=EMG_RATE)
    gain = np.abs(h)
    assert gain[0] < 1e-4
    np.testing.assert_allclose(gain[[1, 3]], 1 / np.sqrt(2), rtol=1e-6)
    assert abs(gain[2] - 1.0) < 1e-3


def test_envelope_tracks_amplitude_in_volts():
    """Rectified Gaussian noise of SD s (in band) has mean sqrt(2/pi) s."""
    rng = np.random.default_rng(11)
    band = signal.butter(4, (40.0, 400.0), btype="bandpass", fs=EMG_RATE, output="sos")
    carrier = signal.sosfilt(band, rng.standard_normal((40000, 1)), axis=0)
    carrier /= carrier.std()
    env = envelope(np.hstack([1e-3 * carrier, 3e-3 * carrier]))
    steady = env[4000:].mean(axis=0)
    np.testing.assert_allclose(steady, np.sqrt(2 / np.pi) * np.array([1e-3, 3e-3]), rtol=0.03)


def test_percent_mvc_and_mvc_amplitude(raw):
    e_max = mvc_amplitude(raw)
    np.testing.assert_allclose(e_max, envelope(raw).max(axis=0))
    pct = percent_mvc(envelope(raw), e_max)
    np.testing.assert_allclose(pct.max(axis=0), 1.0)
    with pytest.raises(ValueError, match="e_max"):
        percent_mvc(envelope(raw), np.zeros(8))
    with pytest.raises(ValueError, match="e_max"):
        percent_mvc(envelope(raw), np.ones(7))
    with pytest.raises(ValueError, match="calibration_emg"):
        mvc_amplitude(np.full((10, 8), np.nan))
    with pytest.raises(ValueError, match="no activity"):
        mvc_amplitude(np.zeros((100, 8)))


def test_motion_onset_is_the_first_sample_above_threshold():
    qd = np.array([0.0, 0.1, 0.2, 0.19, 0.21, 0.5, -1.0])
    assert motion_onset(qd) == 4  # 0.2 itself does not exceed 0.2
    assert motion_onset(qd, threshold=0.05) == 1
    # signed: a backswing is not the onset
    assert motion_onset(np.array([0.0, -0.5, -0.3, 0.3])) == 3
    # what comes after the onset does not matter
    assert motion_onset(np.array([0.0, 0.3, np.nan])) == 1


def test_motion_onset_errors():
    with pytest.raises(ValueError, match="never exceeds"):
        motion_onset(np.zeros(10))
    with pytest.raises(ValueError, match="NaN"):
        motion_onset(np.array([0.0, np.nan, 0.5]))
    with pytest.raises(ValueError, match="qd_shoulder"):
        motion_onset(np.zeros((3, 2)))
    with pytest.raises(ValueError, match="threshold"):
        motion_onset(np.ones(3), threshold=0.0)


@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"fs": 0.0}, "fs"),
        ({"n_channels": 0}, "n_channels"),
        ({"band": (450.0, 20.0)}, "band"),
        ({"band": (20.0, 1500.0)}, "band"),
        ({"band": (20.0,)}, "band"),
        ({"lowpass": -6.0}, "lowpass"),
        ({"lowpass": 1500.0}, "lowpass"),
        ({"band_order": 0}, "band_order"),
    ],
)
def test_bad_filter_arguments_name_the_argument(kwargs, name):
    with pytest.raises(ValueError, match=name):
        CausalEnvelope(**kwargs)


def test_bad_chunk_and_options():
    with pytest.raises(ValueError, match="chunk"):
        CausalEnvelope(n_channels=8).process(np.zeros((5, 7)))
    with pytest.raises(ValueError, match="emg"):
        envelope(np.zeros(10))
    with pytest.raises(TypeError, match="lowpas"):
        envelope(np.zeros((10, 2)), lowpas=5.0)

"""Estimator files, HDF5 recordings and XDF import: round trips and refusals."""

import json
import math
import os
import shutil
import struct

import numpy as np
import pytest

import goalassist as ga
from goalassist.wearer import SimulatedSubject
from goalassist.estimator import EstimatorFileError
from goalassist.realtime.recorder import Recorder
from goalassist.recordings import RecordingFileError, load_recording, read_xdf
from goalassist.streams import EMG, MARKERS, ROBOT, marker

h5py = pytest.importorskip("h5py")


@pytest.fixture(scope="module")
def wearer():
    return SimulatedSubject(seed=2)


@pytest.fixture(scope="module")
def throws(wearer):
    return [wearer.throw(d, k, session=3) for d, k in ((1.0, 0), (3.0, 0), (2.0, 1))]


@pytest.fixture(scope="module")
def estimator(throws):
    X, y = ga.onset_features(throws, 80, 30)
    return ga.GoalEstimator().fit(X, y), X


# --- estimator files --------------------------------------------------------------------


def test_estimator_round_trip_predicts_identically(estimator, tmp_path):
    est, X = estimator
    est.save(tmp_path / "e.npz", latency_ms=80.0, emg_max=[1e-3] * 8)
    back = ga.GoalEstimator.load(tmp_path / "e.npz")
    np.testing.assert_array_equal(back.predict(X), est.predict(X))
    np.testing.assert_array_equal(back.project(X), est.project(X))
    coef, b = back.to_linear()
    np.testing.assert_allclose(coef @ X.T + b, est.predict(X), atol=1e-12)
    assert back.context_ == {"latency_ms": 80.0, "emg_max": [1e-3] * 8}


def _rewrite(src, dst, **changes):
    with np.load(src, allow_pickle=False) as z:
        d = {k: z[k] for k in z.files}
    d.update(changes)
    np.savez(dst, **d)


def test_estimator_files_that_are_not_right_are_refused(estimator, tmp_path):
    est, _ = estimator
    good = tmp_path / "e.npz"
    est.save(good)
    raw = good.read_bytes()
    (tmp_path / "trunc.npz").write_bytes(raw[: len(raw) // 2])
    with pytest.raises(EstimatorFileError, match="truncated or corrupt"):
        ga.GoalEstimator.load(tmp_path / "trunc.npz")
    _rewrite(good, tmp_path / "v.npz", version=np.array(99))
    with pytest.raises(EstimatorFileError, match="version 99"):
        ga.GoalEstimator.load(tmp_path / "v.npz")
    _rewrite(good, tmp_path / "m.npz", format=np.array("something else"))
    with pytest.raises(EstimatorFileError, match="not a goalassist estimator"):
        ga.GoalEstimator.load(tmp_path / "m.npz")
    with np.load(good) as z:
        coef = z["pls.coef_"].copy()
    coef[0, 3] += 1e-3  # a silently damaged model no longer reproduces its saved predictions
    _rewrite(good, tmp_path / "c.npz", **{"pls.coef_": coef})
    with pytest.raises(EstimatorFileError, match="does not reproduce"):
        ga.GoalEstimator.load(tmp_path / "c.npz")
    with pytest.raises(ValueError, match="JSON"):
        est.save(tmp_path / "x.npz", bad=object())
    with pytest.raises(FileNotFoundError):
        ga.GoalEstimator.load(tmp_path / "missing.npz")


# --- recordings ------------------------------------------------------------------------

T0 = 1234.5  # an LSL clock reading


def _streams(throws):
    """The throws laid end to end as the stand-in publishes them: EMG stamped T_g - 0.5 ms
    and T_g, robot state at T_g, a trial-start marker at each throw's first sample."""
    emg, emg_t, rob, rob_t, marks = [], [], [], [], []
    g = 0
    for tr in throws:
        marks.append((T0 + g * 1e-3, marker("trial-start", goal=tr.goal, subject=tr.subject)))
        for i in range(tr.n_samples):
            rows = range(max(0, 2 * i - 1), 2 * i + 1)
            for r in rows:
                emg.append(tr.emg[r])
                emg_t.append(T0 + g * 1e-3 - (2 * i - r) * 0.5e-3)
            rob.append(np.r_[tr.q[i], tr.qd[i], tr.pressure[i]])
            rob_t.append(T0 + g * 1e-3)
            g += 1
        marks.append((T0 + (g - 1) * 1e-3, marker("release", scored=bool(tr.scored), miss=float(tr.miss))))
    return np.array(emg), np.array(emg_t), np.array(rob), np.array(rob_t), marks


@pytest.fixture(scope="module")
def recording(throws, wearer, tmp_path_factory):
    path = tmp_path_factory.mktemp("rec") / "rec.h5"
    emg, emg_t, rob, rob_t, marks = _streams(throws)
    rec = Recorder(path, {"emg_max": wearer.emg_max.tolist()})
    # In arrival order, in uneven chunks, as the loop hands them over.
    for lo in range(0, len(emg_t), 7):
        rec.emg(emg[lo : lo + 7], emg_t[lo : lo + 7], emg_t[min(lo + 6, len(emg_t) - 1)] + 3e-4)
    for lo in range(0, len(rob_t), 3):
        rec.robot(rob[lo : lo + 3], rob_t[lo : lo + 3], rob_t[min(lo + 2, len(rob_t) - 1)] + 3e-4)
    for t, m in marks:
        rec.marker(t, m)
    for i, t in enumerate(rob_t):
        rec.command(t + 4e-4, [0.1, 0.2], t, i, 2 * i, t, t + 3e-4, math.nan, 0, 1)
    rec.event(T0, "fault", "a test fault")
    rec.close()
    return path


def test_recording_reads_back_as_the_trials_it_streamed(recording, throws):
    rec = load_recording(recording)
    trials = rec.trials()
    assert len(trials) == len(throws)
    for got, want in zip(trials, throws):
        assert got.goal == want.goal and got.subject == want.subject and got.scored == want.scored and got.miss == want.miss
        np.testing.assert_array_equal(got.q, want.q)
        np.testing.assert_array_equal(got.pressure, want.pressure)
        np.testing.assert_allclose(got.time - got.time[0], want.time, atol=1e-9)
        # The EMG of the whole stream, filtered once from its start: the trial's own samples,
        assert got.emg.shape == want.emg.shape and np.array_equal(got.emg, want.emg)
        np.testing.assert_array_equal(got.pressure_ref, np.tile([0.1, 0.2], (got.n_samples, 1)))
    # and for the first trial, which starts with the stream, the envelope of the trial.
    np.testing.assert_allclose(trials[0].envelope, throws[0].envelope, rtol=1e-9, atol=1e-15)
    # Later trials keep the filter state of the preceding throw, as the online loop does; the
    # features move by the filter's memory of the previous throw only (small: ~0.3 s rest).
    X_rec, _ = ga.onset_features(trials, 80, 30)
    X_sim, _ = ga.onset_features(throws, 80, 30)
    np.testing.assert_allclose(X_rec[0], X_sim[0], rtol=1e-9)
    np.testing.assert_allclose(X_rec[:, 8:], X_sim[:, 8:], rtol=0, atol=0)
    assert rec.events == [(T0, "fault", "a test fault")]


def _copy(src, dst):
    shutil.copy(src, dst)
    return dst


def test_damaged_recordings_are_refused(recording, tmp_path):
    raw = open(recording, "rb").read()
    (tmp_path / "trunc.h5").write_bytes(raw[: len(raw) // 2])
    with pytest.raises(RecordingFileError, match="truncated or corrupt"):
        load_recording(tmp_path / "trunc.h5")
    # A flipped byte inside the EMG data: the Fletcher-32 checksum catches it.
    bad = _copy(recording, tmp_path / "flip.h5")
    with h5py.File(bad, "r") as f:
        ds = f["emg/data"]
        offset = ds.id.get_chunk_info(0).byte_offset
    with open(bad, "r+b") as f:
        f.seek(offset + 100)
        b = f.read(1)
        f.seek(offset + 100)
        f.write(bytes([b[0] ^ 0xFF]))
    with pytest.raises(RecordingFileError, match="truncated or corrupt"):
        load_recording(bad).trials()
    for attr, value, needle in (("version", 7, "version 7"), ("format", "other", "not a goalassist recording")):
        p = _copy(recording, tmp_path / f"{attr}.h5")
        with h5py.File(p, "r+") as f:
            f.attrs[attr] = value
        with pytest.raises(RecordingFileError, match=needle):
            load_recording(p)
    p = _copy(recording, tmp_path / "complete.h5")
    with h5py.File(p, "r+") as f:
        f["committed/complete"][()] = 0
    with pytest.raises(RecordingFileError, match="incomplete recording"):
        load_recording(p)
    assert not load_recording(p, allow_incomplete=True).complete
    p = _copy(recording, tmp_path / "rows.h5")
    with h5py.File(p, "r+") as f:
        names = json.loads(f["committed/rows"].attrs["names"])
        f["committed/rows"][names.index("robot/time")] = 5
    with pytest.raises(RecordingFileError, match="robot/time has 5 committed rows, robot/data has"):
        load_recording(p)
    with h5py.File(p, "r+") as f:
        f["committed/rows"][names.index("robot/time")] = 10**9
        f["committed/rows"][names.index("robot/data")] = 10**9
        f["committed/rows"][names.index("robot/arrival")] = 10**9
    with pytest.raises(RecordingFileError, match="robot/data has .* rows, 1000000000 were committed"):
        load_recording(p)
    with pytest.raises(FileNotFoundError):
        load_recording(tmp_path / "none.h5")


def test_stamps_from_other_machines_are_put_on_the_loop_clock(throws, wearer, recording, tmp_path):
    # The same session as `recording`, but the EMG amplifier, the robot and the marker source
    # each stamp with their own clock: local = stamp + offset, the offset measured by the loop
    # (time_correction) and applied to the samples that arrive after each measurement. The
    # EMG clock drifts: its offset moves by 40 us halfway through.
    emg, emg_t, rob, rob_t, marks = _streams(throws)
    mid = T0 + 0.5 * (rob_t[-1] - T0)
    clocks = {"emg": [(T0 - 1.0, 1000.25), (mid, 1000.25 + 40e-6)], "robot": [(T0 - 1.0, -3.5)], "markers": [(T0 - 1.0, 7.0)]}

    def offset(role, arrival):
        times, offs = zip(*clocks[role])
        return np.asarray(offs)[np.searchsorted(times, arrival, side="right") - 1]

    emg_arr, rob_arr = emg_t + 3e-4, rob_t + 3e-4
    path = tmp_path / "clocks.h5"
    rec = Recorder(path, {"emg_max": wearer.emg_max.tolist()})
    for role, values in clocks.items():
        for t, off in values:
            rec.clock(role, t, off)
    for lo in range(0, len(emg_t), 7):
        sl = slice(lo, lo + 7)
        a = emg_arr[sl][-1]
        rec.emg(emg[sl], emg_t[sl] - offset("emg", a), a)
    for lo in range(0, len(rob_t), 3):
        sl = slice(lo, lo + 3)
        a = rob_arr[sl][-1]
        rec.robot(rob[sl], rob_t[sl] - offset("robot", a), a)
    for t, m in marks:
        rec.marker(t - 7.0, m, t + 1e-4)
    rec.close()
    got = load_recording(path)
    want = load_recording(recording)
    np.testing.assert_allclose(got.emg_time, want.emg_time, rtol=0, atol=1e-9)
    np.testing.assert_allclose(got.robot_time, want.robot_time, rtol=0, atol=1e-9)
    np.testing.assert_allclose(got.raw_times["robot"] - got.robot_time, 3.5, rtol=0, atol=1e-9)  # raw = local - offset
    assert got.clock_offsets["emg"][1].tolist() == [1000.25, 1000.25 + 40e-6]
    trials, ref = got.trials(), want.trials()
    assert [t.goal for t in trials] == [t.goal for t in ref] == [t.goal for t in throws]
    for a, b in zip(trials, ref):
        np.testing.assert_array_equal(a.q, b.q)
        np.testing.assert_array_equal(a.emg, b.emg)  # EMG paired with the robot exactly as on one clock
    np.testing.assert_allclose(ga.onset_features(trials, 80, 30)[0], ga.onset_features(ref, 80, 30)[0], rtol=1e-12)
    # ga.load_any_trials reads recordings too, on the loop's clock.
    via_load_trials = ga.load_any_trials(path)
    assert len(via_load_trials) == len(trials)
    for a, b in zip(via_load_trials, trials):
        assert a.equals(b)
    # Without the correction the streams do not even overlap in time.
    raw = ga.Recording(got.emg, got.raw_times["emg"], got.robot, got.raw_times["robot"], markers=list(zip(got.raw_times["markers"], [m for _, m in marks])), meta=got.meta)
    with pytest.raises(ValueError, match="no EMG during its robot samples"):
        raw.trials()


_WRITER = """
import sys
import numpy as np
from goalassist.realtime.recorder import Recorder

rec = Recorder(sys.argv[1], {"emg_max": [1.0] * 8}, flush_every=0.02)
t, i, flushes = 0.0, 0, 0
while True:
    rec.robot(np.full((1, 6), float(i)), [t], t)
    rec.emg(np.full((2, 8), float(i)), [t - 5e-4, t], t)
    rec.command(t, [0.1, 0.2], t, i, 2 * i, t, t, 1.0, 1, 1)
    i, t = i + 1, t + 1e-3
    rec.maybe_flush(t)
    if rec.flushes > flushes:
        flushes = rec.flushes
        print(flushes, rec.rows["robot/data"], flush=True)
"""


def test_a_killed_writer_leaves_what_it_flushed(tmp_path):
    # A writer flushing every 20 ms (of its own clock) is killed with SIGKILL after its
    # fifth commit: the file opens, holds at least everything committed, and is consistent.
    import signal
    import subprocess
    import sys

    path = tmp_path / "killed.h5"
    env = dict(os.environ)
    env["PYTHONPATH"] = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "python") + os.pathsep + env.get("PYTHONPATH", "")
    p = subprocess.Popen([sys.executable, "-c", _WRITER, str(path)], stdout=subprocess.PIPE, text=True, env=env)
    try:
        committed = 0
        for line in p.stdout:
            n_flush, committed = map(int, line.split())
            if n_flush >= 5:
                break
        os.kill(p.pid, signal.SIGKILL)
    finally:
        p.kill()
        p.wait()
    assert p.returncode == -signal.SIGKILL and committed > 0
    with pytest.raises(RecordingFileError, match="incomplete recording"):
        load_recording(path)
    rec = load_recording(path, allow_incomplete=True)
    assert not rec.complete
    n = rec.robot.shape[0]
    assert n >= committed
    np.testing.assert_array_equal(rec.robot[:, 0], np.arange(n))
    np.testing.assert_array_equal(rec.emg[::2, 0], np.arange(n))
    assert rec.emg.shape[0] == 2 * n and rec.commands["robot_index"].tolist() == list(range(n))
    np.testing.assert_allclose(rec.robot_time, np.arange(n) * 1e-3, atol=1e-9)


def test_version_1_recordings_are_still_read(recording, tmp_path):
    # Version 1 (written whole at the end): the same datasets without clock offsets or marker
    # arrivals, each with its row count as an attribute, and a root `complete` attribute.
    v1 = tmp_path / "v1.h5"
    with h5py.File(recording, "r") as src, h5py.File(v1, "w") as dst:
        dst.attrs.update({"format": src.attrs["format"], "version": 1, "meta": src.attrs["meta"], "complete": True})
        names = json.loads(src["committed/rows"].attrs["names"])
        for name, n in zip(names, src["committed/rows"][()]):
            if name.startswith("clock/") or name == "markers/arrival":
                continue
            data = src[name][:n]
            ds = dst.create_dataset(name, data=data.astype(object) if data.dtype.kind == "O" else data, dtype=src[name].dtype)
            ds.attrs["rows"] = n
        dst["commands/table"].attrs["columns"] = src["commands/table"].attrs["columns"]
    old, new = load_recording(v1), load_recording(recording)
    assert old.clock_offsets["emg"][0].size == 0 and old.complete
    for a, b in zip(old.trials(), new.trials()):
        assert a.equals(b)
    with h5py.File(v1, "r+") as f:
        f.attrs["complete"] = False
    with pytest.raises(RecordingFileError, match="incomplete recording"):
        load_recording(v1)


# --- XDF ---------------------------------------------------------------------------------


def _varlen(n: int) -> bytes:
    return (b"\x01" + struct.pack("<B", n)) if n < 256 else (b"\x04" + struct.pack("<I", n))


def _chunk(tag: int, content: bytes) -> bytes:
    body = struct.pack("<H", tag) + content
    return b"\x04" + struct.pack("<I", len(body)) + body


def _header(spec, fmt: str) -> bytes:
    return (
        f'<?xml version="1.0"?><info><name>{spec.name}</name><type>{spec.type}</type><channel_count>{spec.n_channels}</channel_count>'
        f"<nominal_srate>{spec.rate:g}</nominal_srate><channel_format>{fmt}</channel_format><created_at>{T0 - 1}</created_at></info>"
    ).encode()


def write_xdf(path, streams):
    """An XDF 1.0 file as LabRecorder writes it: file header, stream headers, sample chunks
    (each sample with its 8-byte timestamp), clock offsets and stream footers."""
    out = [b"XDF:", _chunk(1, b'<?xml version="1.0"?><info><version>1.0</version></info>')]
    for sid, (spec, fmt, values, stamps) in enumerate(streams, start=1):
        out.append(_chunk(2, struct.pack("<I", sid) + _header(spec, fmt)))
    for sid, (spec, fmt, values, stamps) in enumerate(streams, start=1):
        for lo in range(0, len(stamps), 100):
            body = struct.pack("<I", sid) + _varlen(len(stamps[lo : lo + 100]))
            for x, t in zip(values[lo : lo + 100], stamps[lo : lo + 100]):
                body += b"\x08" + struct.pack("<d", t)
                if fmt == "string":
                    s = x.encode()
                    body += _varlen(len(s)) + s
                else:
                    body += struct.pack(f"<{len(x)}d", *x)
            out.append(_chunk(3, body))
        for t in (stamps[0], stamps[-1]):
            out.append(_chunk(4, struct.pack("<Idd", sid, t, 0.0)))
    for sid, (spec, fmt, values, stamps) in enumerate(streams, start=1):
        footer = f'<?xml version="1.0"?><info><first_timestamp>{stamps[0]}</first_timestamp><last_timestamp>{stamps[-1]}</last_timestamp><sample_count>{len(stamps)}</sample_count></info>'
        out.append(_chunk(6, struct.pack("<I", sid) + footer.encode()))
    with open(path, "wb") as f:
        f.write(b"".join(out))


def test_xdf_from_labrecorder_reads_as_the_same_trials(recording, throws, wearer, tmp_path):
    pytest.importorskip("pyxdf")
    emg, emg_t, rob, rob_t, marks = _streams(throws)
    path = tmp_path / "session.xdf"
    write_xdf(path, [(EMG, "double64", emg, emg_t), (ROBOT, "double64", rob, rob_t), (MARKERS, "string", [m for _, m in marks], [t for t, _ in marks])])
    from_xdf = read_xdf(path, emg_max=wearer.emg_max).trials()
    from_h5 = load_recording(recording).trials()
    assert len(from_xdf) == len(from_h5) == 3
    for a, b in zip(from_xdf, from_h5):
        assert a.goal == b.goal and a.scored == b.scored
        np.testing.assert_array_equal(a.q, b.q)
        np.testing.assert_array_equal(a.emg, b.emg)
        np.testing.assert_array_equal(a.envelope, b.envelope)
    with pytest.raises(ValueError, match="no stream named 'goalassist-emg'"):
        p2 = tmp_path / "no_emg.xdf"
        write_xdf(p2, [(ROBOT, "double64", rob, rob_t)])
        read_xdf(p2)

"""Recordings of the assist loop read back as `Trial`s: its HDF5 files (h5py), LabRecorder XDF
files (pyxdf), and `load_any_trials`, the one reader that takes any of them or a trial file.

HDF5 layout (``format`` = ``"goalassist.recording"``, ``version`` = `RECORDING_VERSION`)
-------------------------------------------------------------------------------------------
Root attributes: ``format``, ``version`` and ``meta`` (JSON: the loop settings, ``emg_max``,
the goal model, latency and window, the stream descriptions), written when the file is
created. Every other entry is a dataset that only grows, one row per sample:

``emg/data`` (N, 8) V, ``emg/time`` (N,) LSL s as stamped by the sender, ``emg/arrival`` (N,)
local receipt time; ``robot/data`` (M, 6) ``q1 q2 qd1 qd2 p1 p2``, ``robot/time``,
``robot/arrival``; ``markers/time``, ``markers/arrival``, ``markers/text`` (JSON strings, see
`goalassist.streams`); ``commands/table`` (C, 11), columns `COMMAND_COLUMNS`: every
command pushed, with the robot sample it answers, the newest EMG sample the envelope had
reached (both times on the loop's clock, see below), the controller's goal estimate and
phase, and the trial counter; ``events/time``, ``events/kind``, ``events/text``: faults and
re-arms; ``clock/<role>/time`` and ``clock/<role>/offset`` for ``role`` in emg, robot,
markers: the inlet's clock offsets (below).

The live loop writes these files incrementally (`goalassist.realtime.recorder`): a reader
trusts only the rows counted in ``committed/rows``, so a file cut short by a crash reads up
to its last flush.

Checksums: every dataset is chunked with the Fletcher-32 filter, which HDF5 computes per
chunk whenever it writes that chunk. Appending to a partly filled chunk rewrites the chunk
and its checksum, so at every flush each chunk on disk carries the checksum of its current
contents, and a corrupted byte anywhere in the data is detected when read (`load_recording`
raises). The incremental writing does not change what the checksum covers, only how often
the last chunk of a dataset is rewritten.

Clocks of several machines
--------------------------
LSL stamps each sample with the sender's clock. When the EMG amplifier and the robot run on
other computers than the loop, their clocks differ by an offset that LSL measures per inlet
(``StreamInlet.time_correction()``: add it to a remote stamp to get the local clock). The
loop measures it while connecting, before any sample is used, and again every
``clock_every_s`` (1 s; liblsl refreshes its estimate every few seconds), and stores each
measurement (local time, offset) in ``clock/<role>``. Online it uses, for each sample, the
latest offset measured before the sample arrived; `load_recording` applies the same rule to
the raw stamps and arrival times it reads (`clock_corrected`), so the recorded trials are
on the loop's clock and pair EMG with robot samples exactly as the loop did. The raw stamps
stay in the file (and in ``Recording.raw_times``), as LabRecorder keeps them, rather than
stamps corrected by liblsl (``processing_flags=proc_clocksync``), so a later analysis can
refit the offsets (e.g. a linear drift model). On one machine the offsets are about 0.

From samples to trials
----------------------
`Recording.trials` cuts the streams at the ``trial-start`` markers (one trial for the
whole recording without markers). The envelope is the causal chain run once over the whole
EMG stream from its first sample, as the loop ran it, divided by ``emg_max``. A trial's
kinematics are its robot samples; its EMG starts at the sample stamped with its first
robot sample, so EMG sample ``2 i`` of the trial is the one paired with robot sample ``i``
(checked: a gap or drifting clocks raise ``ValueError``).

Version 1 files (written whole when the loop stopped, without clock offsets) are still read.
"""

from __future__ import annotations

import json
import math
import os

import numpy as np

from . import streams as S
from ._validation import path as _path
from .emg import CausalEnvelope
from .trials import Trial, TrialSet, load_trials

RECORDING_FORMAT = "goalassist.recording"
RECORDING_VERSION = 2
COMMAND_COLUMNS = ("push_time", "u1", "u2", "robot_time", "robot_index", "emg_index", "emg_time", "emg_arrival", "goal_estimate", "phase", "trial")
#: The inlets whose clock offsets are recorded.
CLOCK_ROLES = ("emg", "robot", "markers")

# name, row shape, kind ("f" float64 or "s" string), rows per chunk (about 1 s of data).
DATASETS = (
    ("emg/data", (8,), "f", 2048),
    ("emg/time", (), "f", 2048),
    ("emg/arrival", (), "f", 2048),
    ("robot/data", (6,), "f", 1024),
    ("robot/time", (), "f", 1024),
    ("robot/arrival", (), "f", 1024),
    ("markers/time", (), "f", 64),
    ("markers/arrival", (), "f", 64),
    ("markers/text", (), "s", 64),
    ("commands/table", (len(COMMAND_COLUMNS),), "f", 1024),
    ("events/time", (), "f", 64),
    ("events/kind", (), "s", 64),
    ("events/text", (), "s", 64),
    *((f"clock/{role}/{col}", (), "f", 64) for role in CLOCK_ROLES for col in ("time", "offset")),
)
DATASET_NAMES = tuple(d[0] for d in DATASETS)


class RecordingFileError(ValueError):
    """A recording that cannot be read: truncated, corrupt, wrong magic or version, inconsistent."""


def clock_corrected(stamps, arrival, clock_time, clock_offset) -> np.ndarray:
    """Remote LSL stamps on the local clock: ``stamps + offset``, the offset being the latest
    measurement taken at or before each sample's `arrival` (0 before the first; a NaN arrival
    uses the stamp itself), which is the offset the loop applied online.

    Parameters
    ----------
    stamps, arrival : array_like, shape (n,)
        s.
    clock_time, clock_offset : array_like, shape (k,)
        When (local s) each offset (s) was measured, in increasing time.
    """
    ts = np.asarray(stamps, dtype=np.float64)
    ct = np.asarray(clock_time, dtype=np.float64)
    if ct.size == 0:
        return ts.copy()
    if np.any(np.diff(ct) < 0):
        raise ValueError("clock_time must be increasing")
    off = np.r_[0.0, np.asarray(clock_offset, dtype=np.float64)]
    arr = np.asarray(arrival, dtype=np.float64)
    arr = np.where(np.isnan(arr), ts, arr)
    return ts + off[np.searchsorted(ct, arr, side="right")]


class Recording:
    """Streams of one session (from `load_recording` or `read_xdf`).

    Attributes
    ----------
    emg : ndarray (N, 8) V; emg_time : (N,) s
    robot : ndarray (M, 6); robot_time : (M,) s
    markers : list of (time, dict)
    commands : dict of column name -> ndarray, or None (`COMMAND_COLUMNS`)
    events : list of (time, kind, text)
    meta : dict
    emg_rate, rate : float
        Nominal rates (Hz).
    complete : bool
        False for a recording whose loop stopped without closing it (read with
        ``allow_incomplete=True``): it ends at the loop's last flush.
    clock_offsets : dict of role -> (time, offset) ndarrays
        The inlets' measured clock offsets (HDF5 recordings of version 2; empty otherwise).
    raw_times : dict of role -> ndarray
        The sender's stamps before the clock correction (``emg``, ``robot``, ``markers``).
    """

    complete = True
    clock_offsets: dict = {}
    raw_times: dict = {}

    def __init__(self, emg, emg_time, robot, robot_time, markers=(), commands=None, events=(), meta=None, emg_rate=2000.0, rate=1000.0, emg_arrival=None, robot_arrival=None):
        self.emg = np.asarray(emg, dtype=np.float64).reshape(-1, 8) if np.size(emg) else np.zeros((0, 8))
        self.emg_time = np.asarray(emg_time, dtype=np.float64).reshape(-1)
        self.robot = np.asarray(robot, dtype=np.float64).reshape(-1, 6) if np.size(robot) else np.zeros((0, 6))
        self.robot_time = np.asarray(robot_time, dtype=np.float64).reshape(-1)
        if self.emg.shape[0] != self.emg_time.size or self.robot.shape[0] != self.robot_time.size:
            raise RecordingFileError("sample and timestamp counts differ")
        self.markers = [(float(t), S.parse_marker(x)) for t, x in markers]
        self.commands = commands
        self.events = list(events)
        self.meta = dict(meta or {})
        self.emg_rate, self.rate = float(emg_rate), float(rate)
        self.emg_arrival, self.robot_arrival = emg_arrival, robot_arrival

    @property
    def emg_max(self) -> np.ndarray | None:
        m = self.meta.get("emg_max")
        return None if m is None else np.asarray(m, dtype=np.float64)

    def envelope(self, emg_max=None) -> np.ndarray:
        """The causal envelope of the whole EMG stream as a fraction of MVC, shape (N, 8)."""
        e_max = self.emg_max if emg_max is None else np.asarray(emg_max, dtype=np.float64)
        if e_max is None:
            raise ValueError("emg_max is needed (the recording does not store it): pass the MVC amplitudes")
        return CausalEnvelope(self.emg_rate, 8).process(self.emg) / e_max

    def segments(self) -> list[tuple[float, float, dict]]:
        """``(start, end, trial-start marker)`` per trial; the whole recording without markers."""
        starts = [(t, m) for t, m in self.markers if m.get("event") == "trial-start"]
        if not starts:
            return [(-math.inf, math.inf, {})]
        out = []
        for i, (t, m) in enumerate(starts):
            end = starts[i + 1][0] if i + 1 < len(starts) else math.inf
            out.append((t, end, m))
        return out

    def trials(self, emg_max=None, subject: str | None = None, condition: str = "A") -> TrialSet:
        """The recording as one `Trial` per ``trial-start`` marker (see the module docstring)."""
        env = self.envelope(emg_max)
        e_max = self.emg_max if emg_max is None else np.asarray(emg_max, dtype=np.float64)
        half_r, half_e = 0.5 / self.rate, 0.25 / self.emg_rate
        trials = []
        for i, (t0, t1, m) in enumerate(self.segments()):
            sel = np.flatnonzero((self.robot_time >= t0 - half_r * 0.5) & (self.robot_time < t1 - half_r * 0.5))
            if sel.size < 2:
                continue
            rt = self.robot_time[sel]
            grid = rt[0] + np.arange(sel.size) / self.rate
            if np.max(np.abs(rt - grid)) > 0.5 * half_r:
                raise ValueError(f"trial {i}: robot timestamps are not uniform at {self.rate:g} Hz (largest deviation {np.max(np.abs(rt - grid)) * 1e3:.3f} ms)")
            e0 = int(np.searchsorted(self.emg_time, rt[0] - half_e))
            e1 = int(np.searchsorted(self.emg_time, rt[-1] + half_e, side="right"))
            if e0 >= e1:
                raise ValueError(f"trial {i}: no EMG during its robot samples")
            paired = e0 + 2 * np.arange(sel.size)
            ok = paired < e1
            if not np.all(np.abs(self.emg_time[paired[ok]] - rt[ok]) <= half_e):
                j = int(np.flatnonzero(np.abs(self.emg_time[paired[ok]] - rt[ok]) > half_e)[0])
                raise ValueError(f"trial {i}: EMG sample {2 * j} is not paired with robot sample {j} (an EMG gap or drifting clocks near t = {rt[j]:.4f} s)")
            pressure_ref = None
            if self.commands is not None:
                c = self.commands
                pressure_ref = np.full((sel.size, 2), np.nan)
                idx = c["robot_index"].astype(np.int64)
                pos = np.searchsorted(sel, idx)
                hit = (idx >= 0) & (pos < sel.size)
                hit[hit] &= sel[pos[hit]] == idx[hit]
                pressure_ref[pos[hit]] = np.column_stack([c["u1"], c["u2"]])[hit]
            # The throw's outcome: an ``outcome`` marker (or, in version 1-2 files, the release marker).
            release = [mm for t, mm in self.markers if mm.get("event") in ("outcome", "release") and "scored" in mm and t0 <= t < t1]
            rel = release[0] if release else {}
            goal = m.get("goal")
            trials.append(
                Trial(
                    time=grid,
                    q=self.robot[sel, 0:2],
                    qd=self.robot[sel, 2:4],
                    rate=self.rate,
                    emg=self.emg[e0:e1],
                    envelope=env[e0:e1],
                    emg_max=e_max,
                    emg_rate=self.emg_rate,
                    goal=float(goal) if isinstance(goal, (int, float)) and goal > 0 else math.nan,
                    subject=str(m.get("subject", subject if subject is not None else self.meta.get("subject", ""))),
                    condition=str(m.get("condition", condition)),
                    channels=tuple(self.meta.get("emg_channels", S.EMG_CHANNELS)),
                    pressure=self.robot[sel, 4:6],
                    pressure_ref=pressure_ref,
                    miss=float(rel.get("miss", math.nan)) if rel.get("miss") is not None else math.nan,
                    scored=rel.get("scored"),
                )
            )
        return TrialSet(trials)

    def online_estimates(self) -> list[float]:
        """The controller's goal estimate in each trial (NaN where it made none).

        Trials are told apart by the loop's trial counter (it counts the ``trial-start``
        markers it acted on), so a marker that reached the loop a tick late still gives the
        estimate of its own trial.
        """
        if self.commands is None:
            raise ValueError("this recording has no command log")
        c = self.commands
        out = []
        has_markers = any(m.get("event") == "trial-start" for _, m in self.markers)
        for i, _ in enumerate(self.segments()):
            sel = np.isfinite(c["goal_estimate"]) & (c["robot_index"] >= 0)
            if has_markers:
                sel &= c["trial"] == i + 1
            out.append(float(c["goal_estimate"][sel][0]) if sel.any() else math.nan)
        return out


def load_recording(path, allow_incomplete: bool = False) -> Recording:
    """Read an HDF5 recording of `goalassist run --record`, on the loop's clock.

    The stamps of each stream are corrected by its recorded clock offsets
    (`clock_corrected`); the raw ones are kept in ``raw_times``.

    Parameters
    ----------
    path : str or os.PathLike
    allow_incomplete : bool
        Read a recording whose loop was killed or crashed (it never closed the file): what
        was flushed until then, up to one flush interval before the end. Its ``complete``
        is False. By default such a file is refused.

    Raises
    ------
    RecordingFileError
        Truncated or corrupt file (HDF5 or Fletcher-32 checksum error), another magic or
        version, a missing dataset, inconsistent row counts, or an incomplete file without
        `allow_incomplete`.
    FileNotFoundError
    """
    import h5py

    where = _path(path)
    if not os.path.exists(where):
        raise FileNotFoundError(where)
    try:
        try:
            f = h5py.File(where, "r")
        except OSError as e:
            if "already open for write" not in str(e):
                raise
            # A writer that was killed leaves the file marked open; SWMR readers may read it.
            f = h5py.File(where, "r", swmr=True)
        with f:
            fmt = f.attrs.get("format")
            if fmt != RECORDING_FORMAT:
                raise RecordingFileError(f"{where}: not a goalassist recording (format {fmt!r})")
            version = int(f.attrs.get("version", -1))
            if version not in (1, RECORDING_VERSION):
                raise RecordingFileError(f"{where}: recording version {version}; this build reads versions 1 and {RECORDING_VERSION}")
            meta = json.loads(f.attrs["meta"])
            get, complete = (_reader_v1 if version == 1 else _reader_v2)(f, where)
            if not complete and not allow_incomplete:
                raise RecordingFileError(
                    f"{where}: incomplete recording (the loop did not close it: killed or crashed); "
                    "load_recording(path, allow_incomplete=True) reads what it flushed until then"
                )
            data = {name: get(name) for name in DATASET_NAMES if version == 2 or not name.startswith(("clock/", "markers/arrival"))}
            columns = tuple(json.loads(f["commands/table"].attrs["columns"]))
    except RecordingFileError:
        raise
    except (OSError, KeyError, ValueError, TypeError) as e:
        raise RecordingFileError(f"{where}: truncated or corrupt recording ({type(e).__name__}: {e})") from None
    if columns != COMMAND_COLUMNS:
        raise RecordingFileError(f"{where}: unexpected command columns {columns}")
    text = lambda name: [x.decode() if isinstance(x, bytes) else str(x) for x in data[name]]  # noqa: E731
    clocks = {role: (data.get(f"clock/{role}/time", np.zeros(0)), data.get(f"clock/{role}/offset", np.zeros(0))) for role in CLOCK_ROLES}
    raw = {"emg": data["emg/time"], "robot": data["robot/time"], "markers": data["markers/time"]}
    try:
        emg_time = clock_corrected(raw["emg"], data["emg/arrival"], *clocks["emg"])
        robot_time = clock_corrected(raw["robot"], data["robot/arrival"], *clocks["robot"])
        marker_time = clock_corrected(raw["markers"], data.get("markers/arrival", np.full(raw["markers"].size, np.nan)), *clocks["markers"])
    except ValueError as e:
        raise RecordingFileError(f"{where}: bad clock offsets ({e})") from None
    table = data["commands/table"].reshape(-1, len(COMMAND_COLUMNS))
    commands = {name: table[:, i] for i, name in enumerate(COMMAND_COLUMNS)}
    streams = meta.get("streams", {})
    rec = Recording(
        data["emg/data"], emg_time, data["robot/data"], robot_time,
        markers=list(zip(marker_time.tolist(), text("markers/text"))),
        commands=commands,
        events=list(zip(data["events/time"].tolist(), text("events/kind"), text("events/text"))),
        meta=meta,
        emg_rate=streams.get("emg", {}).get("nominal_srate", S.EMG.rate),
        rate=streams.get("robot", {}).get("nominal_srate", S.ROBOT.rate),
        emg_arrival=data["emg/arrival"],
        robot_arrival=data["robot/arrival"],
    )
    rec.complete, rec.clock_offsets, rec.raw_times = bool(complete), clocks, raw
    return rec


def _reader_v1(f, where):
    """Version 1: written whole at the end; each dataset's ``rows`` attribute is its count."""

    def get(name):
        if name not in f:
            raise RecordingFileError(f"{where}: dataset {name} is missing")
        ds = f[name]
        data = ds[()]
        if int(ds.attrs.get("rows", -1)) != data.shape[0]:
            raise RecordingFileError(f"{where}: dataset {name} has {data.shape[0]} rows, the file says {ds.attrs.get('rows')}")
        return data

    return get, bool(f.attrs.get("complete", False))


def _reader_v2(f, where):
    """Version 2: appended at each flush; ``committed/rows`` says how many rows are valid."""
    if "committed/rows" not in f or "committed/complete" not in f:
        raise RecordingFileError(f"{where}: the commit record is missing")
    names = tuple(json.loads(f["committed/rows"].attrs["names"]))
    counts = f["committed/rows"][()]
    if names != DATASET_NAMES or counts.shape != (len(DATASET_NAMES),) or np.any(counts < 0):
        raise RecordingFileError(f"{where}: the commit record does not list this version's datasets")
    rows = dict(zip(names, (int(c) for c in counts)))
    group_rows: dict = {}
    for name in names:
        group = name.rsplit("/", 1)[0]
        first = group_rows.setdefault(group, (name, rows[name]))
        if rows[name] != first[1]:
            raise RecordingFileError(f"{where}: dataset {name} has {rows[name]} committed rows, {first[0]} has {first[1]}")

    def get(name):
        if name not in f:
            raise RecordingFileError(f"{where}: dataset {name} is missing")
        ds = f[name]
        if ds.shape[0] < rows[name]:
            raise RecordingFileError(f"{where}: dataset {name} has {ds.shape[0]} rows, {rows[name]} were committed")
        return ds[: rows[name]]

    return get, bool(f["committed/complete"][()])


def read_xdf(path, *, emg=S.EMG, robot=S.ROBOT, markers=S.MARKERS, command=S.COMMAND, emg_max=None) -> Recording:
    """Read a LabRecorder XDF file (via ``pyxdf``) holding the loop's streams.

    Streams are picked by name and type (`goalassist.streams`); pyxdf's clock
    synchronisation is applied, its de-jittering is not (the loop pairs samples by their
    stamped times). The command stream, if recorded, becomes ``commands`` with the pushed
    values only.

    Parameters
    ----------
    path : str or os.PathLike
    emg, robot, markers, command : StreamSpec
    emg_max : array_like, shape (8,) or None
        The MVC amplitudes (V), stored as ``meta["emg_max"]`` for `Recording.trials`.
    """
    import pyxdf

    where = _path(path)
    if not os.path.exists(where):
        raise FileNotFoundError(where)
    try:
        streams, header = pyxdf.load_xdf(where, dejitter_timestamps=False, synchronize_clocks=True)
    except Exception as e:  # pyxdf raises assorted errors on damaged files
        raise RecordingFileError(f"{where}: not a readable XDF file ({type(e).__name__}: {e})") from None

    def pick(spec, required=True):
        for s in streams:
            info = s["info"]
            if info["name"][0] == spec.name and info["type"][0] == spec.type:
                return s
        if required:
            have = [(s["info"]["name"][0], s["info"]["type"][0]) for s in streams]
            raise ValueError(f"{where}: no stream named '{spec.name}' of type '{spec.type}'; the file has {have}")
        return None

    e, r = pick(emg), pick(robot)
    for s, spec in ((e, emg), (r, robot)):
        n = int(s["info"]["channel_count"][0])
        if n != spec.n_channels:
            raise ValueError(f"{where}: stream '{spec.name}' has {n} channels; expected {spec.n_channels}")
    m = pick(markers, required=False) if markers is not None else None
    c = pick(command, required=False) if command is not None else None
    marker_list = [] if m is None else [(t, x[0]) for t, x in zip(m["time_stamps"], m["time_series"])]
    commands = None
    if c is not None and len(c["time_stamps"]):
        u = np.asarray(c["time_series"], dtype=np.float64)
        n = u.shape[0]
        commands = {k: np.full(n, np.nan) for k in COMMAND_COLUMNS}
        commands["push_time"], commands["u1"], commands["u2"] = np.asarray(c["time_stamps"]), u[:, 0], u[:, 1]
        commands["robot_index"] = np.full(n, -1.0)
    meta = {"source": "xdf", "header": {k: v[0] if isinstance(v, list) and v else v for k, v in header.get("info", {}).items()}}
    if emg_max is not None:
        meta["emg_max"] = np.asarray(emg_max, dtype=np.float64).tolist()
    return Recording(
        np.asarray(e["time_series"], dtype=np.float64), e["time_stamps"],
        np.asarray(r["time_series"], dtype=np.float64), r["time_stamps"],
        markers=marker_list, commands=commands, meta=meta,
        emg_rate=float(e["info"]["nominal_srate"][0]), rate=float(r["info"]["nominal_srate"][0]),
    )


#: The first bytes of each file kind `load_any_trials` reads.
_SIGNATURES = ((b"\x89HDF\r\n\x1a\n", "hdf5"), (b"XDF:", "xdf"), (b"PK", "npz"))


def file_kind(path) -> str:
    """``"hdf5"``, ``"xdf"`` or ``"npz"`` from the file's first bytes (its signature), not its
    name; anything else is ``"npz"``, whose reader says what is wrong with it."""
    with open(_path(path), "rb") as f:
        head = f.read(8)
    return next((kind for signature, kind in _SIGNATURES if head.startswith(signature)), "npz")


def load_any_trials(paths, emg_max=None) -> TrialSet:
    """The trials of every file in `paths`, whatever each is: a recording of ``goalassist run
    --record`` (HDF5, cut at its markers on the loop's clock), a LabRecorder XDF file or a trial
    file of `save_trials` (NPZ), told apart by their first bytes.

    Parameters
    ----------
    paths : str, os.PathLike or a sequence of them
    emg_max : array_like, shape (8,), optional
        The channels' MVC amplitudes (V) for recordings that do not store them.
    """
    if isinstance(paths, (str, os.PathLike)):
        paths = [paths]
    out = []
    for p in paths:
        kind = file_kind(p)
        if kind == "hdf5":
            out.extend(load_recording(p).trials(emg_max))
        elif kind == "xdf":
            out.extend(read_xdf(p, emg_max=emg_max).trials())
        else:
            out.extend(load_trials(p))
    return TrialSet(out)

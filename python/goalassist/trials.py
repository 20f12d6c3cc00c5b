"""Recorded throws: the `Trial` data model, `TrialSet`, their NPZ file format and a C3D importer.

A trial holds the joint kinematics sampled by the robot's encoders (``rate``, 1 kHz in the
simulated study) and the raw surface EMG (``emg_rate``, 2 kHz) and/or its %MVC envelope,
both starting at ``time[0]``, plus its labels: goal distance (m), subject, condition.

File format (``.npz``, version 1)
---------------------------------
A NumPy ``.npz`` archive written with ``numpy.savez_compressed`` and read with
``allow_pickle=False``. Keys:

``format``
    0-d str array, always ``"goalassist.trials"`` (the magic).
``version``
    0-d int64 array, `FORMAT_VERSION`; a reader refuses versions it does not know.
``meta``
    0-d str array: JSON list with one object per trial: ``goal``, ``subject``,
    ``condition``, ``rate``, ``emg_rate``, ``channels``, ``miss``, ``scored``,
    ``release_time`` and ``marker_time`` (null if unknown; absent in older files, read as
    unknown) and ``arrays`` (the names of the arrays stored for that trial).
``trial<i>.<name>``
    float64 arrays of trial ``i`` (0-based): always ``time``, ``q``, ``qd``; optionally
    ``emg``, ``envelope``, ``emg_max``, ``tau_human``, ``pressure``, ``pressure_ref``.

NaN samples round-trip as NaN. A truncated or corrupt archive, a wrong magic, an unknown
version or a missing key raise `TrialFileError` (a ``ValueError``) naming the problem.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from . import _validation as v

FORMAT_NAME = "goalassist.trials"
FORMAT_VERSION = 1

#: The sample rates a `Trial` accepts (Hz), for the kinematics and the EMG alike: from 1 Hz
#: to 1 MHz. Surface-EMG amplifiers sample at 1-20 kHz and encoders at up to a few tens of
#: kHz, so the range holds every real recording with room to spare, and keeps the sample
#: index arithmetic of the features (``time * rate``) exact in float64.
RATE_RANGE = (1.0, 1e6)

#: Arrays a trial may carry besides ``time``, ``q``, ``qd``.
OPTIONAL_ARRAYS = ("emg", "envelope", "emg_max", "tau_human", "pressure", "pressure_ref")


class TrialFileError(ValueError):
    """A trial file that cannot be read: truncated, corrupt, wrong magic or version, missing key."""


def _array(value, name: str, ndim: int) -> np.ndarray:
    try:
        kind = np.asarray(value).dtype.kind if not isinstance(value, np.ndarray) else value.dtype.kind
    except ValueError as e:  # a ragged nested sequence
        raise ValueError(f"{name} must be a rectangular array of real numbers ({e})") from None
    if kind not in "fiu":  # no silent casts of complex, bool, strings or objects
        raise v.ArgumentTypeError(f"{name} must be an array of real numbers, got dtype {np.asarray(value).dtype}")
    a = np.array(value, dtype=np.float64, order="C")
    if a.ndim != ndim:
        raise ValueError(f"{name} must be {ndim}-D, got shape {a.shape}")
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class Trial:
    """One throw (or a calibration recording).

    Arrays are float64, C-contiguous and read-only; NaN marks a lost sample (kept as is:
    the feature code refuses it with a clear error rather than guessing).

    Parameters
    ----------
    time : ndarray, shape (T,)
        Kinematic sample times (s), uniform at `rate`.
    q : ndarray, shape (T, 2)
        Joint angles ``[q1, q2]`` (rad): shoulder from the arm hanging down, positive
        forward; elbow relative to the upper arm, 0 straight, positive flexed.
    qd : ndarray, shape (T, 2)
        Joint velocities (rad/s).
    rate : float
        Kinematic sampling rate (Hz), within `RATE_RANGE` (1 Hz to 1 MHz).
    emg : ndarray, shape (T_emg, C) or None
        Raw EMG (V), sample ``j`` at ``time[0] + j / emg_rate``.
    envelope : ndarray, shape (T_emg, C) or None
        Causal EMG envelope as a fraction of MVC (1.0 = 100 %MVC), same sample times as
        `emg`. When present, the features use it as is.
    emg_max : ndarray, shape (C,) or None
        ``e_max`` (V) of the subject's MVC calibration; needed to use the raw `emg`.
    emg_rate : float
        EMG sampling rate (Hz), within `RATE_RANGE`.
    goal : float
        Intended throw distance (m); NaN for an unlabelled or calibration trial.
    subject : str
        Subject identifier.
    condition : str
        ``"NA"`` (robot worn, no assist), ``"A"`` (assisted), ``"MVC"`` (calibration) or
        any other label.
    channels : tuple of str or None
        EMG channel names, one per column; ``None`` gives ``EMG1 .. EMGC``.
    tau_human : ndarray, shape (T, 2) or None
        The wearer's own joint torques (N m), known in simulation only.
    pressure, pressure_ref : ndarray, shape (T, 2) or None
        Measured PAM pressures and the commands (MPa).
    miss : float
        Signed miss (m, + = long; `ball_flight`: the closest approach to the hoop centre); NaN if unknown.
    scored : bool or None
        Whether the ball went in; ``None`` if unknown.
    release_time : float
        When the ball left the hand (s, on `time`'s axis); NaN if unknown.
    marker_time : float
        When the fingertip tactile sensor's release marker reached the robot (s, on `time`'s
        axis; after the release by the sensor's delay, so it may lie past the last sample);
        NaN if unknown.
    """

    time: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    rate: float = 1000.0
    emg: np.ndarray | None = None
    envelope: np.ndarray | None = None
    emg_max: np.ndarray | None = None
    emg_rate: float = 2000.0
    goal: float = math.nan
    subject: str = ""
    condition: str = ""
    channels: tuple[str, ...] | None = None
    tau_human: np.ndarray | None = None
    pressure: np.ndarray | None = None
    pressure_ref: np.ndarray | None = None
    miss: float = math.nan
    scored: bool | None = None
    release_time: float = math.nan
    marker_time: float = math.nan

    def __post_init__(self):
        put = lambda name, value: object.__setattr__(self, name, value)  # noqa: E731 (frozen dataclass)
        put("rate", v.in_range(self.rate, "rate", *RATE_RANGE, "Hz"))
        put("emg_rate", v.in_range(self.emg_rate, "emg_rate", *RATE_RANGE, "Hz"))
        time = _array(self.time, "time", 1)
        if time.size == 0:
            raise ValueError("time must have at least one sample")
        if not np.all(np.isfinite(time)):
            raise ValueError("time must be finite")
        if time.size > 1 and not np.allclose(np.diff(time), 1.0 / self.rate, rtol=1e-6, atol=1e-9):
            raise ValueError(f"time must be uniform at rate = {self.rate:g} Hz")
        put("time", time)
        n = time.size
        for name in ("q", "qd", "tau_human", "pressure", "pressure_ref"):
            value = getattr(self, name)
            if value is None:
                if name in ("q", "qd"):
                    raise v.ArgumentTypeError(f"{name} must be an array of shape ({n}, 2), got None")
                continue
            a = _array(value, name, 2)
            if a.shape != (n, 2):
                raise ValueError(f"{name} must have shape ({n}, 2) to match time, got {a.shape}")
            put(name, a)
        n_channels = None
        for name in ("emg", "envelope"):
            value = getattr(self, name)
            if value is None:
                continue
            a = _array(value, name, 2)
            if n_channels is not None and a.shape != self.emg.shape:
                raise ValueError(f"envelope must have the shape of emg {self.emg.shape}, got {a.shape}")
            n_channels = a.shape[1]
            put(name, a)
        if self.emg_max is not None:
            e_max = _array(self.emg_max, "emg_max", 1)
            if n_channels is not None and e_max.shape != (n_channels,):
                raise ValueError(f"emg_max must have shape ({n_channels},), got {e_max.shape}")
            if not np.all(np.isfinite(e_max) & (e_max > 0)):
                raise ValueError("emg_max must be > 0 and finite on every channel")
            n_channels = e_max.size
            put("emg_max", e_max)
        if self.channels is None:
            if n_channels is not None:
                put("channels", tuple(f"EMG{i + 1}" for i in range(n_channels)))
        else:
            channels = tuple(str(c) for c in self.channels)
            if n_channels is not None and len(channels) != n_channels:
                raise ValueError(f"channels must name {n_channels} EMG columns, got {len(channels)}")
            put("channels", channels)
        goal = v.real(self.goal, "goal") if not (isinstance(self.goal, float) and math.isnan(self.goal)) else math.nan
        if not (math.isnan(goal) or goal > 0):
            raise ValueError(f"goal must be a distance > 0 m (or NaN for unlabelled), got {goal}")
        put("goal", goal)
        miss = self.miss
        if not (isinstance(miss, (float, np.floating)) and math.isnan(miss)):
            miss = v.real(miss, "miss")  # no silent casts: "0.1" or True is not a distance
        put("miss", float(miss))
        for name in ("release_time", "marker_time"):
            x = getattr(self, name)
            if not (isinstance(x, (float, np.floating)) and math.isnan(x)):
                x = v.real(x, name)
            put(name, float(x))
        if self.marker_time < self.release_time:
            raise ValueError(f"marker_time ({self.marker_time:g} s) must not come before release_time ({self.release_time:g} s)")
        if self.scored is not None:
            if not isinstance(self.scored, (bool, np.bool_)):
                raise ValueError(f"scored must be True, False or None, got {type(self.scored).__name__} {self.scored!r}")
            put("scored", bool(self.scored))
        put("subject", str(self.subject))
        put("condition", str(self.condition))

    @property
    def n_samples(self) -> int:
        return self.time.size

    @property
    def duration(self) -> float:
        """From the first to the last kinematic sample (s)."""
        return float(self.time[-1] - self.time[0])

    @property
    def emg_time(self) -> np.ndarray | None:
        """Sample times of `emg`/`envelope` (s), shape (T_emg,)."""
        a = self.envelope if self.envelope is not None else self.emg
        return None if a is None else self.time[0] + np.arange(a.shape[0]) / self.emg_rate

    def replace(self, **changes) -> Trial:
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)

    def equals(self, other: Trial) -> bool:
        """Field by field, arrays exactly (NaN equal to NaN)."""
        if not isinstance(other, Trial):
            return False
        for f in dataclasses.fields(self):
            a, b = getattr(self, f.name), getattr(other, f.name)
            if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
                if a is None or b is None or not np.array_equal(a, b, equal_nan=True):
                    return False
            elif isinstance(a, float) and isinstance(b, float):
                if not (a == b or (math.isnan(a) and math.isnan(b))):
                    return False
            elif a != b:
                return False
        return True


class TrialSet(Sequence):
    """An ordered, immutable collection of trials, saved and loaded as one file.

    Parameters
    ----------
    trials : iterable of Trial
    """

    def __init__(self, trials: Iterable[Trial] = ()):
        trials = tuple(v.sequence(trials, "trials", "Trial"))
        for i, t in enumerate(trials):
            if not isinstance(t, Trial):
                raise v.ArgumentTypeError(f"trials[{i}] must be a Trial, got {type(t).__name__}")
        self._trials = trials

    def __len__(self) -> int:
        return len(self._trials)

    def __getitem__(self, index):
        if isinstance(index, slice):
            return TrialSet(self._trials[index])
        return self._trials[index]

    def __repr__(self) -> str:
        return f"TrialSet({len(self)} trials, goals {sorted(set(self.goals[~np.isnan(self.goals)].tolist()))}, subjects {sorted(set(self.subjects))})"

    def __add__(self, other) -> TrialSet:
        return TrialSet((*self._trials, *TrialSet(other)._trials))

    @property
    def goals(self) -> np.ndarray:
        """Goal distance of each trial (m), shape (n,)."""
        return np.array([t.goal for t in self._trials], dtype=np.float64)

    @property
    def subjects(self) -> list[str]:
        return [t.subject for t in self._trials]

    @property
    def conditions(self) -> list[str]:
        return [t.condition for t in self._trials]

    def select(self, *, goal=None, subject=None, condition=None) -> TrialSet:
        """The trials matching every given label (goals compared to 1e-9 m)."""
        keep = []
        for t in self._trials:
            if goal is not None and not abs(t.goal - float(goal)) <= 1e-9:
                continue
            if subject is not None and t.subject != subject:
                continue
            if condition is not None and t.condition != condition:
                continue
            keep.append(t)
        return TrialSet(keep)

    def save(self, path) -> None:
        """Write the set in the version-1 NPZ format (see the module docstring)."""
        save_trials(path, self)

    @classmethod
    def load(cls, path) -> TrialSet:
        return load_trials(path)


def save_trials(path, trials: Iterable[Trial]) -> None:
    """Write trials in the version-1 NPZ format.

    Parameters
    ----------
    path : str or os.PathLike
        Written as given (NumPy appends ``.npz`` when the name lacks it).
    trials : iterable of Trial
    """
    path = v.path(path)
    trials = TrialSet(v.sequence(trials, "trials", "Trial"))
    arrays: dict[str, np.ndarray] = {}
    meta = []
    for i, t in enumerate(trials):
        names = ["time", "q", "qd", *(n for n in OPTIONAL_ARRAYS if getattr(t, n) is not None)]
        for name in names:
            arrays[f"trial{i}.{name}"] = getattr(t, name)
        meta.append(
            {
                "goal": None if math.isnan(t.goal) else t.goal,
                "subject": t.subject,
                "condition": t.condition,
                "rate": t.rate,
                "emg_rate": t.emg_rate,
                "channels": None if t.channels is None else list(t.channels),
                "miss": None if math.isnan(t.miss) else t.miss,
                "scored": t.scored,
                "release_time": None if math.isnan(t.release_time) else t.release_time,
                "marker_time": None if math.isnan(t.marker_time) else t.marker_time,
                "arrays": names,
            }
        )
    # repr of a float round-trips exactly through JSON, so the labels do too.
    np.savez_compressed(
        path,
        format=np.array(FORMAT_NAME),
        version=np.array(FORMAT_VERSION, dtype=np.int64),
        meta=np.array(json.dumps(meta)),
        **arrays,
    )


def load_trials(path) -> TrialSet:
    """Read a file written by `save_trials` (recordings of the live loop and XDF files:
    `goalassist.load_any_trials`, which reads all three).

    Raises
    ------
    TrialFileError
        Truncated or corrupt archive, wrong magic, unsupported version, missing key or
        inconsistent arrays; the message says which.
    """
    where = v.path(path)
    try:
        with np.load(where, allow_pickle=False) as npz:
            keys = set(npz.files)
            for key in ("format", "version", "meta"):
                if key not in keys:
                    raise TrialFileError(f"{where}: missing key '{key}' (not a goalassist trial file?)")
            for key, kinds in (("format", "U"), ("version", "iu"), ("meta", "U")):
                if npz[key].shape != () or npz[key].dtype.kind not in kinds:
                    raise TrialFileError(f"{where}: '{key}' must be a 0-d {'string' if kinds == 'U' else 'integer'} array, got dtype {npz[key].dtype} shape {npz[key].shape}")
            magic = str(npz["format"][()])
            if magic != FORMAT_NAME:
                raise TrialFileError(f"{where}: format is '{magic}', expected '{FORMAT_NAME}'")
            version = int(npz["version"][()])
            if version != FORMAT_VERSION:
                raise TrialFileError(f"{where}: unsupported trial file version {version} (this reader supports {FORMAT_VERSION})")
            try:
                meta = json.loads(str(npz["meta"][()]))
            except json.JSONDecodeError as e:
                raise TrialFileError(f"{where}: meta is not valid JSON ({e})") from None
            if not isinstance(meta, list):
                raise TrialFileError(f"{where}: meta must be a JSON list of trials")
            trials = []
            for i, m in enumerate(meta):
                _check_meta(m, i, where)
                fields = {}
                for name in m["arrays"]:
                    key = f"trial{i}.{name}"
                    if key not in keys:
                        raise TrialFileError(f"{where}: missing key '{key}'")
                    fields[name] = npz[key]
                try:
                    trials.append(
                        Trial(
                            **fields,
                            rate=m["rate"],
                            emg_rate=m["emg_rate"],
                            goal=math.nan if m["goal"] is None else m["goal"],
                            subject=m["subject"],
                            condition=m["condition"],
                            channels=m["channels"],
                            miss=math.nan if m["miss"] is None else m["miss"],
                            scored=m["scored"],
                            # files written before these fields load with them unknown
                            release_time=_optional_time(m, "release_time"),
                            marker_time=_optional_time(m, "marker_time"),
                        )
                    )
                except (TypeError, ValueError, KeyError) as e:
                    raise TrialFileError(f"{where}: trial {i} is inconsistent: {e}") from None
    except TrialFileError:
        raise
    except FileNotFoundError:
        raise
    except Exception as e:  # crafted content (a bad .npy header raises TokenError, NotImplementedError, ...)
        raise TrialFileError(f"{where}: truncated or corrupt trial file ({type(e).__name__}: {e}); a recording (HDF5, XDF) is read by goalassist.load_any_trials") from None
    return TrialSet(trials)


_META_TYPES = {
    "arrays": (list,),
    "rate": (int, float),
    "emg_rate": (int, float),
    "goal": (int, float, type(None)),
    "miss": (int, float, type(None)),
    "subject": (str,),
    "condition": (str,),
    "channels": (list, type(None)),
    "scored": (bool, type(None)),
}


#: Metadata keys of later writers; a file without them loads with NaN.
_OPTIONAL_META_TYPES = {"release_time": (int, float, type(None)), "marker_time": (int, float, type(None))}


def _optional_time(m: dict, key: str) -> float:
    x = m.get(key)
    return math.nan if x is None else x


def _check_meta(m, i: int, where: str) -> None:
    """Strict JSON types for trial `i`'s metadata: no silent casts (``"yes"`` is not a bool,
    ``true`` is not a rate)."""
    if not isinstance(m, dict):
        raise TrialFileError(f"{where}: meta[{i}] must be a JSON object, got {type(m).__name__}")
    for key, types in _META_TYPES.items():
        if key not in m:
            raise TrialFileError(f"{where}: meta[{i}] is missing '{key}'")
        value = m[key]
        if not isinstance(value, types) or (isinstance(value, bool) and bool not in types):
            raise TrialFileError(f"{where}: meta[{i}]['{key}'] has type {type(value).__name__}, expected {' or '.join(t.__name__ for t in types)}")
    for key, types in _OPTIONAL_META_TYPES.items():
        value = m.get(key)
        if not isinstance(value, types) or isinstance(value, bool):
            raise TrialFileError(f"{where}: meta[{i}]['{key}'] has type {type(value).__name__}, expected {' or '.join(t.__name__ for t in types)}")
    for key in ("arrays", "channels"):
        if m[key] is not None and not all(isinstance(v, str) for v in m[key]):
            raise TrialFileError(f"{where}: meta[{i}]['{key}'] must be a list of strings")


# --- C3D import -------------------------------------------------------------------------

_EMG_UNIT_SCALE = {"v": 1.0, "": 1.0, "mv": 1e-3, "uv": 1e-6, "µv": 1e-6, "μv": 1e-6}


def read_c3d(path, mapping: Mapping, *, goal: float = math.nan, subject: str = "", condition: str = "", angle_unit: str = "deg", emg_max=None) -> Trial:
    """Import one throw from a C3D file (via ``ezc3d``).

    Parameters
    ----------
    path : str or os.PathLike
    mapping : mapping
        Which C3D labels hold what:

        ``"emg"``: sequence of the analog labels of the EMG channels, in channel order;
        ``"q1"``, ``"q2"``: a point label and component ``(label, axis)`` with axis 0, 1
        or 2 (a bare label means axis 0), or an analog label;
        ``"qd1"``, ``"qd2"`` (optional): the same for velocities. Without them the
        velocities are the causal backward difference of the angles (``qd[0] = 0``), as
        an encoder-differencing controller would compute them.

        Labels are looked up in the point labels first, then the analog labels. Angles
        and velocities must all come from points or all from analogs; their rate is the
        trial's `rate`, the analog rate is `emg_rate`.
    goal : float
        Throw distance (m) of this recording, NaN if unknown.
    subject, condition : str
    angle_unit : {"deg", "rad"}
        Unit of the stored angles (and velocities per second); Vicon model outputs use
        degrees.
    emg_max : array_like, shape (C,) or None
        ``e_max`` of the subject's MVC calibration, stored with the trial.

    Returns
    -------
    Trial
        EMG in volts (``ANALOG:UNITS`` of V, mV or uV converted), angles in rad.
    """
    import ezc3d  # optional dependency, needed only here

    if not isinstance(mapping, Mapping):
        raise ValueError(f"mapping must be a mapping of names, got {type(mapping).__name__}")
    unknown = sorted(set(mapping) - {"emg", "q1", "q2", "qd1", "qd2"})
    if unknown:
        raise ValueError(f"mapping has unknown key(s) {unknown}; allowed: emg, q1, q2, qd1, qd2")
    for key in ("emg", "q1", "q2"):
        if key not in mapping:
            raise ValueError(f"mapping must give '{key}'")
    if angle_unit not in ("deg", "rad"):
        raise ValueError(f"angle_unit must be 'deg' or 'rad', got {angle_unit!r}")
    emg_labels = mapping["emg"]
    if isinstance(emg_labels, str) or not isinstance(emg_labels, Sequence) or len(emg_labels) == 0:
        raise ValueError("mapping['emg'] must be a non-empty sequence of analog labels")

    where = os.fspath(path)
    if not os.path.exists(where):
        raise FileNotFoundError(where)
    try:
        c3d = ezc3d.c3d(where)
    except Exception as e:  # ezc3d raises RuntimeError/IOError variants for bad files
        raise TrialFileError(f"{where}: not a readable C3D file ({e})") from None
    params = c3d["parameters"]
    point_labels = [s.strip() for s in params["POINT"]["LABELS"]["value"]]
    analog_labels = [s.strip() for s in params["ANALOG"]["LABELS"]["value"]] if "ANALOG" in params else []
    points = c3d["data"]["points"]  # (4, n_points, n_frames)
    analogs = c3d["data"]["analogs"]  # (1, n_analogs, n_analog_frames)
    point_rate = float(params["POINT"]["RATE"]["value"][0])
    analog_rate = float(params["ANALOG"]["RATE"]["value"][0]) if analog_labels else math.nan
    first_frame = int(c3d["header"]["points"]["first_frame"])

    emg_columns = []
    for i, label in enumerate(emg_labels):
        if label not in analog_labels:
            raise ValueError(f"mapping['emg'][{i}] = {label!r} is not an analog label of {where}; available: {analog_labels}")
        emg_columns.append(analog_labels.index(label))
    units = params["ANALOG"]["UNITS"]["value"] if "UNITS" in params["ANALOG"] else []
    scales = []
    for col in emg_columns:
        unit = units[col].strip().lower() if col < len(units) else ""
        if unit not in _EMG_UNIT_SCALE:
            raise ValueError(f"EMG channel {analog_labels[col]!r} has unit {units[col]!r}; expected V, mV or uV")
        scales.append(_EMG_UNIT_SCALE[unit])
    emg = analogs[0, emg_columns, :].T * np.asarray(scales)

    def signal(key):
        spec = mapping[key]
        label, axis = (spec, 0) if isinstance(spec, str) else tuple(spec)
        if label in point_labels:
            if axis not in (0, 1, 2):
                raise ValueError(f"mapping[{key!r}] axis must be 0, 1 or 2, got {axis!r}")
            return "point", points[axis, point_labels.index(label), :]
        if label in analog_labels:
            return "analog", analogs[0, analog_labels.index(label), :]
        raise ValueError(f"mapping[{key!r}] = {label!r} is neither a point nor an analog label of {where}; points: {point_labels}, analogs: {analog_labels}")

    kin_keys = [k for k in ("q1", "q2", "qd1", "qd2") if k in mapping]
    if ("qd1" in mapping) != ("qd2" in mapping):
        raise ValueError("mapping must give both 'qd1' and 'qd2' or neither")
    sources = {k: signal(k) for k in kin_keys}
    kinds = {kind for kind, _ in sources.values()}
    if len(kinds) != 1:
        raise ValueError("mapping: angles and velocities must all be point data or all analog channels")
    kind = kinds.pop()
    rate = point_rate if kind == "point" else analog_rate
    to_rad = math.pi / 180.0 if angle_unit == "deg" else 1.0
    q = np.column_stack([sources["q1"][1], sources["q2"][1]]) * to_rad
    if "qd1" in sources:
        qd = np.column_stack([sources["qd1"][1], sources["qd2"][1]]) * to_rad
    else:
        qd = np.zeros_like(q)
        qd[1:] = np.diff(q, axis=0) * rate
    time = first_frame / point_rate + np.arange(q.shape[0]) / rate
    return Trial(
        time=time,
        q=q,
        qd=qd,
        rate=rate,
        emg=emg,
        emg_max=emg_max,
        emg_rate=analog_rate,
        goal=goal,
        subject=subject,
        condition=condition,
        channels=tuple(emg_labels),
    )

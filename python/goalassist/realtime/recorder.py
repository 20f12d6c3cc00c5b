"""The live loop's recorder: everything it receives and sends, appended to an HDF5 file
(the layout of `goalassist.recordings`) between two ticks.

Incremental writing and what a crash loses
------------------------------------------
The loop hands every sample to the `Recorder`, which keeps them in memory for at most
``flush_every`` seconds (`FLUSH_EVERY` = 1 s) and then appends them to the datasets
(resizable, chunked), between two ticks. The file is opened in HDF5's single-writer /
multiple-reader (SWMR) mode, whose writes keep the file's structure valid on disk at every
moment, so a loop killed at any time (``kill -9``, a power cut after the OS wrote its cache)
leaves a readable file that ends at its last flush: at most the last second is lost.

Each flush ends by writing ``committed/rows``, the row count of every dataset (their names in
its ``names`` attribute), and ``committed/complete``, 1 once the loop closed the file. A
reader trusts only the committed rows: rows appended by a flush that was cut short are
ignored, and every dataset of one group (e.g. ``emg/*``) must have the same committed count.
"""

from __future__ import annotations

import json
import math
import os

import numpy as np

from .._validation import path as _path
from ..recordings import CLOCK_ROLES, COMMAND_COLUMNS, DATASET_NAMES, DATASETS, RECORDING_FORMAT, RECORDING_VERSION

#: Seconds of data the recorder holds in memory before appending it to the file.
FLUSH_EVERY = 1.0


class _Table:
    """A growable float64 table (rows appended, capacity doubled), emptied after each flush."""

    def __init__(self, width: int, capacity: int = 4096):
        self.a = np.empty((capacity, width))
        self.n = 0

    def _room(self, k: int) -> None:
        if self.n + k > self.a.shape[0]:
            grown = np.empty((max(2 * self.a.shape[0], self.n + k), self.a.shape[1]))
            grown[: self.n] = self.a[: self.n]
            self.a = grown

    def extend(self, rows: np.ndarray) -> None:
        k = rows.shape[0]
        self._room(k)
        self.a[self.n : self.n + k] = rows
        self.n += k

    def row(self, values) -> None:
        self._room(1)
        self.a[self.n] = values
        self.n += 1

    @property
    def data(self) -> np.ndarray:
        return self.a[: self.n]


class Recorder:
    """Writes everything the loop receives and sends to an HDF5 file, flushed incrementally.

    Samples are kept in memory until the next `flush` (the loop calls `maybe_flush` between
    ticks, which flushes every `flush_every` seconds) and `close` (on stop, Ctrl-C or
    SIGTERM) flushes the rest and marks the file complete. The file is created at the first
    flush, so the stream descriptions the loop adds while connecting are in its ``meta``.

    Parameters
    ----------
    path : str or os.PathLike
    meta : dict
        JSON-serialisable description stored in the ``meta`` attribute.
    flush_every : float
        Seconds between flushes (default `FLUSH_EVERY`): what a crash can lose at most.
    """

    def __init__(self, path, meta: dict | None = None, flush_every: float = FLUSH_EVERY):
        self.path = _path(path)
        self.meta = dict(meta or {})
        self.meta.setdefault("streams", {})
        self.flush_every = float(flush_every)
        if not self.flush_every > 0:
            raise ValueError(f"flush_every must be > 0 s, got {flush_every}")
        self._emg = _Table(10, 1 << 13)
        self._robot = _Table(8, 1 << 12)
        self._cmd = _Table(len(COMMAND_COLUMNS), 1 << 12)
        self._markers: list = []
        self._events: list = []
        self._clock: dict = {role: [] for role in CLOCK_ROLES}
        self._f = None
        self._cycle: list | None = None  # the datasets a flush in progress still has to append
        self._written: dict = {}
        self._last_flush = -math.inf
        self.rows = dict.fromkeys(DATASET_NAMES, 0)  # committed rows per dataset
        self.flushes = 0
        # Fail now, not after an hour of recording, if the file cannot be written.
        with open(self.path + ".tmp", "wb"):
            pass
        os.remove(self.path + ".tmp")

    def stream_info(self, role: str, info) -> None:
        self.meta["streams"][role] = {
            "name": info.name(),
            "type": info.type(),
            "channel_count": info.channel_count(),
            "nominal_srate": info.nominal_srate(),
            "source_id": info.source_id(),
            "hostname": info.hostname(),
        }

    def emg(self, data, ts, arrival: float) -> None:
        n = len(ts)
        rows = np.empty((n, 10))
        rows[:, :8] = data[:n]
        rows[:, 8] = ts
        rows[:, 9] = arrival
        self._emg.extend(rows)

    def robot(self, data, ts, arrival: float) -> None:
        n = len(ts)
        rows = np.empty((n, 8))
        rows[:, :6] = data[:n]
        rows[:, 6] = ts
        rows[:, 7] = arrival
        self._robot.extend(rows)

    def marker(self, ts: float, text: str, arrival: float = math.nan) -> None:
        """A marker with its stamp and local arrival (NaN: unknown, its stamp is used)."""
        self._markers.append((float(ts), float(arrival), str(text)))

    def event(self, ts: float, kind: str, text: str) -> None:
        self._events.append((float(ts), kind, text))

    def clock(self, role: str, local_time: float, offset: float) -> None:
        """An inlet's clock offset (s, `StreamInlet.time_correction`) measured at `local_time`."""
        if role not in self._clock:
            raise ValueError(f"role must be one of {CLOCK_ROLES}, got {role!r}")
        self._clock[role].append((float(local_time), float(offset)))

    def command(self, push_time, u, robot_ts, robot_index, emg_index, emg_ts, emg_arrival, goal, phase, trial) -> None:
        self._cmd.row((push_time, u[0], u[1], robot_ts, robot_index, emg_index, emg_ts, emg_arrival, goal, phase, trial))

    # --- writing ------------------------------------------------------------------------

    def _create(self) -> None:
        import h5py

        f = h5py.File(self.path, "w", libver="latest")
        f.attrs["format"] = RECORDING_FORMAT
        f.attrs["version"] = RECORDING_VERSION
        f.attrs["meta"] = json.dumps(self.meta)
        for name, shape, kind, chunk in DATASETS:
            dtype = h5py.string_dtype() if kind == "s" else np.float64
            f.create_dataset(name, shape=(0, *shape), maxshape=(None, *shape), dtype=dtype, chunks=(chunk, *shape), fletcher32=kind == "f")
        f["commands/table"].attrs["columns"] = json.dumps(COMMAND_COLUMNS)
        f.create_dataset("committed/rows", data=np.zeros(len(DATASET_NAMES), dtype=np.int64))
        f["committed/rows"].attrs["names"] = json.dumps(DATASET_NAMES)
        f.create_dataset("committed/complete", data=np.int8(0))
        f.swmr_mode = True  # from here on the file stays readable whatever happens to this process
        self._f = f

    def _pending(self):
        e, r, c = self._emg.data, self._robot.data, self._cmd.data
        m, ev = self._markers, self._events
        yield "emg/data", e[:, :8]
        yield "emg/time", e[:, 8]
        yield "emg/arrival", e[:, 9]
        yield "robot/data", r[:, :6]
        yield "robot/time", r[:, 6]
        yield "robot/arrival", r[:, 7]
        yield "markers/time", [x[0] for x in m]
        yield "markers/arrival", [x[1] for x in m]
        yield "markers/text", [x[2] for x in m]
        yield "commands/table", c
        yield "events/time", [x[0] for x in ev]
        yield "events/kind", [x[1] for x in ev]
        yield "events/text", [x[2] for x in ev]
        for role in CLOCK_ROLES:
            yield f"clock/{role}/time", [x[0] for x in self._clock[role]]
            yield f"clock/{role}/offset", [x[1] for x in self._clock[role]]

    def _snapshot(self) -> list:
        """The pending rows of every dataset (copies), and the buffers emptied."""
        parts = [(name, np.array(rows, dtype=object) if isinstance(rows, list) and name.endswith(("text", "kind")) else np.array(rows, dtype=np.float64))
                 for name, rows in self._pending()]
        self._emg.n = self._robot.n = self._cmd.n = 0
        self._markers.clear()
        self._events.clear()
        for role in CLOCK_ROLES:
            self._clock[role].clear()
        return [(name, rows) for name, rows in parts if len(rows)]

    def _append(self, name: str, rows: np.ndarray) -> None:
        ds = self._f[name]
        n0 = ds.shape[0]
        ds.resize(n0 + len(rows), axis=0)
        ds[n0:] = rows
        self._written[name] = n0 + len(rows)

    def _commit(self, complete: bool) -> None:
        self.rows.update(self._written)
        self._f["committed/rows"][...] = np.array([self.rows[n] for n in DATASET_NAMES], dtype=np.int64)
        self._f["committed/complete"][()] = np.int8(1 if complete else 0)
        self._f.flush()
        self.flushes += 1

    def flush(self, complete: bool = False) -> None:
        """Append everything received since the last flush, then commit the row counts."""
        if self._f is None:
            self._create()
        for name, rows in self._cycle or ():  # finish a flush that `maybe_flush` began
            self._append(name, rows)
        self._cycle = None
        for name, rows in self._snapshot():
            self._append(name, rows)
        self._commit(complete)

    def maybe_flush(self, now: float) -> bool:
        """Called by the loop between ticks: a flush every `flush_every` seconds, in steps.

        A flush takes a snapshot of the buffers, then appends one dataset per call (each a
        fraction of a millisecond) and commits at the last step, so no tick waits for a
        whole flush. Returns True when a step was done.
        """
        if self._cycle:
            self._append(*self._cycle.pop(0))
            return True
        if self._cycle is not None:  # every dataset appended: commit
            self._cycle = None
            self._commit(False)
            return True
        if now - self._last_flush < self.flush_every:
            return False
        self._last_flush = now
        if self._f is None:  # the first call creates the file
            self._create()
            self._commit(False)
            return True
        self._cycle = self._snapshot()
        return True

    def close(self) -> str:
        """Flush the rest, mark the file complete and close it; returns its path."""
        if self._f is not None and not self._f.id.valid:
            return self.path
        self.flush(complete=True)
        self._f.close()
        return self.path

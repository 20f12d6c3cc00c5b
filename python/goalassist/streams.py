"""The stream layout of the assist loop on the Lab Streaming Layer (LSL).

Four streams, found by name and type (both configurable):

* EMG in: ``goalassist-emg``, type ``EMG``, 8 raw channels in the order of
  `EMG_CHANNELS` (the muscles of `goalassist.wearer.MUSCLES`), V, 2000 Hz;
* robot in: ``goalassist-robot``, type ``RobotState``, ``q1 q2 qd1 qd2 p1 p2`` in rad,
  rad/s and MPa, 1000 Hz;
* command out: ``goalassist-command``, type ``Command``, ``p1_ref p2_ref`` in MPa, one
  sample per robot sample, always within 0-0.8 MPa;
* markers in (optional): ``goalassist-markers``, type ``Markers``, one JSON string per
  event, irregular.

Joint convention: ``q1`` shoulder flexion, ``q2`` elbow flexion (rad), ``qd`` their
velocities (rad/s), ``p1, p2`` the measured PAM pressures (MPa gauge). Timestamps are LSL
seconds (``pylsl.local_clock``) of acquisition. Markers are JSON objects with an
``"event"`` key: ``trial-start`` (with ``goal`` in m, optional ``k``, ``condition``,
``subject``), ``release`` (optional ``scored``, ``miss``) and ``session-end``.
"""

from __future__ import annotations

import json
from dataclasses import dataclass

#: EMG channel labels of the simulated wearer (and the default channel order of a real amplifier).
EMG_CHANNELS = ("AD", "PD", "PMC", "BBL", "TBL", "BRA", "BRD", "TBLat")
ROBOT_CHANNELS = ("q1", "q2", "qd1", "qd2", "p1", "p2")
ROBOT_UNITS = ("rad", "rad", "rad/s", "rad/s", "MPa", "MPa")
COMMAND_CHANNELS = ("p1_ref", "p2_ref")


@dataclass(frozen=True)
class StreamSpec:
    """What the loop expects of one stream: LSL name and type, channels, units, rate (Hz, 0 = irregular)."""

    name: str
    type: str
    channels: tuple[str, ...]
    units: tuple[str, ...]
    rate: float

    @property
    def n_channels(self) -> int:
        return len(self.channels)

    def predicate(self) -> str:
        """XPath predicate for ``pylsl.resolve_bypred``."""
        return f"name='{self.name}' and type='{self.type}'"

    def info(self, source_id: str = ""):
        """A ``pylsl.StreamInfo`` with the channel labels and units in its description."""
        import pylsl

        fmt = pylsl.cf_string if self.rate == 0 else pylsl.cf_double64
        info = pylsl.StreamInfo(self.name, self.type, self.n_channels, self.rate, fmt, source_id or self.name)
        chans = info.desc().append_child("channels")
        for label, unit in zip(self.channels, self.units):
            ch = chans.append_child("channel")
            ch.append_child_value("label", label)
            ch.append_child_value("unit", unit)
        return info

    def renamed(self, name: str | None = None, type: str | None = None) -> "StreamSpec":
        return StreamSpec(name or self.name, type or self.type, self.channels, self.units, self.rate)


EMG = StreamSpec("goalassist-emg", "EMG", EMG_CHANNELS, ("V",) * 8, 2000.0)
ROBOT = StreamSpec("goalassist-robot", "RobotState", ROBOT_CHANNELS, ROBOT_UNITS, 1000.0)
COMMAND = StreamSpec("goalassist-command", "Command", COMMAND_CHANNELS, ("MPa", "MPa"), 1000.0)
MARKERS = StreamSpec("goalassist-markers", "Markers", ("event",), ("",), 0.0)


def marker(event: str, **fields) -> str:
    """A marker string: ``{"event": event, **fields}`` as JSON."""
    return json.dumps({"event": event, **fields})


def parse_marker(text) -> dict:
    """The marker's dict; a string that is not a JSON object gives ``{"event": text}``."""
    if isinstance(text, bytes):
        text = text.decode("utf-8", "replace")
    try:
        d = json.loads(text)
    except (TypeError, ValueError):
        return {"event": str(text)}
    return d if isinstance(d, dict) and "event" in d else {"event": str(text)}


def request_realtime(priority: int = 50) -> str:
    """Put the calling thread under ``SCHED_FIFO`` at `priority` (Linux; needs root or
    CAP_SYS_NICE). Returns what happened, for the log; never raises."""
    import os

    if not hasattr(os, "sched_setscheduler"):
        return "real-time scheduling is not available on this system; running at normal priority"
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(int(priority)))
    except (OSError, ValueError) as e:
        return f"could not get SCHED_FIFO priority {priority} ({e}); running at normal priority"
    return f"running under SCHED_FIFO priority {priority}"


def normal_priority() -> None:
    """Back to the normal scheduler for the calling thread (worker threads of a real-time process)."""
    import os

    if hasattr(os, "sched_setscheduler"):
        try:
            os.sched_setscheduler(0, os.SCHED_OTHER, os.sched_param(0))
        except OSError:
            pass


def lowest_realtime_priority() -> None:
    """For a worker thread of a real-time process that shares the GIL with the loop:
    ``SCHED_FIFO`` priority 1 if the thread inherited ``SCHED_FIFO`` (so ordinary processes
    cannot preempt it while it holds the GIL the loop waits for, and the loop, at its higher
    priority, still preempts it), else unchanged."""
    import os

    if hasattr(os, "sched_getscheduler") and os.sched_getscheduler(0) == os.SCHED_FIFO:
        try:
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(1))
        except OSError:
            pass

"""The live loop's safety chain, each link testable on its own: `safe_command`, the last clamp
of every command pushed (0 to the PAMs' 0.8 MPa limit, non-finite entries vented), and
`SampleGuard`, which judges each incoming sample against `Limits` and its stream's clock
(a fault is the first problem it names), and `layout_problem`, the start-up check of a
stream's layout."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._core import PRESSURE_MAX

#: The vent pressure (MPa gauge): the lower end of every command.
P_MIN = 0.0


def safe_command(u) -> np.ndarray:
    """``u`` as a (2,) float array inside [0, 0.8] MPa; non-finite entries become 0 (vent)."""
    a = np.asarray(u, dtype=np.float64).reshape(2)
    a = np.where(np.isfinite(a), a, 0.0)
    return np.clip(a, P_MIN, PRESSURE_MAX)


@dataclass(frozen=True)
class Limits:
    """Plausible ranges of the inputs; a sample outside them is a fault.

    Attributes
    ----------
    emg : float
        Largest absolute raw EMG (V); surface EMG is a few mV, amplifier ranges are +-5 to 100 mV.
    q : float
        Largest absolute joint angle (rad).
    qd : float
        Largest absolute joint velocity (rad/s); fast throws reach about 15 rad/s.
    pressure : (float, float)
        Measured PAM pressure range (MPa gauge); the sensors read slightly below 0 at rest.
    """

    emg: float = 0.1
    q: float = 2 * math.pi
    qd: float = 50.0
    pressure: tuple[float, float] = (-0.05, 1.0)


class SampleGuard:
    """The watchdog's sample checks: finite, inside `Limits`, and stamped after the previous
    sample of its stream (the sender's raw stamps, which a clock-offset update cannot move).

    Parameters
    ----------
    limits : Limits
    channels : dict
        ``{"emg": names, "robot": names}``, for the messages.
    """

    def __init__(self, limits: Limits, channels: dict):
        if not all(math.isfinite(v) for v in (limits.emg, limits.q, limits.qd, *limits.pressure)):
            raise ValueError(f"limits must be finite, got {limits}")
        self.limits, self.channels = limits, channels
        # Each channel's plausible range, for the vectorised check of a chunk.
        p_lo, p_hi = limits.pressure
        q, qd = limits.q, limits.qd
        self._bounds = {
            "emg": (np.full(8, -limits.emg), np.full(8, limits.emg)),
            "robot": (np.array([-q, -q, -qd, -qd, p_lo, p_lo]), np.array([q, q, qd, qd, p_hi, p_hi])),
        }
        self.restart()

    def restart(self) -> None:
        """Forget the streams' last stamps (a new session or a re-arm)."""
        self.last_ts = {"emg": -math.inf, "robot": -math.inf}

    def check_chunk(self, role: str, data: np.ndarray, ts) -> str | None:
        """The first problem in a chunk of samples (`check`'s message), or None.

        A chunk of good samples, by far the common case, is judged by one vectorised test;
        only a chunk with a problem is walked sample by sample, for the first message."""
        lo, hi = self._bounds[role]
        if ts[0] > self.last_ts[role] and np.all((data >= lo) & (data <= hi)) and (len(ts) == 1 or np.all(np.diff(ts) > 0)):
            self.last_ts[role] = float(ts[-1])
            return None
        for k in range(len(ts)):
            problem = self.check(role, data[k], float(ts[k]))
            if problem:
                return problem
        return None

    def check(self, role: str, x: np.ndarray, ts: float) -> str | None:
        """A problem with one sample (`ts`: the sender's raw stamp, which must increase), or None."""
        lim = self.limits
        if not ts > self.last_ts[role]:
            what = "stalled (repeated)" if ts == self.last_ts[role] else "went backwards"
            return f"{role} timestamps {what}: {ts:.6f} s after {self.last_ts[role]:.6f} s"
        self.last_ts[role] = ts
        names = self.channels[role]
        bad = ~np.isfinite(x)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            return f"{role} channel {names[i]} is not finite ({x[i]}) at t = {ts:.6f} s"
        if role == "emg":
            over = np.abs(x) > lim.emg
            rng = f"|x| <= {lim.emg:g} V"
        else:
            over = np.r_[np.abs(x[0:2]) > lim.q, np.abs(x[2:4]) > lim.qd, (x[4:6] < lim.pressure[0]) | (x[4:6] > lim.pressure[1])]
            rng = f"|q| <= {lim.q:.3g} rad, |qd| <= {lim.qd:g} rad/s, p in [{lim.pressure[0]:g}, {lim.pressure[1]:g}] MPa"
        if over.any():
            i = int(np.flatnonzero(over)[0])
            return f"{role} channel {names[i]} = {x[i]:.6g} is out of range ({rng}) at t = {ts:.6f} s"
        return None


def layout_problem(role: str, spec, info, rate_tolerance: float) -> str | None:
    """Why the stream `info` (a ``pylsl.StreamInfo``) does not match its `StreamSpec`: its
    channel count, or a nominal rate more than `rate_tolerance` (a fraction) off; else None."""
    n, rate = info.channel_count(), info.nominal_srate()
    if n != spec.n_channels:
        return f"{role} stream '{info.name()}' has {n} channels; expected {spec.n_channels} ({', '.join(spec.channels)})"
    if abs(rate - spec.rate) > rate_tolerance * spec.rate:
        return f"{role} stream '{info.name()}' has a nominal rate of {rate:g} Hz; expected {spec.rate:g} Hz"
    return None

"""`stream-wearer`: a hardware stand-in publishing a simulated wearer in the exoskeleton on LSL.

Each 1 ms tick (its own clock: it sleeps until the absolute deadline ``t0 + g / 1 kHz`` on
``pylsl.local_clock``, so lateness never accumulates into drift): take the newest command received on
the command stream (0 MPa until the first), apply it to the wearer's `ThrowRun` (the
plant integrates it over the tick), and publish the new sensor sample with acquisition
time ``T_g = t0 + g / 1 kHz``: the raw EMG samples new at that tick (2 kHz, stamped
``T_g - 0.5 ms`` and ``T_g``) and the robot state ``q1 q2 qd1 qd2 p1 p2``. Throws follow
one another on the schedule, each after ``rest`` s (at least; longer while the next
throw is being planned, in a worker thread) of rest: the arm held still at the start
posture, 0 MPa measured, EMG at the resting tone plus amplifier noise (distances cycled,
``throws`` per distance); a
``trial-start`` marker (goal, k, subject) precedes each and ``session-end`` closes the session.

The release: the wearer lets the ball go when its throw is done (`ThrowRun.done`); a
fingertip tactile sensor, as in the paper's set-up, reports it after the wearer's own
``tactile_delay_ms`` (`ThrowRun.marker_tick`: the same delay as in the simulated study; a
``release`` marker stamped when the sensor fires, at that tick), and once the ball's
flight is known an ``outcome`` marker (scored, miss) follows. The arm then goes back to rest
physically (`ReturnToRest`: the follow-through decays, a minimum-jerk path takes it to the
rest posture, every sample's angle consistent with its velocity), and the measured PAM
pressures follow the commands through the actuator's first-order lag, never a jump.

A command that has not arrived by the next tick leaves the previous one in force, as a
robot's zero-order hold would; such ticks are counted (``stale_commands``).

For fault tests the stand-in can misbehave on purpose from ``fault_at`` seconds into the
session: one ``nan``, ``inf`` or ``huge`` sample in EMG channel 1, ``stall`` (the robot clock repeats
its timestamp), ``backwards`` (it jumps back 10 ms; the EMG's clock runs on in both), ``silence`` (stops publishing but
stays alive), ``jump`` (one robot sample with both joint angles 1 rad off and the velocities
unchanged, as a glitching encoder); and publish a wrong channel count or rate (``emg_channels``, ``emg_rate``).
``emg_lag_ms`` holds every EMG sample back that long before publishing it (stamps
unchanged), as an amplifier that sends in blocks or over a slower link does.
"""

from __future__ import annotations

import json
import math
import sys
import time
from dataclasses import dataclass, field

import numpy as np

from .. import streams as S
from .._core import PRESSURE_MAX

FAULTS = ("nan", "inf", "huge", "stall", "backwards", "silence", "jump")


@dataclass
class WearerStreamConfig:
    distances: tuple[float, ...] = (1.0, 2.0, 3.0)
    throws: int = 10
    seed: int = 0
    session: int = 0
    emg: S.StreamSpec = S.EMG
    robot: S.StreamSpec = S.ROBOT
    command: S.StreamSpec = S.COMMAND
    markers: S.StreamSpec = S.MARKERS
    wait_timeout: float = 60.0
    emg_channels: int = 8
    emg_rate: float | None = None
    fault: str | None = None
    fault_at: float = 0.5
    emg_lag_ms: float = 0.0
    rest: float = 0.3
    #: From the release back to the rest posture (s). Assumption: an unhurried return.
    return_s: float = 0.8
    stats: dict = field(default_factory=dict)


class WearerStreamer:
    """Publishes a `SimulatedSubject` on LSL in real time (see the module docstring)."""

    def __init__(self, config: WearerStreamConfig, wearer=None, log=print):
        from ..wearer import SimulatedSubject

        if config.fault is not None and config.fault not in FAULTS:
            raise ValueError(f"fault must be one of {FAULTS}, got {config.fault!r}")
        if not config.distances:
            raise ValueError("distances must not be empty")
        if not (math.isfinite(config.emg_lag_ms) and config.emg_lag_ms >= 0):
            raise ValueError(f"emg_lag_ms must be finite and >= 0, got {config.emg_lag_ms}")
        self.cfg = config
        self.wearer = wearer if wearer is not None else SimulatedSubject(seed=config.seed)
        self.log = log
        self._stop = False

    def request_stop(self) -> None:
        self._stop = True

    def _outlets(self):
        import pylsl

        c = self.cfg
        emg_spec = c.emg
        if c.emg_channels != 8 or c.emg_rate is not None:
            labels = tuple(f"EMG{i + 1}" for i in range(c.emg_channels))
            emg_spec = S.StreamSpec(c.emg.name, c.emg.type, labels, ("V",) * c.emg_channels, c.emg_rate or c.emg.rate)
        self.emg_out = pylsl.StreamOutlet(emg_spec.info("stream-wearer-emg"), 0, 360)
        self.robot_out = pylsl.StreamOutlet(c.robot.info("stream-wearer-robot"), 0, 360)
        self.marker_out = pylsl.StreamOutlet(c.markers.info("stream-wearer-markers"), 0, 360)

    def run(self) -> dict:
        """Connect, wait for the assist loop, stream the whole schedule; returns the counts."""
        import pylsl

        c = self.cfg
        self._outlets()
        self.log(f"stream-wearer: publishing '{c.emg.name}' ({c.emg_channels} ch EMG), '{c.robot.name}', '{c.markers.name}'; waiting for '{c.command.name}'")
        found = pylsl.resolve_bypred(c.command.predicate(), 1, c.wait_timeout)
        if not found:
            raise TimeoutError(f"no command stream '{c.command.name}' (type '{c.command.type}') within {c.wait_timeout:g} s")
        cmd_in = pylsl.StreamInlet(found[0], max_buflen=360, recover=False)
        cmd_in.open_stream(timeout=c.wait_timeout)
        for out in (self.emg_out, self.robot_out):
            if not out.wait_for_consumers(c.wait_timeout):
                raise TimeoutError(f"nobody subscribed to the sensor streams within {c.wait_timeout:g} s")
        time.sleep(0.2)  # let the consumer's inlets finish connecting (markers included)
        buf = np.zeros((256, 2))
        command = np.zeros(2)
        n_emg = n_robot = n_cmd = stale = late = 0
        max_late = 0.0
        results = []
        schedule = [d for _ in range(c.throws) for d in c.distances]
        clock = pylsl.local_clock
        t0 = clock() + 0.05
        g = -1
        last_ts = math.nan
        fault_tick = round(c.fault_at * 1e3) if c.fault else None
        from collections import deque

        held: deque = deque()  # EMG samples waiting out emg_lag_ms: (due, sample, stamp)
        self.log(f"stream-wearer: {len(schedule)} throws ({c.throws} x {'/'.join(f'{d:g}' for d in c.distances)} m), seed {c.seed}")

        def publish(sample, g):
            nonlocal n_emg, n_robot, last_ts
            ts = rts = t0 + g * 1e-3  # the EMG's and the robot's stamps
            emg, q = sample.emg, sample.q
            if fault_tick is not None and g >= fault_tick:
                if c.fault == "silence":
                    return
                emg = emg.copy()
                if c.fault in ("nan", "inf", "huge") and g == fault_tick:  # one bad sample, then good data again
                    emg[-1, 0] = {"nan": math.nan, "inf": math.inf, "huge": 1e6}[c.fault]
                elif c.fault == "stall":  # the robot's clock only: the EMG keeps its own
                    rts = last_ts
                elif c.fault == "backwards":
                    rts = t0 + (g - 10) * 1e-3
                elif c.fault == "jump" and g == fault_tick:
                    q = q + 1.0
            n = emg.shape[0]
            if c.emg_channels != 8:
                emg = np.resize(emg, (n, c.emg_channels))
            for r in range(n):
                held.append((ts + c.emg_lag_ms * 1e-3, emg[r].copy(), ts - (n - 1 - r) * 0.5e-3))
            while held and held[0][0] <= ts:
                _, e, e_ts = held.popleft()
                self.emg_out.push_sample(e, e_ts)
                n_emg += 1
            self.robot_out.push_sample(np.r_[q, sample.qd, sample.pressure], rts)
            n_robot += 1
            last_ts = rts

        from concurrent.futures import ThreadPoolExecutor

        sys.setswitchinterval(2e-4)  # the planning thread must not hold the GIL across a tick
        pool = ThreadPoolExecutor(1, initializer=S.lowest_realtime_priority)
        rest = _Rest(self.wearer, c)
        schedule_iter = iter(schedule)

        def prepare(d):
            return d, self.wearer.start_throw(d, session=c.session, condition="A")

        def finish_and_prepare(d, run, nd):
            trial = run.finish()  # the wearer learns here, so the next throw is planned after it
            return trial, (prepare(nd) if nd is not None else None)

        def next_tick():
            nonlocal g, command, n_cmd, stale, late, max_late
            g += 1
            wait = t0 + g * 1e-3 - clock()
            if wait > 0:
                time.sleep(wait)
            else:
                late += 1
                if -wait > max_late:
                    max_late = -wait
                    self.cfg.stats["max_late_at_s"] = g * 1e-3
            try:
                k = len(cmd_in.pull_chunk(timeout=0.0, max_samples=buf.shape[0], dest_obj=buf, as_numpy=True)[1])
            except Exception as e:  # pylsl.LostError: the assist loop closed its command outlet
                if not self._stop:
                    self.log(f"stream-wearer: the command stream '{c.command.name}' is gone ({type(e).__name__}): the assist loop stopped; stopping")
                self._stop = True
                return
            if k:
                command = buf[k - 1].copy()
                n_cmd += k
            else:
                stale += 1

        d0 = next(schedule_iter, None)
        future = pool.submit(prepare, d0) if d0 is not None else None
        if future is not None:
            future.result()
        import gc

        gc.collect()
        gc.freeze()
        gc.disable()  # no collector pauses while streaming (nothing here makes cycles to collect)
        t0 = clock() + 0.05  # after the collection, which can take longer than the 50 ms lead
        try:
            while future is not None and not self._stop:
                # Rest (the arm still at the start posture) until the next throw is planned.
                rest_until = g + round(c.rest * 1e3)
                while not self._stop and (g < rest_until or not future.done()):
                    next_tick()
                    publish(rest.sample(command), g)
                if self._stop:
                    break
                d, run = future.result()
                next_tick()
                self.marker_out.push_sample([S.marker("trial-start", goal=d, k=run.k, subject=self.wearer.subject_id, condition="A")], t0 + g * 1e-3)
                publish(run.sample, g)
                while not run.done and not self._stop:
                    next_tick()
                    publish(run.tick(command), g)
                if self._stop:
                    break
                # The ball has left (tick g): the fingertip sensor fires the wearer's tactile
                # delay later, while the arm follows through and returns to rest.
                g_release = g
                g_sensor = g_release + (run.marker_tick - run.release_tick)
                back = ReturnToRest(run.sample, rest.q, c.return_s)
                rest.pressure = run.sample.pressure.copy()
                nd = next(schedule_iter, None)
                future = pool.submit(finish_and_prepare, d, run, nd)
                while not self._stop and (g < g_sensor or not back.done(g - g_release) or not future.done()):
                    next_tick()
                    if g == g_sensor:
                        self.marker_out.push_sample([S.marker("release", goal=d, source="fingertip")], t0 + g * 1e-3)
                    publish(rest.sample(command, *back.state(g - g_release)), g)
                if self._stop:
                    break
                trial, nxt = future.result()
                results.append({"goal": d, "k": run.k, "scored": bool(trial.scored), "miss": float(trial.miss), "release_tick": g_release, "marker_tick": g_sensor})
                self.marker_out.push_sample([S.marker("outcome", goal=d, scored=bool(trial.scored), miss=float(trial.miss))], t0 + g * 1e-3)
                self.log(f"stream-wearer: throw {len(results)}/{len(schedule)} to {d:g} m: {'SCORED' if trial.scored else 'missed'} (miss {trial.miss:+.3f} m)")
                future = None if nd is None else _Done(nxt)
            if not self._stop:
                for _ in range(round(c.rest * 1e3)):
                    next_tick()
                    publish(rest.sample(command), g)
        finally:
            self.marker_out.push_sample([S.marker("session-end")], t0 + g * 1e-3)
            gc.enable()
            gc.unfreeze()
            pool.shutdown(wait=False, cancel_futures=True)
            time.sleep(0.1)
            try:
                n_cmd += len(cmd_in.pull_chunk(timeout=0.0, max_samples=buf.shape[0], dest_obj=buf, as_numpy=True)[1])
            except Exception:  # the assist loop closed its outlet first (pylsl.LostError)
                pass
        stats = {
            "emg_sent": n_emg,
            "robot_sent": n_robot,
            "commands_received": n_cmd,
            "stale_commands": stale,
            "late_ticks": late,
            "max_late_ms": max_late * 1e3,
            "throws": results,
        }
        self.cfg.stats.update(stats)
        self.log("stream-wearer: done " + json.dumps({k: v for k, v in stats.items() if k != "throws"}))
        return stats


class ReturnToRest:
    """The arm after the release, back to the rest posture `rest_q` in `duration` s.

    ``q(t) = q_r + v_r tau (1 - exp(-t / tau)) + c m(t / T)`` per joint: the follow-through
    (the release velocity ``v_r`` decaying with ``tau`` = 30 ms, an assumption: the wearer
    brakes the arm within a few tens of ms) plus a minimum-jerk path
    ``m(s) = 10 s^3 - 15 s^4 + 6 s^5`` whose amplitude ``c`` ends the path exactly at rest.
    The velocity is the path's derivative, so consecutive samples are consistent (the
    controller's continuity check), and the velocity is continuous at the release.
    """

    TAU = 0.03

    def __init__(self, released, rest_q, duration: float):
        self.q0 = np.asarray(released.q, dtype=np.float64).copy()
        self.v0 = np.asarray(released.qd, dtype=np.float64).copy()
        self.rest = np.asarray(rest_q, dtype=np.float64)
        self.T = float(duration)
        self.c = self.rest - self.q0 - self.v0 * self.TAU * (1.0 - math.exp(-self.T / self.TAU))

    def done(self, ticks: int) -> bool:
        return ticks * 1e-3 >= self.T

    def state(self, ticks: int) -> tuple[np.ndarray, np.ndarray]:
        """Angles and velocities `ticks` ms after the release."""
        t = ticks * 1e-3
        if t >= self.T:
            return self.rest, np.zeros(2)
        s, e = t / self.T, math.exp(-t / self.TAU)
        q = self.q0 + self.v0 * self.TAU * (1.0 - e) + self.c * (s**3 * (10.0 - 15.0 * s + 6.0 * s * s))
        qd = self.v0 * e + self.c * (30.0 * s * s * (1.0 - s) ** 2) / self.T
        return q, qd


class _Rest:
    """Sensor samples of the wearer between throws: at rest (or on the way back to it), the
    resting tone's EMG, and the PAM pressures following the commands through the
    actuator's first-order lag (`PamParams` rise and fall time constants)."""

    def __init__(self, wearer, cfg: WearerStreamConfig):
        from types import SimpleNamespace

        from .._core import PamParams

        self._rng = np.random.default_rng(np.random.SeedSequence(cfg.seed, spawn_key=(7919, cfg.session)))
        self._w = wearer
        self.q = np.asarray(wearer.task.start, dtype=np.float64)
        self.pressure = np.zeros(2)
        pam = PamParams()
        self._decay = {True: math.exp(-1e-3 / pam.tc_rise), False: math.exp(-1e-3 / pam.tc_fall)}
        self._ns = SimpleNamespace

    def _lag(self, command) -> None:
        u = np.clip(np.where(np.isfinite(command), command, 0.0), 0.0, PRESSURE_MAX)
        for j in range(2):
            a = self._decay[bool(u[j] > self.pressure[j])]
            self.pressure[j] = u[j] + (self.pressure[j] - u[j]) * a

    def sample(self, command, q=None, qd=None):
        w = self._w
        from ..wearer.electrodes import emg_amplitude

        self._lag(command)
        p = w.params  # between throws: the resting tone's EMG and amplifier noise
        emg = w.emg_gain * emg_amplitude(p.tone, p.emg_shape) * self._rng.standard_normal((2, 8)) + p.sensor_noise * self._rng.standard_normal((2, 8))
        return self._ns(emg=emg, q=self.q if q is None else q, qd=np.zeros(2) if qd is None else qd, pressure=self.pressure.copy())


class _Done:
    """A finished future holding `value`."""

    def __init__(self, value):
        self._value = value

    def done(self) -> bool:
        return True

    def result(self):
        return self._value

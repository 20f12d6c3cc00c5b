"""`AssistLoop`: the assist controller on live LSL streams, with a watchdog.

One tick per robot-state sample (the robot's 1 kHz servo clock is the control clock):

1. take the next robot sample ``(q1, q2, qd1, qd2, p1, p2)`` with acquisition time ``t``;
2. take every EMG sample that has arrived; filter, in order, those stamped at or before
   ``t`` through the causal envelope chain (`goalassist.emg.CausalEnvelope`: band-pass,
   rectification, low-pass) and divide the newest envelope by ``emg_max`` (%MVC as a
   fraction);
3. ``u = AssistController.tick(t, envelope, q, qd, p)``, clamped to 0-0.8 MPa (non-finite
   entries become 0), and pushed to the command outlet.

The loop never waits for EMG. The command of tick ``t`` does not depend on the envelope at
``t``: before the onset the command is 0 MPa, at the onset the goal is estimated from
features averaged over a window that ends ``latency_ms`` earlier, and after it the weights
are fixed. So when the EMG stamped up to ``t`` has not arrived (EMG and robot state travel
on separate connections, and amplifiers send in blocks), the loop ticks with the newest
envelope it has and, once the EMG for ``t`` arrives, writes its envelope into the
controller's feature history (`AssistController.revise_emg`), before any onset can average
it. The one exception is a possible onset (shoulder velocity above the threshold) whose
window would include a tick still missing its EMG (a trial shorter than the latency, or a
zero latency): then the loop waits for that EMG, at most ``emg_wait_ms``. EMG lagging by
more than the latency plus the window is a fault.

Stamps from other machines are put on the loop's clock first, by each inlet's latest offset
(``StreamInlet.time_correction``), the rule `goalassist.recordings` applies to a recording;
the watchdog's ordering check uses the raw stamps, which a new offset cannot move.

Because EMG and kinematics are paired by timestamp rather than by arrival, the controller
sees for tick ``i`` the envelope at EMG sample ``2 i`` of the trial, exactly the sample the
offline features (`goalassist.features`) read, so the goal it estimates online equals
``GoalEstimator.predict`` on the features of the recording.

Watchdog (a latched fault vents: 0 MPa on every tick, and the controller is not called):

* an inlet silent for longer than ``timeout_ms`` (default 20 ms), measured from the local
  arrival of its last sample; the loop wakes at least every millisecond to check; an inlet
  whose connection is lost (the sender died and its socket closed) faults at once;
* a sample that is not finite or outside `Limits` (`goalassist.realtime.safety`);
* a timestamp not later than the previous one of its stream (backwards or stalled clock);
* at start-up: a stream whose channel count or nominal rate differs from its `StreamSpec`;
* a fault of the controller itself (non-finite input, time going backwards).

Re-arming is explicit (`AssistLoop.request_rearm`: SIGUSR1 or ``rearm`` on stdin in the
CLI); it resets the controller and the filters and checks the streams again. Stopping
(`request_stop`: Ctrl-C, SIGTERM, ``session-end`` marker, duration or throw count reached)
vents first, then the recording is closed. Between ticks the loop hands the recording's
buffered samples to the file once a second (`goalassist.realtime.recorder.Recorder`), so a
loop that is killed loses at most the last second of its recording.

Why the loop is Python: with the envelope filter in the core (`EmgEnvelope`, 1.4 us a
sample) a tick answers the robot in 0.17 ms (p50) and 0.41 ms (p99) at 1 kHz
(``benches/lsl_loop.py``; the README's "Speed" section), well inside the 1 ms of a tick.
"""

from __future__ import annotations

import gc
import math
import os
import threading
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ..emg import ONSET_THRESHOLD, CausalEnvelope
from .. import streams as S
from .safety import Limits, SampleGuard, layout_problem, safe_command

#: What the loop is doing, as shown and recorded (``commands/table``'s ``phase`` column: the index).
PHASES = ("waiting-for-onset", "assisting", "past-horizon", "fault", "no-emg", "released", "compensating", "following-emg")
PHASE_CODE = {p: i for i, p in enumerate(PHASES)}


@dataclass
class LoopConfig:
    """Settings of `AssistLoop` (the CLI's options)."""

    emg: S.StreamSpec = S.EMG
    robot: S.StreamSpec = S.ROBOT
    command: S.StreamSpec = S.COMMAND
    markers: S.StreamSpec | None = S.MARKERS
    timeout_ms: float = 20.0
    emg_wait_ms: float = 2.0
    resolve_timeout: float = 30.0
    marker_resolve_timeout: float = 1.0
    limits: Limits = field(default_factory=Limits)
    duration: float = 0.0
    throws: int = 0
    stop_on_session_end: bool = True
    rest_ms: float = 200.0
    rate_tolerance: float = 0.01
    clock_every_s: float = 1.0
    clock_timeout: float = 2.0
    #: Stop at the first latched fault (scripted sessions) instead of venting until stopped.
    exit_on_fault: bool = False


class AssistLoop:
    """The real-time loop (see the module docstring).

    Parameters
    ----------
    controller : AssistController
    emg_max : array_like, shape (8,)
        ``e_max`` (V) of the wearer's MVC calibration.
    config : LoopConfig
    recorder : Recorder or None
        Receives every sample, marker, command and fault.
    log : callable
        Where state changes are printed (one line each).
    """

    def __init__(self, controller, emg_max, config: LoopConfig | None = None, recorder=None, log: Callable[[str], None] = print):
        self.ctrl = controller
        self.emg_max = np.asarray(emg_max, dtype=np.float64).reshape(8)
        if not np.all(np.isfinite(self.emg_max) & (self.emg_max > 0)):
            raise ValueError("emg_max must be > 0 and finite on all 8 channels")
        self.cfg = config or LoopConfig()
        self.rec = recorder
        self.log = log
        self.envelope = CausalEnvelope(S.EMG.rate, 8)
        self._guard = SampleGuard(self.cfg.limits, {"emg": self.cfg.emg.channels, "robot": self.cfg.robot.channels})
        self._stop = threading.Event()
        self._rearm = threading.Event()
        self.fault: str | None = None
        self.phase = "waiting-for-streams"
        self.throws_done = 0
        self.trial = 0
        self.stop_reason = ""
        self.n_robot = 0
        self.n_emg = 0
        self.n_emg_filtered = 0
        self.outlet = None
        self.inlets: dict = {}
        #: The latest clock offset of each inlet (s): add it to a stamp for the local clock.
        self.clock_offset = {"emg": 0.0, "robot": 0.0, "markers": 0.0}

    # --- control from outside (signal handlers, stdin thread) ---------------------------

    def request_stop(self, reason: str = "stop requested") -> None:
        if not self._stop.is_set():
            self.stop_reason = reason
        self._stop.set()

    def request_rearm(self) -> None:
        self._rearm.set()

    # --- set-up -------------------------------------------------------------------------

    def open_outlet(self):
        import pylsl

        self.outlet = pylsl.StreamOutlet(self.cfg.command.info("goalassist-run"), 1, 360)
        self._push(np.zeros(2), math.nan, -1)
        return self.outlet

    def connect(self) -> None:
        """Resolve the inlets (raises ``TimeoutError`` naming a missing stream) and check
        their layout (a mismatch latches a fault)."""
        import pylsl

        self.inlets = {}
        for role, spec in (("emg", self.cfg.emg), ("robot", self.cfg.robot)):
            found = pylsl.resolve_bypred(spec.predicate(), 1, self.cfg.resolve_timeout)
            if not found:
                raise TimeoutError(f"no LSL stream with name '{spec.name}' and type '{spec.type}' ({role}) within {self.cfg.resolve_timeout:g} s")
            info = found[0]
            inlet = pylsl.StreamInlet(info, max_buflen=360, recover=False)
            self.inlets[role] = inlet
            if self.rec is not None:
                self.rec.stream_info(role, info)
            problem = layout_problem(role, spec, info, self.cfg.rate_tolerance)
            if problem:
                self._set_fault(problem)
        self.markers = None
        if self.cfg.markers is not None:
            found = pylsl.resolve_bypred(self.cfg.markers.predicate(), 1, self.cfg.marker_resolve_timeout)
            if found:
                self.markers = pylsl.StreamInlet(found[0], max_buflen=360, recover=False)
                if self.rec is not None:
                    self.rec.stream_info("markers", found[0])
        # The clock offsets before the data: the first measurement takes about 0.5 s per inlet
        # (run side by side), and a sender that starts once subscribed would meanwhile fill
        # the inlets with a backlog the loop would have to catch up on.
        inlets = {role: inlet for role, inlet in (*self.inlets.items(), ("markers", self.markers)) if inlet is not None}
        threads = [threading.Thread(target=self._measure_clock, args=(role, inlet, self.cfg.clock_timeout)) for role, inlet in inlets.items()]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        for inlet in inlets.values():
            inlet.open_stream(timeout=self.cfg.resolve_timeout)
        self._emg_buf = np.zeros((4096, 8))
        self._rob_buf = np.zeros((256, 6))

    def _measure_clock(self, role: str, inlet, timeout: float) -> None:
        """Update the inlet's clock offset (LSL ``time_correction``) and record it.

        The offset applies to the samples pulled from now on (the recording stores the local
        time of the measurement, and `load_recording` applies the same rule). A failed
        measurement (no estimate yet, or a lost inlet) keeps the previous offset.
        """
        import pylsl

        try:
            offset = float(inlet.time_correction(timeout=timeout))
        except Exception:  # TimeoutError before the first estimate, LostError  # noqa: BLE001
            return
        if not math.isfinite(offset):
            return
        self.clock_offset[role] = offset
        if self.rec is not None:
            self.rec.clock(role, pylsl.local_clock(), offset)

    def _update_clocks(self) -> None:
        for role, inlet in (("emg", self.inlets.get("emg")), ("robot", self.inlets.get("robot")), ("markers", getattr(self, "markers", None))):
            if inlet is not None and role not in getattr(self, "_lost", ()):
                self._measure_clock(role, inlet, 0.0)

    # --- state --------------------------------------------------------------------------

    def _set_fault(self, reason: str) -> None:
        if self.fault is not None:
            return
        import pylsl

        self.fault = reason
        now = pylsl.local_clock()
        self._push(np.zeros(2), math.nan, -1)  # vent at once
        if self.cfg.exit_on_fault:
            self.log(f"FAULT: {reason}; venting 0 MPa and stopping (--exit-on-fault).")
            self.request_stop(f"fault with --exit-on-fault: {reason}")
        else:
            self.log(f"FAULT: {reason}; venting 0 MPa until re-armed (kill -USR1 {os.getpid()}, or 'rearm' on stdin) or stopped.")
        if self.rec is not None:
            self.rec.event(now, "fault", reason)
        self._show("fault")

    def _show(self, phase: str, extra: str = "") -> None:
        if phase != self.phase:
            self.phase = phase
            if phase != "fault":
                self.log(f"[{self.trial}] {phase}{extra}")

    def _do_rearm(self) -> None:
        import pylsl

        self._rearm.clear()
        was = self.fault
        self.fault = None
        self._reset_controller()
        self.envelope.reset()
        self._pending_n = 0
        self._env = None
        now = pylsl.local_clock()
        self._arrival = {"emg": now, "robot": now}
        if getattr(self, "_lost", None):
            self._set_fault(f"cannot re-arm: the {' and '.join(sorted(self._lost))} inlet is lost; restart the loop once the sender is back")
            return
        for role, spec in (("emg", self.cfg.emg), ("robot", self.cfg.robot)):
            problem = layout_problem(role, spec, self.inlets[role].info(), self.cfg.rate_tolerance)
            if problem:
                self._set_fault(problem)
                return
        self.log(f"re-armed (was: {was})")
        if self.rec is not None:
            self.rec.event(now, "rearm", str(was))
        self.phase = ""
        self._show("waiting-for-onset")

    # --- the loop -----------------------------------------------------------------------

    def run(self) -> str:
        """Tick until stopped; returns why it stopped. Vents on the way out."""
        import pylsl

        clock = pylsl.local_clock
        if self.outlet is None:
            self.open_outlet()
        if not self.inlets:
            self.connect()
        self._pending = np.zeros((8192, 8))
        self._pending_ts = np.zeros(8192)
        self._pending_arrival = np.zeros(8192)
        self._pending_n = 0
        self._env = None
        self._ticks = 0
        self._late: deque = deque()
        self._guard.restart()
        self._started = {"emg": False, "robot": False}
        self._arrival = {"emg": math.nan, "robot": math.nan}
        self._last_push = -math.inf
        self._lost: set = set()
        self._still = 0
        self._silences = 0
        self._emg_used = (-1, math.nan, math.nan)
        timeout = self.cfg.timeout_ms * 1e-3
        robot = self.inlets["robot"]
        start = clock()
        next_clock = start + 0.5 * self.cfg.clock_every_s  # half a period away from the flushes
        if self.rec is not None:
            self.rec.maybe_flush(start)  # creates the file: it exists from the first tick on
        self._cpu0, self._wall0 = time.process_time(), time.perf_counter()
        self._warm_up()
        if self.fault is None:
            self._show("waiting-for-onset", " (streams connected)")
        gc.collect()
        gc.freeze()
        gc.disable()
        try:
            while not self._stop.is_set():
                if self._rearm.is_set():
                    self._do_rearm()
                self._poll_markers()
                # Wake at the next millisecond, or right when a silence would pass the timeout.
                wait = 1e-3
                if self.fault is None:
                    now = clock()
                    for role in ("robot", "emg"):
                        if self._started[role]:
                            wait = min(wait, max(0.0, self._arrival[role] + timeout - now + 2e-5))
                ts_list = self._pull(robot, "robot", timeout=wait, max_samples=self._rob_buf.shape[0], dest_obj=self._rob_buf, min_samples=1, as_numpy=True)
                now = clock()
                if len(ts_list):
                    self._arrival["robot"] = now
                    self._started["robot"] = True
                    if self.rec is not None:
                        self.rec.robot(self._rob_buf[: len(ts_list)], ts_list, now)
                    # Check the whole chunk first: a bad sample faults before any EMG that
                    # arrived with it is looked at, and before the samples ahead of it are used.
                    if self.fault is None:
                        problem = self._guard.check_chunk("robot", self._rob_buf[: len(ts_list)], ts_list)
                        if problem:
                            self._set_fault(problem)
                    for k in range(len(ts_list)):
                        self.n_robot += 1
                        self._tick(self._rob_buf[k], float(ts_list[k]), clock)
                else:
                    self._pull_emg(now)
                self._watchdog(clock())
                if self.fault is not None and clock() - self._last_push >= 1e-3:
                    self._push(np.zeros(2), math.nan, -1)
                # Between ticks (the command is out): refresh the clock offsets, flush the recording.
                now = clock()
                if now >= next_clock:
                    next_clock = now + self.cfg.clock_every_s
                    self._update_clocks()
                elif self.rec is not None:
                    self.rec.maybe_flush(now)
                if self.cfg.duration and clock() - start >= self.cfg.duration:
                    self.request_stop(f"duration {self.cfg.duration:g} s reached")
        finally:
            gc.enable()
            gc.unfreeze()
            for _ in range(3):
                self._push(np.zeros(2), math.nan, -1)
            self.cpu_seconds = time.process_time() - self._cpu0
            self.wall_seconds = time.perf_counter() - self._wall0
            self.log(f"stopped ({self.stop_reason or 'exception'}): vented 0 MPa")
        return self.stop_reason

    def _pull(self, inlet, role: str, **kw):
        """Timestamps of the samples pulled into the buffer; a lost connection is a fault."""
        if role in self._lost:
            if kw.get("timeout"):
                time.sleep(kw["timeout"])  # keep the loop's 1 ms pace: never spin (it may be real-time)
            return ()
        try:
            return inlet.pull_chunk(**kw)[1]
        except Exception as e:  # pylsl.LostError: the sender closed the connection or died
            self._lost.add(role)
            self._set_fault(f"{role} inlet lost: the sender closed the connection ({type(e).__name__})")
            return ()

    def _warm_up(self) -> None:
        """Run every per-tick code path once on dummy data before the first real tick, so
        first-call costs (lazy imports, caches) do not land on the control clock."""
        self.envelope.process(np.zeros((2, 8)))
        self.envelope.reset()
        x = np.zeros(2)
        self.ctrl.tick(0.0, np.zeros(8), x, np.array([1.0, 0.0]), x)
        self.ctrl.release(0.0)
        self.ctrl.tick(1e-3, np.zeros(8), x, np.array([1.0, 0.0]), x)
        np.array2string(self.ctrl.weights, precision=3)
        self.ctrl.reset()
        safe_command(x)
        np.searchsorted(self._pending_ts[:1], 0.0, side="right")

    def _watchdog(self, now: float) -> None:
        if self.fault is not None:
            return
        timeout = self.cfg.timeout_ms * 1e-3
        for role in ("robot", "emg"):
            if self._started[role] and now - self._arrival[role] > timeout:
                self._set_fault(f"{role} inlet silent for {(now - self._arrival[role]) * 1e3:.1f} ms (timeout {self.cfg.timeout_ms:g} ms){self._lag_note(role)}")
                return

    def _lag_note(self, role: str) -> str:
        """What the watchdog saw of the sender: how far behind its own stamps its last sample
        arrived (a sender that lags is starved of CPU, not the link), for the first silence."""
        if self._silences:
            return ""
        self._silences += 1
        lag = self._arrival[role] - (self._guard.last_ts[role] + self.clock_offset[role])
        if not math.isfinite(lag):
            return ""
        return (f"; its last sample arrived {lag * 1e3:.1f} ms after its own timestamp (the sender's lag"
                + (": the sender is running behind its clock, e.g. on a busy machine" if lag > 2e-3 else "") + ")")

    def _poll_markers(self) -> None:
        if self.markers is None:
            return
        import pylsl
        while True:
            try:
                sample, ts = self.markers.pull_sample(timeout=0.0)
            except Exception as e:  # pylsl.LostError: the marker source went away
                self.log(f"marker stream lost ({type(e).__name__}); trials now restart after {self.cfg.rest_ms:g} ms of rest")
                self.markers = None
                return
            if sample is None:
                return
            text = sample[0]
            if self.rec is not None:
                self.rec.marker(ts, text, pylsl.local_clock())
            m = S.parse_marker(text)
            event = m.get("event")
            if event == "trial-start" and self.fault is None:
                self._reset_controller()
                self.trial += 1
                self._still = 0
                goal = m.get("goal")
                self.phase = ""
                self._show("waiting-for-onset", f" (trial {self.trial}" + (f", goal {goal:g} m)" if isinstance(goal, (int, float)) else ")"))
            elif event == "release" and self.fault is None:
                # The ball left the hand (a fingertip sensor): the controller ramps to 0 MPa
                # from its first tick at or after the marker's stamp, on the loop's clock.
                self.ctrl.release(float(ts) + self.clock_offset["markers"])
            elif event == "session-end" and self.cfg.stop_on_session_end:
                self.request_stop("session-end marker")

    def _pull_emg(self, now: float) -> None:
        ts = self._pull(self.inlets["emg"], "emg", timeout=0.0, max_samples=self._emg_buf.shape[0], dest_obj=self._emg_buf, as_numpy=True)
        n = len(ts)
        if not n:
            return
        self._arrival["emg"] = now
        self._started["emg"] = True
        self.n_emg += n
        if self.rec is not None:
            self.rec.emg(self._emg_buf[:n], ts, now)
        if self.fault is None:
            problem = self._guard.check_chunk("emg", self._emg_buf[:n], ts)
            if problem:
                self._set_fault(problem)
        if self.fault is not None:
            return
        p = self._pending_n
        if p + n > self._pending.shape[0]:
            self._set_fault(f"EMG backlog over {self._pending.shape[0]} samples (the robot stream lags the EMG)")
            return
        self._pending[p : p + n] = self._emg_buf[:n]
        self._pending_ts[p : p + n] = ts  # on the loop's clock:
        self._pending_ts[p : p + n] += self.clock_offset["emg"]
        self._pending_arrival[p : p + n] = now
        self._pending_n = p + n

    def _emg_in(self, ts: float) -> bool:
        """The EMG stamped up to `ts` (loop clock) has arrived."""
        return self._pending_n > 0 and self._pending_ts[self._pending_n - 1] >= ts - 0.25 / self.cfg.emg.rate

    def _filter_until(self, ts: float) -> np.ndarray | None:
        """Filter, in order, the pending EMG stamped at or before `ts`; the newest envelope
        (fraction of MVC), or None if there was none."""
        p = self._pending_n
        m = int(np.searchsorted(self._pending_ts[:p], ts + 0.25 / self.cfg.emg.rate, side="right"))
        if not m:
            return None
        env = self.envelope.process(self._pending[:m])[-1]
        self._emg_used = (self.n_emg_filtered + m - 1, float(self._pending_ts[m - 1]), float(self._pending_arrival[m - 1]))
        self.n_emg_filtered += m
        rest = p - m
        if rest:
            self._pending[:rest] = self._pending[m:p]
            self._pending_ts[:rest] = self._pending_ts[m:p]
            self._pending_arrival[:rest] = self._pending_arrival[m:p]
        self._pending_n = rest
        return env / self.emg_max

    def _fill_late_emg(self) -> None:
        """Write the envelopes of earlier ticks whose EMG has now arrived into the controller's
        feature history (`AssistController.revise_emg`), oldest first."""
        while self.fault is None and self._late and self._emg_in(self._late[0][1]):
            tick, ts, _ = self._late.popleft()
            env = self._filter_until(ts)
            if env is None:  # a gap in the EMG: no sample belongs to that tick, its placeholder stays
                continue
            self._env = env
            try:
                self.ctrl.revise_emg(self._ticks - 1 - tick, env)
            except ValueError as e:
                self._set_fault(f"late EMG: {e}")
            if self.ctrl.fault:
                self._set_fault(f"controller: {self.ctrl.fault_reason}")

    def _lagging_in_time(self, missing: int, now: float) -> bool:
        """The oldest tick missing its EMG arrived long enough ago (half the time its `missing`
        ticks span) for its EMG to be late, not just behind in a backlog: after a stall of the
        machine, both streams' backlogs arrive at once, the robot's possibly first."""
        return now - self._late[0][2] >= 0.5 * missing / self.cfg.robot.rate

    def _reset_controller(self) -> None:
        """A new trial (or a re-arm): the controller forgets, and so do the ticks awaiting EMG."""
        self.ctrl.reset()
        self._ticks = 0
        self._late.clear()

    def _tick(self, x: np.ndarray, ts_raw: float, clock) -> None:
        """One control tick for a robot sample already checked (`run`)."""
        ts = ts_raw + self.clock_offset["robot"]  # the loop's clock, as the EMG's pending stamps
        self._pull_emg(clock())
        self._fill_late_emg()
        # Lag (in ticks, after this tick) of the oldest tick still missing its EMG, or None.
        missing = self._ticks - self._late[0][0] if self._late else (None if self._emg_in(ts) else 0)
        if self.fault is None and missing is not None and self.ctrl.phase == "waiting-for-onset" and x[2] > ONSET_THRESHOLD and missing >= min(self.ctrl.latency_ticks, self._ticks):
            # This sample may be the onset, and its estimate would average a tick still
            # missing its EMG: wait for that EMG (at most emg_wait_ms).
            until = clock() + self.cfg.emg_wait_ms * 1e-3
            while self.fault is None and not self._emg_in(ts) and clock() < until:
                time.sleep(5e-5)
                self._pull_emg(clock())
            self._fill_late_emg()
        elif self.fault is None and missing is not None and missing >= self.ctrl.latency_ticks + self.ctrl.window_ticks and self._lagging_in_time(missing, clock()):
            self._set_fault(f"EMG lags the robot state by {missing} ticks, more than the feature latency and window: the goal estimate would miss it")
        if self.fault is not None:
            self._push(np.zeros(2), ts, self.n_robot - 1)
            return
        on_time = not self._late and self._emg_in(ts)
        env = self._filter_until(ts)  # this tick's envelope if on time, else the newest there is
        if env is not None:
            self._env = env
        if self._env is None:
            self._show("no-emg", " (no EMG sample at or before the robot sample yet: venting)")
            self._push(np.zeros(2), ts, self.n_robot - 1)
            return
        if not on_time:
            # Tick on: the command does not depend on this tick's EMG (the estimate reads
            # features `latency` ticks old); `_fill_late_emg` writes the true one in later.
            self._late.append((self._ticks, ts, self._arrival["robot"]))
        u = self.ctrl.tick(ts, self._env, x[0:2], x[2:4], x[4:6])
        self._ticks += 1
        phase = self.ctrl.phase
        if self.ctrl.fault:
            self._set_fault(f"controller: {self.ctrl.fault_reason}")
            return
        goal = self.ctrl.goal_estimate
        self._push(u, ts, self.n_robot - 1, goal, phase)
        if phase != self.phase:
            was = self.phase
            if phase == "assisting":
                self._show(phase, f": onset at t = {ts:.3f} s, goal estimate {goal:.3f} m, weights {np.array2string(self.ctrl.weights, precision=3)}")
            elif phase == "released":
                self._show(phase, f" (release marker at t = {self.ctrl.release_time:.3f} s): ramping to 0 MPa")
            else:
                self._show(phase)
            if phase in ("past-horizon", "released") and was in ("assisting", "compensating", "following-emg"):
                self.throws_done += 1
                if self.cfg.throws and self.throws_done >= self.cfg.throws:
                    self.request_stop(f"{self.throws_done} assisted throws done")
        if phase == "past-horizon" and self.markers is None:
            # No trial markers: the next trial starts once the shoulder has been still for rest_ms.
            self._still = self._still + 1 if abs(x[2]) < 0.2 else 0
            if self._still >= self.cfg.rest_ms * 1e-3 * self.cfg.robot.rate:
                self._reset_controller()
                self.trial += 1
                self._still = 0
                self._show("waiting-for-onset")

    def _push(self, u, robot_ts: float, robot_index: int, goal=None, phase: str | None = None) -> None:
        import pylsl

        cmd = safe_command(u)
        if self.fault is not None or phase is None:
            cmd = np.zeros(2) if self.fault is not None else cmd
        now = pylsl.local_clock()
        self.outlet.push_sample(cmd, now)
        self._last_push = now
        if self.rec is not None:
            idx, emg_ts, emg_arr = getattr(self, "_emg_used", (-1, math.nan, math.nan))
            code = PHASE_CODE["fault"] if self.fault is not None else PHASE_CODE.get(phase or "", PHASE_CODE["no-emg"])
            self.rec.command(now, cmd, robot_ts, robot_index, idx, emg_ts, emg_arr, math.nan if goal is None else goal, code, self.trial)

    def summary(self) -> str:
        cpu = getattr(self, "cpu_seconds", math.nan) / max(getattr(self, "wall_seconds", math.nan), 1e-9)
        return f"received {self.n_robot} robot and {self.n_emg} EMG samples; {self.throws_done} assisted throws; loop CPU {100 * cpu:.0f}% of one core"

"""Two-process LSL sessions for the tests: the real `goalassist stream-wearer` and
`goalassist run` commands as subprocesses, talking over loopback."""

from __future__ import annotations

import os
import subprocess
import sys
import threading
import time
import uuid

import goalassist as ga
from goalassist.wearer import SimulatedSubject

SEED = 0
LATENCY_MS, WINDOW_MS = 80.0, 30.0


def make_bank_and_estimator(folder, refined: bool = False):
    """A 1 m + 3 m bank for the wearer's body and an estimator trained offline on its throws
    (`refined`: with the refinement during the movement, as ``goalassist train --estimator
    refined`` saves it)."""
    w = SimulatedSubject(seed=SEED)
    bank = ga.BlendedPolicy([ga.plan_throw(w.body, ga.ThrowTask(distance=d)) for d in (1.0, 3.0)])
    bank_path = os.path.join(folder, "bank.gab")
    ga.save_policies(bank_path, bank)
    train = [w.throw(d, k, session=7) for d in (1.0, 3.0) for k in range(4)]
    X, y = ga.onset_features(train, LATENCY_MS, WINDOW_MS)
    est = ga.GoalEstimator().fit(X, y)
    est_path = os.path.join(folder, "est-refined.npz" if refined else "est.npz")
    extra = {"variant": "refined", "refinement": ga.fit_refinement(train, LATENCY_MS, WINDOW_MS).to_dict()} if refined else {}
    est.save(est_path, latency_ms=LATENCY_MS, window_ms=WINDOW_MS, emg_max=w.emg_max.tolist(), **extra)
    return bank_path, est_path


def _env():
    env = dict(os.environ)
    src = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "python")
    env["PYTHONPATH"] = src + os.pathsep + env.get("PYTHONPATH", "")
    env["PYTHONUNBUFFERED"] = "1"
    return env


def names(tag: str | None = None) -> list[str]:
    """Stream-name options unique to one session, so sessions never see each other's streams."""
    tag = tag or uuid.uuid4().hex[:8]
    out = []
    for role in ("emg", "robot", "command", "markers"):
        out += [f"--{role}-name", f"ga-test-{tag}-{role}"]
    return out


RUNNING: list = []


def kill_all() -> None:
    """Kill the subprocesses a test left running (a failed assertion skips its waits)."""
    while RUNNING:
        p = RUNNING.pop()
        if p.p.poll() is None:
            p.p.kill()
            p.p.wait()


class Proc:
    """A CLI subprocess whose output lines are collected as they come."""

    def __init__(self, args, stdin=subprocess.DEVNULL):
        self.p = subprocess.Popen([sys.executable, "-m", "goalassist.cli", *args], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, stdin=stdin, text=True, env=_env())
        self.lines: list[str] = []
        self._t = threading.Thread(target=self._read, daemon=True)
        self._t.start()
        RUNNING.append(self)

    def _read(self):
        for line in self.p.stdout:
            self.lines.append(line.rstrip("\n"))

    @property
    def text(self) -> str:
        return "\n".join(l for l in self.lines if " INFO|" not in l)

    def wait_for(self, needle: str, timeout: float = 30.0) -> bool:
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if any(needle in l for l in self.lines):
                return True
            if self.p.poll() is not None:
                self._t.join(1)
                return any(needle in l for l in self.lines)
            time.sleep(0.01)
        return False

    def wait(self, timeout: float = 60.0) -> int:
        try:
            rc = self.p.wait(timeout)
        finally:
            if self.p.poll() is None:
                self.p.kill()
                self.p.wait()
        self._t.join(2)
        return rc


def session(tmp, bank, est, wearer_args=(), run_args=(), tag=None):
    """Start stream-wearer, then run (recording into tmp/rec.h5); returns both processes."""
    n = names(tag)
    stats = os.path.join(tmp, "stats.json")
    # --realtime: SCHED_FIFO where allowed (root here), normal priority elsewhere.
    sw = Proc(["stream-wearer", "--realtime", "--seed", str(SEED), "--stats", stats, "--wait-timeout", "30", *n, *wearer_args])
    run = Proc(["run", "--realtime", "--bank", bank, "--estimator", est, "--record", os.path.join(tmp, "rec.h5"), "--resolve-timeout", "30", *n, *run_args])
    return sw, run

"""Many short loopback sessions of the live loop on a busy machine (not a test: it prints
numbers): each session is `goalassist stream-wearer` and `goalassist run` as two real-time
processes, a 1 m and a 3 m throw with the default 20 ms watchdog, then the stand-in is
killed (SIGKILL) in the rest after its last throw.

    PYTHONPATH=python python benches/lsl_sessions.py [--sessions 20] [--no-realtime]

Prints, per session and in total:
* faults before the kill (a start-up fault is one of these), with their messages;
* saturated commands (>= 0.8 MPa) and commands above the bank's own largest planned
  command, after each release marker reached the loop (both must be 0);
* the vent time after the sender was killed: the fault's time minus the arrival of the last
  robot sample (the watchdog bound is the timeout plus one 1 ms tick);
* the load average (1 min) at the start of each session.
"""

import argparse
import os
import signal
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "tests"))


def one_session(folder, bank, est, realtime: bool) -> dict:
    from lsl_helpers import Proc, names

    from goalassist.recordings import load_recording
    from goalassist.realtime.loop import PHASE_CODE

    n = names()
    rt = ["--realtime"] if realtime else []
    load = os.getloadavg()[0]
    sw = Proc(["stream-wearer", *rt, "--seed", "0", "--distances", "1", "3", "--throws", "1", "--wait-timeout", "60", *n])
    rec_path = os.path.join(folder, "rec.h5")
    run = Proc(["run", *rt, "--bank", bank, "--estimator", est, "--record", rec_path, "--resolve-timeout", "60", *n])
    try:
        done = sw.wait_for("throw 2/2", 120)
        sw.p.send_signal(signal.SIGKILL)
        sw.wait(10)
        killed = time.monotonic()
        run.wait_for("inlet lost", 5) or run.wait_for("inlet silent", 1)
        run.p.send_signal(signal.SIGTERM)
        run.wait(30)
    finally:
        for p in (sw, run):
            if p.p.poll() is None:
                p.p.kill()
    rec = load_recording(rec_path)
    c = rec.commands
    u = np.column_stack([c["u1"], c["u2"]])
    faults = [(t, msg) for t, kind, msg in rec.events if kind == "fault"]
    last_robot = rec.robot_arrival[-1]
    kill_fault = [t for t, msg in faults if t >= last_robot]
    early = [msg for t, msg in faults if t < last_robot]
    released = c["phase"] == PHASE_CODE["released"]
    return {
        "load": load,
        "completed": bool(done),
        "early_faults": early,
        "released_commands": int(released.sum()),
        "saturated_after_release": int(np.sum(np.any(u[released] >= 0.8 - 1e-12, axis=1))),
        "max_after_release": float(u[released].max()) if released.any() else float("nan"),
        "vent_ms": (kill_fault[0] - last_robot) * 1e3 if kill_fault else float("nan"),
        "throws": int(sum(1 for line in sw.lines if "stream-wearer: throw " in line)),
        "killed_at": killed,
    }


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sessions", type=int, default=20)
    ap.add_argument("--no-realtime", action="store_true", help="run both processes at normal priority")
    args = ap.parse_args()
    from lsl_helpers import make_bank_and_estimator

    import goalassist as ga

    with tempfile.TemporaryDirectory() as tmp:
        bank, est = make_bank_and_estimator(tmp)
        b = ga.load_policies(bank)
        plan_max = max(float(np.max(b.policy_arrays(i)["u"])) for i in range(b.n_policies))
        rows = []
        for i in range(args.sessions):
            folder = os.path.join(tmp, f"s{i}")
            os.makedirs(folder)
            r = one_session(folder, bank, est, not args.no_realtime)
            rows.append(r)
            print(f"session {i + 1:2d}: load {r['load']:.1f}, throws {r['throws']}, faults before the kill {len(r['early_faults'])}"
                  f"{' ' + repr(r['early_faults']) if r['early_faults'] else ''}, released commands {r['released_commands']}, "
                  f"saturated after release {r['saturated_after_release']}, max after release {r['max_after_release']:.3f} MPa, "
                  f"vent after the kill {r['vent_ms']:.1f} ms", flush=True)
    loads = [r["load"] for r in rows]
    vents = np.array([r["vent_ms"] for r in rows])
    print(f"\n{len(rows)} sessions, load average (1 min) {min(loads):.1f}-{max(loads):.1f} (median {np.median(loads):.1f})")
    print(f"sessions with a fault before the kill: {sum(bool(r['early_faults']) for r in rows)}; throws streamed {sum(r['throws'] for r in rows)} of {2 * len(rows)}")
    print(f"saturated commands after a release: {sum(r['saturated_after_release'] for r in rows)}; "
          f"commands above the plan's own maximum ({plan_max:.3f} MPa) after a release: "
          f"{sum(int(r['max_after_release'] > plan_max) for r in rows)} sessions")
    ok = vents[np.isfinite(vents)]
    print(f"vent after a killed sender: {ok.size} of {len(rows)} measured, median {np.median(ok):.2f} ms, max {np.max(ok):.2f} ms "
          f"(bound: timeout 20 ms + one 1 ms tick = 21 ms)")


if __name__ == "__main__":
    main()

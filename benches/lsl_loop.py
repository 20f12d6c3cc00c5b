"""Benchmark of the LSL assist loop: `goalassist stream-wearer` and `goalassist run` in two
processes over loopback for about a minute at 1 kHz (not a test: it prints numbers).

    PYTHONPATH=python python benches/lsl_loop.py [--throws 19] [--no-realtime]

Prints, from the run's recording and the stand-in's counts:
* tick period: |interval between consecutive commands - 1 ms|, p50 / p99 / max;
* missed deadlines: share of robot samples answered more than 1 ms after they arrived
  (the loop's own deadline), and more than 1 ms after their acquisition stamp (end to end,
  including the stand-in's lateness and the transport);
* latency from the arrival of the newest EMG sample the command used to the push, p50 / p99;
* samples lost: sent by the stand-in minus received by the loop, per stream;
* CPU of the loop process (share of one core), and the stand-in's own lateness.
"""

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "tests"))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--throws", type=int, default=19, help="throws per distance (1, 2, 3 m); 19 is about 60 s")
    ap.add_argument("--no-realtime", action="store_true", help="run both processes at normal priority")
    ap.add_argument("--keep", default=None, help="folder to keep the recording in")
    ap.add_argument("--timeout-ms", type=float, default=1000.0, help="the run's watchdog (default 1000 ms, so that one stall of a loaded machine does not end the measurement; the gaps are reported against 20 ms)")
    args = ap.parse_args()
    from lsl_helpers import make_bank_and_estimator, names

    from goalassist.recordings import load_recording

    tmp = args.keep or tempfile.mkdtemp()
    os.makedirs(tmp, exist_ok=True)
    bank, est = make_bank_and_estimator(tmp)
    rt = [] if args.no_realtime else ["--realtime"]
    env = dict(os.environ, PYTHONPATH=os.path.join(HERE, "..", "python"))
    n = names()
    stats_path, rec_path = os.path.join(tmp, "stats.json"), os.path.join(tmp, "bench.h5")
    cmd = [sys.executable, "-m", "goalassist.cli"]
    sw_log = open(os.path.join(tmp, "stand-in.log"), "w")
    sw = subprocess.Popen([*cmd, "stream-wearer", *rt, "--distances", "1", "2", "3", "--throws", str(args.throws), "--stats", stats_path, *n], env=env, stdout=sw_log, stderr=subprocess.STDOUT)
    start = time.perf_counter()
    run = subprocess.run([*cmd, "run", *rt, "--bank", bank, "--estimator", est, "--record", rec_path, "--timeout-ms", str(args.timeout_ms), *n], env=env, capture_output=True, text=True)
    sw.wait(60)
    wall = time.perf_counter() - start
    out = run.stdout
    cpu = re.search(r"loop CPU (\d+)%", out)
    faults = [l for l in out.splitlines() if "FAULT" in l]
    if not os.path.exists(stats_path):
        sw_log.close()
        print(f"the stand-in wrote no statistics (exit code {sw.returncode}); it said:\n{open(sw_log.name).read()[-3000:]}\nthe loop said:\n{out[-1500:]}")
        return
    stats = json.load(open(stats_path))
    rec = load_recording(rec_path)
    c = rec.commands
    from goalassist.realtime.loop import PHASE_CODE

    # Commands that answer a robot sample while armed (a latched fault vents on its own clock).
    ans = (c["robot_index"] >= 0) & (c["phase"] != PHASE_CODE["fault"])
    idx = c["robot_index"][ans].astype(int)
    push = c["push_time"][ans]
    period = np.abs(np.diff(push) - 1e-3)
    own = push - rec.robot_arrival[idx]
    e2e = push - c["robot_time"][ans]
    lat = push - c["emg_arrival"][ans]
    pct = lambda a, q: np.percentile(a, q) * 1e3 if a.size else float("nan")  # noqa: E731
    if push.size < 2:
        print(f"the loop faulted after {push.size} ticks: {faults}; stand-in: {({k: v for k, v in stats.items() if k != 'throws'})}")
        return
    gaps = np.diff(rec.robot_arrival)
    duration = rec.robot_time[-1] - rec.robot_time[0]
    print(f"LSL assist loop, {duration:.1f} s at 1 kHz ({len(push)} ticks), {'SCHED_FIFO' if rt else 'normal priority'}, load average {os.getloadavg()[0]:.1f}, wall {wall:.0f} s")
    print(f"  tick period |dt - 1 ms|   p50 {pct(period, 50):.3f}  p99 {pct(period, 99):.3f}  max {period.max() * 1e3:.3f} ms")
    print(f"  missed 1 ms deadline      loop (after arrival) {100 * np.mean(own > 1e-3):.3f} %   end to end (after acquisition stamp) {100 * np.mean(e2e > 1e-3):.3f} %")
    print(f"  robot arrival -> push     p50 {pct(own, 50):.3f}  p99 {pct(own, 99):.3f}  max {own.max() * 1e3:.3f} ms")
    print(f"  EMG arrival -> push       p50 {pct(lat, 50):.3f}  p99 {pct(lat, 99):.3f}  max {lat.max() * 1e3:.3f} ms")
    print(f"  samples lost              EMG {stats['emg_sent'] - rec.emg.shape[0]} of {stats['emg_sent']}, robot {stats['robot_sent'] - rec.robot.shape[0]} of {stats['robot_sent']}")
    print(f"  robot arrival gaps        max {gaps.max() * 1e3:.1f} ms, {int(np.sum(gaps > 20e-3))} longer than the default 20 ms watchdog")
    print(f"  loop CPU                  {cpu.group(1) if cpu else '?'} % of one core")
    print(f"  stand-in                  late ticks {stats['late_ticks']} (max {stats['max_late_ms']:.1f} ms), commands not in by the next tick {stats['stale_commands']} ({100 * stats['stale_commands'] / stats['robot_sent']:.2f} %)")
    print(f"  throws                    {len(stats['throws'])}, scored {sum(t['scored'] for t in stats['throws'])}; faults: {faults or 'none'}")


if __name__ == "__main__":
    main()

"""Wall and CPU time of `goalassist reproduce` on its defaults (3 simulated subjects, 10
throws, 2 jobs), against the 5-minute budget on 2 cores. Not a test: it prints numbers.

    python benches/reproduce.py [--runs 1] [-- extra reproduce arguments]

Each run is the installed command in a fresh temporary folder, as a user runs it. Printed per
run: wall time, CPU time of the run and its workers (user + system; the machine's other load
stretches the wall time but hardly the CPU time), the 1-minute load average before and after,
and the sha256 of ``results.json`` (the same for every run of one version).

Measured on the 2-core machine at a load of 1.4-2: 230 s wall, 440 s CPU (before the line
search's warm start and the per-subject task chain: 336 s, 604 s).
"""

import argparse
import hashlib
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time

BUDGET_S = 300.0


def one_run(extra: list[str]) -> dict:
    out = tempfile.mkdtemp(prefix="goalassist-reproduce-")
    try:
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        load0 = os.getloadavg()[0]
        t0 = time.perf_counter()
        cmd = [sys.executable, "-c", "import sys; from goalassist.cli import main; sys.exit(main())", "reproduce", "--out", out, "--quiet", *extra]
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
        wall = time.perf_counter() - t0
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        with open(os.path.join(out, "results.json"), "rb") as f:
            digest = hashlib.sha256(f.read()).hexdigest()
        cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
        return {"wall": wall, "cpu": cpu, "load": (load0, os.getloadavg()[0]), "sha256": digest}
    finally:
        shutil.rmtree(out, ignore_errors=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=1)
    ap.add_argument("extra", nargs="*", help="more reproduce arguments (after --)")
    args = ap.parse_args()
    for k in range(args.runs):
        r = one_run(args.extra)
        verdict = "within" if r["wall"] <= BUDGET_S else "over"
        print(f"run {k + 1}: wall {r['wall']:.0f} s ({verdict} the {BUDGET_S:.0f} s budget), CPU {r['cpu']:.0f} s, load {r['load'][0]:.1f} -> {r['load'][1]:.1f}, results.json sha256 {r['sha256'][:16]}")


if __name__ == "__main__":
    main()

"""Speed-up of the study on a Dask LocalCluster with 1 vs 2 worker processes (and the local
local process pool for reference), and a check that all give byte-identical ``results.json``.

Prints wall times, the speed-up and the identity; no asserts. The machine's other load
enters the times, so run it on a quiet machine. Run:
``python benches/study_engine.py [--subjects 2] [--throws 3]``.
"""

import argparse
import time

from dask.distributed import LocalCluster

from goalassist.study import StudyConfig, run_study


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--subjects", type=int, default=2)
    ap.add_argument("--throws", type=int, default=3)
    args = ap.parse_args()
    cfg = StudyConfig(n_subjects=args.subjects, throws=args.throws, jobs=2)
    texts, times = {}, {}
    for workers in (1, 2):
        with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
            t0 = time.perf_counter()
            texts[f"dask {workers}"] = run_study(cfg, progress=False, scheduler=cluster.scheduler_address).to_json()
            times[f"dask {workers}"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    texts["local 2"] = run_study(cfg, progress=False).to_json()
    times["local 2"] = time.perf_counter() - t0
    print(f"study of {cfg.n_subjects} subjects x {cfg.throws} throws")
    for k, t in times.items():
        print(f"  {k:<9} workers: {t:7.1f} s")
    print(f"  speed-up 1 -> 2 Dask workers: {times['dask 1'] / times['dask 2']:.2f}x")
    print(f"  results.json byte-identical across engines: {len(set(texts.values())) == 1}")


if __name__ == "__main__":
    main()

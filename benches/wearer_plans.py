"""The simulated wearers' own plans as a fixed workload: capture them from a small study, then
re-solve every captured problem with one build of goalassist and compare two builds' times,
iterations, statuses and final costs. Not a test: it prints numbers.

    python benches/wearer_plans.py capture plans.pkl [--seed 3]
    PYTHONPATH=/path/to/build-a python benches/wearer_plans.py solve plans.pkl a.json
    PYTHONPATH=/path/to/build-b python benches/wearer_plans.py solve plans.pkl b.json
    python benches/wearer_plans.py compare a.json b.json

`capture` runs `goalassist reproduce --subjects 2 --throws 2 --jobs 1` and keeps every call of
`SimulatedSubject.plan` (the wearer, the distance, its internal model, the start and the warm
start), so both builds solve exactly the same problems. The plans are non-convex: two
solvers may end in different local minima, so `compare` reports the distribution of the
relative cost difference, not just its mean.

Measured (seed 3, 102 plans; both builds at once, one per core): the line search that
starts from twice the last accepted step against the one that always started from 1:
solve time 75.9 -> 59.2 s, iterations 8105 -> 10312, final cost equal at the median
(better in 52 plans, worse in 50; 5-95 % of the relative difference -2.8 % to +3.6 %), plans
that ended at the iteration cap 2 -> 4.
"""

import argparse
import collections
import json
import pickle
import tempfile
import time

import numpy as np


def capture(path: str, seed: int) -> None:
    from goalassist.cli import main
    from goalassist.wearer import subject as S

    plan, problems = S.SimulatedSubject.plan, []

    def recording(self, distance, model, x0, u_init=None):
        problems.append((pickle.dumps(self), distance, model, x0, u_init))
        return plan(self, distance, model, x0, u_init=u_init)

    S.SimulatedSubject.plan = recording
    with tempfile.TemporaryDirectory() as out:
        main(["reproduce", "--subjects", "2", "--throws", "2", "--seed", str(seed), "--jobs", "1", "--out", out, "--quiet", "--no-banks"])
    with open(path, "wb") as f:
        pickle.dump(problems, f)
    print(f"{len(problems)} plans captured into {path}")


def solve(path: str, out: str) -> None:
    with open(path, "rb") as f:
        problems = pickle.load(f)
    rows = []
    for blob, distance, model, x0, u_init in problems:
        wearer = pickle.loads(blob)
        t0 = time.perf_counter()
        sol = wearer.plan(distance, model, x0, u_init=u_init)
        rows.append({"time": time.perf_counter() - t0, "iterations": int(sol.iterations), "status": str(sol.status), "cost": float(sol.cost)})
    with open(out, "w") as f:
        json.dump(rows, f)
    print(f"{out}: {len(rows)} plans, {sum(r['time'] for r in rows):.1f} s, {sum(r['iterations'] for r in rows)} iterations")


def compare(a_path: str, b_path: str) -> None:
    a, b = (json.load(open(p)) for p in (a_path, b_path))
    total = lambda rows, k: sum(r[k] for r in rows)  # noqa: E731
    print(f"time {total(a, 'time'):.1f} -> {total(b, 'time'):.1f} s, iterations {total(a, 'iterations')} -> {total(b, 'iterations')}")
    print("statuses (a, b):", dict(collections.Counter((x["status"], y["status"]) for x, y in zip(a, b))))
    rel = np.array([(y["cost"] - x["cost"]) / x["cost"] for x, y in zip(a, b)])
    q = np.quantile(rel, [0.05, 0.5, 0.95])
    print(f"relative cost b vs a: better in {(rel < 0).sum()}, worse in {(rel > 0).sum()}; 5/50/95 %: {q[0]:+.4f} {q[1]:+.4f} {q[2]:+.4f}")


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="what", required=True)
    c = sub.add_parser("capture")
    c.add_argument("path")
    c.add_argument("--seed", type=int, default=3)
    s = sub.add_parser("solve")
    s.add_argument("path")
    s.add_argument("out")
    m = sub.add_parser("compare")
    m.add_argument("a")
    m.add_argument("b")
    args = ap.parse_args()
    if args.what == "capture":
        capture(args.path, args.seed)
    elif args.what == "solve":
        solve(args.path, args.out)
    else:
        compare(args.a, args.b)

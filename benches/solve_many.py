"""Parallel banks and receding-horizon re-planning, in one run.

    python benches/solve_many.py [--reps 5]

1. ``ga.solve_many`` on a bank of independent problems (default-subject throws to 1-3 m and
   torque-driven reaches) against the sequential loop of ``ga.solve``: wall times, speed-up
   and a check that the results are bit-identical.
2. Receding horizon: a 0.5 s torque-driven reach (N = 50, dt = 10 ms) re-planned every 10 ms
   from the state the plant reached (the plant is the model plus Gaussian state noise of
   standard deviation ``sd`` per step), three ways, each from the previous plan shifted by one
   knot: ``warm`` is ``Solver.solve(x, warm=True, shift=1)`` (the controls shifted, single
   shooting from their rollout); ``x_init`` also passes the shifted state trajectory
   (``solve(x, u_init=u, x_init=x_plan)``, its last knot the model's step; multiple shooting:
   the measured state opens a gap at knot 0 that the first full step closes); ``u_init`` is
   ``warm`` through the arguments. Prints per-replan time (median, p99) and outer iterations
   (median, max) over 200 re-plans per row.
   Measured (load 0.8): the three take the same 3 iterations at the median; per re-plan
   ``warm`` 0.068 ms (p99 0.20 ms), ``x_init`` 0.072 ms (p99 0.21 ms) at sd = 1e-3; at
   sd = 0.05 ``warm`` 0.067 ms (p99 0.22 ms, worst 7 iterations), ``x_init`` 0.071 ms (p99
   0.20 ms, worst 4 iterations). The state shift costs a few microseconds per call (the gaps'
   bookkeeping, the extra array) and only pays under large disturbances, so ``warm=True``
   stays the controls-only shift; pass ``x_init`` when the plant can be pushed far from the
   plan.
No asserts: timings depend on the machine's load.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import numpy as np

import goalassist as ga


def bank():
    s = ga.Subject()
    plant, w = ga.ArmPam(s), ga.ThrowWeights()
    out = []
    for d in (1.0, 1.5, 2.0, 2.5, 3.0):
        task = ga.ThrowTask(distance=d)
        out.append(dict(model=plant, x0=task.start_state(), cost=w.cost(task.release_target(s)), horizon=task.horizon, dt=task.dt,
                        u_init=np.full((task.horizon, 2), 0.1), max_iter=500))
    for q1 in np.linspace(0.6, 1.6, 5):
        cost = ga.Cost(R=1e-3, Qf=np.array([1e3, 1e3, 10.0, 10.0]), x_target=np.array([q1, 1.4, 0.0, 0.0]))
        out.append(dict(model=s.arm(), x0=np.array([0.3, 0.6, 0, 0]), cost=cost, horizon=500, dt=1e-3))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--reps", type=int, default=5)
    args = ap.parse_args()
    problems = bank()
    print(f"machine: {os.cpu_count()} logical cores, load average {os.getloadavg()[0]:.2f}")
    seq, par = [], []
    for _ in range(args.reps):
        t0 = time.perf_counter()
        a = [ga.solve(**p) for p in problems]
        t1 = time.perf_counter()
        b = ga.solve_many(problems)
        t2 = time.perf_counter()
        seq.append(t1 - t0)
        par.append(t2 - t1)
    same = all(np.array_equal(x.u, y.u) and np.array_equal(x.K, y.K) and x.cost == y.cost for x, y in zip(a, b))
    print(f"bank of {len(problems)} problems ({sum(len(s.trace['cost']) for s in a)} iterations): sequential median {1e3 * statistics.median(seq):.1f} ms, "
          f"solve_many median {1e3 * statistics.median(par):.1f} ms, speed-up {statistics.median(seq) / statistics.median(par):.2f}x; bit-identical: {same}")

    arm, dt, n = ga.Subject().arm(), 0.01, 50
    cost = ga.Cost(R=1e-2, Qf=np.array([1e3, 1e3, 10.0, 10.0]), x_target=np.array([1.2, 1.4, 0.0, 0.0]))
    print(f"receding horizon N={n} dt={dt:g}, 200 re-plans per row, each from the previous plan shifted by one knot:")
    for sd in (1e-3, 5e-2):
        for start in ("warm", "x_init", "u_init"):
            receding_horizon(arm, cost, n, dt, sd, start)


def receding_horizon(arm, cost, n: int, dt: float, sd: float, start: str, replans: int = 200) -> None:
    """Re-plan every `dt` from the plant's state (the model plus state noise `sd`), started
    from the previous plan shifted by one knot as `start` says (see the module docstring)."""
    solver = ga.Solver(arm, cost, n, dt)
    x = np.array([0.3, 0.6, 0.0, 0.0])
    sol = solver.solve(x)
    times, iters, converged = [], [], True
    rng = np.random.default_rng(0)
    for _ in range(replans):
        x = arm.step(x, sol.u[0], dt) + rng.normal(0.0, sd, 4)
        u = np.vstack([sol.u[1:], sol.u[-1:]])
        x_plan = np.vstack([sol.x[1:], arm.step(sol.x[-1], sol.u[-1], dt)[None]])
        t0 = time.perf_counter()
        if start == "warm":
            sol = solver.solve(x, warm=True, shift=1)
        elif start == "x_init":
            sol = solver.solve(x, u_init=u, x_init=x_plan)
        else:
            sol = solver.solve(x, u_init=u)
        times.append(time.perf_counter() - t0)
        iters.append(len(sol.trace["cost"]))
        converged &= sol.converged
    print(f"  sd={sd:g} {start:7s} per re-plan median {1e3 * statistics.median(times):.3f} ms, p99 {1e3 * np.percentile(times, 99):.3f} ms; "
          f"iterations median {statistics.median(iters):g}, max {max(iters)}; all converged: {converged}")

if __name__ == "__main__":
    main()

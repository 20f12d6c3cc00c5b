"""iLQG on the muscle arm: predicted against Monte Carlo expected cost, and iLQG against iLQR.

    python benches/ilqg_muscle.py [--samples 300] [--horizon 50] [--dt 0.01]

A 15 cm reach of Li & Todorov's six-muscle arm (``MuscleArm.li_todorov()``, 0.5 s), energy
plus terminal error, under ``MotorNoise(scale, constant=0.01)`` for scale 0.05, 0.2 and 0.5.
iLQR is solved from 1 % excitation; iLQG from the same start. Each policy
``u = clip(u_bar + K (x - x_bar), 0, 1)`` is run closed loop with ``u + eps`` driving the arm
(its activation dynamics clip the excitation to [0, 1]); both policies see the same draws.
Prints, per scale: iLQG's status, iterations and solve time, its predicted expected cost
(``Solution.expected_cost``) and the Monte Carlo mean (with its standard error), iLQR's
Monte Carlo mean, and the paired difference iLQR - iLQG. No asserts: this measures an open
problem (issue 25, item 1), see below.

Measured (300 throws, the defaults): the second-order iLQG does not hold on this arm. At
scale 0.05, 0.2, 0.5 it ends ``max-iterations`` after 1549, 1686, 1815 iterations, predicts
0.061, 0.096, 0.084 where Monte Carlo gives 380, 48, 1171, against iLQR's 6.8, 8.8, 15.0
under the same draws. Both clips rectify: the noise near zero excitation
(``E[clip(u + eps)] > u``) and the feedback ``K dx`` on commands near zero (iLQR's gains
reach 700-7000 per unit state with ``R dt = 1e-4``), which an expansion around the
nominal does not see. With ``--horizon 400 --dt 0.00125`` (0.5 s in 1.25 ms steps, iLQG
started from the iLQR plan) the iLQG policy was the better one (7.5 against 77 at scale 0.5)
but still predicted 4.5e-4. Without the constant part (``constant=0``, scale 0.05, the
defaults otherwise, 100 throws) iLQG converges, predicts 3.6e-4 and gives 2.5e-3, iLQR 2.3e-3.

Re-measured at ``--horizon 400 --dt 0.00125`` (300 throws, iLQG from 1 % excitation): iLQR
converges (134 iterations, cost 3.7e-4); iLQG ends ``max-iterations`` (1463, 1459, 1387) and
predicts 0.011, 0.0016, 0.00045 at scale 0.05, 0.2, 0.5 where Monte Carlo gives 39.9, 76.4,
7.5 against iLQR's 88.5, 85.3, 75.2. Where the cost comes from (iLQR's policy, 60 throws):
80 % of its commands are below 0.01 (48 % exactly 0), so the constant part alone excites the
idle muscles on average; the plan run open loop and noise-free with the rectified mean
``E max(0, u + eps)`` in place of ``u`` already ends at terminal cost 13.6 (scale 0.05) and
10.8 (0.5), which is the open-loop (``K = 0``) Monte Carlo cost, 14.3 and 16.5. Feedback then
makes it worse through the policy's own clip: ``K`` scaled by 0.1, 0.3, 1 gives 86, 93, 89
(scale 0.05); the same ``K`` without the policy's clip (the arm still clips) gives 12.5, and
``K`` on the joint states only, 99. The gains reach 7074 per unit joint state (103 on the
activations) while the commands they act on sit near 0, so ``clip(u_bar + K dx, 0, 1)``
passes only the positive half of each correction.

Tried, not kept: iLQG on the mean of the noisy step (5-point Gauss-Hermite along each
control's noise, exact for the muscle arm's separable activations; 25 model evaluations per
step, 275-418 s per solve at N = 400; Monte Carlo in Rust, 300 throws of its own draws,
the three policies paired). It removes the first effect (the plan's mean path is
the noisy arm's) but not the second: Monte Carlo 0.51 at scale 0.05 (iLQR 86.7, iLQG 40.2)
but 164 at 0.2 (iLQR 83.5, iLQG 75.7) and 167 at 0.5 (iLQR 74.6, iLQG 7.2), prediction
0.016, 0.0018, 0.045; at N = 100 (iterations
capped at 150) 5.3, 211, 75 against iLQG's 0.30, 2.7, 26.8. A prediction that agrees with
Monte Carlo has to carry the state's spread through the policy's clip (sigma points over the
state as well as the noise, e.g. an unscented closed-loop rollout), and the gains then have
to pay for what the clip rectifies.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests"))

import goalassist as ga  # noqa: E402
from test_muscle_arm import REACHES, ik  # noqa: E402


def muscle_reach(n: int, dt: float):
    """Li & Todorov's muscle arm, a 15 cm reach from the centre of its workspace: model,
    start and cost (energy plus terminal error; the horizon does not enter)."""
    m = ga.MuscleArm.li_todorov()
    q0 = np.array(m.optimal_angles)
    qt = ik(m, m.arm.hand_position(q0) + np.array(REACHES[0]))
    cost = ga.Cost(R=1e-2, Qf=np.r_[1e4, 1e4, 1e2, 1e2, np.zeros(6)], x_target=np.r_[qt, np.zeros(8)])
    return m, np.r_[q0, np.zeros(8)], cost


def muscle_closed_loop(model, cost, sol, noise, dt, z):
    """Total costs of `u = clip(u_bar + K (x - x_bar), 0, 1)` with `u + eps` driving the arm
    (whose activation dynamics clip the excitation to [0, 1]), `eps = (scale u + constant) z`
    for the standard-normal draws `z` (samples, N, 6)."""
    qf, target = np.asarray(cost.Qf), np.asarray(cost.x_target)
    costs = np.empty(len(z))
    for i in range(len(z)):
        x, total = sol.x[0].copy(), 0.0
        for t in range(sol.horizon):
            u = np.clip(sol.u[t] + sol.K[t] @ (x - sol.x[t]), 0.0, 1.0)
            total += dt * 0.5 * cost.R * u @ u
            x = model.step(x, u + noise.std(u) * z[i, t], dt)
        costs[i] = total + 0.5 * (x - target) @ (qf * (x - target))
    return costs


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=300)
    ap.add_argument("--horizon", type=int, default=50)
    ap.add_argument("--dt", type=float, default=0.01)
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args()
    n, dt = a.horizon, a.dt
    m, x0, cost = muscle_reach(n, dt)
    t0 = time.perf_counter()
    ilqr = ga.solve(m, x0, cost, n, dt, u_init=np.full((n, 6), 0.01), max_iter=2000)
    print(f"reach N = {n}, dt = {dt * 1e3:g} ms, {a.samples} throws per policy; iLQR {ilqr.status} after {ilqr.iterations} ({time.perf_counter() - t0:.1f} s), cost {ilqr.cost:.4g}")
    z = np.random.default_rng(a.seed).standard_normal((a.samples, n, 6))
    print(f"{'scale':>6} {'iLQG status':>15} {'iter':>5} {'time s':>7} {'predicted':>10} {'MC iLQG':>10} {'+-':>8} {'pred/MC':>8} {'MC iLQR':>10} {'iLQR-iLQG':>10} {'+-':>8}")
    for scale in (0.05, 0.2, 0.5):
        noise = ga.MotorNoise(scale=scale, constant=0.01)
        t0 = time.perf_counter()
        g = ga.solve(m, x0, cost, n, dt, u_init=np.full((n, 6), 0.01), max_iter=2000, noise=noise)
        elapsed = time.perf_counter() - t0
        cg, cr = muscle_closed_loop(m, cost, g, noise, dt, z), muscle_closed_loop(m, cost, ilqr, noise, dt, z)
        d = cr - cg
        se = lambda v: v.std(ddof=1) / np.sqrt(len(v))  # noqa: E731
        print(
            f"{scale:>6g} {g.status:>15} {g.iterations:>5} {elapsed:>7.1f} {g.expected_cost:>10.4g} {cg.mean():>10.4g} {se(cg):>8.2g} "
            f"{g.expected_cost / cg.mean():>8.3f} {cr.mean():>10.4g} {d.mean():>10.4g} {se(d):>8.2g}"
        )


if __name__ == "__main__":
    main()

"""The `goalassist` command line."""

from __future__ import annotations

import argparse
import sys

import numpy as np


def _demo(args) -> int:
    from .planning import plan_throw
    from .subject import Subject
    from .throw import ThrowTask, ball_flight

    subject = Subject(body_mass=args.body_mass, height=args.height)
    print(f"Simulated subject: {subject.body_mass:g} kg, {subject.height:g} m, in the exoskeleton, 0.6 kg ball")
    for d in args.distances:
        task = ThrowTask(distance=d)
        policy = plan_throw(subject, task)
        flight = ball_flight(subject, policy.release_state, task)
        target = task.release_target(subject)
        err = policy.release_error
        sol = policy.solution
        print(
            f"{d:.1f} m: target q=({target[0]:.3f}, {target[1]:.3f}) rad, qd=({target[2]:.2f}, {target[3]:.2f}) rad/s | "
            f"iLQR {sol.status} in {sol.iterations} it, cost {sol.cost:.3f} | "
            f"release error q {err[0]:.4f} {err[1]:.4f} rad, qd {err[2]:.4f} {err[3]:.4f} rad/s | "
            f"peak pressure {sol.u.max():.2f} MPa | ball {'SCORES' if flight.scored else 'misses'} (miss {flight.miss:+.3f} m)"
        )
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="goalassist", description="Intention-driven optimal assistive control of a pneumatic exoskeleton (simulated).")
    sub = p.add_subparsers(dest="command", required=True)
    demo = sub.add_parser("demo", help="plan optimal PAM throws for a simulated subject and print release targets, errors and outcomes")
    demo.add_argument("--distances", type=float, nargs="+", default=[1.0, 2.0, 3.0], help="goal distances in m (default: 1 2 3)")
    demo.add_argument("--body-mass", type=float, default=70.0, help="kg (default 70)")
    demo.add_argument("--height", type=float, default=1.70, help="m (default 1.70)")
    demo.set_defaults(func=_demo)
    return p


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    np.set_printoptions(precision=4, suppress=True)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())

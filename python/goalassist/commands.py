"""The library's own commands: ``plan`` (a policy bank for a subject, fixed goals or designed
to a tolerance) and ``demo`` (optimal throws and their outcomes, printed)."""

from __future__ import annotations

import sys
import warnings

from ._options import body_options, cli_names


def _demo(args) -> int:
    from .planning import plan_throw
    from .subject import Subject
    from .throw import ThrowTask, ball_flight

    from ._validation import OutOfRangeWarning

    try:
        subject = Subject(body_mass=args.body_mass, height=args.height)
        tasks = [ThrowTask(distance=d) for d in args.distances]
        for task in tasks:
            task.release_target(subject)
    except ValueError as e:
        raise SystemExit(f"goalassist demo: error: {cli_names(e)}") from None
    print(f"Simulated subject: {subject.body_mass:g} kg, {subject.height:g} m, in the exoskeleton, 0.6 kg ball")
    for d, task in zip(args.distances, tasks):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", OutOfRangeWarning)  # the status says it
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


def _plan(args) -> int:
    from ._core import BlendedPolicy
    from ._validation import OutOfRangeWarning, output_file
    from .planning import plan_throw
    from .policy_io import save_policies
    from .subject import Subject
    from .throw import ThrowTask, ball_flight

    if args.goal_range is not None:
        return _plan_to_tolerance(args)
    if args.tol_angle is not None or args.tol_velocity is not None:
        raise SystemExit("goalassist plan: error: --tol-angle and --tol-velocity go with --goal-range (an adaptive bank)")
    distances = sorted(set(args.distances or (1.0, 3.0)))
    if len(distances) < 2:
        raise SystemExit("goalassist plan: error: --distances needs at least two different goals (a bank blends >= 2 policies)")
    try:
        output_file(args.out, "--out")
        subject = Subject(body_mass=args.body_mass, height=args.height)
        tasks = [ThrowTask(distance=d) for d in distances]
        for task in tasks:
            task.release_target(subject)  # refuses a hoop behind the release point, naming distance
        if args.temperature is not None and not args.temperature > 0:
            raise ValueError(f"temperature must be > 0, got {args.temperature}")
    except ValueError as e:
        raise SystemExit(f"goalassist plan: error: {cli_names(e)}") from None
    policies, unreachable = [], []
    for d, task in zip(distances, tasks):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", OutOfRangeWarning)  # reported below, in one line
            policy = plan_throw(subject, task)
        flight = ball_flight(subject, policy.release_state, task)
        err = policy.release_error
        print(
            f"{d:g} m: iLQR {policy.solution.status}, cost {policy.solution.cost:.3f}, release error q {err[0]:.4f} {err[1]:.4f} rad, "
            f"qd {err[2]:.4f} {err[3]:.4f} rad/s, lands at {flight.distance:.3f} m"
        )
        if policy.solution.status != "converged":
            unreachable.append(f"{d:g} m ({policy.solution.status}, lands at {flight.distance:.2f} m)")
        policies.append(policy)
    if unreachable:
        raise SystemExit(
            f"goalassist plan: error: --distances {', '.join(unreachable)}: the optimal throw misses its release target within the "
            f"0-0.8 MPa limit for a {subject.body_mass:g} kg, {subject.height:g} m subject; no bank written"
        )
    bank = BlendedPolicy(policies, temperature=args.temperature)
    save_policies(args.out, bank)
    print(f"Wrote a bank of {bank.n_policies} policies ({subject.body_mass:g} kg, {subject.height:g} m, temperature {bank.temperature:g}) to {args.out}")
    return 0


def _plan_to_tolerance(args) -> int:
    """`plan --goal-range LO HI --tol-angle A --tol-velocity V`: an adaptive bank."""
    from ._validation import OutOfRangeWarning, output_file
    from .bank_design import ToleranceWarning, plan_bank
    from .policy_io import save_policies
    from .subject import Subject

    if args.distances is not None:
        raise SystemExit("goalassist plan: error: give --distances or --goal-range, not both")
    options = {"goal_range": "--goal-range", "tol_angle": "--tol-angle", "tol_velocity": "--tol-velocity", "max_policies": "--max-policies", "probes": "--probes"}
    try:
        output_file(args.out, "--out")
        subject = Subject(body_mass=args.body_mass, height=args.height)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", OutOfRangeWarning)
            warnings.simplefilter("ignore", ToleranceWarning)  # the status is printed below
            design = plan_bank(
                subject,
                goal_range=tuple(args.goal_range),
                tol_angle=args.tol_angle,
                tol_velocity=args.tol_velocity,
                temperature=args.temperature,
                max_policies=args.max_policies,
                probes=args.probes,
            )
    except ValueError as e:
        text = cli_names(e)
        for name, option in options.items():
            if text.startswith(name + " ") or text.startswith(name + ":"):
                text = option + text[len(name) :]
        raise SystemExit(f"goalassist plan: error: {text}") from None
    bad = [f"{p.task.distance:g} m ({p.solution.status})" for p in design.bank.policies if p.solution.status != "converged"]
    if bad:
        raise SystemExit(f"goalassist plan: error: --goal-range: {', '.join(bad)} out of reach within 0-0.8 MPa for this subject; no bank written")
    for w in caught:
        print(f"warning: {w.message}")
    worst = design.curve.worst()
    print(f"Adaptive bank for {args.goal_range[0]:g}-{args.goal_range[1]:g} m ({subject.body_mass:g} kg, {subject.height:g} m, temperature {design.bank.temperature:g}):")
    print(f"  {design.size} policies at knots {', '.join(f'{k:g}' for k in design.knots)} m")
    print(
        f"  worst release error against the optimum over {len(design.curve.goals)} measured goals: {worst['angle']:.4f} rad, "
        f"{worst['velocity']:.4f} rad/s; landing miss {1e3 * worst['miss']:.1f} mm"
    )
    save_policies(args.out, design.bank)
    print(f"Wrote the bank to {args.out}")
    if not design.met:
        tol = ", ".join(f"{x:g} {u}" for x, u in ((args.tol_angle, "rad"), (args.tol_velocity, "rad/s")) if x is not None)
        print(f"goalassist plan: error: tolerance {tol} not met (status {design.status}; at most --max-policies {args.max_policies})", file=sys.stderr)
        return 1
    return 0


def add_commands(sub) -> None:
    """Register ``plan`` and ``demo`` on the CLI's subparsers."""
    plan = sub.add_parser(
        "plan",
        help="compute a bank of optimal throw policies for a subject and save it to a file",
        description="Plan the optimal PAM throw to each distance for a subject in the exoskeleton and save them as a policy bank "
        "(goalassist.load_policies reads it back). With --goal-range LO HI and --tol-angle/--tol-velocity, the goals are chosen "
        "adaptively (goalassist.plan_bank) until the blended throw to any goal in the range releases within the tolerance of that "
        "goal's optimum; prints the knots, the bank size and the worst error, and exits with status 1 if the tolerance is not met.",
    )
    plan.add_argument("--out", required=True, help="bank file to write (e.g. bank.gab)")
    plan.add_argument("--distances", type=float, nargs="+", default=None, help="goal distances in m, at least two (default: 1 3)")
    body_options(plan)
    plan.add_argument("--temperature", type=float, default=None, help="LBC temperature of the bank (default: the core's)")
    from ._core import MAX_POLICIES

    plan.add_argument("--goal-range", type=float, nargs=2, default=None, metavar=("LO", "HI"), help="design the bank adaptively for every goal in LO-HI m, instead of --distances")
    plan.add_argument("--tol-angle", type=float, default=None, help="with --goal-range: largest release-angle error against the optimum (rad)")
    plan.add_argument("--tol-velocity", type=float, default=None, help="with --goal-range: largest release-velocity error against the optimum (rad/s)")
    plan.add_argument("--max-policies", type=int, default=MAX_POLICIES, help=f"with --goal-range: largest bank (default {MAX_POLICIES}); exit status 1 if the tolerance needs more")
    plan.add_argument("--probes", type=int, default=7, help="with --goal-range: goals measured inside each segment, 1, 3, 7 or 15 (default 7)")
    plan.set_defaults(func=_plan)
    demo = sub.add_parser("demo", help="plan optimal PAM throws for a simulated subject and print release targets, errors and outcomes")
    demo.add_argument("--distances", type=float, nargs="+", default=[1.0, 2.0, 3.0], help="goal distances in m (default: 1 2 3)")
    body_options(demo)
    demo.set_defaults(func=_demo)

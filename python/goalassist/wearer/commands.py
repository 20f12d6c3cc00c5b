"""``goalassist animate``: a throw drawn as a GIF (and a still): the optimal plan, a bank's
blended rollout, a recorded trial, or an assisted throw of a simulated wearer, which is why
the command belongs to the wearer application."""

from __future__ import annotations

from .._options import body_options, cli_names


def _animate(args) -> int:
    from .._validation import output_file
    from ..animation import animate_throw, draw_throw
    from ..subject import Subject
    from ..throw import ThrowTask

    try:
        output_file(args.out, "--out")
        if not args.out.lower().endswith(".gif"):
            raise ValueError(f"--out must end in .gif, got {args.out!r}")
        if args.still is not None:
            output_file(args.still, "--still")
        subject = Subject(body_mass=args.body_mass, height=args.height)
        task = ThrowTask(distance=args.distance)
        task.release_target(subject)
        throw, shown = _animated_throw(args, subject, task)
    except ValueError as e:
        raise SystemExit(f"goalassist animate: error: {cli_names(e, {'distance': '--distance'})}") from None
    anim = animate_throw(throw, args.out, subject=shown, task=task, fps=args.fps, slowdown=args.slowdown)
    rec = anim.record
    f = rec.flight
    print(
        f"{rec.label}: release at {rec.release_time:.3f} s, ball {'SCORES' if f.scored else 'misses'} "
        f"(lands {f.distance:.3f} m from the shoulder, miss {f.miss:+.3f} m)"
    )
    print(f"Wrote {anim.n_frames} frames ({anim.n_frames / args.fps:.1f} s at {args.fps:g} fps, {args.slowdown:g}x slow motion) to {args.out}")
    if args.still is not None:
        draw_throw(throw, subject=shown, task=task).savefig(args.still, dpi=90)
        print(f"Wrote the whole throw as one picture to {args.still}")
    return 0


def _animated_throw(args, subject, task):
    """The throw `animate` draws and the body to draw it with."""
    import warnings

    from .._core import DEFAULT_LATENCY_MS, DEFAULT_WINDOW_MS, BlendedPolicy
    from ..assist import assist_controller
    from ..blend import calibrate_weights, goal_weights
    from ..estimator import GoalEstimator
    from ..features import onset_features
    from ..planning import plan_throw
    from . import SimulatedSubject
    from ..throw import ThrowTask
    from ..trials import load_trials

    if args.trials is not None:
        trials = load_trials(args.trials)
        if not 0 <= args.index < len(trials):
            raise ValueError(f"--index must be in [0, {len(trials)}) for {args.trials}, got {args.index}")
        return trials[args.index], subject
    if args.wearer is not None:
        wearer = SimulatedSubject(seed=args.wearer)
        bank = BlendedPolicy([plan_throw(wearer.body, ThrowTask(distance=d)) for d in args.bank])
        X, y = onset_features(wearer.throw_trials(distances=tuple(args.bank), n=10), latency_ms=DEFAULT_LATENCY_MS, window_ms=DEFAULT_WINDOW_MS)
        ctrl = assist_controller(bank, GoalEstimator().fit(X, y).to_linear())
        trial = wearer.throw(task.distance, k=args.k, assist=ctrl)
        print(f"Simulated wearer {wearer.subject_id}: goal estimate {ctrl.goal_estimate:.2f} m for a {task.distance:g} m throw")
        return trial, wearer.body
    if args.blend is not None:
        goals = sorted(set(args.blend))
        if len(goals) < 2:
            raise ValueError("--blend needs at least two different goals")
        bank = BlendedPolicy([plan_throw(subject, ThrowTask(distance=d)) for d in goals])
        wmap = calibrate_weights(bank, subject, goal_range=(goals[0], goals[-1]))
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            weights = goal_weights(wmap, task.distance)
        for w in caught:
            print(f"warning: {w.message}")
        return bank.rollout(task.start_state(), weights), subject
    return plan_throw(subject, task), subject


def add_commands(sub) -> None:
    """Register ``animate`` on the CLI's subparsers."""
    anim = sub.add_parser(
        "animate",
        help="draw a throw as a GIF: the arm in the exoskeleton, PAM pressures, the ball's flight and the hoop",
        description="Animate one throw: by default the optimal plan to --distance; with --blend, the blended rollout of a bank; "
        "with --wearer, a simulated wearer's assisted throw (online goal estimate, 1 m + 3 m bank); with --trials, a recorded trial.",
    )
    anim.add_argument("--out", required=True, help="GIF file to write (e.g. throw.gif)")
    anim.add_argument("--distance", type=float, default=2.0, help="goal distance in m (default 2)")
    body_options(anim)
    anim.add_argument("--blend", type=float, nargs="+", default=None, metavar="D", help="animate the blended rollout of a bank planned for these goals (m)")
    anim.add_argument("--wearer", type=int, default=None, metavar="SEED", help="animate an assisted throw of SimulatedSubject(seed=SEED)")
    anim.add_argument("--bank", type=float, nargs="+", default=[1.0, 3.0], metavar="D", help="with --wearer: the bank's goals (default: 1 3)")
    anim.add_argument("--k", type=int, default=0, help="with --wearer: the trial number (default 0)")
    anim.add_argument("--trials", default=None, help="animate a trial from this trial file (goalassist.save_trials format)")
    anim.add_argument("--index", type=int, default=0, help="with --trials: which trial (default 0)")
    anim.add_argument("--fps", type=float, default=20.0, help="frames per second (default 20)")
    anim.add_argument("--slowdown", type=float, default=4.0, help="slow motion factor (default 4)")
    anim.add_argument("--still", default=None, help="also write the whole throw as one PNG picture")
    anim.set_defaults(func=_animate)

"""The live loop's commands: ``run`` (the assist loop on LSL streams), ``stream-wearer`` (the
hardware stand-in) and ``train`` (a goal estimator from recordings or a simulated wearer)."""

from __future__ import annotations

import argparse
import math
import os
import signal
import sys
import threading

import numpy as np

from .. import streams as S
from .._core import DEFAULT_LATENCY_MS, DEFAULT_MODE, DEFAULT_WINDOW_MS


def _realtime_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--realtime", action="store_true", help="run the loop under SCHED_FIFO (Linux, root or CAP_SYS_NICE); falls back to normal priority")
    p.add_argument("--rt-priority", type=int, default=50, help="SCHED_FIFO priority with --realtime (default 50)")


def _stream_options(p: argparse.ArgumentParser, markers: bool = True) -> None:
    g = p.add_argument_group("streams (LSL name and type)")
    for role, spec in (("emg", S.EMG), ("robot", S.ROBOT), ("command", S.COMMAND)) + ((("markers", S.MARKERS),) if markers else ()):
        g.add_argument(f"--{role}-name", default=spec.name, help=f"default {spec.name}")
        g.add_argument(f"--{role}-type", default=spec.type, help=f"default {spec.type}")


def _specs(args) -> dict:
    out = {}
    for role, spec in (("emg", S.EMG), ("robot", S.ROBOT), ("command", S.COMMAND), ("markers", S.MARKERS)):
        name = getattr(args, f"{role}_name", None)
        if name is not None:
            out[role] = spec.renamed(name, getattr(args, f"{role}_type"))
    return out


def _fail(cmd: str, msg) -> SystemExit:
    return SystemExit(f"goalassist {cmd}: error: {msg}")


#: Keyword names in the library's messages, and the flag a user of the CLI typed for each.
_FLAGS = {name: "--" + name.replace("_", "-") for name in (
    "latency_ms", "window_ms", "timeout_ms", "emg_wait_ms", "resolve_timeout", "emg_lag_ms",
    "fault_at", "wait_timeout", "emg_max", "emg_channels", "emg_rate")}


def _flagged(msg) -> str:
    """`msg` with the library's argument names replaced by the CLI flags they come from."""
    import re

    return re.sub(r"\b(" + "|".join(_FLAGS) + r")\b", lambda m: _FLAGS[m.group(1)], str(msg))


def _require_lsl(cmd: str, quiet: bool = True) -> None:
    """Fail in one line, before anything else, when the ``lsl`` extra is missing; then make
    liblsl's own log quiet (errors included: a normal end logs "Stream transmission broke
    off") unless `quiet` is False or the user configures liblsl (LSLAPICFG or an
    lsl_api.cfg of their own, which then decides)."""
    import importlib.util

    missing = [m for m in ("pylsl", "h5py") if importlib.util.find_spec(m) is None]
    if missing:
        raise _fail(cmd, f"the live loop needs the 'lsl' extra ({' and '.join(missing)} missing): pip install \".[lsl]\" from a clone of goalassist")
    if quiet and not _user_lsl_config():
        import pylsl

        pylsl.set_config_content("[log]\nlevel = -3\n")


def _user_lsl_config() -> bool:
    paths = ("lsl_api.cfg", os.path.expanduser("~/lsl_api/lsl_api.cfg"), "/etc/lsl_api/lsl_api.cfg")
    return bool(os.environ.get("LSLAPICFG")) or any(os.path.exists(p) for p in paths)


def _check_numbers(cmd: str, args, positive=(), non_negative=()) -> None:
    for name in positive:
        v = getattr(args, name)
        if v is not None and not (math.isfinite(v) and v > 0):
            raise _fail(cmd, f"{_FLAGS.get(name, '--' + name.replace('_', '-'))} must be > 0, got {v:g}")
    for name in non_negative:
        v = getattr(args, name)
        if v is not None and not (math.isfinite(v) and v >= 0):
            raise _fail(cmd, f"{'--' + name.replace('_', '-')} must be >= 0, got {v:g}")


def _run(args) -> int:
    _require_lsl("run", quiet=args is None or not args.lsl_log)
    _check_numbers("run", args, positive=("timeout_ms", "resolve_timeout"), non_negative=("emg_wait_ms", "duration", "throws", "latency_ms"))
    import pylsl

    from ..assist import assist_controller, estimator_variant
    from ..blend import bank_goals
    from ..estimator import GoalEstimator
    from ..policy_io import load_policies
    from .loop import AssistLoop, LoopConfig
    from .recorder import Recorder

    try:
        bank = load_policies(args.bank)
        est = GoalEstimator.load(args.estimator)
    except (OSError, ValueError) as e:
        raise _fail("run", e) from None
    ctx = getattr(est, "context_", {})
    latency = args.latency_ms if args.latency_ms is not None else ctx.get("latency_ms", DEFAULT_LATENCY_MS)
    window = args.window_ms if args.window_ms is not None else ctx.get("window_ms", DEFAULT_WINDOW_MS)
    emg_max = args.emg_max if args.emg_max is not None else ctx.get("emg_max")
    if emg_max is None:
        raise _fail("run", "the estimator file has no emg_max (MVC amplitudes): pass --emg-max with 8 values in V")
    try:
        if args.emg_gain is not None and args.assist != "emg-proportional":
            raise ValueError(f"--emg-gain is used only by --assist emg-proportional, not {args.assist}")
        goals = bank_goals(bank)
        variant = estimator_variant(est)
        ctrl = assist_controller(bank, est.to_linear(), variant, mode=args.assist, latency_ms=latency, window_ms=window, emg_gain=args.emg_gain, refinement=variant["refinement"])
    except (AttributeError, ValueError) as e:
        raise _fail("run", _flagged(e)) from None
    specs = _specs(args)
    cfg = LoopConfig(
        emg=specs["emg"], robot=specs["robot"], command=specs["command"], markers=None if args.no_markers else specs["markers"],
        timeout_ms=args.timeout_ms, emg_wait_ms=args.emg_wait_ms, resolve_timeout=args.resolve_timeout,
        duration=args.duration, throws=args.throws, exit_on_fault=args.exit_on_fault,
    )
    rec = None
    if args.record:
        meta = {
            "emg_max": list(map(float, emg_max)),
            "goal_model": {"coef": est.to_linear()[0].tolist(), "intercept": est.to_linear()[1]},
            "latency_ms": latency,
            "window_ms": window,
            "assist": args.assist,
            "timeout_ms": args.timeout_ms,
            "bank": os.path.abspath(args.bank),
            "estimator": os.path.abspath(args.estimator),
            "emg_channels": list(S.EMG_CHANNELS),
            "bank_goals": goals.tolist(),
        }
        try:
            rec = Recorder(args.record, meta)
        except OSError as e:
            raise _fail("run", f"cannot write the recording {args.record}: {e}") from None

    def log(msg):
        print(f"{pylsl.local_clock():10.3f} {msg}", flush=True)

    if args.realtime:
        log("run: " + S.request_realtime(args.rt_priority))
    loop = AssistLoop(ctrl, emg_max, cfg, recorder=rec, log=log)
    loop.open_outlet()
    signal.signal(signal.SIGINT, lambda *_: loop.request_stop("Ctrl-C"))
    signal.signal(signal.SIGTERM, lambda *_: loop.request_stop("SIGTERM"))
    if hasattr(signal, "SIGUSR1"):
        signal.signal(signal.SIGUSR1, lambda *_: loop.request_rearm())

    def stdin_commands():
        for line in sys.stdin:
            word = line.strip().lower()
            if word == "rearm":
                loop.request_rearm()
            elif word in ("quit", "stop"):
                loop.request_stop("stop on stdin")

    if sys.stdin is not None and not sys.stdin.closed:
        threading.Thread(target=lambda: (S.normal_priority(), stdin_commands()), daemon=True).start()
    log(f"run: bank of {bank.n_policies} policies ({'/'.join(f'{g:g}' for g in goals)} m), latency {latency:g} ms, window {window:g} ms, watchdog {args.timeout_ms:g} ms; "
        f"command outlet '{cfg.command.name}'; resolving '{cfg.emg.name}' and '{cfg.robot.name}'")
    code = 0
    try:
        loop.connect()
        loop.run()
    except TimeoutError as e:
        log(f"run: {e}")
        code = 2
    finally:
        for _ in range(3):
            loop._push(np.zeros(2), math.nan, -1)
        log("run: " + loop.summary())
        if rec is not None:
            log(f"run: wrote {rec.close()}")
    if loop.fault is not None:
        log(f"run: ended with a latched fault: {loop.fault}")
        return 3
    return code


def _stream_wearer(args) -> int:
    _require_lsl("stream-wearer", quiet=not args.lsl_log)
    import pylsl

    from .wearer_stream import WearerStreamConfig, WearerStreamer

    specs = _specs(args)
    try:
        cfg = WearerStreamConfig(
            distances=tuple(args.distances), throws=args.throws, seed=args.seed, session=args.session,
            emg=specs["emg"], robot=specs["robot"], command=specs["command"], markers=specs["markers"],
            wait_timeout=args.wait_timeout, emg_channels=args.emg_channels, emg_rate=args.emg_rate,
            fault=args.fault, fault_at=args.fault_at, emg_lag_ms=args.emg_lag_ms,
        )
        streamer = WearerStreamer(cfg, log=lambda m: print(f"{pylsl.local_clock():10.3f} {m}", flush=True))
    except ValueError as e:
        raise _fail("stream-wearer", _flagged(e)) from None
    if args.realtime:
        print("stream-wearer: " + S.request_realtime(args.rt_priority), flush=True)
    signal.signal(signal.SIGINT, lambda *_: streamer.request_stop())
    signal.signal(signal.SIGTERM, lambda *_: streamer.request_stop())
    try:
        stats = streamer.run()
    except TimeoutError as e:
        print(f"stream-wearer: {e}", flush=True)
        return 2
    if args.stats:
        import json

        with open(args.stats, "w") as f:
            json.dump(stats, f, indent=1)
    return 0


#: The simulated wearer's training throws for ``train --simulated``: the paper's two goals, in
#: the exoskeleton at 0 MPa, in a session of their own (the stand-in streams session 0).
SIMULATED_GOALS, SIMULATED_SESSION = (1.0, 3.0), 1


def _simulated_trials(seed: int, throws: int):
    from ..wearer import SimulatedSubject

    w = SimulatedSubject(seed=seed)
    print(f"train: {throws} throws to each of {' and '.join(f'{g:g}' for g in SIMULATED_GOALS)} m by SimulatedSubject(seed={seed}) in the exoskeleton, unassisted", flush=True)
    return list(w.throw_trials(SIMULATED_GOALS, throws, session=SIMULATED_SESSION, condition="training"))


def _train(args) -> int:
    from ..estimator import GoalEstimator
    from ..assist import variant_maps
    from ..features import LATENCIES_MS, onset_features, select_latency, trial_groups
    from ..recordings import load_any_trials
    from ..refinement import fit_refinement

    if (args.trials is None) == (args.simulated is None):
        raise _fail("train", "give either --trials FILE ... (recordings) or --simulated SEED (a simulated wearer's throws)")
    if args.throws < 2:
        raise _fail("train", f"--throws must be >= 2, got {args.throws}")
    try:
        loaded = _simulated_trials(args.simulated, args.throws) if args.simulated is not None else load_any_trials(args.trials, args.emg_max)
        trials = [t for t in loaded if not math.isnan(t.goal)]
        if args.estimator in ("paper", "cautious", "refined"):  # the paper's training set: the nearest and the farthest goal
            ends = (min(t.goal for t in trials), max(t.goal for t in trials)) if trials else ()
            trials = [t for t in trials if t.goal in ends]
        if len(trials) < 2:
            raise ValueError(f"need at least 2 labelled trials (with a goal), found {len(trials)}")
        if args.latency_ms is not None:
            latency, table = args.latency_ms, None
        else:
            n_groups = np.unique(trial_groups(trials)).size
            n_splits = min(5, n_groups)
            if n_splits < 2:
                latency, table = DEFAULT_LATENCY_MS, None
            else:
                sel = select_latency(trials, LATENCIES_MS, (args.window_ms,), n_splits=n_splits)
                latency, table = sel.latency_ms, sel
        X, y = onset_features(trials, latency, args.window_ms)
        est = GoalEstimator(n_components=args.components).fit(X, y)
        maps = variant_maps(args.estimator, est.predict(X), y)
        refinement = fit_refinement(trials, latency, args.window_ms).to_dict() if args.estimator == "refined" else None
    except (OSError, ValueError) as e:
        raise _fail("train", _flagged(e)) from None
    if table is not None:
        print(table)
    e_max = [t.emg_max for t in trials if t.emg_max is not None]
    same = bool(e_max) and all(np.array_equal(e_max[0], m) for m in e_max)
    context = {"latency_ms": float(latency), "window_ms": float(args.window_ms), "n_trials": len(trials), "goals": sorted(set(float(t.goal) for t in trials)),
               "variant": args.estimator, "sigmoid_a": maps["sigmoid_a"], "sigmoid_b": maps["sigmoid_b"], "map_x": maps["map_x"].tolist(), "map_y": maps["map_y"].tolist()}
    if refinement is not None:
        context["refinement"] = refinement
    if same:
        context["emg_max"] = e_max[0].tolist()
    est.save(args.out, **context)
    rmse = float(np.sqrt(np.mean((est.predict(X) - y) ** 2)))
    print(f"Trained the goal estimator ({args.estimator}) on {len(trials)} trials (goals {', '.join(f'{g:g}' for g in context['goals'])} m), latency {latency:g} ms, "
          f"window {args.window_ms:g} ms; training RMSE {rmse:.3f} m. Wrote {args.out}")
    return 0


def add_commands(sub) -> None:
    """Register ``run``, ``stream-wearer`` and ``train`` on the CLI's subparsers."""
    from ..assist import ASSIST_MODES, ESTIMATORS

    run = sub.add_parser(
        "run",
        help="run the assist controller on live LSL streams (EMG + robot state in, PAM commands out)",
        description="The real-time assist loop: resolves the EMG (8 ch, 2 kHz) and robot-state (q1 q2 qd1 qd2 p1 p2, 1 kHz) streams, "
        "opens the 2-channel command outlet (MPa) and ticks once per robot sample. A watchdog vents (0 MPa) and latches a fault on a "
        "silent stream, bad samples, wrong stream layout or a clock going backwards; re-arm with SIGUSR1 or 'rearm' on stdin. "
        "Ctrl-C/SIGTERM vent, then close the recording (written every second, so a killed loop loses at most the last second).",
    )
    run.add_argument("--bank", required=True, help="policy bank (goalassist plan --out)")
    run.add_argument("--estimator", required=True, help="goal estimator (goalassist train --out)")
    run.add_argument("--record", default=None, help="HDF5 file to record every sample, command and clock offset into (flushed every second)")
    run.add_argument("--timeout-ms", type=float, default=20.0, help="watchdog: longest silence of an inlet (default 20 ms)")
    run.add_argument("--emg-wait-ms", type=float, default=2.0, help="at a possible onset whose feature window still misses EMG: the longest wait for it (default 2 ms)")
    run.add_argument("--resolve-timeout", type=float, default=30.0, help="seconds to wait for the streams (default 30)")
    run.add_argument("--duration", type=float, default=0.0, help="stop after this many seconds (default: run until stopped)")
    run.add_argument("--throws", type=int, default=0, help="stop after this many assisted throws (default: no limit)")
    run.add_argument("--latency-ms", type=float, default=None, help="feature latency (default: the estimator's)")
    run.add_argument("--assist", choices=ASSIST_MODES, default=DEFAULT_MODE,
                     help="assist mode: the paper's blend by the clock since the onset (default), the blend at the estimated movement phase, "
                     "transparent (the robot carries its own links: gravity and inertia compensation), or emg-proportional (each PAM's "
                     "pressure follows its agonists' EMG envelope, as a fraction of MVC)")
    run.add_argument("--emg-gain", type=float, default=None, metavar="G",
                     help="with --assist emg-proportional: the pressure at the agonists' MVC as a fraction of the PAM's 0.8 MPa limit (default 1)")
    run.add_argument("--window-ms", type=float, default=None, help="feature window (default: the estimator's)")
    run.add_argument("--emg-max", type=float, nargs=8, default=None, metavar="V", help="MVC amplitudes (V) if the estimator file has none")
    run.add_argument("--no-markers", action="store_true", help="do not look for a marker stream (trials then restart after 200 ms of rest)")
    run.add_argument("--exit-on-fault", action="store_true", help="for scripted sessions: stop at the first latched fault (after venting), exit status 3; "
                     "by default run stays up, publishing 0 MPa, until re-armed or stopped")
    run.add_argument("--lsl-log", action="store_true", help="show liblsl's own log (quiet by default)")
    _realtime_options(run)
    _stream_options(run)
    run.set_defaults(func=_run)

    sw = sub.add_parser(
        "stream-wearer",
        help="hardware stand-in: a simulated wearer in the exoskeleton, streaming EMG and robot state on LSL in real time",
        description="Publishes a simulated wearer's raw EMG (2 kHz) and robot state (1 kHz) in real time, applies the commands of the "
        "command stream to the exoskeleton's PAMs, and throws on a schedule with trial markers. For tests, --fault makes it misbehave.",
    )
    sw.add_argument("--distances", type=float, nargs="+", default=[1.0, 2.0, 3.0], help="goal distances in m, cycled (default 1 2 3)")
    sw.add_argument("--throws", type=int, default=10, help="throws per distance (default 10)")
    sw.add_argument("--seed", type=int, default=0, help="simulated wearer's seed (default 0)")
    sw.add_argument("--session", type=int, default=0, help="noise session (default 0)")
    sw.add_argument("--wait-timeout", type=float, default=60.0, help="seconds to wait for the assist loop (default 60)")
    sw.add_argument("--stats", default=None, help="write the sent-sample counts and outcomes to this JSON file")
    sw.add_argument("--emg-channels", type=int, default=8, help=argparse.SUPPRESS)
    sw.add_argument("--emg-rate", type=float, default=None, help=argparse.SUPPRESS)
    sw.add_argument("--fault", default=None, help="misbehave on purpose: nan, inf, huge, stall, backwards, silence or jump")
    sw.add_argument("--lsl-log", action="store_true", help="show liblsl's own log (quiet by default)")
    sw.add_argument("--fault-at", type=float, default=0.5, help="seconds into the session for --fault (default 0.5)")
    sw.add_argument("--emg-lag-ms", type=float, default=0.0, help="publish each EMG sample this much later than its robot sample (stamps unchanged; default 0)")
    _realtime_options(sw)
    _stream_options(sw)
    sw.set_defaults(func=_stream_wearer)

    tr = sub.add_parser(
        "train",
        help="fit the goal estimator on recorded throws and save it",
        description="Fits the PLS goal estimator on the onset features of labelled trials from recordings (.h5 of goalassist run "
        "--record), LabRecorder files (.xdf) or trial files (.npz), choosing the latency by grouped cross-validation unless given.",
    )
    tr.add_argument("--trials", nargs="+", default=None, help="recordings / XDF / trial files")
    tr.add_argument("--simulated", type=int, default=None, metavar="SEED", help="instead of recordings: the training throws (1 m and 3 m) of SimulatedSubject(seed=SEED), the wearer stream-wearer --seed SEED simulates")
    tr.add_argument("--throws", type=int, default=10, help="with --simulated: throws per goal (default 10)")
    tr.add_argument("--out", required=True, help="estimator file to write (.npz)")
    tr.add_argument("--latency-ms", type=float, default=None, help="feature latency (default: chosen by grouped CV over 60-100 ms)")
    tr.add_argument("--window-ms", type=float, default=DEFAULT_WINDOW_MS, help=f"feature window (default {DEFAULT_WINDOW_MS:g} ms)")
    tr.add_argument("--components", type=int, default=1, help="PLS components (default 1)")
    tr.add_argument("--estimator", choices=ESTIMATORS, default="train123",
                    help="goal-estimator variant, the names of the study's: paper (the nearest and farthest goals of the trials, and `run` blends a "
                    "two-policy bank by the sigmoid a logistic regression fits on them), train123 (every goal, the bank's calibrated weights; "
                    "the default, as before this option), monotone (train123 plus an isotonic map from the estimate to the goal), cautious "
                    "(paper, its weights read at the lower end of its interval: leaning to the nearer goal's policy)")
    tr.add_argument("--emg-max", type=float, nargs=8, default=None, metavar="V", help="MVC amplitudes (V) for XDF files")
    tr.set_defaults(func=_train)

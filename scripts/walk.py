"""The walk of one value through the package: which functions receive it, in which modules,
and how often the walk goes back to a module it had left (a "return").

    python scripts/walk.py distance   # a throw's goal distance: planned, thrown, scored
    python scripts/walk.py latency    # the feature latency: trained, saved, loaded, run

A function is a *stop* when one of its arguments (not ``self``) is the traced value, or an
object whose ``distance`` / ``latency_ms`` / ``task.distance`` attribute is (a `ThrowTask`, a
`Policy`); a *room* is a module with at least one stop. The value is a number no default has (2.0173 m,
83.25 ms), so every stop is on its path. Prints the rooms in order of first visit, the stops
per room, and the returns.
"""

from __future__ import annotations

import argparse
import inspect
import sys
import tempfile
import warnings
from pathlib import Path

DISTANCE, LATENCY = 2.0173, 83.25


def _carries(value, target: float, attrs) -> bool:
    if isinstance(value, float) and value == target:
        return True
    for a in attrs:
        obj = value
        for part in a.split("."):
            obj = getattr(obj, part, None)
            if obj is None:
                break
        if isinstance(obj, float) and obj == target:
            return True
    return False


def trace(run, target: float, attrs) -> list[tuple[str, str]]:
    """(module, function) of every call into goalassist that receives `target`, in order."""
    stops, own = [], []

    def profile(frame, event, arg):
        if event != "call":
            return
        module = frame.f_globals.get("__name__", "")
        if not module.startswith("goalassist") or frame.f_code.co_name.startswith("<"):
            return
        code = frame.f_code
        if "__create_fn__" in code.co_qualname:  # a dataclass's generated __init__: storing, not using
            return
        n_args = code.co_argcount + code.co_kwonlyargcount
        names = [n for n in code.co_varnames[:n_args] if n not in ("self", "cls")]
        values = [frame.f_locals.get(n) for n in names]
        if code.co_flags & inspect.CO_VARKEYWORDS:  # **kwargs
            values += list(frame.f_locals.get(code.co_varnames[n_args + bool(code.co_flags & inspect.CO_VARARGS)], {}).values())
        if any(_carries(v, target, attrs) for v in values):
            stops.append((module, code.co_qualname))
        elif code.co_argcount and code.co_varnames[0] == "self" and _carries(frame.f_locals.get("self"), target, attrs):
            own.append(code.co_qualname)

    sys.setprofile(profile)
    try:
        run()
    finally:
        sys.setprofile(None)
    return stops, own


def distance_walk():
    """Plan a throw to the distance, throw it as a simulated wearer, score it."""
    import goalassist as ga
    from goalassist.wearer import SimulatedSubject

    def run():
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ga.plan_throw(ga.Subject(), ga.ThrowTask(distance=DISTANCE, horizon=60))
            SimulatedSubject(seed=0).throw(DISTANCE, k=0)

    return trace(run, DISTANCE, ("distance", "task.distance"))


def latency_walk():
    """`goalassist train` on a simulated wearer's throws at the latency, then the controller
    `goalassist run` would build from the saved estimator."""
    import goalassist as ga
    from goalassist.cli import main

    with tempfile.TemporaryDirectory() as tmp:
        est = str(Path(tmp) / "est.npz")

        def run():
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                main(["train", "--simulated", "0", "--throws", "2", "--out", est, "--latency-ms", str(LATENCY)])
                loaded = ga.GoalEstimator.load(est)
                bank = ga.BlendedPolicy([ga.plan_throw(ga.Subject(), ga.ThrowTask(distance=d)) for d in (1.0, 3.0)])
                latency = loaded.context_["latency_ms"]
                if hasattr(ga, "assist_controller"):
                    ga.assist_controller(bank, loaded.to_linear(), latency_ms=latency)
                else:  # the package before the one builder: the controller as `goalassist run` built it
                    ga.AssistController(bank, goal_model=loaded.to_linear(), weights=ga.calibrate_weights(bank, ga.Subject(), goal_range=(1.0, 3.0)), latency_ms=latency, window_ms=30.0)

        return trace(run, LATENCY, ("latency_ms",))


def report(walk) -> None:
    stops, own = walk
    rooms, returns, last = [], 0, None
    for module, _ in stops:
        if module != last:
            if module in rooms:
                returns += 1
            else:
                rooms.append(module)
            last = module
    functions = {s for s in stops}
    print(f"{len(stops)} calls of {len(functions)} functions in {len(rooms)} rooms, {returns} returns")
    for room in rooms:
        names = sorted({f for m, f in stops if m == room})
        print(f"  {room}: " + ", ".join(f"{f} x{stops.count((room, f))}" for f in names))
    computed = {f: own.count(f) for f in sorted(set(own)) if f.endswith(("release_target", "release_point", "start_state"))}
    if computed:
        print("methods of the value's own object, calls: " + ", ".join(f"{f} x{n}" for f, n in computed.items()))


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("value", choices=("distance", "latency"))
    report(distance_walk() if p.parse_args().value == "distance" else latency_walk())


if __name__ == "__main__":
    main()

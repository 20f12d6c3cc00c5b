"""The simulated wearer's tick: the numpy reference (`tests/reference/wearer_tick.py`, the
implementation the Rust core replaced) against the core (`_core.WearerThrow`), on the same
throw set-up (plan, draws) of wearer 0. Prints the time per simulated millisecond of each
and their ratio; no asserts. Run: `python benches/wearer_tick.py [--throws N]`.

Three ways through the same throw: the core alone to the release (`run_vented`, what a
throw without assist does), the core stepped from Python one tick at a time with each tick's
sample (what a throw with an assist in the loop does), and the numpy reference stepped the same
way."""

import argparse
import pathlib
import sys
import time

import numpy as np

import goalassist as ga
from goalassist.wearer import SimulatedSubject
from goalassist import _core
from goalassist.wearer.throw_run import ThrowRun

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "tests"))
from reference.wearer_tick import PythonThrow  # noqa: E402


def throw_setups(n: int) -> list[dict]:
    """The core's set-up of `n` throws of wearer 0 to 2 m (with the robot, sensed release)."""
    made, start = [], ThrowRun._start
    ThrowRun._start = staticmethod(lambda setup: made.append(setup) or start(setup))
    try:
        w = SimulatedSubject(seed=0)
        for k in range(n):
            w.start_throw(2.0, k)
    finally:
        ThrowRun._start = staticmethod(start)
    return made


def per_ms(make, run, setups) -> float:
    """Seconds per simulated ms over the throws (set-up of each engine excluded)."""
    total, ticks = 0.0, 0
    for s in setups:
        engine = make(s)
        t0 = time.perf_counter()
        run(engine)
        total += time.perf_counter() - t0
        ticks += engine.release_tick
    return total / ticks


def stepped(engine) -> None:
    vent = np.zeros(2)
    while not engine.done:
        engine.tick(vent)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--throws", type=int, default=3)
    args = parser.parse_args()
    setups = throw_setups(args.throws)
    core = lambda s: _core.WearerThrow(**s)  # noqa: E731
    reference = lambda s: PythonThrow(**s)  # noqa: E731
    whole = per_ms(core, lambda e: e.run_vented(), setups)
    ticked = per_ms(core, stepped, setups)
    numpy = per_ms(reference, stepped, setups)
    print(f"wearer tick, wearer 0, {args.throws} throws to 2 m with the robot")
    print(f"numpy reference, stepped from Python   {numpy * 1e6:8.1f} us per simulated ms")
    print(f"Rust core, stepped from Python         {ticked * 1e6:8.1f} us per simulated ms   ratio numpy/core = {numpy / ticked:.1f}x")
    print(f"Rust core, whole throw (run_vented)    {whole * 1e6:8.1f} us per simulated ms   ratio numpy/core = {numpy / whole:.1f}x")


if __name__ == "__main__":
    main()

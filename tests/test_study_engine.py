"""The engine: a real Dask LocalCluster (2 worker processes) gives byte-identical results to
the local joblib run; a lost worker is retried, or the run fails with a clear message."""

import json
import os

import pytest

distributed = pytest.importorskip("dask.distributed")

from goalassist.study import StudyConfig, run_study  # noqa: E402
from goalassist.study.engine import Engine, EngineError  # noqa: E402


@pytest.fixture(scope="module")
def cluster():
    import dask

    with dask.config.set({"distributed.scheduler.allowed-failures": 1}):
        with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as c:
            yield c


def test_cluster_results_are_byte_identical_to_local(cluster, tiny_study):
    # One subject on the cluster against the local study's first: a subject's seed is
    # SeedSequence(seed).spawn(n)[i] whatever n, so its results may not depend on how many
    # were drawn, nor on where its tasks ran. (The command-line test compares whole files.)
    from conftest import TINY_STUDY

    remote = run_study(StudyConfig(**{**TINY_STUDY, "n_subjects": 1}, jobs=2), progress=False, scheduler=cluster.scheduler_address)
    first = lambda r: json.dumps(json.loads(r.to_json())["subjects"][0])  # noqa: E731
    assert first(remote) == first(tiny_study)
    assert remote.bank_files == {k: v for k, v in tiny_study.bank_files.items() if k.startswith("S1-")}


def _die_once(marker: str, x: int) -> int:
    if not os.path.exists(marker):
        open(marker, "w").close()
        os._exit(1)  # the worker process dies mid-task
    return x * 10


def _always_die(x: int) -> int:
    os._exit(1)


def test_a_lost_worker_is_retried(cluster, tmp_path):
    with Engine(scheduler=cluster.scheduler_address) as eng:
        assert eng.map([(_die_once, (str(tmp_path / "m"), 4))]) == [40]


def test_a_task_that_keeps_killing_workers_fails_clearly(cluster):
    with Engine(scheduler=cluster.scheduler_address) as eng:
        with pytest.raises(EngineError, match="worker died"):
            eng.map([(_always_die, (1,))])


def test_an_unreachable_scheduler_is_named():
    with pytest.raises(EngineError, match="tcp://127.0.0.1:1"):
        with Engine(scheduler="tcp://127.0.0.1:1", timeout="2s"):
            pass


def _wait_for(marker: str) -> bool:
    """Wait (up to a minute) for `marker` to appear: whether the follow-up ran meanwhile."""
    import time

    deadline = time.monotonic() + 60.0
    while time.monotonic() < deadline:
        if os.path.exists(marker):
            return True
        time.sleep(0.02)
    return False


def _touch(marker: str) -> str:
    open(marker, "w").close()
    return "touched"


def _follow_with_touch(marker):
    def follow(key, result):
        return {"touch": (_touch, (marker,))} if key == "quick" else {}

    return follow


@pytest.mark.parametrize("where", ["local", "cluster"])
def test_follow_up_tasks_start_before_the_first_tasks_end(where, tmp_path, request):
    # "slow" waits for the file that only the follow-up of "quick" writes: with a barrier
    # between the first tasks and their follow-ups it would wait in vain.
    marker = str(tmp_path / "follow-up-ran")
    tasks = {"slow": (_wait_for, (marker,)), "quick": (_touch, (str(tmp_path / "quick"),))}
    scheduler = request.getfixturevalue("cluster").scheduler_address if where == "cluster" else None
    with Engine(jobs=2, scheduler=scheduler) as eng:
        done = eng.run(tasks, _follow_with_touch(marker))
    assert done == {"slow": True, "quick": "touched", "touch": "touched"}


def test_one_job_runs_the_follow_ups_in_process(tmp_path):
    calls = []

    def follow(key, result):
        calls.append(key)
        return {("next", key): (_touch, (str(tmp_path / f"{key}-next"),))} if key in (1, 2) else {}

    with Engine(jobs=1) as eng:
        done = eng.run({1: (_touch, (str(tmp_path / "a"),)), 2: (_touch, (str(tmp_path / "b"),))}, follow)
    assert set(done) == {1, 2, ("next", 1), ("next", 2)} and calls == [1, 2, ("next", 1), ("next", 2)]
    assert eng.map([(_touch, (str(tmp_path / "c"),))] * 3) == ["touched"] * 3


_ORPHAN_SCRIPT = '''
import os, sys, time
from goalassist.study.engine import Engine

def task(folder, i):
    with open(os.path.join(folder, f"worker-{i}"), "w") as f:
        f.write(str(os.getpid()))
    time.sleep(120)  # a long plan
    return i

if __name__ == "__main__":
    with Engine(jobs=2) as eng:
        eng.map([(task, (sys.argv[1], i)) for i in range(2)])
'''


def _alive(pid: int) -> bool:
    """Running (a zombie is not: PID 1 of a container may never reap it)."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except FileNotFoundError:
        return False


@pytest.mark.skipif(not os.path.exists("/proc/self/stat"), reason="reads /proc")
def test_a_killed_run_takes_its_workers_with_it(tmp_path):
    import signal
    import subprocess
    import sys
    import time

    script = tmp_path / "run.py"
    script.write_text(_ORPHAN_SCRIPT)
    run = subprocess.Popen([sys.executable, str(script), str(tmp_path)])
    try:
        deadline = time.monotonic() + 120
        while len(list(tmp_path.glob("worker-*"))) < 2 and time.monotonic() < deadline and run.poll() is None:
            time.sleep(0.2)
        pids = [int(p.read_text()) for p in tmp_path.glob("worker-*")]
        assert len(pids) == 2 and all(_alive(p) for p in pids), "the workers did not start"
    finally:
        run.send_signal(signal.SIGKILL)  # no clean-up in the run at all
        run.wait()
    deadline = time.monotonic() + 15
    while any(_alive(p) for p in pids) and time.monotonic() < deadline:
        time.sleep(0.2)
    assert not any(_alive(p) for p in pids), "a worker outlived its killed run"

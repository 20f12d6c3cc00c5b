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

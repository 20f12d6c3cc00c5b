"""Where the study's tasks run: worker processes on this machine, or a Dask cluster.

A task is ``(function, args)``; `Engine.map` returns the results in task order and
`Engine.run` by task key, whatever the order they finish in, so a result never depends on
the engine, on the number of workers or on scheduling. Every task is deterministic (its randomness comes from the seeds in its
arguments), so a task that is run again (e.g. after a worker was lost) gives the same
result.

Dask (``scheduler="tcp://host:8786"``, needs ``dask.distributed``): tasks are submitted
with ``pure=False`` and `retries` retries; the scheduler also re-runs a task whose worker
died (up to its ``allowed-failures``). A task that still fails raises `EngineError` naming
it; nothing is written then (``results.json`` is only written after all tasks finished).
"""

from __future__ import annotations

import os


class EngineError(RuntimeError):
    """A task could not be completed (e.g. its Dask workers kept dying)."""


class Engine:
    """Runs lists of tasks locally (a process pool) or on a Dask scheduler.

    Parameters
    ----------
    jobs : int or None
        Local worker processes; None or -1 = all cores; ignored with a scheduler.
    scheduler : str, dask.distributed.Client or None
        A scheduler address or an existing client; None = local.
    progress : bool
        A tqdm bar per `map` on stderr.
    retries : int
        Extra attempts of a failed Dask task.
    timeout : str
        How long to try to reach the scheduler.
    """

    def __init__(self, jobs: int | None = 2, scheduler=None, progress: bool = False, retries: int = 2, timeout: str = "20s"):
        self.jobs, self.scheduler, self.progress, self.retries, self.timeout = jobs, scheduler, progress, retries, timeout
        self._client = None
        self._own_client = False

    def __enter__(self):
        if self.scheduler is not None:
            try:
                from dask.distributed import Client
            except ImportError:  # pragma: no cover - depends on the installation
                raise EngineError("--scheduler needs dask.distributed: pip install 'goalassist[cluster]'") from None
            if isinstance(self.scheduler, Client):
                self._client = self.scheduler
            else:
                try:
                    self._client = Client(self.scheduler, timeout=self.timeout)
                except (OSError, TimeoutError) as e:
                    raise EngineError(f"cannot reach the Dask scheduler at {self.scheduler}: {e}") from None
                self._own_client = True
        return self

    def __exit__(self, *exc):
        if self._own_client:
            self._client.close()
        self._client = None

    def map(self, tasks, desc: str = "tasks") -> list:
        """Run `tasks` (a list of ``(function, args)``) and return their results in order."""
        tasks = list(tasks)
        done = self.run(dict(enumerate(tasks)), desc=desc)
        return [done[j] for j in range(len(tasks))]

    def run(self, tasks: dict, follow=None, desc: str = "tasks") -> dict:
        """Run `tasks` (``{key: (function, args)}``, started in the order given) and return
        ``{key: result}``. When a task finishes, ``follow(key, result)`` may return more
        tasks (a dict of the same form), which join the same pool at once: a study's
        assisted blocks start as soon as their subject's first stage is done, instead of
        after every subject's (with 3 subjects on 2 workers the last first stage ran alone,
        one worker idle for a third of it)."""
        from tqdm.auto import tqdm

        out: dict = {}
        with tqdm(total=len(tasks), desc=desc, unit="task", disable=not self.progress) as bar:

            def finished(key, result) -> dict:
                out[key] = result
                bar.update()
                more = follow(key, result) if follow is not None else {}
                if more:
                    bar.total += len(more)
                    bar.refresh()
                return more

            if self._client is not None:
                self._dask(dict(tasks), finished)
            elif _workers(self.jobs) == 1 or (len(tasks) <= 1 and follow is None):
                queue = list(tasks.items())
                while queue:
                    key, (f, args) = queue.pop(0)
                    queue += finished(key, f(*args)).items()
            else:
                self._local(dict(tasks), finished)
        return out

    def _local(self, tasks: dict, finished) -> None:
        import multiprocessing
        from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

        workers = _workers(self.jobs)
        # Fresh processes (spawn: no inherited threads or locks), sharing the cores' BLAS
        # threads between them (cores // workers each), as joblib's workers do.
        context = multiprocessing.get_context("spawn")
        threads = max(1, (os.cpu_count() or 1) // workers)
        with ProcessPoolExecutor(max_workers=workers, mp_context=context, initializer=_worker_init, initargs=(threads, os.getpid())) as executor:
            pending = {executor.submit(f, *args): key for key, (f, args) in tasks.items()}
            try:
                while pending:
                    done, _ = wait(pending, return_when=FIRST_COMPLETED)
                    for fut in done:
                        key = pending.pop(fut)
                        for k, (f, args) in finished(key, fut.result()).items():
                            pending[executor.submit(f, *args)] = k
            finally:
                for fut in pending:
                    fut.cancel()

    def _dask(self, tasks: dict, finished) -> None:
        from dask.distributed import as_completed

        try:
            from distributed import KilledWorker
        except ImportError:  # pragma: no cover
            KilledWorker = RuntimeError  # noqa: N806
        client = self._client
        futures: dict = {}

        def submit(key, f, args):
            fut = client.submit(f, *args, pure=False, retries=self.retries, key=f"goalassist-{f.__name__}-{len(futures)}-{id(futures)}")
            futures[fut] = key
            return fut

        running = as_completed([submit(k, f, a) for k, (f, a) in tasks.items()])
        try:
            for fut in running:
                for k, (f, args) in finished(futures[fut], fut.result()).items():
                    running.add(submit(k, f, args))
        except KilledWorker as e:
            for fut in futures:
                fut.cancel()
            raise EngineError(f"a Dask worker died while running a study task ({e}); the scheduler re-ran it and gave up; no results were written") from None
        except Exception as e:
            for fut in futures:
                fut.cancel()
            raise EngineError(f"a study task failed on the Dask cluster: {type(e).__name__}: {e}") from e


def _workers(jobs: int | None) -> int:
    """Worker processes for `jobs`: None or -1 = all cores."""
    return os.cpu_count() or 1 if jobs is None or jobs < 0 else jobs


#: How often a local worker checks that the run it works for is still there (s).
PARENT_CHECK_S = 1.0


def _worker_init(threads: int, parent: int) -> None:
    """A local worker: its BLAS threads limited, and a watch on the run's process. A run that
    is killed (SIGTERM, SIGKILL, a closed terminal) runs no clean-up, and its workers would
    finish their task, often minutes of planning, for nobody. So each worker exits within
    `PARENT_CHECK_S` of its parent's end (it is re-parented then)."""
    import threading
    import time

    from threadpoolctl import threadpool_limits

    threadpool_limits(limits=threads)

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(PARENT_CHECK_S)
        os._exit(1)

    threading.Thread(target=watch, name="goalassist-parent-watch", daemon=True).start()

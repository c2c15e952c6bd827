"""Run jobs in worker processes that can be stopped at once and never outlive the sweep.

:class:`LocalPool` keeps ``workers`` processes, hands each one job at a time,
and returns results as they arrive. Unlike
:class:`concurrent.futures.ProcessPoolExecutor`:

* **nothing is queued inside a worker**, so stopping cancels every job not
  yet started, exactly;
* **stopping is immediate**: the workers are killed and the jobs they were
  running are abandoned (their recordings are temporary files that the next
  sweep in the folder removes), and the caller learns which ones;
* **a worker that dies loses only its own job**: the pool reports it and
  starts a fresh worker.

Workers ignore SIGINT (the parent decides) and, on Linux, ask the kernel to
kill them when their parent dies (``PR_SET_PDEATHSIG``).
"""

from __future__ import annotations

import contextlib
import ctypes
import multiprocessing as mp
import os
import pickle
import re
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterable, Iterator
from multiprocessing.connection import Connection, wait
from typing import Any

from .. import interrupt
from ..errors import SchedulerError, WorkerDied

__all__ = ["DaskPool", "LocalPool", "check_scheduler", "local_workers", "ordered_map", "wait_for_workers"]

_PR_SET_PDEATHSIG = 1


def _die_with_parent() -> None:
    if sys.platform.startswith("linux"):
        with contextlib.suppress(OSError, AttributeError):
            ctypes.CDLL("libc.so.6", use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGKILL)


def _worker(conn: Connection, initializer: Callable[..., None] | None, initargs: tuple, fn: Callable) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _die_with_parent()
    if initializer is not None:
        initializer(*initargs)
    while True:
        try:
            job = conn.recv()
        except EOFError:
            return
        if job is None:
            return
        conn.send(fn(job))


def _quietly(fn: Callable[[], Any]) -> None:
    with contextlib.suppress(Exception):
        fn()


class LocalPool:
    """Worker processes on this machine (module docstring).

    Parameters
    ----------
    fn : callable
        ``fn(job) -> result``, run in a worker; it must not raise (wrap errors
        into the result), and ``job`` and the result must pickle.
    workers : int
        Number of processes (at most the number of jobs is started).
    initializer, initargs
        Run once in every worker before its first job.
    meanwhile : callable, optional
        Run once in a thread of this process, started once the first
        workers are (this process mostly waits for results meanwhile); its
        errors are ignored. A worker started later (in place of one that
        died) waits for it to end, so that no process forks while the thread
        may hold a lock, such as an import's.
    """

    def __init__(
        self,
        fn: Callable[[Any], Any],
        workers: int,
        initializer: Callable | None = None,
        initargs: tuple = (),
        meanwhile: Callable[[], Any] | None = None,
    ) -> None:
        self.fn, self.workers, self.initializer, self.initargs = fn, max(1, workers), initializer, initargs
        self._ctx = mp.get_context("fork" if "fork" in mp.get_all_start_methods() else "spawn")
        self._procs: dict[Connection, tuple[mp.Process, Any]] = {}  # conn -> (process, job or None)
        self.meanwhile, self._thread = meanwhile, None

    def _start(self) -> Connection:
        if self._thread is not None:
            self._thread.join()
        parent, child = self._ctx.Pipe()
        p = self._ctx.Process(target=_worker, args=(child, self.initializer, self.initargs, self.fn), daemon=True)
        p.start()
        child.close()
        self._procs[parent] = (p, None)
        return parent

    def run(self, jobs: Iterable[Any], stop: Callable[[], bool] = lambda: False) -> Iterator[tuple[Any, Any]]:
        """Yield ``(job, result)`` as jobs finish; ``result`` is a :class:`WorkerDied` for a job whose worker died.

        ``stop()`` is polled a few times a second; once it is true no further
        job starts, running ones are abandoned and the iteration ends. Call
        :meth:`abandoned` afterwards for the jobs that were running.
        """
        pending = list(jobs)
        pending.reverse()
        self._abandoned: list[Any] = []
        try:
            for _ in range(min(self.workers, len(pending))):
                self._start()
            if self.meanwhile is not None and self._thread is None:
                self._thread = threading.Thread(target=_quietly, args=(self.meanwhile,), daemon=True)
                self._thread.start()
            idle = list(self._procs)
            while True:
                while idle and pending and not stop():
                    conn = idle.pop()
                    job = pending.pop()
                    conn.send(job)
                    self._procs[conn] = (self._procs[conn][0], job)
                busy = [c for c, (_, j) in self._procs.items() if j is not None]
                if not busy or stop():
                    break
                sentinels = {self._procs[c][0].sentinel: c for c in busy}
                ready = wait([*busy, *sentinels], timeout=0.2)
                for r in ready:
                    conn = sentinels.get(r, r)
                    if conn not in self._procs:
                        continue
                    proc, job = self._procs[conn]
                    if job is None:
                        continue
                    try:
                        result = conn.recv() if r is conn else None
                    except (EOFError, OSError):
                        result = None
                    if result is None:  # the worker died mid-job: replace it
                        proc.join(timeout=1)
                        del self._procs[conn]
                        conn.close()
                        yield job, WorkerDied(f"worker process died (exit code {proc.exitcode})")
                        if pending:
                            idle.append(self._start())
                        continue
                    self._procs[conn] = (proc, None)
                    idle.append(conn)
                    yield job, result
        finally:
            self._abandoned = [j for _, j in self._procs.values() if j is not None]
            self.close()

    def abandoned(self) -> list[Any]:
        """Jobs that were running when :meth:`run` stopped early."""
        return list(getattr(self, "_abandoned", []))

    def close(self) -> None:
        """Stop every worker now (idle ones are told to exit, busy ones are killed); wait for ``meanwhile``, so
        that no thread of the pool's outlives it (the caller may fork next)."""
        for conn, (proc, job) in list(self._procs.items()):
            if job is None:
                with contextlib.suppress(OSError, BrokenPipeError):
                    conn.send(None)
            else:
                proc.kill()
        for conn, (proc, _) in list(self._procs.items()):
            proc.join(timeout=2)
            if proc.is_alive():
                proc.kill()
                proc.join(timeout=2)
            conn.close()
        self._procs.clear()
        if self._thread is not None:
            self._thread.join()


def local_workers(workers: int, executor: str = "local") -> int:
    """The processes of this machine a phase beside the runs (the design, the speed section) may use: ``workers``
    (0: one per core) for the local executor, one under Dask (a cluster's workers are not this machine's)."""
    return (workers or os.cpu_count() or 1) if executor == "local" else 1


def ordered_map(
    fn: Callable[[Any], Any], items: list, workers: int, announce: Callable[[Any], object] = lambda item: None
) -> list:
    """``fn`` of every item, over ``workers`` forked processes (in this one for one worker or one item); the
    results in the items' order.

    An error is raised as one process would meet it: the first failing item's in their order (the items
    after it may have run meanwhile; one process would not have started them). ``announce(item)`` is called
    as each item starts; the pool hands them out in their order, so the calls come in it. ``fn`` and the
    items travel by the fork, not by pickle; only the results (and errors) must pickle. A stop noted by a
    signal (:mod:`nlhinf.interrupt`) ends it with KeyboardInterrupt.
    """
    if workers <= 1 or len(items) <= 1:
        out = []
        for item in items:
            interrupt.check()  # a Ctrl-C whose raise was lost in an earlier item
            announce(item)
            out.append(fn(item))
        return out
    interrupt.check()
    n = min(workers, len(items))
    for item in items[:n]:
        announce(item)
    outcomes: dict[int, Any] = {}
    pool = LocalPool(lambda index: _caught(fn, items[index]), n)
    for index, outcome in pool.run(range(len(items)), stop=interrupt.requested):
        outcomes[index] = outcome
        if n + len(outcomes) - 1 < len(items):
            announce(items[n + len(outcomes) - 1])
    interrupt.check()  # the pool stopped early for a Ctrl-C whose raise was lost
    for index in range(len(items)):
        if isinstance(outcomes[index], BaseException):  # its error, or a WorkerDied
            raise outcomes[index]
    return [outcomes[i][0] for i in range(len(items))]


def _caught(fn: Callable[[Any], Any], item: Any) -> Any:
    """``(fn(item),)`` (a pool reads a None result as its worker's death), or its error returned (a
    :class:`LocalPool` job must not raise); an error that does not pickle (a constructor of its own) as a
    RuntimeError of its text."""
    try:
        return (fn(item),)
    except Exception as exc:  # noqa: BLE001 - the parent raises it, in the items' order
        try:
            pickle.dumps(exc)
        except Exception:  # noqa: BLE001
            return RuntimeError(f"{type(exc).__name__}: {exc}")
        return exc


#: Seconds a sweep waits for a Dask scheduler before it refuses the address (distributed's own default is 30 s,
#: with retries that took a bad address a minute to report); a reachable scheduler answers in milliseconds.
CONNECT_TIMEOUT_S = 5.0
#: Seconds a sweep waits for a scheduler's first worker before it refuses the scheduler: a cluster that has none
#: (its workers not started, or all gone) would take the sweep's jobs and never run them.
WORKERS_TIMEOUT_S = 30.0
#: A scheduler address as ``distributed`` reads it: ``[PROTOCOL://]HOST:PORT``.
_ADDRESS = re.compile(r"(?:(tcp|tls|ws|wss|ucx)://)?(\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9_.-]+):([0-9]{1,5})")


def check_scheduler(address: str, timeout: float | None = None) -> None:
    """Refuse a scheduler address that is malformed or unreachable, before a sweep does any work.

    The address is read as ``[PROTOCOL://]HOST:PORT``; then a client connects
    (``timeout`` seconds at most, default :data:`CONNECT_TIMEOUT_S`), waits for
    the scheduler's first worker (:data:`WORKERS_TIMEOUT_S` at most) and
    disconnects.

    Raises
    ------
    SchedulerError
        With one line naming the address and why.
    """
    match = _ADDRESS.fullmatch(address.strip())
    if match is None or not 0 < int(match.group(3)) < 65536:
        raise SchedulerError(f"--scheduler {address!r} is not a scheduler address (tcp://HOST:PORT)")
    timeout = CONNECT_TIMEOUT_S if timeout is None else timeout
    try:
        import distributed
    except ImportError:
        raise SchedulerError("the Dask executor needs the dask extra: pip install 'nlhinf[dask]'") from None
    try:
        client = distributed.Client(address.strip(), timeout=timeout, set_as_default=False)
    except (OSError, TimeoutError, ValueError) as exc:
        why = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise SchedulerError(f"no Dask scheduler answers at {address} within {timeout:g} s ({why})") from None
    try:
        wait_for_workers(client, address)
    finally:
        client.close()


def wait_for_workers(client, address: str) -> None:
    """Wait up to :data:`WORKERS_TIMEOUT_S` for a worker of ``client``'s scheduler; SchedulerError if none joins."""
    try:
        client.wait_for_workers(1, timeout=WORKERS_TIMEOUT_S)
    except (TimeoutError, OSError):
        raise SchedulerError(
            f"the Dask scheduler at {address} has no workers (none joined within {WORKERS_TIMEOUT_S:g} s): "
            f"start some (dask worker {address}) or give another --scheduler"
        ) from None


#: The pool whose initialisation this Dask worker process has run last (a worker holds one sweep's state).
_dask_pool: str | None = None


def _dask_call(fn: Callable, initializer: Callable | None, key: str, initargs: tuple, job: Any) -> Any:
    """Run ``fn(job)`` in a Dask worker, after ``initializer(*initargs)`` once per pool and worker process."""
    global _dask_pool
    if initializer is not None and _dask_pool != key:
        initializer(*initargs)
        _dask_pool = key
    return fn(job)


class DaskPool:
    """The same contract as :class:`LocalPool` on a Dask ``distributed`` cluster (``pip install 'nlhinf[dask]'``).

    Without ``scheduler`` a :class:`distributed.LocalCluster` of ``workers``
    single-threaded processes is started for the sweep and closed after it;
    with a scheduler address (``tcp://host:8786``: a ``dask scheduler`` with
    ``dask worker`` processes, or a ``dask-jobqueue`` cluster on SLURM) the
    jobs go to its workers, which must import this package and reach the
    results folder (a shared filesystem: each worker writes its recording
    under a temporary name there, and the sweep renames it when it files the
    run). The initialisation data is scattered once to every worker. Stopping
    cancels every job not started; a running job cannot be killed on a remote
    worker, so it is abandoned (its temporary recording is removed by the next
    sweep in the folder).
    """

    def __init__(
        self,
        fn: Callable[[Any], Any],
        workers: int,
        initializer: Callable | None = None,
        initargs: tuple = (),
        *,
        scheduler: str | None = None,
    ) -> None:
        try:
            import distributed
        except ImportError:
            raise RuntimeError("the Dask executor needs the dask extra: pip install 'nlhinf[dask]'") from None
        self._distributed = distributed
        self.fn, self.workers, self.initializer, self.initargs = fn, max(1, workers), initializer, initargs
        self.scheduler = scheduler
        self._abandoned: list[Any] = []

    def run(self, jobs: Iterable[Any], stop: Callable[[], bool] = lambda: False) -> Iterator[tuple[Any, Any]]:
        """Yield ``(job, result)`` as jobs finish (:meth:`LocalPool.run`); a lost worker's job is a WorkerDied."""
        import uuid

        distributed = self._distributed
        jobs = list(jobs)
        self._abandoned = []
        cluster = None
        if self.scheduler is None:
            # the worker processes start with SIGINT ignored (a new interpreter keeps an ignored SIGINT), so a
            # terminal's Ctrl-C reaches only this process, which decides, as with LocalPool
            previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
            try:
                cluster = self._local_cluster(len(jobs))
            finally:
                signal.signal(signal.SIGINT, previous)
        try:
            client = distributed.Client(cluster if cluster is not None else self.scheduler, set_as_default=False)
        except BaseException:
            if cluster is not None:  # started for this sweep: its processes must not outlive a failed connect
                cluster.close()
            raise
        futures: dict = {}
        try:
            if self.scheduler is not None:  # its workers may have gone since the check: refuse, do not hang
                wait_for_workers(client, self.scheduler)
            key = uuid.uuid4().hex
            initargs = client.scatter(self.initargs, broadcast=True, hash=False) if self.initargs else ()
            futures = {
                client.submit(_dask_call, self.fn, self.initializer, key, initargs, job, pure=False): job
                for job in jobs
            }
            done = distributed.as_completed(list(futures), loop=client.loop, with_results=False)
            while not done.is_empty() and not stop():
                if not done.has_ready():
                    time.sleep(0.05)  # stop() is polled as often as LocalPool polls it
                    continue
                for future in done.next_batch(block=False):
                    job = futures.pop(future)
                    try:
                        result = future.result()
                    except Exception as exc:  # noqa: BLE001 - a worker lost (KilledWorker) or a transport error
                        result = WorkerDied(f"Dask worker lost the job: {type(exc).__name__}: {exc}")
                    yield job, result
                    if stop():
                        break
        finally:
            pending = list(futures)
            self._abandoned = [futures[f] for f in pending if f.status not in ("pending", "cancelled")]
            with contextlib.suppress(Exception):
                client.cancel(pending, force=True)
            client.close()
            if cluster is not None:
                cluster.close()

    def _local_cluster(self, jobs: int):
        return self._distributed.LocalCluster(
            n_workers=min(self.workers, max(1, jobs)),
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            silence_logs=40,  # errors only: the sweep's progress line stays readable
        )

    def abandoned(self) -> list[Any]:
        """Jobs that had started (or may have) when :meth:`run` stopped early."""
        return list(self._abandoned)

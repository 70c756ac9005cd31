"""Executors: run a job function over plain job dicts and yield ``(job, result)`` as jobs finish.

The job function is given as an import string ``"module:function"`` (``"module:Class.method"`` works too)
so that worker processes and Dask workers import it themselves; only the string and the job dict travel.
Each job runs inside :func:`execute`, which never lets a job's exception escape: a job that raises becomes
a result with status ``"failed"`` and a one-line ``"ExceptionType: message"`` error (the traceback is kept in
the part file), and the other jobs go on. A worker that dies (segfault, out of memory) fails the jobs it had
in flight the same way.

Executors:

- :class:`SerialExecutor`: in this process, one job after the other (``workers=1``; easy to debug).
- :class:`ProcessExecutor`: a ``concurrent.futures.ProcessPoolExecutor`` whose workers are forked from a
  fork server that has imported the job function once (``"spawn"`` where there is none), with BLAS,
  OpenMP and numba pinned to one thread per worker (see the class for why).
- :class:`DaskExecutor`: ``dask.distributed``; an existing scheduler (``tcp://host:8786``) or a LocalCluster.

Results are yielded in completion order; callers must not rely on it (the tables are sorted).
"""

from __future__ import annotations

import abc
import importlib
import logging
import multiprocessing
import os
import signal
import threading
import time
import traceback
import uuid
from collections.abc import Callable, Iterable, Iterator, Mapping
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any

from suspbench.runner.provenance import job_provenance, utc_now
from suspbench.runner.store import error_message, failed_result, iso_utc, normalise_result

Job = Mapping[str, Any]
Result = dict[str, Any]

#: Thread-pool variables pinned to 1 in worker processes so that N workers use N cores, not N x cores.
THREAD_VARS: tuple[str, ...] = (
    "OMP_NUM_THREADS",
    "OPENBLAS_NUM_THREADS",
    "MKL_NUM_THREADS",
    "VECLIB_MAXIMUM_THREADS",
    "NUMEXPR_NUM_THREADS",
    "NUMBA_NUM_THREADS",
)
THREAD_ENV: dict[str, str] = dict.fromkeys(THREAD_VARS, "1")

log = logging.getLogger(__name__)


# ---------------------------------------------------------------------------------------- job function

_FUNCTIONS: dict[str, Callable[[Job], Any]] = {}


def load_function(fn_path: str) -> Callable[[Job], Any]:
    """Import ``"package.module:function"`` (cached per process). Raises ValueError/ImportError."""
    fn = _FUNCTIONS.get(fn_path)
    if fn is not None:
        return fn
    module, sep, attr = fn_path.partition(":")
    if not sep or not module or not attr:
        raise ValueError(f"job function: got {fn_path!r}, expected 'package.module:function'")
    obj: Any = importlib.import_module(module)
    for name in attr.split("."):
        obj = getattr(obj, name)
    if not callable(obj):
        raise ValueError(f"job function: {fn_path!r} is not callable")
    _FUNCTIONS[fn_path] = obj
    return obj


def execute(fn_path: str, job: Job) -> Result:
    """Run one job and return its normalised result; job errors become a ``failed`` result.

    Runs on the worker. Timing (``wall_s``, ``started``, ``finished``) is filled in where the job function
    did not report it, and the worker's provenance is attached under ``"provenance"``.
    """
    from threadpoolctl import threadpool_limits

    started = utc_now()
    t0 = time.perf_counter()
    tb = None
    try:
        # one BLAS thread, as in a worker process (THREAD_ENV): a threaded BLAS sums in another order,
        # and a job run in the calling process would differ from the same job on a worker in the last
        # bits, which a chaotic statistic (a peak of a near-zero signal) turns into visible differences
        with threadpool_limits(limits=1):
            result = normalise_result(job, load_function(fn_path)(job))
    except (Exception, SystemExit) as exc:  # KeyboardInterrupt is let through: it stops the run
        result = failed_result(job, error_message(exc))
        tb = traceback.format_exc()
    head = result["job"]
    if head.get("wall_s") is None:
        head["wall_s"] = time.perf_counter() - t0
    if head.get("started") is None:
        head["started"] = iso_utc(started)
    if head.get("finished") is None:
        head["finished"] = iso_utc(utc_now())
    result["provenance"] = job_provenance()
    result["traceback"] = tb
    return result


def _lost(job: Job, message: str) -> Result:
    """Result for a job whose execution failed outside :func:`execute` (worker died, pickling, ...)."""
    result = failed_result(job, message)
    result["provenance"] = job_provenance()
    result["traceback"] = None
    return result


# --------------------------------------------------------------------------------------------- base


class Executor(abc.ABC):
    """Runs jobs. Use as a context manager; :meth:`map_unordered` yields ``(job, result)`` pairs.

    If iteration stops early (Ctrl-C, an exception, or the generator is closed), jobs not yet started are
    cancelled and :meth:`close` abandons the ones in flight rather than waiting for them.
    """

    workers: int = 1

    def __enter__(self) -> Executor:
        self.start()
        return self

    def __exit__(self, exc_type: object, *exc: object) -> None:
        if exc_type is not None:
            self.abort()
        self.close()

    def start(self) -> None:  # noqa: B027 - optional hook
        """Acquire resources (worker pool, cluster)."""

    def close(self) -> None:  # noqa: B027 - optional hook
        """Release resources; waits for running jobs unless the run was aborted."""

    def abort(self) -> None:  # noqa: B027 - optional hook
        """Mark the run as interrupted: :meth:`close` then stops workers instead of waiting."""

    @abc.abstractmethod
    def map_unordered(self, fn_path: str, jobs: Iterable[Job]) -> Iterator[tuple[Job, Result]]:
        """Run ``fn_path`` on every job; yield ``(job, result)`` in completion order."""


class SerialExecutor(Executor):
    """One job after the other in this process (``workers=1``). Errors are caught as in the pools.

    Runs with this process's BLAS threading (it cannot be changed once numpy is loaded), which cannot
    oversubscribe the cores since only one job runs at a time.
    """

    workers = 1

    def map_unordered(self, fn_path: str, jobs: Iterable[Job]) -> Iterator[tuple[Job, Result]]:
        load_function(fn_path)
        for job in jobs:
            yield job, execute(fn_path, job)


# ------------------------------------------------------------------------------------ process pool


def _parent_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # exists, owned by someone else (the pid was reused): treat as gone
        return False
    return True


def _watch_parent(parent_pid: int, direct_parent: int) -> None:
    while True:
        time.sleep(1.0)
        # the run's process died (e.g. SIGKILL), or the process that started us (the fork server, which
        # exits with the run's process): do not linger as an orphan
        if os.getppid() != direct_parent or not _parent_alive(parent_pid):
            os._exit(1)


def _init_worker(parent_pid: int) -> None:
    """Initializer of pool workers: pin threads, leave Ctrl-C to the parent, exit with the parent (the
    run's process and, with a fork server, the server), and print warnings as the CLI does (one line
    each)."""
    import warnings

    from suspbench.errors import one_line_warning

    warnings.showwarning = one_line_warning
    unpinned = [k for k in THREAD_VARS if os.environ.get(k) != "1"]
    os.environ.update(THREAD_ENV)  # for subprocesses of the job; numpy already saw it at spawn time
    if unpinned:  # a fork server started by other code, or a parent that did not set them
        log.warning("worker started without %s = 1: it may use several threads", ", ".join(unpinned))
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent handles Ctrl-C and stops us
    threading.Thread(
        target=_watch_parent, args=(parent_pid, os.getppid()), daemon=True, name="parent-watch"
    ).start()


#: Fork servers started by :class:`ProcessExecutor` in this process (at most one: the module's).
_OWN_FORKSERVER: list[int] = []
#: The environment variable that tells the fork server the parent's main script
#: (:mod:`suspbench.runner.preload` imports it there once). Every worker process runs the parent's main
#: script again before its first job (multiprocessing's "safe importing of the main module"): the
#: console script imports the whole CLI, a user's script whatever it imports. A worker forked from a
#: server that has done so finds it done. (multiprocessing's own preload of ``"__main__"`` looks for a
#: key its preparation data does not carry, on Python 3.11, so it does not happen.)
MAIN_ENV = "SUSPBENCH_FORKSERVER_MAIN"


def _forkserver_pid() -> int | None:
    from multiprocessing import forkserver

    return getattr(getattr(forkserver, "_forkserver", None), "_forkserver_pid", None)


def choose_context(preferred: str | None = None) -> str:
    """The start method of :class:`ProcessExecutor`: ``preferred`` if given, else ``"forkserver"``
    where the platform has it and no other code started this process's fork server (whose environment
    and preloaded modules would then be someone else's), else ``"spawn"``."""
    if preferred is not None:
        return preferred
    if "forkserver" not in multiprocessing.get_all_start_methods():
        return "spawn"
    pid = _forkserver_pid()
    if pid is not None and pid not in _OWN_FORKSERVER:
        return "spawn"
    return "forkserver"


def _stop_pool(pool: ProcessPoolExecutor) -> None:
    """Stop a pool now: cancel queued work and terminate workers (their jobs in flight are lost)."""
    terminate = getattr(pool, "terminate_workers", None)  # Python >= 3.14
    if terminate is not None:
        terminate()
        return
    procs = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for p in procs:
        if p.is_alive():
            p.terminate()
    for p in procs:
        p.join(5)
        if p.is_alive():
            p.kill()
            p.join(5)


class ProcessExecutor(Executor):
    """A ``ProcessPoolExecutor`` of ``workers`` processes, one job per process at a time.

    Threads: ``OMP_NUM_THREADS`` / ``OPENBLAS_NUM_THREADS`` / ``MKL_NUM_THREADS`` / ``NUMBA_NUM_THREADS``
    (and the Accelerate and numexpr equivalents) are set to 1 in ``os.environ`` while the executor is
    open, i.e. *before* any worker (or fork server) is started, and restored on close. BLAS libraries and
    numba read them once, when first imported, so they must be in the worker's environment from the start;
    the initializer sets them again for any subprocess of a job (and warns if they were not inherited).

    Start method (``context``; default :func:`choose_context`): "forkserver" where available. The fork
    server is a fresh interpreter started once per process, with the pinned environment, that imports
    this module and the job function's module once (``set_forkserver_preload``); each worker is a fork of
    it, so it starts with numpy, scipy and the job code already imported instead of importing them
    itself. Measured on a 2-core machine: spawn cost 2.5-5 s per pool before the first job (each worker
    importing scipy & co. from scratch, ~20 % of the 1- vs 2-worker speed-up of a 6-job matrix); a warm
    fork server's workers start in ~0.1 s, and a process that runs several matrices (the benchmark, a
    notebook, a replaced pool after a crash) pays the import once. Nothing is forked from *this* process,
    which may hold threads (tqdm, dask) and an initialised BLAS pool. The server is the workers' parent,
    so the exit-with-parent watch checks both it and this process. If other code started the process's
    fork server first (its environment and preloads are then not ours), or the platform has none, the
    start method is "spawn": fresh interpreters that import everything themselves.

    At most ``window`` jobs (default ``2 * workers``) are submitted ahead, so an interrupt has little to
    cancel. If a worker dies, the pool is replaced and its jobs in flight are recorded as failed.
    """

    def __init__(self, workers: int, *, window: int | None = None, context: str | None = None):
        if workers < 1:
            raise ValueError(f"workers: got {workers!r}, expected an integer >= 1")
        self.workers = int(workers)
        self.window = window or 2 * self.workers
        self.context = context
        self.start_method = choose_context(context)
        self._pool: ProcessPoolExecutor | None = None
        self._saved_env: dict[str, str | None] = {}
        self._pending: dict[Future[Result], tuple[Job, ProcessPoolExecutor]] = {}
        self._aborted = False

    def _new_pool(self) -> ProcessPoolExecutor:
        self.start_method = choose_context(self.context)
        return ProcessPoolExecutor(
            max_workers=self.workers,
            mp_context=multiprocessing.get_context(self.start_method),
            initializer=_init_worker,
            initargs=(os.getpid(),),
        )

    def _preload(self, fn_path: str) -> None:
        """Before the first worker starts the fork server: have it import this module and the job's, and
        the parent's main script (:data:`MAIN_ENV`)."""
        if self.start_method == "forkserver" and _forkserver_pid() is None:
            from multiprocessing import spawn

            main_path = spawn.get_preparation_data("suspbench").get("init_main_from_path")
            if main_path:
                os.environ[MAIN_ENV] = main_path
            modules = [__name__, "suspbench.runner.preload", fn_path.partition(":")[0]]
            multiprocessing.get_context("forkserver").set_forkserver_preload(modules)

    def _note_forkserver(self) -> None:
        pid = _forkserver_pid()
        if self.start_method == "forkserver" and pid is not None and pid not in _OWN_FORKSERVER:
            _OWN_FORKSERVER.append(pid)

    def start(self) -> None:
        self._saved_env = {k: os.environ.get(k) for k in THREAD_VARS}
        os.environ.update(THREAD_ENV)
        self._aborted = False
        self._pool = self._new_pool()

    def abort(self) -> None:
        self._aborted = True

    def close(self) -> None:
        os.environ.pop(MAIN_ENV, None)  # read once, when the fork server starts
        pool, self._pool = self._pool, None
        try:
            if pool is not None:
                if self._aborted or self._pending:
                    for fut in self._pending:
                        fut.cancel()
                    self._pending.clear()
                    _stop_pool(pool)
                else:
                    pool.shutdown(wait=True)
        finally:
            for k, v in self._saved_env.items():
                if v is None:
                    os.environ.pop(k, None)
                else:
                    os.environ[k] = v
            self._saved_env = {}

    def _replace_pool(self, broken: ProcessPoolExecutor) -> None:
        if self._pool is broken:
            log.warning("a worker process died; starting a new pool")
            broken.shutdown(wait=False, cancel_futures=True)
            self._pool = self._new_pool()

    def _submit(self, fn_path: str, job: Job) -> None:
        assert self._pool is not None, "use the executor as a context manager"
        pool = self._pool
        try:
            fut = pool.submit(execute, fn_path, job)
        except BrokenProcessPool:
            self._replace_pool(pool)
            pool = self._pool
            fut = pool.submit(execute, fn_path, job)
        self._note_forkserver()
        self._pending[fut] = (job, pool)

    def map_unordered(self, fn_path: str, jobs: Iterable[Job]) -> Iterator[tuple[Job, Result]]:
        load_function(fn_path)  # fail fast on a bad import string, here rather than in every worker
        self._preload(fn_path)
        todo = iter(jobs)
        pending = self._pending
        exhausted = False

        def fill() -> None:
            nonlocal exhausted
            while not exhausted and len(pending) < self.window:
                job = next(todo, None)
                if job is None:
                    exhausted = True
                else:
                    self._submit(fn_path, job)

        try:
            fill()
            while pending:
                done, _ = wait(list(pending), return_when=FIRST_COMPLETED)
                for fut in done:
                    job, pool = pending.pop(fut)
                    try:
                        result = fut.result()
                    except BrokenProcessPool as exc:
                        self._replace_pool(pool)
                        result = _lost(job, f"worker process died (crashed or killed?): {error_message(exc)}")
                    except Exception as exc:
                        result = _lost(job, error_message(exc))
                    yield job, result
                fill()
        finally:
            if pending:  # stopped early: cancel what has not started; close() stops the workers
                self._aborted = True
                for fut in pending:
                    fut.cancel()


# -------------------------------------------------------------------------------------------- dask


class DaskExecutor(Executor):
    """``dask.distributed``: join ``scheduler`` (``"tcp://host:8786"``) or start a LocalCluster.

    The LocalCluster has ``workers`` worker processes with one thread each and BLAS pinned to one thread
    (via the nannies' environment). On an existing cluster, start the workers with the same variables set
    (e.g. ``job_script_prologue`` / ``env_extra`` in dask-jobqueue). All jobs are submitted at once; the
    scheduler queues them. Workers import the job function and suspbench themselves.
    """

    def __init__(
        self,
        workers: int | None = None,
        scheduler: str | None = None,
        *,
        dashboard_address: str | None = ":8787",
        silence_logs: int = logging.ERROR,
        connect_timeout: str = "30s",
    ):
        self.connect_timeout = connect_timeout
        self.workers = int(workers) if workers else (os.cpu_count() or 1)
        self.scheduler = scheduler
        self.dashboard_address = dashboard_address
        self.silence_logs = silence_logs
        self.client: Any = None
        self.cluster: Any = None
        self._pending: dict[str, tuple[Any, Job]] = {}

    @property
    def address(self) -> str | None:
        """The scheduler address (of the LocalCluster, if this executor started one)."""
        return self.client.scheduler.address if self.client is not None else self.scheduler

    def start(self) -> None:
        from dask.distributed import Client, LocalCluster

        if self.scheduler:
            try:
                self.client = Client(self.scheduler, timeout=self.connect_timeout)
            except (OSError, TimeoutError) as err:
                raise ConnectionError(f"cannot reach the dask scheduler at {self.scheduler}: {err}") from err
            return
        self.cluster = LocalCluster(
            n_workers=self.workers,
            threads_per_worker=1,
            processes=True,
            env=dict(THREAD_ENV),
            dashboard_address=self.dashboard_address,
            silence_logs=self.silence_logs,
        )
        self.client = Client(self.cluster)

    def abort(self) -> None:
        self._cancel_pending()

    def _cancel_pending(self) -> None:
        if self._pending and self.client is not None:
            try:
                self.client.cancel([f for f, _ in self._pending.values()])
            except Exception as exc:  # the cluster may already be gone (Ctrl-C reaches local workers too)
                log.debug("cancelling dask futures failed: %s", exc)
        self._pending.clear()

    def close(self) -> None:
        self._cancel_pending()
        client, cluster, self.client, self.cluster = self.client, self.cluster, None, None
        for thing in (client, cluster):
            if thing is not None:
                try:
                    thing.close()
                except Exception as exc:
                    log.debug("closing %s failed: %s", type(thing).__name__, exc)

    def map_unordered(self, fn_path: str, jobs: Iterable[Job]) -> Iterator[tuple[Job, Result]]:
        from dask.distributed import as_completed

        assert self.client is not None, "use the executor as a context manager"
        load_function(fn_path)
        token = uuid.uuid4().hex[:8]
        pending = self._pending
        for job in jobs:
            fut = self.client.submit(
                execute, fn_path, job, key=f"suspbench-{job['job_id']}-{token}", pure=False, retries=0
            )
            pending[fut.key] = (fut, job)
        try:
            for fut in as_completed([f for f, _ in pending.values()]):
                _, job = pending.pop(fut.key)
                try:
                    result = fut.result()
                except Exception as exc:  # KilledWorker, CancelledError, ...
                    result = _lost(job, error_message(exc))
                yield job, result
        finally:
            self._cancel_pending()


# ----------------------------------------------------------------------------------------- factory


def default_workers() -> int:
    """CPUs this process may use (respects affinity masks, e.g. a SLURM allocation)."""
    counter = getattr(os, "process_cpu_count", None)  # Python >= 3.13
    if counter is not None:
        return counter() or 1
    try:
        return len(os.sched_getaffinity(0)) or 1
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def make_executor(
    kind: str = "process", workers: int | None = None, scheduler: str | None = None
) -> Executor:
    """``"process"`` (serial when ``workers == 1``) or ``"dask"``."""
    if workers is not None and (not isinstance(workers, int) or isinstance(workers, bool) or workers < 1):
        raise ValueError(f"workers: got {workers!r}, expected an integer >= 1")
    if kind == "process":
        if scheduler:
            raise ValueError("scheduler: only used with executor 'dask'")
        n = workers or default_workers()
        return SerialExecutor() if n == 1 else ProcessExecutor(n)
    if kind == "dask":
        return DaskExecutor(workers or default_workers(), scheduler)
    raise ValueError(f"executor: got {kind!r}, expected 'process' or 'dask'")

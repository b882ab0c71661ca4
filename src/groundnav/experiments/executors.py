"""Executors for sweeps and benchmarks: in-process, local processes, or Dask.

``make_executor`` is a context manager yielding an object with the ``concurrent.futures.Executor``
interface (``submit`` returning futures that work with ``concurrent.futures.wait``):

- ``"local"`` with one worker runs each task in the calling process at ``submit`` time (no pool,
  no pickling: tracebacks and debuggers work as usual);
- ``"local"`` with more workers uses a ``ProcessPoolExecutor`` (default: ``os.cpu_count()``)
  whose workers ignore SIGINT and run :func:`warm_up` as their initializer; on Ctrl-C the pool
  is stopped without waiting for running tasks (:func:`stop_now` terminates the workers);
- ``"dask"`` with a scheduler address connects ``dask.distributed.Client(address)``; ``"dask"``
  alone starts a ``LocalCluster`` of single-threaded worker processes and closes it afterwards.
  Every worker runs :func:`warm_up` once (``Client.run``) before tasks are submitted;
- an ``Executor`` instance is used as it is and left open (for callers that keep one pool
  across several sweeps, e.g. the sweep benchmark).

:func:`warm_up` imports the navigator and loads its compiled (numba-cached) kernels, so each
worker pays that start-up once, at the same time as the other workers, instead of inside its
first run. :func:`wait_ready` starts every worker now and waits for its warm-up.

Both Dask paths use ``Client.get_executor()``, which the dask.distributed documentation describes
as returning an executor fully compatible with the ``concurrent.futures`` API (its futures cancel
the Dask task when cancelled). The ``LocalCluster`` options used here (``n_workers``,
``threads_per_worker``, ``processes``, ``dashboard_address``, ``silence_logs``) are the ones
documented in the Dask deployment guide ("Python API",
https://docs.dask.org/en/latest/deploying-python.html) and the
``distributed.deploy.local.LocalCluster`` docstring.
"""

from __future__ import annotations

import contextlib
import logging
import os
import signal
import time
import warnings
from collections.abc import Callable, Iterator
from concurrent.futures import Executor, Future, ProcessPoolExecutor
from typing import Any

from groundnav.errors import ConfigError

EXECUTORS = ("local", "dask")
DASK_MISSING = "the Dask executor needs the optional extra: pip install 'groundnav[dask]'"
WARM_UP_SCENARIOS = ("two-walls", "dwa-field")
WARM_UP_TIME = 0.2

_ready_at: float | None = None


def warm_up() -> None:
    """Import the navigator and load its compiled kernels in this process.

    Runs :data:`WARM_UP_SCENARIOS` for :data:`WARM_UP_TIME` simulated seconds each (a grid plan
    and a few DWA commands). Never raises an ``Exception``: a failed warm-up only means that the
    first run pays the start-up itself.
    """
    global _ready_at
    try:
        from groundnav.navigation.navigator import run
        from groundnav.scenarios import get_scenario

        for name in WARM_UP_SCENARIOS:
            run(get_scenario(name).with_overrides({"navigation.max_time": WARM_UP_TIME}))
    except Exception:  # best effort: the runs themselves report any real problem
        pass
    _ready_at = time.time()


def _worker_ready(delay: float) -> tuple[int, float | None]:
    """This worker's process id and when its warm-up finished (``time.time()``)."""
    time.sleep(delay)
    return os.getpid(), _ready_at


class InlineExecutor(Executor):
    """Runs every task immediately in the calling process; ``submit`` returns a done future.

    ``KeyboardInterrupt`` (and other ``BaseException`` that are not ``Exception``) propagate out
    of ``submit`` so Ctrl-C stops a sweep at once.
    """

    slots = 1

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> Future:
        fut: Future = Future()
        try:
            fut.set_result(fn(*args, **kwargs))
        except Exception as exc:
            fut.set_exception(exc)
        return fut


def _check_workers(workers: int | None) -> None:
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int)
                                or workers < 1):
        raise ConfigError(
            f"workers must be an integer >= 1 (or None for all CPUs), got {workers!r}"
        )


def check_executor(workers: int | None = None, executor: str | Executor = "local",
                   scheduler: str | None = None) -> None:
    """Raise ConfigError for options :func:`make_executor` would refuse, without starting any
    worker (so callers can check them before drawing a progress bar)."""
    _check_workers(workers)
    if isinstance(executor, Executor):
        if scheduler is not None:
            raise ConfigError(f"--scheduler {scheduler!r} needs --executor dask")
        return
    if executor not in EXECUTORS:
        raise ConfigError(f"executor must be one of {', '.join(EXECUTORS)}, got {executor!r}")
    if scheduler is not None and executor != "dask":
        raise ConfigError(f"--scheduler {scheduler!r} needs --executor dask")
    if executor == "dask":
        import importlib.util

        if importlib.util.find_spec("distributed") is None:
            raise ConfigError(DASK_MISSING)


def _init_worker() -> None:
    """A pool worker's initializer: ignore Ctrl-C (the parent stops the pool and terminates its
    workers, so a terminal's SIGINT to the process group prints no worker tracebacks), then
    :func:`warm_up`."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    warm_up()


def stop_now(executor: Executor) -> None:
    """Stop ``executor`` without waiting for running tasks: cancel what has not started and, for
    a process pool, terminate its workers (their partial runs are lost; finished results were
    already handed back)."""
    if isinstance(executor, ProcessPoolExecutor):
        processes = list((getattr(executor, "_processes", None) or {}).values())
        for proc in processes:
            with contextlib.suppress(Exception):
                proc.terminate()
        for proc in processes:
            with contextlib.suppress(Exception):
                proc.join(timeout=2.0)
        # The workers are gone, so this returns at once (the pool sees them broken); waiting
        # lets its manager thread finish before the interpreter's exit hook runs.
        executor.shutdown(wait=True, cancel_futures=True)
        return
    with contextlib.suppress(Exception):
        executor.shutdown(wait=False, cancel_futures=True)


def capacity(executor: Executor) -> int:
    """How many tasks ``executor`` runs at once (used to keep a bounded number in flight)."""
    slots = getattr(executor, "slots", None)
    if isinstance(slots, int) and slots > 0:
        return slots
    n = getattr(executor, "_max_workers", None)
    if isinstance(n, int) and n > 0:
        return n
    client = getattr(executor, "_client", None)
    if client is not None:
        try:
            total = sum(client.nthreads().values())
        except Exception:
            total = 0
        return max(int(total), 1)
    return os.cpu_count() or 1


def wait_ready(executor: Executor, timeout: float = 120.0) -> float:
    """Start every worker of ``executor`` and wait until each has warmed up (or ``timeout``).

    Returns the ``time.time()`` at which the last worker finished :func:`warm_up` (an
    :class:`InlineExecutor` warms up the calling process).
    """
    if isinstance(executor, InlineExecutor):
        warm_up()
        return _ready_at or time.time()
    if not isinstance(executor, ProcessPoolExecutor):
        return time.time()  # Dask workers warmed up when the executor was made
    n = capacity(executor)
    ready: dict[int, float] = {}
    deadline = time.monotonic() + timeout
    while len(ready) < n and time.monotonic() < deadline:
        for fut in [executor.submit(_worker_ready, 0.05) for _ in range(n)]:
            pid, at = fut.result()
            ready[pid] = at if at is not None else time.time()
    return max(ready.values(), default=time.time())


def _warm_dask(client: Any) -> None:
    """Run :func:`warm_up` on every Dask worker at once (best effort)."""
    try:
        client.run(warm_up)
    except Exception:  # e.g. groundnav missing on a remote worker: its tasks will say so
        pass


@contextlib.contextmanager
def make_executor(
    workers: int | None = None,
    executor: str | Executor = "local",
    scheduler: str | None = None,
) -> Iterator[Executor]:
    """A context manager yielding a ``concurrent.futures``-style executor (see the module doc).

    On ``KeyboardInterrupt`` inside the block the executor is stopped at once (:func:`stop_now`,
    unless it was passed in open) and the interrupt propagates."""
    check_executor(workers, executor, scheduler)
    if isinstance(executor, Executor):
        yield executor
        return
    if executor == "local":
        n = workers if workers is not None else (os.cpu_count() or 1)
        if n == 1:
            yield InlineExecutor()
            return
        pool = ProcessPoolExecutor(max_workers=n, initializer=_init_worker)
        try:
            yield pool
        except BaseException:
            stop_now(pool)
            raise
        pool.shutdown(wait=True, cancel_futures=True)
        return
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError:
        raise ConfigError(DASK_MISSING) from None
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        if scheduler is not None:
            try:
                client = Client(scheduler, timeout="10s")
            except OSError as exc:
                raise ConfigError(
                    f"cannot connect to the Dask scheduler at {scheduler!r}: {exc}"
                ) from None
            cluster = None
        else:
            cluster = LocalCluster(
                n_workers=workers or 2,
                threads_per_worker=1,
                processes=True,
                dashboard_address=None,
                silence_logs=logging.ERROR,
            )
            client = Client(cluster)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            _warm_dask(client)
        yield client.get_executor()
    finally:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            client.close()
            if cluster is not None:
                cluster.close()

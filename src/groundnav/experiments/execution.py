"""Running many scenarios on an executor: the worker-side ``execute`` and the driver ``drive``.

Sweeps and the BARN benchmark both turn their work into :class:`Task` objects whose function is
:func:`execute`: it applies overrides to a scenario inside the worker and runs it with a run
function named ``"module:attribute"`` (so a worker process imports it itself), turning every
failure into an error string so one bad run never loses the others. :func:`drive` keeps a
bounded number of tasks in flight and hands each result back as it finishes.
"""

from __future__ import annotations

import importlib
import time
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, Executor, Future, wait
from dataclasses import dataclass
from typing import Any

from groundnav.errors import ConfigError, GroundnavError

#: The run function used when a sweep or benchmark is given none: the navigator.
DEFAULT_RUN_FN = "groundnav.navigation.navigator:run"

ProgressFn = Callable[[int, int, dict], None]


@dataclass
class RunResult:
    """What a worker sends back: the summary, the (slimmed) trace, or an error message."""

    key: str
    overrides: dict[str, Any]
    summary: dict | None = None
    trace: Any = None
    error: str = ""
    seconds: float = 0.0


def resolve(dotted: str) -> Callable[..., Any]:
    """``"package.module:attr"`` -> the object (imported in the worker process)."""
    mod, sep, attr = dotted.partition(":")
    if not sep or not mod or not attr:
        raise ConfigError(f"run function must be 'module:attribute', got {dotted!r}")
    try:
        obj = importlib.import_module(mod)
        for part in attr.split("."):
            obj = getattr(obj, part)
    except (ImportError, AttributeError) as exc:
        raise ConfigError(f"cannot load run function {dotted!r}: {exc}") from None
    return obj


def slim(trace: Any) -> Any:
    """Drop what ``Trace.save`` does not write (per-step predictions, samples, sub-goal queues,
    step timings and the grid), so a worker sends back only what tables and figures use."""
    import numpy as np

    for name in ("predicted", "samples", "subgoal_queue"):
        if hasattr(trace, name):
            setattr(trace, name, [])
    if hasattr(trace, "step_ms"):
        trace.step_ms = np.zeros(0)
    if hasattr(trace, "grid"):
        trace.grid = None
    return trace


def execute(run_fn: str, scenario: Any, key: str, overrides: dict[str, Any]) -> RunResult:
    """Apply ``overrides`` to ``scenario`` and run it; any failure becomes ``RunResult.error``."""
    from groundnav.scenarios.scenario import normalise_override

    t0 = time.perf_counter()
    res = RunResult(key=key, overrides=dict(overrides))
    try:
        norm = dict(normalise_override(k, v) for k, v in overrides.items())
        sc = scenario.with_overrides(norm) if norm else scenario
        trace = resolve(run_fn)(sc)
        res.summary = dict(trace.summary())
        res.trace = slim(trace)
    except GroundnavError as exc:
        res.error = " ".join(str(exc).split())
    except Exception as exc:  # a bug in one run must not lose the other runs of a sweep
        res.error = f"{type(exc).__name__}: {' '.join(str(exc).split())}"
    res.seconds = time.perf_counter() - t0
    return res


@dataclass
class Task:
    """A unit of work for :func:`drive`: ``fn(*args)`` identified by ``key``."""

    key: str
    fn: Callable[..., Any]
    args: tuple


def drive(
    tasks: Sequence[Task],
    on_result: Callable[[str, Any], None],
    workers: int | None = None,
    executor: str | Executor = "local",
    scheduler: str | None = None,
) -> bool:
    """Run ``tasks`` on an executor, calling ``on_result(key, value)`` as each finishes.

    ``executor`` is a name for :func:`~groundnav.experiments.executors.make_executor` or an open
    ``Executor`` (used as it is, left open). At most ``2 x capacity`` tasks are in flight. Returns
    ``False`` when interrupted (Ctrl-C): pending futures are cancelled, a pool made here is shut
    down without waiting for its running tasks, and results delivered so far are kept.
    """
    from groundnav.experiments.executors import capacity, make_executor

    try:
        with make_executor(workers, executor, scheduler) as ex:
            limit = 2 * capacity(ex)
            todo = iter(tasks)
            pending: set[Future] = set()
            keys: dict[Future, str] = {}
            try:
                while True:
                    while len(pending) < limit:
                        task = next(todo, None)
                        if task is None:
                            break
                        fut = ex.submit(task.fn, *task.args)
                        keys[fut] = task.key
                        pending.add(fut)
                        if fut.done():
                            break
                    if not pending:
                        return True
                    done, pending = wait(pending, return_when=FIRST_COMPLETED)
                    for fut in sorted(done, key=lambda f: keys[f]):
                        on_result(keys.pop(fut), fut.result())
            except KeyboardInterrupt:
                for fut in pending:
                    fut.cancel()
                raise
    except KeyboardInterrupt:  # make_executor has stopped its own pool without waiting
        return False

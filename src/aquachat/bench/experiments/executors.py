"""Where a sweep's jobs run: this process, a local process pool, or a Ray cluster.

Every executor takes the same picklable jobs and the same top-level function and yields each
result the moment it is ready (completion order, not submission order), so the caller records
rows as they finish. Closing the iterator (the caller stops, Ctrl-C) cancels what has not
started.

- ``serial``: one job after the other in this process (debugging, tiny sweeps).
- ``pool``: :class:`concurrent.futures.ProcessPoolExecutor` with ``spawn`` workers (no fork
  of a process that holds threads: a progress bar, numba, a model).
- ``ray``: ``ray.init(address=...)`` for a cluster, or a local instance with ``workers`` CPUs
  (``pip install 'aquachat[cluster]'``); one task per job, gathered with ``ray.wait``.
"""

from __future__ import annotations

import multiprocessing
import os
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from typing import Any, TypeVar

__all__ = ["EXECUTORS", "map_unordered"]

EXECUTORS: tuple[str, ...] = ("pool", "ray", "serial")
"""Executor names accepted by :func:`map_unordered`."""

J = TypeVar("J")
R = TypeVar("R")


def _default_workers(workers: int | None, n_jobs: int) -> int:
    n = workers if workers is not None else (os.cpu_count() or 1)
    if n < 1:
        raise ValueError(f"workers: value {n!r} must be >= 1")
    return max(1, min(n, n_jobs))


def map_unordered(
    fn: Callable[[J], R],
    jobs: Sequence[J],
    *,
    executor: str = "pool",
    workers: int | None = None,
    address: str | None = None,
) -> Iterator[R]:
    """``fn(job)`` for every job, yielded as each completes.

    Parameters
    ----------
    fn : callable
        A module-level function (it is pickled by reference).
    jobs : sequence
        Picklable jobs.
    executor : {"pool", "ray", "serial"}
    workers : int, optional
        Processes (pool) or CPUs of a local Ray instance; default the CPU count, at most the
        number of jobs.
    address : str, optional
        Ray only: the cluster to connect to (default: start a local instance).

    Raises
    ------
    ValueError
        Unknown executor, ``workers < 1``, ``address`` without Ray.
    ImportError
        ``ray`` without Ray installed (the message names the extra).
    """
    if executor not in EXECUTORS:
        raise ValueError(f"executor: value {executor!r} is not one of {', '.join(EXECUTORS)}")
    if address is not None and executor != "ray":
        raise ValueError("address: a cluster address is for executor 'ray'")
    n = _default_workers(workers, len(jobs))
    if executor == "serial" or not jobs:
        return _serial(fn, jobs)
    if executor == "pool":
        return _pool(fn, jobs, n)
    return _ray(fn, jobs, n, address)


def _serial(fn: Callable[[J], R], jobs: Sequence[J]) -> Iterator[R]:
    for j in jobs:
        yield fn(j)


def _pool(fn: Callable[[J], R], jobs: Sequence[J], n: int) -> Iterator[R]:
    pool = ProcessPoolExecutor(max_workers=n, mp_context=multiprocessing.get_context("spawn"))
    pending: set[Future[R]] = set()
    try:
        pending = {pool.submit(fn, j) for j in jobs}
        while pending:
            finished, pending = wait(pending, return_when=FIRST_COMPLETED)
            for f in finished:
                yield f.result()
    finally:
        for f in pending:
            f.cancel()
        pool.shutdown(wait=True, cancel_futures=True)


def _ray(fn: Callable[[J], R], jobs: Sequence[J], n: int, address: str | None) -> Iterator[R]:
    try:
        import ray
    except ImportError as err:  # pragma: no cover - ray is in the dev and cluster extras
        raise ImportError("executor 'ray' needs Ray: pip install 'aquachat[cluster]'") from err
    started = False
    if not ray.is_initialized():
        if address is not None:
            ray.init(address=address, log_to_driver=False)
        else:
            ray.init(num_cpus=n, include_dashboard=False, log_to_driver=False)
        started = True
    task: Any = ray.remote(num_cpus=1)(fn)
    pending: list[Any] = []
    try:
        pending = [task.remote(j) for j in jobs]
        while pending:
            finished, pending = ray.wait(pending, num_returns=1)
            yield ray.get(finished[0])
    finally:
        for ref in pending:
            ray.cancel(ref)
        if started:
            ray.shutdown()

"""Large batches over several processes.

The pipeline is vectorised within a process, but the per-task Clarabel solves run on one
core. :class:`ParallelAnalyzer` splits a large batch into chunks and runs them in a pool
of worker processes (forked from a server that has already imported the core), keeping
the order. Small batches run in the calling process, where a pool would only add cost.
"""

from __future__ import annotations

import multiprocessing
import os
import typing
from collections.abc import Callable, Mapping, Sequence
from multiprocessing.pool import Pool
from typing import Any

from . import encode, gcpause
from .analysis import _concat, analyze_batch
from .errors import InvalidInput
from .results import Analyses
from .task import Task
from .validation import validate

Encoded = dict[str, Any] | InvalidInput


def _run_chunk(_offset: int, tasks: Sequence[Task]) -> Analyses:
    return analyze_batch(tasks)


def _run_dicts(_offset: int, tasks: Sequence[Mapping[str, Any]]) -> list[Encoded]:
    """Tasks in their JSON form: validated, analysed and encoded where the chunk lands."""
    built: list[Task] = []
    out: list[Encoded | None] = []
    for d in tasks:
        try:
            built.append(validate(Task, d))
            out.append(None)
        except InvalidInput as exc:
            out.append(exc)
    results = iter(encode.analyses(analyze_batch(built)) if built else [])
    return [next(results) if r is None else r for r in out]


def _warm() -> None:
    # compile the programs once per worker, before the first real chunk arrives
    from .analysis import warm_up

    warm_up()


class ParallelAnalyzer:
    """``analyze_batch`` over ``processes`` worker processes, in order."""

    def __init__(
        self,
        processes: int | None = None,
        min_parallel: int = 200,
        preload: Sequence[str] = (),
    ) -> None:
        self.processes = max(1, processes or _usable_cpus())
        self.min_parallel = min_parallel
        self._pool: Pool | None = None
        if self.processes > 1:
            ctx = multiprocessing.get_context("forkserver")
            # modules the workers need, imported once in the server they fork from
            ctx.set_forkserver_preload(["ssp_core.analysis", *preload])
            # multiprocessing's Pool starts every worker now (concurrent.futures would
            # start them on demand, during the first large batch)
            self._pool = ctx.Pool(self.processes, initializer=_warm)
            # wait until they answer: each has imported the core and compiled its programs
            self._pool.map(_noop, range(self.processes), chunksize=1)

    def map(self, tasks: Sequence[Task]) -> Analyses:
        """``analyze_batch(tasks)``: the typed result, its chunks computed in the workers
        (arrays pickle cheaply) and joined in order."""
        if self._pool is None or len(tasks) < self.min_parallel:
            return analyze_batch(tasks)
        parts = self.map_chunks(_one_part, tasks)
        return typing.cast(Analyses, _concat(parts))

    def map_dicts(self, tasks: Sequence[Mapping[str, Any]]) -> list[Encoded]:
        """Tasks in their JSON form, validated, analysed and encoded in the workers: each
        item its analysis in the JSON shape or its InvalidInput."""
        return self.map_chunks(_run_dicts, tasks)

    def map_chunks(
        self, fn: Callable[[int, Sequence[Any]], list[Any]], items: Sequence[Any]
    ) -> list[Any]:
        """``fn(offset, chunk)`` over consecutive chunks of ``items``, results concatenated.

        For work whose per-item preparation should run in the workers too (a batch
        of raw requests: validated, analysed and encoded where it lands). ``fn`` must
        be picklable; ``offset`` is the index of the chunk's first item.
        """
        if self._pool is None or len(items) < self.min_parallel:
            return fn(0, items)
        # a few chunks per process evens out uneven chunks; each stays large enough for
        # the vectorised part to pay
        n_chunks = min(self.processes * 4, max(1, len(items) // 64))
        size = -(-len(items) // n_chunks)
        jobs = [(i, items[i : i + size]) for i in range(0, len(items), size)]
        out: list[Any] = []
        # the results arrive pickled: unpickling builds as many containers as the workers
        # built, and with the collector on it took 150 instead of 30 µs a task (gcpause)
        with gcpause.paused():
            for part in self._pool.starmap(fn, jobs, chunksize=1):
                out.extend(part)
        return out

    def close(self) -> None:
        if self._pool is not None:
            self._pool.terminate()
            self._pool.join()
            self._pool = None

    def __enter__(self) -> ParallelAnalyzer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _usable_cpus() -> int:
    """CPUs this process may run on (its affinity, not the machine's count)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def _one_part(offset: int, tasks: Sequence[Task]) -> list[Analyses]:
    return [_run_chunk(offset, tasks)]


def _noop(_: int) -> None:
    return None

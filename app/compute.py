"""Calls into ``ssp_core``, off the event loop and within the request timeout.

The core is CPU-bound; running it in a worker thread keeps the health endpoints
answering while it works. One computation at a time per process: more threads would
only fight over the GIL (and the shared solvers) and starve the event loop, so that
/livez would wait behind them. Requests queue for that slot; the wait counts toward
``request_timeout_s``, past which the request gets a 503 problem (an abandoned
computation finishes on its own).

The slot is one daemon thread of the process (:class:`_ComputeThread`), fed from the
event loop one job at a time: a request holds the app's limiter from before its job is
handed over until its answer is back on the loop (or it stops waiting), so the thread
never finds a second job waiting; it takes each one after blocking on its empty queue,
which lets go of the GIL, and the event loop runs between any two. (A thread fed freely
by a queue, tried before, took the next job straight after the last without letting go
of the GIL, and the loop waited for the interpreter's forced switch, 5 ms, each time: in
``bench.soak`` the /livez maximum went from 27 to 110 ms.) A job whose request timed out
before it started is skipped. Against anyio's worker threads (``to_thread.run_sync``,
before), interleaved in one process with the computation stubbed out, a request took
42-59 µs less; under ``bench.soak --seconds 20 --connections 32``, 796-839 against
509-737 requests/s, the analyses' p99 83-94 against 126-152 ms, /livez the same.
Only after a timeout can a job wait behind the one abandoned.

A large batch that goes to the worker processes does not take the slot: it is awaited
on the event loop (:func:`await_within_timeout`), so single analyses keep the slot while
it computes; the same timeout applies to it. :func:`run_chunks` is that choice, for every
route that computes a batch (analyses, imports, motions).
"""

from __future__ import annotations

import asyncio
import contextlib
import os
import queue
import threading
from collections.abc import Awaitable, Callable, Sequence
from typing import Any, TypeVar

import anyio
from fastapi import Request

import ssp_core

from .errors import TIMEOUT, ProblemError
from .settings import Settings

T = TypeVar("T")
R = TypeVar("R")


def settings_of(request: Request) -> Settings:
    settings: Settings = request.app.state.settings
    return settings


def _limiter(request: Request) -> anyio.CapacityLimiter:
    state = request.app.state
    limiter: anyio.CapacityLimiter | None = getattr(state, "core_limiter", None)
    if limiter is None:
        limiter = state.core_limiter = anyio.CapacityLimiter(1)
    return limiter


class _Job:
    """A computation handed to the compute thread, and where its answer goes."""

    __slots__ = ("args", "fn", "future", "given_up", "loop")

    def __init__(
        self, loop: asyncio.AbstractEventLoop, fn: Callable[..., Any], args: tuple[object, ...]
    ) -> None:
        self.loop, self.fn, self.args = loop, fn, args
        self.future: asyncio.Future[Any] = loop.create_future()
        self.given_up = False  # set on the loop when its request stops waiting


def _deliver(future: asyncio.Future[Any], result: Any, error: BaseException | None) -> None:
    if future.done():  # cancelled: its request timed out meanwhile
        return
    if error is None:
        future.set_result(result)
    else:
        future.set_exception(error)


class _ComputeThread:
    """The process's compute slot: one daemon thread running the jobs handed to it, in
    order (so never two at once, even when a timed-out request's job computes on). A
    daemon, so that a stuck computation does not hold the process at exit; started on
    first use in each process (a forked child starts its own)."""

    def __init__(self) -> None:
        self._jobs: queue.SimpleQueue[_Job] = queue.SimpleQueue()
        self._pid = -1
        self._start = threading.Lock()

    async def run(self, fn: Callable[..., T], args: tuple[object, ...]) -> T:
        """``fn(*args)`` on the compute thread, awaited on the running event loop."""
        if self._pid != os.getpid():
            self._start_thread()
        job = _Job(asyncio.get_running_loop(), fn, args)
        self._jobs.put(job)
        try:
            result: T = await job.future
        except asyncio.CancelledError:
            job.given_up = True  # not started yet: the thread skips it
            raise
        return result

    def _start_thread(self) -> None:
        with self._start:
            if self._pid != os.getpid():
                self._jobs = queue.SimpleQueue()
                threading.Thread(
                    target=self._work, args=(self._jobs,), name="ssp-compute", daemon=True
                ).start()
                self._pid = os.getpid()

    @staticmethod
    def _work(jobs: queue.SimpleQueue[_Job]) -> None:
        while True:
            job = jobs.get()
            if job.given_up:
                continue
            result, error = None, None
            try:
                result = job.fn(*job.args)
            except BaseException as exc:  # the request's to raise, not this thread's
                error = exc
            # (RuntimeError: the loop has closed, and nobody waits for the answer)
            with contextlib.suppress(RuntimeError):
                job.loop.call_soon_threadsafe(_deliver, job.future, result, error)
            del job, result, error  # hold nothing of a job while idle


_slot = _ComputeThread()


async def run_core(request: Request, fn: Callable[..., T], *args: object) -> T:
    """``fn(*args)`` in the compute slot, within the request timeout."""
    return await await_within_timeout(request, _in_slot(_limiter(request), fn, args))


async def _in_slot(
    limiter: anyio.CapacityLimiter, fn: Callable[..., T], args: tuple[object, ...]
) -> T:
    async with limiter:
        return await _slot.run(fn, args)


# what a client can do about a timeout: a batch can be smaller; a single computation may
# have waited behind one abandoned after its own timeout (see above), which ends on its own
BATCH_ADVICE = "send fewer items per call"
SINGLE_ADVICE = "try again shortly (it may have queued behind an earlier, long computation)"


async def await_within_timeout(
    request: Request, work: Awaitable[T], advice: str = SINGLE_ADVICE
) -> T:
    """``work`` awaited, or cancelled past ``request_timeout_s`` (a 503 problem whose
    detail gives ``advice``)."""
    timeout = settings_of(request).request_timeout_s
    try:
        with anyio.fail_after(timeout):
            return await work
    except TimeoutError:
        raise ProblemError(
            TIMEOUT,
            f"the computation took longer than {timeout:g} s; {advice}",
            headers={"Retry-After": "1"},
        ) from None


async def run_chunks(
    request: Request,
    fn: Callable[[int, Sequence[Any]], list[R]],
    items: Sequence[Any],
    then: Callable[[list[R]], T],
) -> T:
    """``then(fn(0, items))``, ``fn`` over consecutive chunks of ``items`` (``fn(offset,
    chunk)``, results concatenated): the one place that chooses where a batch computes.

    A batch that runs here (``ParallelAnalyzer.runs_here``: no pool, or few items) takes
    the compute slot, as a single analysis does, ``then`` included. A larger one goes to
    the worker processes and is awaited on the event loop without holding the slot, so
    that single analyses keep it meanwhile; only ``then`` (joining or encoding the
    parts: not for the loop) takes the slot then. Both within the request timeout.
    """
    analyzer: ssp_core.ParallelAnalyzer = request.app.state.analyzer
    if analyzer.runs_here(len(items)):
        return await await_within_timeout(
            request, _in_slot(_limiter(request), _here, (analyzer, fn, items, then)), BATCH_ADVICE
        )
    parts = await await_within_timeout(request, analyzer.map_chunks_async(fn, items), BATCH_ADVICE)
    return await run_core(request, then, parts)


def _here(
    analyzer: ssp_core.ParallelAnalyzer,
    fn: Callable[[int, Sequence[Any]], list[R]],
    items: Sequence[Any],
    then: Callable[[list[R]], T],
) -> T:
    return then(analyzer.map_chunks(fn, items))  # here: fn(0, items)

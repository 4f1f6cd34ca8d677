"""Calls into ``ssp_core``, off the event loop and within the request timeout.

The core is CPU-bound; running it in another thread keeps the health endpoints
answering while it works. One computation at a time per process, in the order asked:
more threads would only fight over the GIL (and the shared solvers) and starve the
event loop, so that /livez would wait behind them. So the process has one compute
thread, fed through a queue. A request waits for its result up to ``request_timeout_s``
(the time in the queue counts), past which it gets a 503 problem: a computation not yet
started is then skipped, one under way finishes on its own and the next waits for it.

The hand-off is a queue put and, for the answer, ``call_soon_threadsafe``: anyio's
``to_thread.run_sync`` with a limiter did the same job with 160 µs of overhead against
100 µs, and a wider tail (p99 660 against 350 µs), measured with a 50 µs job on uvloop.
"""

from __future__ import annotations

import asyncio
import contextlib
import queue
import threading
from collections.abc import Callable
from typing import Any, TypeVar

from fastapi import Request

from .errors import TIMEOUT, ProblemError
from .settings import Settings

T = TypeVar("T")

_Job = tuple[asyncio.AbstractEventLoop, "asyncio.Future[Any]", Callable[..., Any], tuple[Any, ...]]


def settings_of(request: Request) -> Settings:
    settings: Settings = request.app.state.settings
    return settings


def _deliver(fut: asyncio.Future[Any], result: Any, exc: BaseException | None) -> None:
    if fut.done():  # its request timed out meanwhile
        return
    if exc is None:
        fut.set_result(result)
    else:
        fut.set_exception(exc)


class ComputeThread:
    """One daemon thread that runs the jobs put to it, one after the other."""

    def __init__(self, name: str = "ssp-compute") -> None:
        self._name = name
        self._jobs: queue.SimpleQueue[_Job] = queue.SimpleQueue()
        self._thread: threading.Thread | None = None
        self._start_lock = threading.Lock()

    def submit(self, fn: Callable[..., T], *args: Any) -> asyncio.Future[T]:
        """A future of the running loop, done with ``fn(*args)`` (or its exception)."""
        loop = asyncio.get_running_loop()
        fut: asyncio.Future[T] = loop.create_future()
        if self._thread is None:
            with self._start_lock:
                if self._thread is None:
                    self._thread = threading.Thread(target=self._run, name=self._name, daemon=True)
                    self._thread.start()
        self._jobs.put((loop, fut, fn, args))
        return fut

    def _run(self) -> None:
        while True:
            loop, fut, fn, args = self._jobs.get()
            # given up while it waited in the queue: not started at all (a read of another
            # thread's future; at worst a request that has just timed out is computed)
            if fut.done():
                continue
            result: Any = None
            error: BaseException | None = None
            try:
                result = fn(*args)
            except BaseException as exc:  # handed to the request, which answers it
                error = exc
            # a RuntimeError: that loop has closed (its app stopped), so nobody waits
            with contextlib.suppress(RuntimeError):
                loop.call_soon_threadsafe(_deliver, fut, result, error)
            del loop, fut, fn, args, result, error  # hold nothing while waiting


#: the process's compute thread (started by its first job)
COMPUTE = ComputeThread()


async def run_core(request: Request, fn: Callable[..., T], *args: object) -> T:
    timeout = settings_of(request).request_timeout_s
    try:
        return await asyncio.wait_for(COMPUTE.submit(fn, *args), timeout)
    except TimeoutError:
        raise ProblemError(
            TIMEOUT,
            f"the computation took longer than {timeout:g} s; send fewer items per call",
            headers={"Retry-After": "1"},
        ) from None

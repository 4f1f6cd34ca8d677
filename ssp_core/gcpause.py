"""The cycle collector paused while a batch builds its results.

A batch's results are many small dicts and lists. None of them forms a reference cycle,
but the collector tracks each one, and as they pile up its full passes walk all of them
again and again: with the collector on, 10 000 of bench.core's random tasks took 633 µs
a task against 497 µs with it off, and the cost per task grew with the batch (1 000 tasks:
692 against 575 µs). Unpickling the results of worker processes is the same: 150 against
30 µs a task. So are a batch's validated models (an invalid item's error, with its
traceback, is a cycle: it waits for the first pass after) and the encoder's lists:
pausing it there too took a batch of 1 000 from 785-930 to 640-655 µs a task
(bench.core, the batch route's work). While any thread is inside :class:`paused` the
collector is off; it is switched back on, if it was on, when the last one leaves.
Nothing is lost: whatever became garbage meanwhile is collected by the first pass after.
The pause is process-wide: in the service, cycles that other threads leave (the event
loop's, during a long in-process batch) wait for its end as well; a few seconds of them
is a little memory, not a leak.
"""

from __future__ import annotations

import gc
import threading

_lock = threading.Lock()
_depth = 0
_was_enabled = False


class paused:  # lower case, as contextlib names its context managers
    """``with paused(): ...`` runs the block with the cycle collector off."""

    __slots__ = ()

    def __enter__(self) -> None:
        global _depth, _was_enabled
        with _lock:
            if _depth == 0:
                _was_enabled = gc.isenabled()
                gc.disable()
            _depth += 1

    def __exit__(self, *exc: object) -> None:
        global _depth
        with _lock:
            _depth -= 1
            if _depth == 0 and _was_enabled:
                gc.enable()

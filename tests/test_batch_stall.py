"""A large batch in the worker processes does not hold the compute slot; pool sizing.

The pool is replaced by a one-thread ``ThreadPool`` (the same interface as the process
pool), so that a chunk can be held on a ``threading.Event``: the order of events is
then fixed by the test, not by how long anything takes.
"""

from __future__ import annotations

import threading
from collections.abc import Iterator
from multiprocessing.pool import ThreadPool
from typing import Any

import pytest

import ssp_core
from app import examples
from app.routes import analyses
from app.settings import batch_pool_processes


@pytest.fixture
def held_pool(monkeypatch) -> Iterator[dict[str, Any]]:
    """An analyzer of 2 'processes' on one pool thread, whose chunks wait for ``release``
    (the first one says ``started``, the first to end ``ended``); ``calls`` counts the
    chunks that ran."""
    analyzer = ssp_core.ParallelAnalyzer(2, pool=False)
    pool = ThreadPool(1)
    analyzer._pool = pool  # type: ignore[assignment]
    state: dict[str, Any] = {
        "analyzer": analyzer,
        "pool": pool,
        "started": threading.Event(),
        "release": threading.Event(),
        "ended": threading.Event(),
        "calls": 0,
    }
    real = analyses.batch_chunk

    def held(fields: Any, offset: int, items: Any) -> Any:
        state["calls"] += 1
        state["started"].set()
        try:
            assert state["release"].wait(30)  # a guard against a hang, not a measure
            return real(fields, offset, items)
        finally:
            state["ended"].set()

    monkeypatch.setattr(analyses, "batch_chunk", held)
    try:
        yield state
    finally:
        state["release"].set()
        pool.close()
        pool.join()
        analyzer._pool = None


def test_a_single_analysis_is_answered_while_a_pooled_batch_computes(make_client, held_pool):
    c = make_client()
    c.app.state.analyzer = held_pool["analyzer"]
    answer: dict[str, Any] = {}

    def send() -> None:
        answer["batch"] = c.post("/v1/analyses:batch", json={"items": [examples.WE3] * 300})

    sender = threading.Thread(target=send)
    sender.start()
    try:
        assert held_pool["started"].wait(60)  # the batch's first chunk is in the pool
        single = c.post("/v1/analyses", json=examples.WE1)
        batch_in_flight = not held_pool["ended"].is_set()
    finally:
        held_pool["release"].set()
        sender.join(120)
    assert single.status_code == 200
    assert single.json()["low_back"]["l5s1"]["compression_n"] > 0
    assert batch_in_flight  # the single was answered before the batch
    batch = answer["batch"]
    assert batch.status_code == 200
    items = batch.json()["items"]
    assert [it["index"] for it in items] == list(range(300))
    assert all("result" in it for it in items)


def test_a_pooled_batch_past_the_timeout_is_a_503_and_sends_no_more_chunks(
    make_client, held_pool, problem
):
    c = make_client(request_timeout_s=0.01)
    c.app.state.analyzer = held_pool["analyzer"]
    n = 600  # 8 chunks (4 per 'process'); at most 4 (2 per process) in the pool at once
    r = c.post("/v1/analyses:batch", json={"items": [examples.WE3] * n})
    answered_while_held = not held_pool["release"].is_set()
    held_pool["release"].set()
    body = problem(r, 503, "computation-timeout")
    assert "0.01 s" in body["detail"] and "send fewer items per call" in body["detail"]
    assert answered_while_held
    held_pool["pool"].close()
    held_pool["pool"].join()  # every chunk that was sent has run
    assert held_pool["calls"] == 4  # the window; the other 4 chunks were never sent
    # the slot is free again: a single analysis is answered (given the time one takes on
    # a loaded machine, not the 10 ms that made the batch time out)
    state = c.app.state
    state.settings = state.settings.model_copy(update={"request_timeout_s": 60.0})
    assert c.post("/v1/analyses", json=examples.WE1).status_code == 200


def test_map_chunks_async_is_only_for_the_pool():
    analyzer = ssp_core.ParallelAnalyzer(1)
    assert analyzer.runs_here(10_000)
    coro = analyzer.map_chunks_async(lambda offset, items: list(items), [1, 2, 3])
    with pytest.raises(ValueError, match="runs in the calling process"):
        coro.send(None)


@pytest.mark.parametrize(
    ("setting", "workers", "cpus", "expected"),
    [
        (0, 1, 2, 2),  # one worker: a process per CPU
        (0, 2, 2, 1),  # two workers share the host's two CPUs: one each, not two
        (0, 4, 2, 1),  # more workers than CPUs: still a pool each, of one
        (0, 3, 8, 2),  # rounded down: 6 of 8 CPUs, never more than the host has
        (0, 1, 1, 1),  # one CPU: a pool of one, so the batch leaves the serving process
        (1, 1, 8, 0),  # 1: no pool, batches in the serving process
        (3, 2, 2, 3),  # n: n per worker, as asked
    ],
)
def test_pool_size_per_host(setting, workers, cpus, expected):
    assert batch_pool_processes(setting, workers, cpus) == expected


def test_the_default_pool_is_sized_per_host(make_client, monkeypatch):
    monkeypatch.setattr(ssp_core.parallel, "usable_cpus", lambda: 2)
    c = make_client(batch_processes=0, workers=2)
    analyzer = c.app.state.analyzer
    assert analyzer.processes == 1
    assert not analyzer.runs_here(analyzer.min_parallel)  # a pool, even of one

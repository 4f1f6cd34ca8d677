"""ssp_core.gcpause: the collector is off inside, restored after, however the block ends."""

from __future__ import annotations

import gc
import threading
from typing import Any

import pytest

from ssp_core import ParallelAnalyzer, Task, analyze_batch, gcpause
from tests import support as S
from tests.support import analyses_json as analyze_many


@pytest.fixture
def collector_on():
    was = gc.isenabled()
    gc.enable()
    yield
    if not was:
        gc.disable()


def test_off_inside_and_on_after_even_on_an_error(collector_on) -> None:
    with pytest.raises(RuntimeError), gcpause.paused():
        assert not gc.isenabled()
        raise RuntimeError
    assert gc.isenabled()


def test_nested_and_overlapping_pauses_restore_only_at_the_last_exit(collector_on) -> None:
    entered, leave = threading.Event(), threading.Event()

    def other() -> None:
        with gcpause.paused():
            entered.set()
            leave.wait(5)

    t = threading.Thread(target=other)
    with gcpause.paused():
        t.start()
        assert entered.wait(5)
        with gcpause.paused():
            pass
        assert not gc.isenabled()  # the inner exit does not switch it back on
    assert not gc.isenabled()  # the other thread is still inside
    leave.set()
    t.join(5)
    assert not t.is_alive()
    assert gc.isenabled()


def test_a_collector_that_was_off_stays_off() -> None:
    was = gc.isenabled()
    gc.disable()
    try:
        analyze_many([Task.from_dict(S.WORKED_EXAMPLES[k]) for k in ("WE1", "WE2")])
        assert not gc.isenabled()
    finally:
        if was:
            gc.enable()


def test_a_batch_leaves_the_collector_on(collector_on) -> None:
    analyze_many([Task.from_dict(S.WORKED_EXAMPLES[k]) for k in ("WE1", "WE2", "WE3")])
    assert gc.isenabled()


def test_parsing_a_large_body_leaves_the_collector_on(collector_on) -> None:
    from app.routing import parse_json

    body = b'{"items":[' + b",".join([b'{"a":[1.5,2.5]}'] * 10_000) + b"]}"
    assert len(body) > 64 * 1024
    assert len(parse_json(body)["items"]) == 10_000
    assert gc.isenabled()


def test_a_parallel_batch_leaves_the_collector_on(collector_on) -> None:
    tasks = [Task.from_dict(S.WORKED_EXAMPLES["WE2"])] * 8
    with ParallelAnalyzer(2, min_parallel=4) as par:
        results = par.map(tasks)
    assert len(results) == 8 and bool(results.ok.all())
    assert gc.isenabled()


def _collector_seen_by(monkeypatch, module: Any, name: str) -> list[bool]:
    """Whether the collector was on at each call of ``module.name`` from now on."""
    seen: list[bool] = []
    real = getattr(module, name)

    def spy(*args: Any) -> Any:
        seen.append(gc.isenabled())
        return real(*args)

    monkeypatch.setattr(module, name, spy)
    return seen


def test_a_batch_job_validates_its_items_with_the_collector_paused(
    collector_on, monkeypatch
) -> None:
    """The validated models of a large batch pile up as the items are read: with the
    collector on, its full passes walked them again and again (bench.core: 1000 tasks
    took ~20 % longer). Errors are kept at their items' indices all the same."""
    from ssp_core import batch

    seen = _collector_seen_by(monkeypatch, batch, "validate")
    good = S.WORKED_EXAMPLES["WE1"]
    r = batch.analyze_items([good, {"subject": {"sex": "robot"}}, good])
    assert seen == [False, False, False]
    assert gc.isenabled()
    assert r.rows == (0, 2) and list(r.errors) == [1]


def test_the_encoder_builds_a_batchs_lists_with_the_collector_paused(
    collector_on, monkeypatch
) -> None:
    from ssp_core import encode

    seen = _collector_seen_by(monkeypatch, encode, "_per_task")
    tasks = [Task.from_dict(S.WORKED_EXAMPLES[k]) for k in ("WE1", "WE2")]
    listed = analyze_many(tasks)
    items = list(encode.iter_analyses(analyze_batch(tasks)))
    assert seen == [False, False]  # analyses() and iter_analyses()
    assert gc.isenabled()
    assert items == listed

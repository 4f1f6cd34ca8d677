"""Numerical faults and time limits at the HTTP level: a clear status, never a 500 or a hang.

The L4/L5 programs are forced to fail the way Clarabel can in production: stopped at its
iteration limit (``max_iter=1``) or its time limit, by rebuilding the shared programs with
starved settings (the pattern of tests/test_schultz.py). Every answer is checked against
the committed schema. The request timeout is forced with a tiny ``request_timeout_s``.
"""

from __future__ import annotations

import gc
import json
import os
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import jsonschema_rs
import pytest

import ssp_core
from app import examples
from app.main import create_app
from app.settings import Settings
from ssp_core.lowback import programs, schultz
from tests.conftest import running
from tests.support import documented_response

SCHEMA = json.loads(
    (Path(__file__).resolve().parents[1] / "openapi" / "openapi.json").read_text("utf-8")
)
LOAD = examples.L4L5_EXAMPLES["api"]["value"]
FAILURES = {"iterations": ("max_iter", 1, "MaxIterations"), "time": ("time_limit", 1e-9, "MaxTime")}
SOLUTIONS = ("min_intensity", "min_compression")


def documented(path: str, status: int, body: Any, method: str = "post") -> None:
    """``body`` fits the committed schema's response ``status`` of the operation."""
    response = documented_response(SCHEMA, path, method, status)
    # the JSON (or problem) content: a batch's 200 may also be text/csv
    content = next(c for m, c in response["content"].items() if m != "text/csv")
    validator = jsonschema_rs.Draft202012Validator(
        {**content["schema"], "components": SCHEMA["components"]}
    )
    errors = [f"{list(e.instance_path)}: {e.message}" for e in validator.iter_errors(body)]
    assert not errors, errors[:5]


@contextmanager
def failing_solver(monkeypatch: pytest.MonkeyPatch, setting: str, value: float) -> Iterator[None]:
    """The shared L4/L5 programs rebuilt with ``setting=value``, then rebuilt as they were."""
    real = programs._settings

    def starved():  # type: ignore[no-untyped-def]
        s = real()
        setattr(s, setting, value)
        return s

    monkeypatch.setattr(programs, "_settings", starved)
    schultz.reset_programs()
    try:
        yield
    finally:
        monkeypatch.setattr(programs, "_settings", real)
        schultz.reset_programs()


def assert_failed(solution: dict[str, Any], solver_status: str) -> None:
    assert solution["status"] == "solver_failed"
    assert solution["solver_status"] == solver_status
    for name in ("compression_n", "shear_anterior_n", "shear_lateral_n", "intensity_n_per_cm2"):
        assert solution[name] is None, name
    assert set(solution["muscles_n"].values()) == {None}


# --- a failing solver ----------------------------------------------------------------------------


@pytest.mark.parametrize("failure", FAILURES)
def test_a_failing_solver_is_a_status_in_an_analysis(client, monkeypatch, failure):
    setting, value, solver_status = FAILURES[failure]
    normal = client.post("/v1/analyses", json=examples.API_EXAMPLE).json()
    with failing_solver(monkeypatch, setting, value):
        r = client.post("/v1/analyses", json=examples.API_EXAMPLE)
    assert r.status_code == 200, r.text[:300]
    body = r.json()
    l4l5 = body["low_back"]["l4l5"]
    for which in SOLUTIONS:
        assert_failed(l4l5[which], solver_status)
    assert l4l5["verdict"] is None
    # everything that does not need the L4/L5 solver is as usual
    for part in ("joints", "ground", "balance", "limits"):
        assert body[part] == normal[part], part
    assert body["low_back"]["l5s1"] == normal["low_back"]["l5s1"]
    assert l4l5["load_local"] == normal["low_back"]["l4l5"]["load_local"]
    documented("/v1/analyses", 200, body)


@pytest.mark.parametrize("failure", FAILURES)
def test_a_failing_solver_is_a_status_from_l4l5(client, monkeypatch, failure):
    setting, value, solver_status = FAILURES[failure]
    with failing_solver(monkeypatch, setting, value):
        r = client.post("/v1/lowback/l4l5", json=LOAD)
    assert r.status_code == 200, r.text[:300]
    body = r.json()
    for which in SOLUTIONS:
        assert_failed(body[which], solver_status)
    documented("/v1/lowback/l4l5", 200, body)


def test_a_failing_solver_is_a_status_in_each_batch_item(client, monkeypatch):
    items = [examples.WE2, examples.WE3, examples.LIFTED_OFF]
    with failing_solver(monkeypatch, "max_iter", 1):
        full = client.post("/v1/analyses:batch", json={"items": items})
        some = client.post(
            "/v1/analyses:batch?fields=low_back.l4l5.min_intensity,low_back.l5s1.compression_n",
            json={"items": items},
        )
    assert full.status_code == some.status_code == 200
    first, second, lifted = full.json()["items"]
    for item in (first, second):
        assert_failed(item["result"]["low_back"]["l4l5"]["min_intensity"], "MaxIterations")
    assert lifted["error"]["type"] == "urn:ssp:problem:invalid-task"  # still checked first
    documented("/v1/analyses:batch", 200, full.json())
    pruned = some.json()["items"][0]["result"]["low_back"]
    assert pruned["l4l5"]["min_intensity"]["status"] == "solver_failed"
    assert pruned["l5s1"]["compression_n"] > 0
    documented("/v1/analyses:batch", 200, some.json())


def test_the_solver_recovers_after_a_failure(client, monkeypatch):
    with failing_solver(monkeypatch, "max_iter", 1):
        failed = client.post("/v1/lowback/l4l5", json=LOAD).json()
    solved = client.post("/v1/lowback/l4l5", json=LOAD).json()
    assert failed["min_intensity"]["status"] == "solver_failed"
    assert solved["min_intensity"]["status"] == "solved"
    assert solved["min_intensity"]["compression_n"] > 450


# --- the request timeout -------------------------------------------------------------------------


def assert_timeout(r, problem, path: str, limit: float) -> None:
    body = problem(r, 503, "computation-timeout")
    assert r.headers["retry-after"] == "1"
    assert f"{limit:g} s" in body["detail"]
    assert body["instance"] == path
    documented(path, 503, body)


def test_a_big_batch_past_the_request_timeout_is_a_prompt_503(make_client, problem, monkeypatch):
    """The 503 comes while the batch is still being computed: the request does not wait
    for it (the computation is abandoned and finishes on its own)."""
    c = make_client(request_timeout_s=0.01)
    analyzer = c.app.state.analyzer
    real_map = analyzer.map_chunks
    answered, finished = threading.Event(), threading.Event()

    def watched(*args: Any, **kw: Any) -> Any:
        try:
            assert answered.wait(60)  # the computation goes on only once the 503 is out
            return real_map(*args, **kw)
        finally:
            finished.set()

    monkeypatch.setattr(analyzer, "map_chunks", watched)
    r = c.post("/v1/analyses:batch", json={"items": [examples.WE3] * 300})
    answered_before_the_end = not finished.is_set()
    answered.set()
    assert_timeout(r, problem, "/v1/analyses:batch", 0.01)
    assert answered_before_the_end
    assert finished.wait(120)  # let it finish before the next test (a guard, not a measure)


@pytest.mark.parametrize(
    ("path", "target", "body"),
    [
        ("/v1/analyses", "analyze", examples.WE1),
        ("/v1/lowback/l4l5", "l4l5_distribution", LOAD),
    ],
)
def test_a_stuck_computation_is_a_503_and_the_service_goes_on(
    make_client, problem, monkeypatch, path, target, body
):
    release = threading.Event()
    real = getattr(ssp_core, target)

    def stuck(*args: Any) -> Any:
        release.wait(60)
        return real(*args)

    c = make_client(request_timeout_s=0.05)
    monkeypatch.setattr(ssp_core, target, stuck)
    try:
        r = c.post(path, json=body)
        assert c.get("/livez").status_code == 200  # alive while the computation is stuck
    finally:
        release.set()
    assert_timeout(r, problem, path, 0.05)
    monkeypatch.setattr(ssp_core, target, real)
    assert c.post(path, json=body).status_code == 200  # and answering once it is not


def test_one_computation_at_a_time_even_after_a_timeout(make_client, monkeypatch):
    """A timed-out request's computation goes on in the compute thread; the next one
    must not run beside it (the limiter's token goes back on the cancel)."""
    running = 0
    most = 0
    lock = threading.Lock()
    release = threading.Event()
    real = ssp_core.analyze

    def counted(task: Any) -> Any:
        nonlocal running, most
        with lock:
            running += 1
            most = max(most, running)
        try:
            if not release.is_set():
                release.wait(60)  # the first call outlives its request (released below)
            return real(task)
        finally:
            with lock:
                running -= 1

    c = make_client(request_timeout_s=0.1)
    monkeypatch.setattr(ssp_core, "analyze", counted)
    first = c.post("/v1/analyses", json=examples.WE1)  # 503, its thread still waiting
    second = c.post("/v1/analyses", json=examples.WE2)  # 503: it queues behind the first
    release.set()
    assert first.status_code == 503
    assert second.status_code == 503
    assert most == 1


def test_a_computation_whose_request_gave_up_in_line_is_never_run(make_client, monkeypatch):
    """A request that times out while its computation waits behind a stuck one takes the
    computation with it: the slot does not compute an answer nobody waits for, and the
    next request is computed as soon as the stuck one ends."""
    calls: list[Any] = []
    release = threading.Event()
    real = ssp_core.analyze

    def counted(task: Any) -> Any:
        calls.append(task)
        if len(calls) == 1:
            release.wait(60)  # the first call outlives its request (released below)
        return real(task)

    c = make_client(request_timeout_s=0.1)
    monkeypatch.setattr(ssp_core, "analyze", counted)
    first = c.post("/v1/analyses", json=examples.WE1)  # 503, still computing
    second = c.post("/v1/analyses", json=examples.WE2)  # 503 while in line behind it
    release.set()
    third = c.post("/v1/analyses", json=examples.WE3)
    assert [first.status_code, second.status_code, third.status_code] == [503, 503, 200]
    assert len(calls) == 2  # the first and the third: the second was never run


def test_the_compute_thread_is_a_daemon_and_a_new_process_starts_its_own(make_client, monkeypatch):
    """A stuck computation must not hold the process at exit (a daemon thread), and a
    process forked after the thread started (its pid differs) starts a thread of its own
    rather than queueing jobs for one that does not exist there."""
    from app import compute

    c = make_client()
    assert c.post("/v1/analyses", json=examples.WE1).status_code == 200
    threads = [t for t in threading.enumerate() if t.name == "ssp-compute"]
    assert len(threads) == 1 and threads[0].daemon
    monkeypatch.setattr(compute._slot, "_pid", -1)  # as a forked child sees it
    assert c.post("/v1/analyses", json=examples.WE2).status_code == 200
    assert compute._slot._pid == os.getpid()
    started = [t for t in threading.enumerate() if t.name == "ssp-compute"]
    assert len(started) == 2 and all(t.daemon for t in started)


# --- garbage collection pauses ----------------------------------------------------------------


def test_what_startup_built_is_kept_out_of_garbage_collections():
    """A full collection walking the model's objects held the GIL for ~90 ms (a /livez
    stall under load): after the warm-up they are frozen, and unfrozen at shutdown."""
    built_before = [object()]  # a container from before the start, like the model's
    with running(create_app(Settings())) as c:
        assert c.get("/readyz").status_code == 200
        assert gc.get_freeze_count() > 0
        assert not any(o is built_before for o in gc.get_objects(generation=2))  # not walked
    assert gc.get_freeze_count() == 0
    assert any(o is built_before for o in gc.get_objects(generation=2))

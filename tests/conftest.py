"""Shared fixtures: one way to build a test client, and schema checks of responses."""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

import jsonschema_rs
import pytest
from fastapi import FastAPI
from fastapi.testclient import TestClient

from app.main import create_app
from app.settings import Settings
from tests import hypothesis_profiles
from tests.browser_support import ARGS, CHROMIUM

# Tests share large batches over processes only where they say so: a pool per test app
# would cost seconds each (the service's default is one process per CPU).
os.environ.setdefault("SSP_BATCH_PROCESSES", "1")

READY_TIMEOUT_S = 120  # a guard against a hung warm-up, not a measurement

# Before any test module builds its settings objects (they start from the profile).
hypothesis_profiles.load()


@contextmanager
def running(app: FastAPI, *, wait_ready: bool = True, **kw: Any) -> Iterator[TestClient]:
    with TestClient(app, **kw) as client:
        if wait_ready:
            assert app.state.readiness.ready.wait(READY_TIMEOUT_S), app.state.readiness.failure
        yield client


@contextmanager
def serving(app: FastAPI) -> Iterator[int]:
    """``app`` served by uvicorn on a free loopback port in a thread, ready; the port."""
    import socket
    import threading

    import uvicorn

    sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    sock.bind(("127.0.0.1", 0))
    port = sock.getsockname()[1]
    server = uvicorn.Server(uvicorn.Config(app, log_level="warning", lifespan="on"))
    thread = threading.Thread(target=server.run, kwargs={"sockets": [sock]}, daemon=True)
    thread.start()
    try:
        assert app.state.readiness.ready.wait(READY_TIMEOUT_S), "the service did not become ready"
        yield port
    finally:
        server.should_exit = True
        thread.join(30)
        sock.close()


@pytest.fixture(scope="session")
def client() -> Iterator[TestClient]:
    """The service with its default settings, warmed up."""
    with running(create_app(Settings())) as c:
        yield c


@pytest.fixture
def make_client() -> Iterator[Callable[..., TestClient]]:
    """``make_client(**settings)``: a service with other settings (and the same checks)."""
    with_stack: list[Any] = []

    def make(
        *,
        warmup: Callable[[], object] | None = None,
        wait_ready: bool = True,
        raise_server_exceptions: bool = True,
        **settings: Any,
    ) -> TestClient:
        kw = {} if warmup is None else {"warmup": warmup}
        app = create_app(Settings(**settings), **kw)
        cm = running(app, wait_ready=wait_ready, raise_server_exceptions=raise_server_exceptions)
        with_stack.append(cm)
        return cm.__enter__()

    yield make
    for cm in reversed(with_stack):
        cm.__exit__(None, None, None)


@pytest.fixture(scope="session")
def openapi_schema(client: TestClient) -> dict[str, Any]:
    response = client.get("/openapi.json")
    assert response.status_code == 200
    return response.json()


@pytest.fixture(scope="session")
def conforms(openapi_schema: dict[str, Any]) -> Callable[[str, Any], None]:
    """``conforms("Analysis", body)``: assert ``body`` is valid by the served schema."""
    validators: dict[str, Any] = {}

    def check(component: str, instance: Any) -> None:
        if component not in validators:
            schema = {
                "$ref": f"#/components/schemas/{component}",
                "components": openapi_schema["components"],
            }
            validators[component] = jsonschema_rs.Draft202012Validator(schema)
        errors = [
            "/" + "/".join(map(str, e.instance_path)) + f": {e.message}"
            for e in validators[component].iter_errors(instance)
        ]
        assert not errors, errors[:5]

    return check


PROBLEM_TYPE = "application/problem+json"


def assert_problem(response: Any, status: int, slug: str | None = None) -> dict[str, Any]:
    """The response is a problem+json of ``status`` (and of type ``slug``); its body."""
    assert response.status_code == status, response.text
    assert response.headers["content-type"].startswith(PROBLEM_TYPE)
    body = response.json()
    assert body["status"] == status
    assert {"type", "title", "status", "detail", "errors"} <= body.keys()
    if slug is not None:
        assert body["type"] == f"urn:ssp:problem:{slug}"
    assert "Traceback" not in response.text
    return body


@pytest.fixture(scope="session")
def problem() -> Callable[..., dict[str, Any]]:
    """``problem(response, status, slug)``: assert a problem+json and return its body."""
    return assert_problem


@pytest.fixture(scope="module")
def server_url() -> Iterator[str]:
    from app.main import create_app
    from app.settings import Settings

    app = create_app(Settings.model_construct())
    with serving(app) as port:
        yield f"http://127.0.0.1:{port}"


@pytest.fixture(scope="module")
def browser() -> Iterator[object]:
    if not CHROMIUM.exists():
        pytest.skip(f"{CHROMIUM} is absent (apt-get install -y chromium)")
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=str(CHROMIUM), args=ARGS, headless=True)
        try:
            yield b
        finally:
            b.close()

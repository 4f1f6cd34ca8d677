"""The service's settings, read from the environment (prefix ``SSP_``).

Lists (``SSP_CORS_ORIGINS``, ``SSP_API_KEYS``) are comma-separated, or a JSON array.
"""

from __future__ import annotations

import json
from typing import Annotated, Literal

from pydantic import Field, SecretStr, field_validator
from pydantic_settings import BaseSettings, NoDecode, SettingsConfigDict

MIB = 1024 * 1024


def _split(value: object) -> object:
    if isinstance(value, str):
        text = value.strip()
        if text.startswith("["):
            return json.loads(text)
        return [part.strip() for part in text.split(",") if part.strip()]
    return value


class Settings(BaseSettings):
    """How to serve: where to listen, how much to accept, how long to compute."""

    model_config = SettingsConfigDict(env_prefix="SSP_", extra="ignore", frozen=True)

    host: str = Field(
        default="127.0.0.1", description="interface to listen on (0.0.0.0 in a container)"
    )
    port: int = Field(default=8000, ge=1, le=65535, description="TCP port")
    workers: int = Field(default=1, ge=1, le=64, description="uvicorn worker processes")
    keep_alive_s: int = Field(
        default=5,
        ge=1,
        le=3600,
        description="seconds an idle keep-alive connection is held; behind a load balancer, "
        "above the balancer's idle timeout",
    )
    log_level: Literal["critical", "error", "warning", "info", "debug", "trace"] = "info"
    cors_origins: Annotated[list[str], NoDecode] = Field(
        default_factory=list, description="origins allowed by CORS; empty = no CORS headers"
    )
    max_body_bytes: int = Field(
        default=16 * MIB,
        ge=1024,
        description="largest request body accepted, bytes (a 10 000-item batch fits)",
    )
    batch_max_items: int = Field(
        default=10_000, ge=1, description="most tasks in one batch request"
    )
    motion_max_frames: int = Field(
        default=20_000,
        ge=10,
        le=100_000,
        description="most frames in one motion (POST /v1/motions); its body limit follows "
        "from it (1 KiB a frame, plus 64 KiB)",
    )
    batch_processes: int = Field(
        default=0,
        ge=0,
        le=64,
        description="processes each uvicorn worker has for large batches (0 = the host's "
        "usable CPUs shared out among the workers, at least one each; 1 = none, batches "
        "are computed in the serving process; n = n each)",
    )
    batch_nice: int = Field(
        default=10,
        ge=0,
        le=19,
        description="added to the batch processes' niceness, so that single requests win "
        "the CPU over a batch's chunks (0 = the same priority)",
    )
    api_keys: Annotated[list[SecretStr], NoDecode] = Field(
        default_factory=list, description="accepted X-API-Key values; empty = no key required"
    )
    request_timeout_s: float = Field(
        default=120.0,
        gt=0,
        description="longest a computation may run before the request gets a 503, s",
    )
    body_timeout_s: float = Field(
        default=30.0,
        gt=0,
        le=3600,
        description="longest wait for the next part of a request body before the request "
        "gets a 408 and its connection is closed, s (a client that stops sending mid-body "
        "would otherwise hold its connection for ever)",
    )

    @field_validator("cors_origins", "api_keys", mode="before")
    @classmethod
    def _comma_separated(cls, value: object) -> object:
        return _split(value)


def batch_pool_processes(batch_processes: int, workers: int, cpus: int) -> int:
    """How many batch processes each uvicorn worker makes; 0 = none (in-process batches).

    ``SSP_BATCH_PROCESSES=0`` sizes the pools per host, not per worker: each of the
    ``workers`` (SSP_WORKERS, which every worker reads too) gets ``cpus // workers``, at
    least one, so that the host runs about one batch process per CPU however many
    workers there are (one pool per CPU in each worker made workers × CPUs processes
    fight over the CPUs). Even one process is a pool: the batch leaves the serving
    process, whose compute slot stays free for single requests. ``1`` keeps batches in
    the serving process (no pool); ``n`` > 1 is ``n`` per worker, as asked.
    """
    if batch_processes == 1:
        return 0
    if batch_processes == 0:
        return max(1, cpus // workers)
    return batch_processes

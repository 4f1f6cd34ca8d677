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
    batch_processes: int = Field(
        default=0,
        ge=0,
        le=64,
        description="processes that share one large batch (0 = one per CPU this process may "
        "use, 1 = in the serving process); with several uvicorn workers, each has its own",
    )
    api_keys: Annotated[list[SecretStr], NoDecode] = Field(
        default_factory=list, description="accepted X-API-Key values; empty = no key required"
    )
    request_timeout_s: float = Field(
        default=120.0,
        gt=0,
        description="longest a computation may run before the request gets a 503, s",
    )

    @field_validator("cors_origins", "api_keys", mode="before")
    @classmethod
    def _comma_separated(cls, value: object) -> object:
        return _split(value)

"""``python -m app``: serve ``app.main:app`` with uvicorn, configured by ``SSP_*``."""

from __future__ import annotations

import copy

import uvicorn
from uvicorn.config import LOGGING_CONFIG

from .settings import Settings


def log_config(level: str) -> dict[str, object]:
    """uvicorn's logging, extended to this service's own loggers."""
    config = copy.deepcopy(LOGGING_CONFIG)
    config["loggers"]["app"] = {"handlers": ["default"], "level": level.upper(), "propagate": False}
    return config


def main() -> None:
    settings = Settings()
    level = "debug" if settings.log_level == "trace" else settings.log_level
    uvicorn.run(
        "app.main:app",
        host=settings.host,
        port=settings.port,
        workers=settings.workers,
        log_level=settings.log_level,
        log_config=log_config(level),
        server_header=False,
        proxy_headers=True,
    )


if __name__ == "__main__":
    main()

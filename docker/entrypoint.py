"""Container entrypoint: serve ``app.main:app`` with uvicorn, configured from the environment.

The image's ``CMD`` is exec-form (so this process is PID 1 and receives SIGTERM
directly), and exec form does not expand variables, hence this launcher.

Environment (all optional):

- ``SSP_HOST``       address to bind, default ``0.0.0.0``
- ``SSP_PORT``       TCP port, default ``8000``
- ``SSP_WORKERS``    uvicorn worker processes, default ``1``
- ``SSP_LOG_LEVEL``  critical | error | warning | info | debug | trace, default ``info``
- ``SSP_KEEP_ALIVE`` seconds an idle HTTP keep-alive connection is held, default ``5``;
  behind a load balancer set it above the balancer's idle timeout
- ``FORWARDED_ALLOW_IPS`` read by uvicorn itself: which proxies' X-Forwarded-* to trust
"""

from __future__ import annotations

import os
import sys
from typing import Any

APP = "app.main:app"
LOG_LEVELS = ("critical", "error", "warning", "info", "debug", "trace")


class ConfigError(ValueError):
    pass


def _int(env: dict[str, str], name: str, default: int, lo: int, hi: int) -> int:
    raw = env.get(name, "").strip()
    if not raw:
        return default
    try:
        value = int(raw)
    except ValueError:
        raise ConfigError(f"{name}={raw!r} is not an integer") from None
    if not lo <= value <= hi:
        raise ConfigError(f"{name}={value} is outside {lo}..{hi}")
    return value


def settings(env: dict[str, str] | None = None) -> dict[str, Any]:
    """The keyword arguments for ``uvicorn.run``, read from ``env`` (default: os.environ)."""
    env = dict(os.environ if env is None else env)
    log_level = env.get("SSP_LOG_LEVEL", "").strip().lower() or "info"
    if log_level not in LOG_LEVELS:
        raise ConfigError(f"SSP_LOG_LEVEL={log_level!r} is not one of {', '.join(LOG_LEVELS)}")
    return {
        "host": env.get("SSP_HOST", "").strip() or "0.0.0.0",
        "port": _int(env, "SSP_PORT", 8000, 1, 65535),
        "workers": _int(env, "SSP_WORKERS", 1, 1, 64),
        "log_level": log_level,
        "timeout_keep_alive": _int(env, "SSP_KEEP_ALIVE", 5, 1, 3600),
        "proxy_headers": True,
        "server_header": False,
    }


def log_config(level: str) -> dict[str, object]:
    """uvicorn's own logging config, with the service's loggers sent to the same handler."""
    import copy

    from uvicorn.config import LOGGING_CONFIG

    config = copy.deepcopy(LOGGING_CONFIG)
    level = "DEBUG" if level == "trace" else level.upper()
    for name in ("app", "ssp_core"):
        config["loggers"][name] = {"handlers": ["default"], "level": level, "propagate": False}
    return config


def main() -> int:
    try:
        kwargs = settings()
    except ConfigError as exc:
        print(f"ssp entrypoint: {exc}", file=sys.stderr)
        return 2
    import uvicorn

    uvicorn.run(APP, log_config=log_config(str(kwargs["log_level"])), **kwargs)
    return 0


if __name__ == "__main__":
    sys.exit(main())

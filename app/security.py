"""API keys: the hook for ``X-API-Key`` (the issue that adds keys documents them).

With ``SSP_API_KEYS`` empty (the default) every request passes. With keys configured
this already fails closed: a request to ``/v1`` without one of them gets a 401 problem,
so that setting keys is never silently ignored.
"""

from __future__ import annotations

import secrets

from fastapi import Request

from .errors import UNAUTHORIZED, ProblemError

HEADER = "X-API-Key"


async def require_api_key(request: Request) -> None:
    keys = request.app.state.settings.api_keys
    if not keys:
        return
    given = request.headers.get(HEADER, "").encode()
    if not any(secrets.compare_digest(given, k.get_secret_value().encode()) for k in keys):
        raise ProblemError(
            UNAUTHORIZED,
            f"send a valid API key in the {HEADER} header",
        )

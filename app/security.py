"""API keys: with ``SSP_API_KEYS`` set, every ``/v1`` request needs one of them in ``X-API-Key``.

With no keys configured (the default) every request passes. With keys, a request to
``/v1`` without an accepted key gets a 401 problem; the health endpoints, ``/metrics``,
``/docs`` and ``/openapi.json`` stay open (probes and scrapers carry no keys).

The key is checked twice, by design:

- :class:`ApiKeyGuard`, an ASGI middleware, refuses before the app runs, so that an
  unauthenticated client never has its body read, parsed or validated (no 400/413/415/422
  feedback and no parsing work for it);
- :func:`require_api_key`, the routers' dependency, declares the scheme in the OpenAPI
  schema (Swagger's *Authorize* button; ``app.openapi`` keeps it only when keys are set)
  and checks again, should a guarded route ever be mounted outside the middleware's prefix.

Keys are compared in constant time: each key is kept as its SHA-256 digest and the given
key's digest is compared with every one of them by :func:`hmac.compare_digest`, with no
early exit, so the time taken says nothing about the keys, their number or their lengths.
"""

from __future__ import annotations

import hashlib
import hmac
from collections.abc import Iterable
from typing import Annotated

from fastapi import Request, Security
from fastapi.security import APIKeyHeader
from pydantic import SecretStr
from starlette.datastructures import Headers
from starlette.types import ASGIApp, Receive, Scope, Send

from .errors import UNAUTHORIZED, ProblemError, ProblemResponse

HEADER = "X-API-Key"
SCHEME = "ApiKey"  # the name of the security scheme in the OpenAPI schema
PREFIX = "/v1"  # the guarded paths
CHALLENGE = f'APIKey header="{HEADER}"'  # RFC 9110 §11.6.1: a 401 carries WWW-Authenticate

api_key_header = APIKeyHeader(
    name=HEADER,
    scheme_name=SCHEME,
    description=f"An API key in the `{HEADER}` header. Required only when the service has "
    "keys configured (`SSP_API_KEYS`); otherwise every request is accepted without one.",
    auto_error=False,
)


def _digest(value: bytes) -> bytes:
    return hashlib.sha256(value).digest()


class KeyRing:
    """The accepted keys, held as digests; ``accepts`` takes the same time for any input."""

    def __init__(self, keys: Iterable[SecretStr | str] = ()) -> None:
        self._digests = tuple(
            _digest((k.get_secret_value() if isinstance(k, SecretStr) else k).encode("utf-8"))
            for k in keys
        )

    def __bool__(self) -> bool:
        return bool(self._digests)

    def __len__(self) -> int:
        return len(self._digests)

    def accepts(self, given: bytes | None) -> bool:
        """Whether ``given`` (the header's raw bytes) is one of the keys; never when empty."""
        digest = _digest(given or b"")
        match = False
        for key in self._digests:  # every key, no short circuit
            match |= hmac.compare_digest(digest, key)
        return match and bool(given)


def unauthorized() -> ProblemError:
    return ProblemError(
        UNAUTHORIZED,
        f"send a valid API key in the {HEADER} header",
        headers={"WWW-Authenticate": CHALLENGE},
    )


def _header_bytes(value: str | None) -> bytes | None:
    # Starlette decodes header bytes as latin-1, so this gives back the bytes as sent
    return None if value is None else value.encode("latin-1")


def guarded(path: str, root_path: str = "") -> bool:
    """Whether ``path`` (an ASGI scope's, possibly with the root path) needs a key."""
    if root_path and path.startswith(root_path):
        path = path[len(root_path) :]
    return path == PREFIX or path.startswith(PREFIX + "/")


class ApiKeyGuard:
    """Answer 401 to a ``/v1`` request without an accepted key, before the app reads it."""

    def __init__(self, app: ASGIApp, keys: KeyRing) -> None:
        self.app = app
        self.keys = keys

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if (
            scope["type"] == "http"
            and self.keys
            and guarded(scope["path"], scope.get("root_path", ""))
            and not self.keys.accepts(_header_bytes(Headers(scope=scope).get(HEADER)))
        ):
            exc = unauthorized()
            response = ProblemResponse(
                exc.body(scope["path"]), status_code=exc.status_code, headers=exc.headers
            )
            await response(scope, receive, send)
            return
        await self.app(scope, receive, send)


async def require_api_key(
    request: Request, key: Annotated[str | None, Security(api_key_header)] = None
) -> None:
    keys: KeyRing = request.app.state.api_keys
    if keys and not keys.accepts(_header_bytes(key)):
        raise unauthorized()

"""The one error hierarchy of the core.

Every rejection of a task names the field it concerns as a JSON pointer into the
task as the HTTP API spells it (``/posture/trunk/flexion_deg``) and says what is
accepted, so that a caller can fix the input without reading code.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager


class SspError(Exception):
    """Base class of every error the core raises on purpose."""


class InvalidInput(SspError, ValueError):
    """A task the model cannot analyse.

    ``pointer`` is an RFC 6901 JSON pointer to the offending field, ``accepted``
    a human-readable statement of the accepted values (for example ``"0 to 180"``).
    """

    def __init__(self, pointer: str, message: str, accepted: str) -> None:
        self.pointer = pointer
        self.message = message
        self.accepted = accepted
        super().__init__(f"{pointer or '/'}: {message} (accepted: {accepted})")

    def __reduce__(self) -> tuple[type[InvalidInput], tuple[str, str, str]]:
        # picklable, so that errors cross process boundaries (parallel batches)
        return (type(self), (self.pointer, self.message, self.accepted))

    def under(self, prefix: str) -> InvalidInput:
        """The same error, re-rooted below ``prefix`` (a pointer such as ``/posture``)."""
        return InvalidInput(prefix + self.pointer, self.message, self.accepted)


@contextmanager
def located(prefix: str) -> Iterator[None]:
    """Re-raise any :class:`InvalidInput` raised inside with ``prefix`` prepended."""
    try:
        yield
    except InvalidInput as exc:
        raise exc.under(prefix) from None

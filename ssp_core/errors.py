"""The one error hierarchy of the core.

Every rejection of a task names the field it concerns as a JSON pointer into the
task as the HTTP API spells it (``/posture/trunk/flexion_deg``) and says what is
accepted, so that a caller can fix the input without reading code.
"""

from __future__ import annotations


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


class located:
    """Re-raise any :class:`InvalidInput` raised inside with ``prefix`` prepended.

    A class rather than ``contextlib.contextmanager``: it is entered a dozen times per
    task, and a generator-based manager costs several times more.
    """

    __slots__ = ("prefix",)

    def __init__(self, prefix: str) -> None:
        self.prefix = prefix

    def __enter__(self) -> None:
        return None

    def __exit__(
        self, kind: type[BaseException] | None, exc: BaseException | None, tb: object
    ) -> None:
        if isinstance(exc, InvalidInput):
            raise exc.under(self.prefix) from None

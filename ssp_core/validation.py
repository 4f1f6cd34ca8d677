"""One validator for every way in: pydantic's errors as the core's field errors.

The input models (:mod:`ssp_core.task`) hold every rule once. This module turns what
pydantic reports into :class:`~ssp_core.errors.FieldError` entries (a JSON pointer, a
message, what is accepted there), so a Python caller and an HTTP client get the same
errors. ``accepted`` is derived from the models themselves (their bounds, literals and
fields), so a range stated once in :mod:`ssp_core.data.constants` shows up everywhere.
"""

from __future__ import annotations

import contextlib
import math
import types
import typing
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, TypeVar

import annotated_types
import orjson
from pydantic import BaseModel, Tag, ValidationError
from pydantic.fields import FieldInfo

from .errors import FieldError, InvalidInput

M = TypeVar("M", bound=BaseModel)

# An error lists at most this many fields. A body can hold any number of bad fields (a
# million unknown keys fit in the service's size limit); translating each would cost far
# more than reading the body did, so the first ones are listed and the count says more.
MAX_FIELD_ERRORS = 50


def field_error(pointer: str, message: str, accepted: str) -> FieldError:
    return {"pointer": pointer, "message": message, "accepted": accepted}


def escape_token(token: str | int) -> str:
    """One reference token of a JSON pointer (RFC 6901 §4)."""
    return str(token).replace("~", "~0").replace("/", "~1")


def join_pointer(*tokens: str | int) -> str:
    return "".join("/" + escape_token(t) for t in tokens)


UNITS = {  # name suffix -> unit, for the "accepted" text; longest suffix first
    "_n_per_cm2": "N/cm²",
    "_nm": "N·m",
    "_deg": "deg",
    "_kg": "kg",
    "_pa": "Pa",
    "_hz": "Hz",
    "_pct": "%",
    "_n": "N",
    "_m": "m",
    "_s": "s",
}


def unit_of(name: str) -> str:
    for suffix, unit in UNITS.items():
        if name.endswith(suffix):
            return unit
    return ""


def fmt(x: float) -> str:
    """A number as the messages print it (``%g``: 0.05, 4448, 1e+06)."""
    return f"{x:g}"


def fmt_given(x: float) -> str:
    """A value the client sent, as the messages print it: ``%g`` unless that rounds it
    (then Python's shortest exact form), so that 180.0000001 is not "180 is out of range"
    beside "a number from 0 to 180"."""
    short = fmt(x)
    if float(short) == x:
        return short
    return str(x) if isinstance(x, int) else repr(float(x))


def _strip(tp: Any) -> Any:
    """``tp`` without ``Annotated`` wrappers and without ``None`` in a union."""
    while True:
        if typing.get_origin(tp) is typing.Annotated:
            tp = typing.get_args(tp)[0]
            continue
        if _is_union(tp):
            members = [m for m in typing.get_args(tp) if m is not type(None)]
            if len(members) == 1:
                tp = members[0]
                continue
        return tp


def _is_union(tp: Any) -> bool:
    return typing.get_origin(tp) in (typing.Union, types.UnionType)


def is_model(tp: Any) -> bool:
    return isinstance(tp, type) and issubclass(tp, BaseModel)


def _tag(tp: Any) -> str | None:
    if typing.get_origin(tp) is typing.Annotated:
        for meta in typing.get_args(tp)[1:]:
            if isinstance(meta, Tag):
                return meta.tag
    return None


def _bounds(metadata: Iterable[Any]) -> tuple[Any, bool, Any, bool]:
    lo: Any = None
    hi: Any = None
    lo_open = hi_open = False
    for m in metadata:
        if isinstance(m, annotated_types.Ge):
            lo = m.ge
        elif isinstance(m, annotated_types.Gt):
            lo, lo_open = m.gt, True
        elif isinstance(m, annotated_types.Le):
            hi = m.le
        elif isinstance(m, annotated_types.Lt):
            hi, hi_open = m.lt, True
    return lo, lo_open, hi, hi_open


def range_text(
    lo: Any,
    hi: Any,
    unit: str,
    lo_open: bool = False,
    hi_open: bool = False,
    kind: str = "a number",
) -> str:
    """``accepted`` for a bounded number: "a number from 0 to 180 deg" and its kin
    (``kind``: "an integer" for an integer field)."""
    u = f" {unit}" if unit else ""
    if lo is not None and hi is not None:
        if lo_open or hi_open:
            left = "above" if lo_open else "at least"
            right = "below" if hi_open else "at most"
            return f"{kind} {left} {fmt(lo)} and {right} {fmt(hi)}{u}"
        return f"{kind} from {fmt(lo)} to {fmt(hi)}{u}"
    if lo is not None:
        return f"{kind} {'above' if lo_open else 'at least'} {fmt(lo)}{u}"
    return f"{kind} {'below' if hi_open else 'at most'} {fmt(hi)}{u}"


def _metadata(tp: Any, field: FieldInfo | None) -> list[Any]:
    metadata: list[Any] = list(field.metadata) if field is not None else []
    if typing.get_origin(tp) is typing.Annotated:  # e.g. the items of a list of bounded floats
        for meta in typing.get_args(tp)[1:]:
            metadata += getattr(meta, "metadata", [meta])
    return metadata


def describe(tp: Any, name: str = "", field: FieldInfo | None = None) -> str:
    """What a field of type ``tp`` accepts, in words (for ``accepted``)."""
    metadata = _metadata(tp, field)
    lo, lo_open, hi, hi_open = _bounds(metadata)
    if lo is not None or hi is not None:
        kind = "an integer" if _strip(tp) is int else "a number"
        return range_text(lo, hi, unit_of(name), lo_open, hi_open, kind)
    tp = _strip(tp)
    if typing.get_origin(tp) is typing.Literal:
        return " | ".join(orjson.dumps(v).decode() for v in typing.get_args(tp))
    if _is_union(tp):
        return " or ".join(describe(m) for m in typing.get_args(tp) if m is not type(None))
    if is_model(tp):
        return "an object with " + ", ".join(tp.model_fields)
    origin = typing.get_origin(tp)
    if origin in (list, Sequence):
        return _array_text(metadata)
    if origin is dict:
        return "an object"
    if tp is int:
        return "an integer"
    if tp is float:
        return "a number"
    if tp is str:
        most = next((m.max_length for m in metadata if isinstance(m, annotated_types.MaxLen)), None)
        return "a string" if most is None else f"a string of at most {most} characters"
    if tp is bool:
        return "true or false"
    return "see the schema"


def _array_text(metadata: Iterable[Any]) -> str:
    """``accepted`` for an array: "an array of 10 to 100000 items" when it is bounded."""
    lo = next((m.min_length for m in metadata if isinstance(m, annotated_types.MinLen)), 0)
    hi = next((m.max_length for m in metadata if isinstance(m, annotated_types.MaxLen)), None)
    if hi is not None and lo:
        return f"an array of {lo} items" if lo == hi else f"an array of {lo} to {hi} items"
    if lo:
        return f"an array of at least {lo} items"
    if hi is not None:
        return f"an array of at most {hi} items"
    return "an array"


@dataclass(slots=True)
class _Located:
    tokens: list[str | int]
    tp: Any
    field: FieldInfo | None
    name: str
    parent: Any


def _locate(root: Any, loc: Sequence[str | int]) -> _Located:
    """Follow pydantic's ``loc`` through the model: the pointer tokens and the field."""
    at = _Located([], root, None, "", None)
    for part in loc:
        tp = _strip(at.tp)
        if _is_union(tp):
            members = typing.get_args(tp)
            if isinstance(part, str) and not any(
                is_model(_strip(m)) and part in _strip(m).model_fields for m in members
            ):
                # a union member's tag (or name) in loc: not a key of the body
                chosen = next(
                    (
                        m
                        for m in members
                        if _tag(m) == part or getattr(_strip(m), "__name__", "") == part
                    ),
                    None,
                )
                if chosen is not None:
                    at.tp = chosen
                continue
            tp = next(
                (
                    _strip(m)
                    for m in members
                    if is_model(_strip(m)) and part in _strip(m).model_fields
                ),
                tp,
            )
        at.tokens.append(part)
        if isinstance(part, int):
            args = typing.get_args(tp)
            # an item keeps its list's name, for the unit of its accepted range
            at.tp, at.field, at.parent = (args[0] if args else Any), None, None
        elif typing.get_origin(tp) is dict:
            args = typing.get_args(tp)
            at.tp, at.field, at.name, at.parent = (args[1] if args else Any), None, str(part), None
        elif is_model(tp) and part in tp.model_fields:
            f = tp.model_fields[part]
            at.tp, at.field, at.name, at.parent = f.annotation, f, part, tp
        else:
            at.tp, at.field, at.name, at.parent = Any, None, str(part), tp
    return at


MESSAGES = {  # pydantic error type -> our message (None: keep pydantic's)
    "missing": "is required",
    "extra_forbidden": "is not a known field",
    "finite_number": "must be a finite number (NaN and infinity are not accepted)",
    "float_type": "must be a number",
    "int_type": "must be an integer",
    "string_type": "must be a string",
    "bool_type": "must be true or false",
    "model_type": "must be an object",
    "model_attributes_type": "must be an object",
    "dict_type": "must be an object",
    "list_type": "must be an array",
    "literal_error": "is not one of the accepted values",
    "too_short": "has too few items",
    "too_long": "has too many items",
    "string_too_long": "is too long",
    "bool_parsing": "is not true or false",
    "float_parsing": "is not a number",
    "int_parsing": "is not an integer",
}
_RANGE_ERRORS = ("less_than_equal", "greater_than_equal", "less_than", "greater_than")


def message(etype: str, err: Mapping[str, Any]) -> str:
    """Our message for one of pydantic's errors (of a body field or a query parameter)."""
    inp = err.get("input")
    if isinstance(inp, str) and etype in _RANGE_ERRORS:  # a query parameter, as text
        with contextlib.suppress(ValueError):
            inp = float(inp)
    if isinstance(inp, float) and math.isnan(inp):
        return MESSAGES["finite_number"]
    if etype in _RANGE_ERRORS:
        return f"{fmt_given(inp) if isinstance(inp, int | float) else inp} is out of range"
    if (
        etype in ("float_type", "finite_number")
        and isinstance(inp, int)
        and not isinstance(inp, bool)
    ):
        # an integer too large for a float (JSON allows any number of digits)
        return f"{len(str(abs(inp)))}-digit number is out of range"
    return MESSAGES.get(etype) or str(err.get("msg", "is not valid"))


def pydantic_errors(
    errors: Iterable[Mapping[str, Any]],
    root: Any,
    prefix: Sequence[str | int] = (),
    limit: int = MAX_FIELD_ERRORS,
) -> list[FieldError]:
    """Pydantic's errors (``loc`` relative to ``root``) as field errors, at most ``limit``.

    ``prefix`` is the pointer of ``root`` in the body (``("items", 3)`` for a batch item).
    A ``ctx`` with ``field`` (set by the models' own validators) names the field within
    the located object; ``accepted`` in ``ctx`` overrides the derived text.
    """
    out: list[FieldError] = []
    seen: set[tuple[str, str]] = set()
    for err in errors:
        if len(out) >= limit:
            break
        at = _locate(root, list(err.get("loc", ())))
        ctx = err.get("ctx") or {}
        tokens: list[str | int] = [*prefix, *at.tokens]
        etype = err.get("type", "")
        if etype == "extra_forbidden":
            accepted = (
                "one of " + ", ".join(at.parent.model_fields)
                if is_model(at.parent)
                else "no other fields"
            )
        elif "field" in ctx:
            # a field below the located object, or a path of them (a tuple of tokens)
            f = ctx["field"]
            tokens.extend(f if isinstance(f, tuple | list) else [f])
            accepted = ctx.get("accepted", "see the schema")
        elif "pointer" in ctx:  # a pointer below the located object (several tokens)
            tokens += [
                t.replace("~1", "/").replace("~0", "~") for t in ctx["pointer"][1:].split("/")
            ]
            accepted = ctx.get("accepted", "see the schema")
        else:
            accepted = ctx.get("accepted") or describe(at.tp, at.name, at.field)
        text = message(etype, err)
        pointer = join_pointer(*tokens)
        if (pointer, text) in seen:
            continue
        seen.add((pointer, text))
        out.append(field_error(pointer, text, accepted))
    return out


def unknown_field_errors(
    model: type[BaseModel], body: Any, prefix: tuple[str | int, ...] = ()
) -> list[FieldError] | None:
    """The first MAX_FIELD_ERRORS unknown top-level fields of ``body``, if it has more
    unknown fields than pydantic should be left to report one by one; else None.

    Pydantic builds one error per unknown field (about 15 µs each): a body with a million
    unknown keys would take seconds, this takes a dict lookup per key.
    """
    if not isinstance(body, dict) or len(body) <= len(model.model_fields) + MAX_FIELD_ERRORS:
        return None
    known = {field.alias or name for name, field in model.model_fields.items()}
    accepted = "one of " + ", ".join(model.model_fields)
    errors = []
    for key in body:
        if key not in known:
            errors.append(
                field_error(join_pointer(*prefix, key), MESSAGES["extra_forbidden"], accepted)
            )
            if len(errors) == MAX_FIELD_ERRORS:
                break
    return errors


def validate(model: type[M], data: Any, prefix: tuple[str | int, ...] = ()) -> M:
    """``data`` (the JSON shape) as ``model``, or InvalidInput listing every bad field."""
    if isinstance(data, model):
        return data
    unknown = unknown_field_errors(model, data, prefix)
    if unknown is not None:
        raise InvalidInput.of(unknown, raised=len(unknown) + 1)
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        errors = pydantic_errors(first_errors(exc), model, prefix)
        raise InvalidInput.of(errors, raised=exc.error_count()) from None


# Past this many errors only the first are made into Python objects: pydantic-core finds
# an error in ~1 µs, but ``errors()`` builds each as dicts (~2.5 µs), so a body of a
# million unknown keys took seconds before its 422 (its JSON, built in Rust, ~0.3 µs).
_FEW_ERRORS = 4 * MAX_FIELD_ERRORS
_ERROR_SEPARATOR = '},{"type":'  # between two errors of ValidationError.json() (a quote
# inside a message is escaped there, so the separator cannot occur within one)


def first_errors(exc: ValidationError) -> list[Any]:
    """``exc.errors(include_url=False)``, or its first ``_FEW_ERRORS`` when it has more
    (the rest are only counted: ``exc.error_count()``)."""
    if exc.error_count() <= _FEW_ERRORS:
        return exc.errors(include_url=False)
    text = exc.json(include_url=False)
    cut, at = 0, 0
    for _ in range(_FEW_ERRORS):
        at = text.find(_ERROR_SEPARATOR, cut)
        if at < 0:
            break
        cut = at + 1
    head: list[Any] = orjson.loads(text[:cut] + "]" if at >= 0 else text)
    for e in head:
        e["loc"] = tuple(e["loc"])
    return head

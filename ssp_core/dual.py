"""Forward-mode derivatives: arrays carried with their tangents (docs/model.md §18 step 7).

A :class:`Dual` is a value array ``v`` of shape ``S`` and its derivatives ``d`` of shape
``(*S, n)`` with respect to n inputs. The operators and the functions below
(:func:`cos`, :func:`sin`, :func:`hypot`, :func:`expit`, :func:`softplus`, :func:`stack`,
:func:`concatenate`, :func:`sum_last`, :func:`cumsum`, :func:`where`) apply the chain rule
exactly, and take plain arrays too (then they are the numpy function), so one piece of
code gives either the values or the values with their exact derivatives. The values of a
Dual are computed by the same numpy operations, in the same order, as the plain arrays'
(the same bits).

Only what the predicted lift's model uses is here: it is not a general library (none of
the maintained automatic-differentiation libraries vectorises forward mode over numpy
arrays without a compiler of its own).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from scipy.special import expit as _expit


class Dual:
    """A value array and its tangents along a trailing axis."""

    __slots__ = ("d", "v")
    __array_ufunc__ = None  # numpy defers to the operators below (ndarray * Dual -> Dual)

    def __init__(self, v: np.ndarray, d: np.ndarray) -> None:
        self.v = v
        self.d = d

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(np.shape(self.v))

    def __getitem__(self, idx: Any) -> Dual:
        t = idx if isinstance(idx, tuple) else (idx,)
        if any(i is Ellipsis for i in t):
            return Dual(self.v[idx], self.d[(*t, slice(None))])
        return Dual(self.v[idx], self.d[idx])

    def __neg__(self) -> Dual:
        return Dual(-self.v, -self.d)

    def __add__(self, o: Operand) -> Dual:
        if isinstance(o, Dual):
            return Dual(self.v + o.v, self.d + o.d)
        return _fit(self.v + o, self.d)

    def __radd__(self, o: Any) -> Dual:
        return _fit(o + self.v, self.d)

    def __sub__(self, o: Operand) -> Dual:
        if isinstance(o, Dual):
            return Dual(self.v - o.v, self.d - o.d)
        return _fit(self.v - o, self.d)

    def __rsub__(self, o: Any) -> Dual:
        return _fit(o - self.v, -self.d)

    def __mul__(self, o: Operand) -> Dual:
        if isinstance(o, Dual):
            return Dual(self.v * o.v, self.d * o.v[..., None] + o.d * self.v[..., None])
        return Dual(self.v * o, self.d * _col(o))

    def __rmul__(self, o: Any) -> Dual:
        return Dual(o * self.v, self.d * _col(o))

    def __truediv__(self, o: Operand) -> Dual:
        if isinstance(o, Dual):
            q = self.v / o.v
            return Dual(q, (self.d - o.d * _col(q)) / _col(o.v))
        return Dual(self.v / o, self.d / _col(o))

    def __rtruediv__(self, o: Any) -> Dual:
        q = o / self.v
        return Dual(q, -self.d * _col(q / self.v))

    def __pow__(self, p: float) -> Dual:
        return Dual(self.v**p, self.d * _col(p * self.v ** (p - 1)))


Operand = Dual | np.ndarray | float


def _fit(v: np.ndarray, d: np.ndarray) -> Dual:
    """A Dual of value v whose tangents d are broadcast to v's shape (a constant added)."""
    shape = np.shape(v)
    if d.shape[:-1] != shape:
        d = np.broadcast_to(d, (*shape, d.shape[-1]))
    return Dual(v, d)


def _col(x: Any) -> Any:
    """x with a trailing axis, to broadcast against tangents (a number as it is)."""
    if isinstance(x, float | int):
        return x
    return np.asarray(x)[..., None]


def value(x: Operand) -> Any:
    """The value of a Dual, or x itself."""
    return x.v if isinstance(x, Dual) else x


def cos(x: Any) -> Any:
    if isinstance(x, Dual):
        return Dual(np.cos(x.v), -x.d * _col(np.sin(x.v)))
    return np.cos(x)


def sin(x: Any) -> Any:
    if isinstance(x, Dual):
        return Dual(np.sin(x.v), x.d * _col(np.cos(x.v)))
    return np.sin(x)


def hypot(a: Any, b: Any) -> Any:
    if isinstance(a, Dual) and isinstance(b, Dual):
        r = np.hypot(a.v, b.v)
        return Dual(r, (a.d * _col(a.v) + b.d * _col(b.v)) / _col(r))
    assert not isinstance(a, Dual) and not isinstance(b, Dual)
    return np.hypot(a, b)


def expit(x: Any) -> Any:
    """The logistic function 1 / (1 + e^(-x))."""
    if isinstance(x, Dual):
        s = _expit(x.v)
        return Dual(s, x.d * _col(s * (1.0 - s)))
    return _expit(x)


def softplus(x: Any) -> Any:
    """ln(1 + e^x), as numpy.logaddexp(0, x)."""
    if isinstance(x, Dual):
        return Dual(np.logaddexp(0.0, x.v), x.d * _col(_expit(x.v)))
    return np.logaddexp(0.0, x)


def stack(xs: Sequence[Any], axis: int = -1) -> Any:
    """numpy.stack along the last axis (the only one used); plain parts get no tangent."""
    assert axis == -1
    duals = [x for x in xs if isinstance(x, Dual)]
    if not duals:
        return np.stack(xs, axis=-1)
    if len(duals) == len(xs):
        return Dual(np.stack([x.v for x in duals], -1), np.stack([x.d for x in duals], -2))
    v = np.stack([value(x) for x in xs], axis=-1)
    n = duals[0].d.shape[-1]
    d = np.stack([x.d if isinstance(x, Dual) else np.zeros((*np.shape(x), n)) for x in xs], axis=-2)
    return Dual(v, d)


def concatenate(xs: Sequence[Any]) -> Any:
    """numpy.concatenate along the last axis; plain parts get no tangent."""
    duals = [x for x in xs if isinstance(x, Dual)]
    if not duals:
        return np.concatenate(xs, axis=-1)
    n = duals[0].d.shape[-1]
    v = np.concatenate([value(x) for x in xs], axis=-1)
    d = np.concatenate(
        [x.d if isinstance(x, Dual) else np.zeros((*np.shape(x), n)) for x in xs], axis=-2
    )
    return Dual(v, d)


def sum_last(x: Any) -> Any:
    """numpy.sum over the last axis."""
    if isinstance(x, Dual):
        return Dual(np.sum(x.v, axis=-1), np.sum(x.d, axis=-2))
    return np.sum(x, axis=-1)


def stack_first(xs: Sequence[Any]) -> Any:
    """numpy.stack along a new first axis (all Duals or all arrays)."""
    if isinstance(xs[0], Dual):
        return Dual(np.stack([x.v for x in xs]), np.stack([x.d for x in xs]))
    return np.stack(xs)


def cumsum(x: Any, axis: int = -1) -> Any:
    assert axis == -1
    if isinstance(x, Dual):
        return Dual(np.cumsum(x.v, -1), np.cumsum(x.d, -2))
    return np.cumsum(x, -1)


def where(mask: np.ndarray, a: Any, b: Any) -> Any:
    """numpy.where(mask, a, b); the mask is a plain boolean array."""
    if not isinstance(a, Dual) and not isinstance(b, Dual):
        return np.where(mask, a, b)
    v = np.where(mask, value(a), value(b))
    da = a.d if isinstance(a, Dual) else 0.0
    db = b.d if isinstance(b, Dual) else 0.0
    return Dual(v, np.where(_col(mask), da, db))


__all__ = [
    "Dual",
    "concatenate",
    "cos",
    "cumsum",
    "expit",
    "hypot",
    "sin",
    "softplus",
    "stack",
    "stack_first",
    "sum_last",
    "value",
    "where",
]

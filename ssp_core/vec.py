"""Small vector helpers for arrays of 3-vectors, shape (n, 3).

``numpy.cross`` handles any axes and broadcasting at a cost of tens of microseconds per
call; the pipeline calls it about a hundred times per batch, so a plain version matters.
"""

from __future__ import annotations

import numpy as np


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross product of (n, 3) arrays."""
    out = np.empty(a.shape if a.shape == b.shape else np.broadcast_shapes(a.shape, b.shape))
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    out[..., 0] = a1 * b2 - a2 * b1
    out[..., 1] = a2 * b0 - a0 * b2
    out[..., 2] = a0 * b1 - a1 * b0
    return out


def dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise dot product of (n, 3) arrays, shape (n,)."""
    return a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1] + a[..., 2] * b[..., 2]


def norm(a: np.ndarray) -> np.ndarray:
    """Row-wise Euclidean norm, shape (n,)."""
    return np.sqrt(dot(a, a))


def vec3(x: np.ndarray | float, y: np.ndarray | float, z: np.ndarray | float) -> np.ndarray:
    """Components (arrays of one shape, or scalars) into vectors, shape (..., 3).

    Cheaper than ``np.stack`` for the small arrays of a single task.
    """
    # the first array gives the shape (np.broadcast_shapes costs more than the rest)
    shape = next((v.shape for v in (x, y, z) if isinstance(v, np.ndarray)), ())
    out = np.empty((*shape, 3))
    out[..., 0] = x
    out[..., 1] = y
    out[..., 2] = z
    return out

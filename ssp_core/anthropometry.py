"""docs/model.md §2: subject -> stature, mass and the link dimensions.

Percentiles use a split normal through the population table's P5, P50 and P95:
stature linear in the standard normal quantile z, mass linear in z in logarithms,
with the lower half's spread from P5 and the upper half's from P95.
"""

from __future__ import annotations

import functools
import math
from typing import NamedTuple

import numpy as np
from scipy.special import ndtri

from .data import constants as K
from .data import table

_POP = table("population")
_SEG = table("segments")
Z95: float = _POP["z_95"]

LINKS = _SEG["links"]
DIMS = _SEG["dimensions_per_stature"]


def _split_normal(p50: float, p5: float, p95: float, z: np.ndarray) -> np.ndarray:
    spread = np.where(z < 0, (p50 - p5) / Z95, (p95 - p50) / Z95)
    return p50 + z * spread


def _quantiles(sex: str) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """(P50, P5, P95) of stature (m) and of the logarithm of mass (kg) for ``sex``."""
    h, m = _POP["sexes"][sex]["stature_m"], _POP["sexes"][sex]["mass_kg"]
    return (
        (h["p50"], h["p5"], h["p95"]),
        (math.log(m["p50"]), math.log(m["p5"]), math.log(m["p95"])),
    )


_QUANTILES = {sex: _quantiles(sex) for sex in _POP["sexes"]}


def from_percentile(sex: str, percentile: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
    """(stature m, mass kg) of the ``percentile`` (1-99) ``sex`` of the population table."""
    pct = np.asarray(percentile, dtype=float)
    z = ndtri(pct / 100.0)
    h, log_m = _QUANTILES[sex]
    stature, mass = _split_normal(*h, z), np.exp(_split_normal(*log_m, z))
    # the split normal passes through the table's values; give them exactly there
    # (exp(log(86.36)) is 86.35999999999999)
    for p, key in ((5.0, "p5"), (50.0, "p50"), (95.0, "p95")):
        at = pct == p
        if at.any():
            stature = np.where(at, _POP["sexes"][sex]["stature_m"][key], stature)
            mass = np.where(at, _POP["sexes"][sex]["mass_kg"][key], mass)
    return stature, mass


@functools.lru_cache(maxsize=1024)
def body_at_percentile(sex: str, percentile: float) -> tuple[float, float]:
    """(stature m, mass kg) of one subject at ``percentile``: :func:`from_percentile`,
    remembered (a service is asked about the same few percentiles again and again)."""
    stature, mass = from_percentile(sex, percentile)
    return float(stature), float(mass)


class Bodies(NamedTuple):
    """A batch of subjects: stature (m), mass (kg), body weight (N), each of shape (n,)."""

    stature_m: np.ndarray
    mass_kg: np.ndarray

    @property
    def body_weight_n(self) -> np.ndarray:
        return self.mass_kg * K.G_M_PER_S2

    def length_m(self, link: str) -> np.ndarray:
        """Length of a link (hand_forearm, upper_arm, pelvis, upper_leg, lower_leg)."""
        return LINKS[link]["length_per_stature"] * self.stature_m

    def dimension_m(self, name: str) -> np.ndarray:
        """Another body dimension of §2 (trunk_axis, shoulder_width, ...)."""
        return DIMS[name] * self.stature_m

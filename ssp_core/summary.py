"""docs/model.md §16: the summary — one answer from the back models, strength and balance
(and fatigue, §19.8, when the task gives options.fatigue), for a batch (arrays (n,)).

Each criterion has a level: 0 acceptable, 1 caution, 2 unacceptable. Compression: below
the action limit, up to the maximum permissible limit, above it (or an L4/L5 solution
beyond the muscles' capacity); strength: the weakest joint at or above the design
limit, between the limits, below the upper limit (level 0 when no joint has a percent
capable); balance: acceptable, critical, unacceptable; fatigue: sustainable, exceeds for
the weak, exceeds for the average (level 0 without options.fatigue). The status is the
highest level, and the first criterion at that level limits.
"""

from __future__ import annotations

import numpy as np

from .balance import STATUSES as BALANCE_STATUSES
from .data import constants as K
from .results import Summary

COMPRESSION_MODELS = ("l5s1", "l4l5")
STATUSES = ("acceptable", "caution", "unacceptable")
#: the criteria in the order that breaks a tie for ``limiting`` (columns of Summary.levels)
CRITERIA = ("compression", "strength", "balance", "fatigue")

#: the ``sagittal_back_model`` warning's text (encode builds it)
SAGITTAL_CODE = "sagittal_back_model"
SAGITTAL_FIELD = "/posture/trunk"
SAGITTAL_MESSAGE = (
    "the L5/S1 lateral bending and twisting moments (root sum of squares over "
    f"{K.SAGITTAL_OFF_AXIS_MOMENT_NM:g} N·m) are outside Chaffin's sagittal L5/S1 "
    "model; the three-dimensional L4/L5 model (low_back.l4l5) accounts for them"
)


def summarize(
    l5s1_compression_n: np.ndarray,
    l4l5_compression_n: np.ndarray,
    l5s1_verdict: np.ndarray,
    l4l5_verdict: np.ndarray,
    exceeds_capacity: np.ndarray,
    percent_capable: np.ndarray,
    strength_verdict: np.ndarray,
    balance_status: np.ndarray,
    fatigue_verdict: np.ndarray | None = None,
) -> Summary:
    """The summary (docs/model.md §16) of n tasks.

    Compressions (N) are (n,); ``l4l5_compression_n`` is the minimum-intensity
    solution's (NaN where it has none: the L5/S1 value governs); ``l5s1_verdict`` and
    ``l4l5_verdict`` (n,) their verdicts (limits.verdict_codes against the task's
    limits); ``exceeds_capacity`` (n,) bool that solution's flag; ``percent_capable``
    and ``strength_verdict`` (n, len(ENTRIES)) each entry's (strength.assess: NaN and
    -1 where an entry has none); ``balance_status`` (n,) indices into balance.STATUSES;
    ``fatigue_verdict`` (n,) indices into fatigue.VERDICTS, -1 (or absent: for all) where
    a task has no options.fatigue (level 0: fatigue does not count).

    The verdicts are those the analysis reports, not computed again: a verdict only
    grows as the compression grows, and as the percent capable falls, so the governing
    compression's verdict is the greater of the two models' (-1, for NaN, loses to any)
    and the weakest joint's is the greatest of the entries'.
    """
    l4l5_governs = l4l5_compression_n > l5s1_compression_n  # NaN compares False: L5/S1
    # the greater, L5/S1's where L4/L5 has none (fmax passes over NaN; Chaffin's closed form
    # always has a value): the governing one, as np.where(l4l5_governs, ...) at half its cost
    compression = np.fmax(l5s1_compression_n, l4l5_compression_n)
    c_verdict = np.maximum(l5s1_verdict, l4l5_verdict)

    # The weakest joint: the least percent capable (fmin passes over NaN; NaN where every
    # entry is NaN), the first in ENTRIES that has it on a tie.
    weakest_pct = np.fmin.reduce(percent_capable, axis=1)
    weakest = (percent_capable == weakest_pct[:, None]).argmax(axis=1)
    weakest[np.isnan(weakest_pct)] = -1  # no entry has a percent
    s_verdict = strength_verdict.max(axis=1)  # -1 where no entry has one

    n = compression.shape[0]
    levels = np.empty((n, len(CRITERIA)), dtype=np.int8)
    # an L4/L5 solution beyond the muscles' capacity is unacceptable, whatever its value
    levels[:, 0] = c_verdict
    levels[exceeds_capacity, 0] = 2
    levels[:, 1] = s_verdict
    levels[:, 2] = balance_status
    fatigue = np.full(n, -1, np.int8) if fatigue_verdict is None else fatigue_verdict
    levels[:, 3] = fatigue
    np.maximum(levels, 0, out=levels)  # -1 (no verdict: NaN, no percent, no fatigue): 0
    status = levels.max(axis=1)
    limiting = levels.argmax(axis=1).astype(np.int8)  # the first criterion at the status
    limiting[status == 0] = -1
    return Summary(
        compression_n=compression,
        compression_model=l4l5_governs.view(np.int8),
        compression_verdict=c_verdict,
        weakest_joint=weakest,
        weakest_percent_capable=weakest_pct,
        strength_verdict=s_verdict,
        balance=np.asarray(balance_status, dtype=np.int8),
        status=status,
        limiting=limiting,
        levels=levels,
        fatigue=np.asarray(fatigue, dtype=np.int8),
    )


def balance_codes(statuses: list[str]) -> np.ndarray:
    """Balance status names (balance.STATUSES) as the codes :func:`summarize` takes."""
    return np.array([BALANCE_STATUSES.index(s) for s in statuses], dtype=np.int8)


def sagittal_warning_mask(
    lateral_bending_moment_nm: np.ndarray, twisting_moment_nm: np.ndarray
) -> np.ndarray:
    """(n,) True where the L5/S1 moments off the sagittal plane (§6's lateral bending and
    twisting moments, N·m) exceed the threshold: the ``sagittal_back_model`` warning."""
    out: np.ndarray = (
        np.hypot(lateral_bending_moment_nm, twisting_moment_nm) > K.SAGITTAL_OFF_AXIS_MOMENT_NM
    )
    return out

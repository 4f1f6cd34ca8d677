"""docs/model.md §8: compression against the NIOSH (1981) action and maximum limits."""

from __future__ import annotations

import numpy as np

VERDICTS = ("below_action_limit", "above_action_limit", "above_maximum_permissible_limit")


def level_codes(past_first: np.ndarray, past_second: np.ndarray, value: np.ndarray) -> np.ndarray:
    """The count of limits ``value`` is past (0, 1 or 2, int8), -1 where it is NaN: the
    verdicts of this module and of strength (docs/model.md §15.5). ``past_*`` are the
    comparisons with each limit, False for NaN (as every comparison with NaN is)."""
    # booleans viewed as int8 (a bool is one byte, 0 or 1): int8 arithmetic, no casts
    code: np.ndarray = past_first.view(np.int8) + past_second.view(np.int8)
    code -= np.isnan(value).view(np.int8)
    return code


def verdict_codes(
    compression_n: np.ndarray, action_n: np.ndarray, maximum_n: np.ndarray
) -> np.ndarray:
    """0, 1 or 2 (index into VERDICTS, int8): C < AL; AL <= C <= MPL; C > MPL. NaN -> -1."""
    return level_codes(compression_n >= action_n, compression_n > maximum_n, compression_n)

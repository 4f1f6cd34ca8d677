"""docs/model.md §8: compression against the NIOSH (1981) action and maximum limits."""

from __future__ import annotations

import numpy as np

VERDICTS = ("below_action_limit", "above_action_limit", "above_maximum_permissible_limit")


def verdict_codes(
    compression_n: np.ndarray, action_n: np.ndarray, maximum_n: np.ndarray
) -> np.ndarray:
    """0, 1 or 2 (index into VERDICTS, int8): C < AL; AL <= C <= MPL; C > MPL. NaN -> -1."""
    # NaN compares False: 0 + 0, then -1 (booleans viewed as int8, as strength.verdict_codes)
    code: np.ndarray = (compression_n >= action_n).view(np.int8) + (compression_n > maximum_n).view(
        np.int8
    )
    code -= np.isnan(compression_n).view(np.int8)
    return code

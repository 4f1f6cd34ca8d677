"""docs/model.md §8: compression against the NIOSH (1981) action and maximum limits."""

from __future__ import annotations

import numpy as np

VERDICTS = ("below_action_limit", "above_action_limit", "above_maximum_permissible_limit")


def verdict_codes(
    compression_n: np.ndarray, action_n: np.ndarray, maximum_n: np.ndarray
) -> np.ndarray:
    """0, 1 or 2 (index into VERDICTS, int8): C < AL; AL <= C <= MPL; C > MPL. NaN -> -1."""
    # NaN compares False: 0 + 0, then -1
    code = np.add(compression_n >= action_n, compression_n > maximum_n, dtype=np.int8)
    code -= np.isnan(compression_n)
    return code

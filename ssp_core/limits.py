"""docs/model.md §8: compression against the NIOSH (1981) action and maximum limits."""

from __future__ import annotations

import numpy as np

VERDICTS = ("below_action_limit", "above_action_limit", "above_maximum_permissible_limit")


def verdict_codes(
    compression_n: np.ndarray, action_n: np.ndarray, maximum_n: np.ndarray
) -> np.ndarray:
    """0, 1 or 2 (index into VERDICTS): C < AL; AL <= C <= MPL; C > MPL. NaN -> -1."""
    code = np.where(compression_n < action_n, 0, np.where(compression_n <= maximum_n, 1, 2))
    return np.where(np.isnan(compression_n), -1, code)

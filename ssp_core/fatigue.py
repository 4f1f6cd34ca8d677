"""docs/model.md §19: localized fatigue — how often and how long a posture may be held
over a working day, for a batch (arrays of shape (n, len(ENTRIES), 3)).

For every strength entry of §15 with a population, at the 5th, 25th and 50th percentile
of strength: the fraction of maximum the demand takes, the maximum duty cycle (Potvin
2012's maximum acceptable effort, inverted) and the longest single exertion (Frey-Law &
Avin 2010's endurance curves). The coefficients and their sources are in
``data/fatigue.json``. :func:`assess` works on the :class:`~ssp_core.strength.Strength`
arrays and the tasks' ``options.fatigue`` (:class:`~ssp_core.task.FatigueOptions`, whose
ranges are here).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from .data import table
from .results import Fatigue, take
from .strength import ENTRIES, Strength

if TYPE_CHECKING:  # the input model, in task beside the other options
    from .task import FatigueOptions

_DATA = table("fatigue")
_INPUT = _DATA["input"]
_CURVES = _DATA["endurance"]["curves"]

#: the strength levels reported (percentiles of the population's strength), in order
LEVELS: tuple[int, ...] = tuple(int(p) for p in _DATA["strength_percentiles"]["levels"])
#: z_p = Φ⁻¹(p / 100) of each level
Z_LEVELS = np.array(_DATA["strength_percentiles"]["z"], dtype=float)
#: the index of the 25th percentile level (the limiting joint is chosen there)
LIMITING_LEVEL = LEVELS.index(25)
POTVIN_EXPONENT = float(_DATA["potvin"]["exponent"])
MIN_ENDURANCE_FRACTION = float(_DATA["endurance"]["min_fraction"])
#: the endurance curves' names (``endurance_source``)
CURVES: tuple[str, ...] = tuple(_CURVES)
_JOINT_CURVE: dict[str, str] = _DATA["endurance"]["joint_curves"]


def _joint(entry: str) -> str:
    return entry.split("_")[0] if entry.startswith("torso") else entry.split("_")[1]


#: each strength entry's endurance curve (index into CURVES)
ENTRY_CURVE = np.array([CURVES.index(_JOINT_CURVE[_joint(e)]) for e in ENTRIES], dtype=np.intp)
_B0_S = np.array([_CURVES[c]["b0_s"] for c in CURVES], dtype=float)[ENTRY_CURVE]
_B1 = np.array([_CURVES[c]["b1"] for c in CURVES], dtype=float)[ENTRY_CURVE]

#: Fatigue.verdict indexes this (-1: no options.fatigue); also the summary level 0/1/2
VERDICTS = ("sustainable", "exceeds_for_weak", "exceeds_for_average")

CYCLE_TIME_MAX_S = float(_INPUT["cycle_time_max_s"])
EXERTIONS_RANGE = tuple(int(x) for x in _INPUT["exertions_per_cycle_range"])
WORKDAY_RANGE_S = tuple(float(x) for x in _INPUT["workday_range_s"])
WORKDAY_DEFAULT_S = float(_INPUT["workday_default_s"])
FIT_TOLERANCE = float(_INPUT["fit_tolerance"])


def _options_arrays(options: Sequence[FatigueOptions | None]) -> np.ndarray:
    """(n, 3): duty cycle (fraction), exertion duration (s), workday (s); NaN rows where
    a task has no options.fatigue."""
    rows = [
        (math.nan,) * 3 if o is None else (o.duty_cycle, o.exertion_duration_s, o.workday_s)
        for o in options
    ]
    return np.array(rows, dtype=float).reshape(len(rows), 3)


def assess(s: Strength, options: Sequence[FatigueOptions | None]) -> Fatigue:
    """docs/model.md §19 for n tasks from their strength (§15) and ``options.fatigue``
    (one per task, None where absent). Only the tasks that ask are computed: the others'
    numbers are NaN (``exceeded`` and ``population`` False) and their verdict -1."""
    n = s.demand_nm.shape[0]
    if len(options) != n:
        raise ValueError(f"{n} tasks and {len(options)} fatigue options")
    given = [(i, o) for i, o in enumerate(options) if o is not None]
    if len(given) == n:
        return _assess(s, [o for _, o in given])
    out = _absent(n, s.demand_nm.shape[1])
    if not given:
        return out
    rows = [i for i, _ in given]
    part = _assess(take(s, np.array(rows)), [o for _, o in given])
    for f in dataclasses.fields(out):
        getattr(out, f.name)[rows] = getattr(part, f.name)
    return out


def _absent(n: int, entries: int) -> Fatigue:
    """The fatigue of n tasks without options.fatigue: each kind of array a view of one
    block (NaN, False, -1), three allocations for eleven arrays."""
    per_level = (n, entries, len(LEVELS))
    size = math.prod(per_level)
    nan = np.empty(2 * n + 4 * size)
    nan.fill(np.nan)
    false = np.zeros(n + n * entries + size, dtype=bool)
    verdict = np.empty(n, dtype=np.int8)
    verdict.fill(-1)
    return Fatigue(
        given=false[:n],
        duty_cycle_percent=nan[:n],
        exertion_duration_s=nan[n : 2 * n],
        population=false[n : n + n * entries].reshape(n, entries),
        strength_nm=nan[2 * n : 2 * n + size].reshape(per_level),
        percent_mvc=nan[2 * n + size : 2 * n + 2 * size].reshape(per_level),
        max_duty_cycle_percent=nan[2 * n + 2 * size : 2 * n + 3 * size].reshape(per_level),
        max_duration_s=nan[2 * n + 3 * size :].reshape(per_level),
        exceeded=false[n + n * entries :].reshape(per_level),
        limiting=verdict.astype(np.intp),
        verdict=verdict,
    )


def _assess(s: Strength, options: Sequence[FatigueOptions]) -> Fatigue:
    """§19 for tasks that all give options.fatigue."""
    opts = _options_arrays(options)
    given = ~np.isnan(opts[:, 0])
    dc, duration_s, workday_s = opts[:, 0], opts[:, 1], opts[:, 2]
    population = ~np.isnan(s.mean_nm)
    # §19.2: S_p = mean + z_p sd; S_p <= 0 is no strength
    with np.errstate(over="ignore", invalid="ignore"):  # a caller's table may be vast
        level_nm = s.mean_nm[..., None] + Z_LEVELS * s.sd_nm[..., None]  # (n, E, 3)
    strong = level_nm > 0.0
    demand = np.abs(s.demand_nm)[..., None]
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        # §19.3: the fraction of maximum; no strength: infinite for a demand, else 0
        fraction = np.where(
            strong, demand / np.where(strong, level_nm, 1.0), np.where(demand > 0.0, np.inf, 0.0)
        )
        below = fraction < 1.0
        # §19.4: Potvin's MAE inverted for the duty cycle
        max_dc = np.where(
            below,
            np.minimum(
                1.0,
                np.clip(1.0 - fraction, 0.0, 1.0) ** (1.0 / POTVIN_EXPONENT)
                + (1.0 / workday_s)[:, None, None],
            ),
            0.0,
        )
        # §19.5: the endurance time of one exertion, within the curves' data
        endurance = _B0_S[:, None] * fraction ** _B1[:, None]
    max_duration = np.where(
        below, np.where(fraction >= MIN_ENDURANCE_FRACTION, endurance, np.nan), 0.0
    )
    dc_pct = 100.0 * dc
    max_dc_pct = 100.0 * max_dc
    # §19.6: exceeded where the duty cycle or one exertion's duration is over its limit
    with np.errstate(invalid="ignore"):
        exceeded = (dc_pct[:, None, None] > max_dc_pct) | (
            ~np.isnan(max_duration) & (duration_s[:, None, None] > max_duration)
        )
    exceeded &= population[..., None] & given[:, None, None]
    # §19.7: the limiting joint at the 25th percentile and the verdict
    at_limit = np.where(population, max_dc_pct[:, :, LIMITING_LEVEL], np.inf)
    any_population = population.any(axis=1)
    limiting = np.where(any_population & given, np.argmin(at_limit, axis=1), -1)
    verdict = np.where(
        exceeded[:, :, 2].any(axis=1), 2, np.where(exceeded[:, :, :2].any(axis=(1, 2)), 1, 0)
    )
    return Fatigue(
        given=given,
        duty_cycle_percent=dc_pct,
        exertion_duration_s=duration_s,
        population=population,
        strength_nm=np.maximum(level_nm, 0.0),
        percent_mvc=100.0 * fraction,
        max_duty_cycle_percent=max_dc_pct,
        max_duration_s=max_duration,
        exceeded=exceeded,
        limiting=limiting.astype(np.intp),
        verdict=np.where(given, verdict, -1).astype(np.int8),
    )

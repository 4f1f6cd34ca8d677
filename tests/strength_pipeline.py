"""The strength, summary and max-load modules fed from today's pipeline, for the tests.

The pipeline does not call them yet; this wiring (what the analysis stage will do) takes
the joint moments and frames from its internals and the low back and balance results
from its analyses, so that the modules can be checked against the worked examples.
"""

from __future__ import annotations

import copy
from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np

from ssp_core import Task, analyze_many, linkage, maxload, statics, strength, summary
from ssp_core.analysis import _stack
from ssp_core.errors import InvalidInput


class Evaluated(NamedTuple):
    demands: strength.Demands
    strength: strength.Strength
    summary: summary.Summary
    lateral_bending_nm: np.ndarray  # L5/S1, §6
    twisting_nm: np.ndarray
    lifted: np.ndarray


def arrays(task_dicts: Sequence[dict[str, Any]]) -> tuple[Any, linkage.Linkage, statics.Statics]:
    tasks = [Task.from_dict(d) for d in task_dicts]
    inp = _stack(tasks)
    link = linkage.build(inp.bodies, inp.posture)
    st = statics.solve(inp.bodies, link, inp.hand_force_n, inp.forced_share_right)
    return inp, link, st


def task_demands(inp: Any, link: linkage.Linkage, st: statics.Statics) -> strength.Demands:
    p = inp.posture
    return strength.demands(
        st.moment_nm,
        p.leg_deg,
        p.flexion_deg,
        p.arm_dir,
        link.trunk_axis,
        link.shoulder_line,
        *strength.disc_axes(link.pelvic_rotation_deg),
    )


def evaluate(
    task_dicts: Sequence[dict[str, Any]],
    options: Sequence[strength.StrengthOptions] | strength.StrengthOptions = (
        strength.DEFAULT_OPTIONS
    ),
) -> Evaluated:
    """Strength and summary of tasks that do not lift the subject off the ground."""
    inp, link, st = arrays(task_dicts)
    d = task_demands(inp, link, st)
    sexes = [t["subject"]["sex"] for t in task_dicts]
    s = strength.assess(d, sexes, inp.bodies.mass_kg, inp.bodies.stature_m, options)
    results = analyze_many([Task.from_dict(t) for t in task_dicts])
    if any(isinstance(r, InvalidInput) for r in results):
        raise AssertionError("a task lifts the subject off the ground")
    rs: list[dict[str, Any]] = results  # type: ignore[assignment]
    l5 = [r["low_back"]["l5s1"] for r in rs]
    mi = [r["low_back"]["l4l5"]["min_intensity"] for r in rs]

    def col(rows: list[dict[str, Any]], key: str) -> np.ndarray:
        return np.array([np.nan if r[key] is None else r[key] for r in rows], dtype=float)

    summ = summary.summarize(
        col(l5, "compression_n"),
        col(mi, "compression_n"),
        inp.action_n,
        inp.maximum_n,
        np.array([m["exceeds_capacity"] for m in mi], dtype=bool),
        s.percent_capable,
        s.design_pct,
        s.upper_pct,
        summary.balance_codes([r["balance"]["status"] for r in rs]),
    )
    return Evaluated(
        d,
        s,
        summ,
        col(l5, "lateral_bending_moment_nm"),
        col(l5, "twisting_moment_nm"),
        st.lifted,
    )


def with_total(task: dict[str, Any], p: maxload.Pattern, total_n: float) -> dict[str, Any]:
    """``task`` with its hand loads scaled to ``total_n`` as ``p`` splits it (a task
    without hand loads gets both hands, straight down)."""
    out = copy.deepcopy(task)
    given = task.get("hand_loads") or {}
    loads = {}
    for k, side in enumerate(("right", "left")):
        h = given.get(side) if given else None
        if h is None and given:
            continue
        angles = (
            {"vertical_deg": -90.0, "horizontal_deg": 90.0}
            if h is None
            else {"vertical_deg": h["vertical_deg"], "horizontal_deg": h["horizontal_deg"]}
        )
        loads[side] = {"magnitude_n": float(total_n * p.share[k]), **angles}
    out["hand_loads"] = loads
    return out


class _Load(NamedTuple):
    magnitude_n: float
    vertical_deg: float
    horizontal_deg: float


def task_pattern(task: dict[str, Any]) -> maxload.Pattern:
    h = task.get("hand_loads") or {}
    right, left = (None if h.get(side) is None else _Load(**h[side]) for side in ("right", "left"))
    return maxload.pattern(right, left)


def max_load(
    task: dict[str, Any], criteria: Sequence[str] = summary.CRITERIA
) -> tuple[maxload.MaxLoad, maxload.Pattern, list[int]]:
    """§17 for one task through today's pipeline; also the batch sizes evaluate saw."""
    p = task_pattern(task)
    inp, _, _ = arrays([task])
    bw = float(inp.bodies.body_weight_n[0])
    cap, reason = maxload.cap_total(p, bw)
    sizes: list[int] = []

    def ev(totals: np.ndarray) -> np.ndarray:
        sizes.append(totals.shape[0])
        e = evaluate([with_total(task, p, float(t)) for t in totals])
        return maxload.passes(e.summary, criteria)

    return maxload.search(ev, cap, reason), p, sizes

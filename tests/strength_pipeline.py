"""The strength, summary and max-load results of the real pipeline, shaped for the tests.

``evaluate`` and ``max_load`` go through ``analyze_batch`` and ``ssp_core.max_load``;
``arrays`` and ``task_demands`` expose the stages' inputs for the unit tests of
``strength.demands``.
"""

from __future__ import annotations

import copy
from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np

import ssp_core
from ssp_core import Task, analysis, analyze_batch, linkage, maxload, statics, strength, summary
from ssp_core.analysis import stack
from ssp_core.task import StrengthOptions

DEFAULT_STRENGTH = StrengthOptions()


class Evaluated(NamedTuple):
    demands: strength.Demands
    strength: strength.Strength
    summary: summary.Summary
    lateral_bending_nm: np.ndarray  # L5/S1, §6
    twisting_nm: np.ndarray
    lifted: np.ndarray


def arrays(task_dicts: Sequence[dict[str, Any]]) -> tuple[Any, linkage.Linkage, statics.Statics]:
    tasks = [Task.from_dict(d) for d in task_dicts]
    inp = stack(tasks)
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
        link.disc_compression_axis,
        link.disc_shear_axis,
    )


def evaluate(
    task_dicts: Sequence[dict[str, Any]],
    options: Sequence[StrengthOptions] | StrengthOptions = DEFAULT_STRENGTH,
) -> Evaluated:
    """Strength and summary of tasks that do not lift the subject off the ground, from
    the real pipeline (``analyze_batch``); ``options`` go in as each task's
    ``options.strength``."""
    opts = [options] * len(task_dicts) if isinstance(options, StrengthOptions) else options
    tasks = []
    for d, o in zip(task_dicts, opts, strict=True):
        t = copy.deepcopy(d)
        if o != DEFAULT_STRENGTH:
            t.setdefault("options", {})["strength"] = o.model_dump(exclude_none=True)
        tasks.append(Task.from_dict(t))
    a = analyze_batch(tasks)
    if not a.ok.all():
        raise AssertionError("a task lifts the subject off the ground")
    inp, link, st = arrays(task_dicts)
    return Evaluated(
        task_demands(inp, link, st),
        a.strength,
        a.summary,
        a.l5s1.lateral_bending_moment_nm,
        a.l5s1.twisting_moment_nm,
        ~a.ok,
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
    task: dict[str, Any], criteria: Sequence[str] | None = None
) -> tuple[maxload.MaxLoad, maxload.Pattern, list[int]]:
    """§17 for one task through the real pipeline's ``max_load``, with the batch sizes
    its search handed to the pipeline (the grid must go as one batch)."""
    sizes: list[int] = []
    real = analysis.analyze_inputs

    def counting(inputs: analysis.Inputs, *args: Any, **kw: Any) -> Any:
        sizes.append(len(inputs.sex))
        return real(inputs, *args, **kw)

    analysis.analyze_inputs = counting  # type: ignore[assignment]
    try:
        r = ssp_core.max_load(task, criteria)
    finally:
        analysis.analyze_inputs = real  # type: ignore[assignment]
    # the last call is the analysis at the answer, not part of the search
    return maxload.MaxLoad(r.total_n, r.binding, r.evaluations), task_pattern(task), sizes[:-1]

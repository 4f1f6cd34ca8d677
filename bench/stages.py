"""Benchmark of one analysis by stage: against its solver floor, and the share of strength
and the summary (docs/model.md §15-§16, with their JSON) in it.

    python -m bench.stages            # prints a table; --quick for a short run

To measure a change against its parent, run the parent's own copy in turn with this one
(this machine's speed drifts over minutes)::

    git archive <commit> | tar -x -C /tmp/base
    (cd /tmp/base && PYTHONPATH=. python -m bench.stages --quick)

It also times one analysis with its array stages made free (:func:`numeric_stages_free`):
the ratio to the floor that compiled kernels for those stages could at best reach; and
with the L4/L5 stage's Python free as well (its bare solves left): what the solver, the
encoder and the pipeline's plumbing cost on their own.

Targets: one analysis with its JSON <= 3 x its solver floor (the bare Clarabel solves it
performs, :func:`bench.core.solver_floor_us`); strength + summary <= 10 % of one analysis;
a batch of 1000 not slower than before. Every ratio is taken within each of several
interleaved rounds (this machine's speed drifts over seconds) and the median over the
rounds is reported, with its quartiles.
"""

from __future__ import annotations

import argparse
import contextlib
import gc
import statistics
import time
from collections.abc import Callable, Iterator
from typing import Any
from unittest import mock

from ssp_core import Task, analysis, analyze, analyze_batch, encode, linkage, statics
from ssp_core import fatigue as fatigue_mod
from ssp_core import strength as strength_mod
from ssp_core import summary as summary_mod
from ssp_core.lowback import chaffin

from .core import replay_solves, solver_floor_us, traced_solves
from .tasks import FLOOR_LIFT, random_valid_tasks
from .timing import median_s


def _median_us(fn: Callable[[], object], repeats: int) -> float:
    return median_s(fn, repeats) * 1e6


def strength_and_summary(task: Task) -> Callable[[], Any]:
    """The §15-§16 stages alone, and their JSON, on one task's statics, called as the
    pipeline (ssp_core.analysis) calls them."""
    inp = analysis.stack([task])
    link = linkage.build(inp.bodies, inp.posture)
    st = statics.solve(inp.bodies, link, inp.hand_force_n, inp.forced_share_right)
    full = analyze(task)
    post = inp.posture

    def run() -> Any:
        d = strength_mod.demands(
            st.moment_nm,
            post.leg_deg,
            post.flexion_deg,
            post.arm_dir,
            link.trunk_axis,
            link.shoulder_line,
            link.disc_compression_axis,
            link.disc_shear_axis,
        )
        s = strength_mod.assess(d, (task.subject.sex,), inp.bodies.mass_kg, inp.bodies.stature_m)
        summ = summary_mod.summarize(
            full.l5s1.compression_n,
            full.l4l5.min_intensity.compression_n,
            full.l5s1_verdict,
            full.l4l5.verdict,
            full.l4l5.min_intensity.exceeds_capacity,
            s.percent_capable,
            s.verdict,
            full.balance.status,
            full.fatigue.verdict,
        )
        return encode.strengths_json(s), encode.summary_json(summ)

    return run


# The array stages of one analysis, by where the pipeline (ssp_core.analysis) finds them:
# everything but the L4/L5 stage (the Clarabel solves and the Python around them), the
# encoder and the pipeline's own plumbing.
NUMERIC_STAGES: tuple[tuple[Any, str], ...] = (
    (linkage, "build"),
    (statics, "solve"),
    (chaffin, "solve"),
    (chaffin, "hip_flexion_deg"),
    (analysis, "_l4l5_local_load"),
    (analysis, "balance_stage"),
    (strength_mod, "demands"),
    (strength_mod, "assess"),
    (fatigue_mod, "assess"),
    (summary_mod, "summarize"),
)


# The L4/L5 stage: with ``solves_only``, its Python (parameter vectors, cleaning, report)
# is made free too, and only its bare Clarabel solves are left.
SCHULTZ_STAGE: tuple[Any, str] = (analysis, "schultz_stage")


@contextlib.contextmanager
def numeric_stages_free(task: Task, solves_only: bool = False) -> Iterator[None]:
    """While inside, the pipeline's array stages cost nothing: each answers ``task``'s
    result, recorded from one real analysis. What one analysis costs then is the floor
    that no faster kernel for those stages (numba, C) could go under.

    ``solves_only``: the L4/L5 stage too answers its recorded result, after replaying its
    bare Clarabel solves (the floor's); what is left is the solver, the encoder and the
    pipeline's own plumbing (stacking, result objects, warnings, verdicts)."""
    stages = (*NUMERIC_STAGES, SCHULTZ_STAGE) if solves_only else NUMERIC_STAGES
    bare = replay_solves(traced_solves(lambda: analyze(task)))
    recorded: dict[tuple[Any, str], Any] = {}

    def recording(key: tuple[Any, str], real: Callable[..., Any]) -> Callable[..., Any]:
        def fn(*args: Any, **kwargs: Any) -> Any:
            recorded[key] = out = real(*args, **kwargs)
            return out

        return fn

    def solves_then(value: Any) -> Callable[..., Any]:
        def fn(*args: Any, **kwargs: Any) -> Any:
            bare()
            return value

        return fn

    with contextlib.ExitStack() as stack:
        for key in stages:
            stack.enter_context(mock.patch.object(*key, recording(key, getattr(*key))))
        analyze(task)
    if set(recorded) != set(stages):
        raise RuntimeError(f"the pipeline did not call {set(stages) - set(recorded)}")
    with contextlib.ExitStack() as stack:
        for key in stages:
            value = recorded[key]
            free = solves_then(value) if key == SCHULTZ_STAGE else (lambda *a, _v=value, **k: _v)
            stack.enter_context(mock.patch.object(*key, free))
        yield


def batch_rate(tasks: list[Task]) -> float:
    """Tasks per second of validated tasks through the pipeline and the encoder."""
    gc.collect()
    t0 = time.perf_counter()
    encode.analyses(analyze_batch(tasks))
    return len(tasks) / (time.perf_counter() - t0)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="fewer rounds and repeats")
    args = ap.parse_args()
    rounds = 5 if args.quick else 10
    repeats = 40 if args.quick else 100
    task = Task.from_dict(FLOOR_LIFT)
    single = lambda: encode.analysis(analyze(task))  # noqa: E731
    stages = strength_and_summary(task)
    batch = [Task.from_dict(t) for t in random_valid_tasks(1000)]
    singles, floors, ratios, shares, rates, bounds, solves_left = [], [], [], [], [], [], []
    for _ in range(rounds):
        one = _median_us(single, repeats)
        floor, n_solves = solver_floor_us(task, repeats)
        extra = _median_us(stages, repeats)
        with numeric_stages_free(task):
            rest = _median_us(single, repeats)
        with numeric_stages_free(task, solves_only=True):
            left = _median_us(single, repeats)
        singles.append(one)
        floors.append(floor)
        ratios.append(one / floor)
        shares.append(extra / one)
        rates.append(batch_rate(batch))
        bounds.append(rest / floor)
        solves_left.append(left / floor)

    def med(xs: list[float]) -> float:
        return statistics.median(xs)

    def quartiles(xs: list[float], fmt: str) -> str:
        q = statistics.quantiles(xs, n=4, method="inclusive")
        return f"{q[0]:{fmt}}–{q[2]:{fmt}}"

    rows = [
        ("single analysis with its JSON (µs)", f"{med(singles):.0f}", ""),
        (f"solver floor: {n_solves} bare Clarabel solves (µs)", f"{med(floors):.0f}", ""),
        (f"single / floor, median of {rounds} rounds", f"{med(ratios):.2f}", "≤ 3"),
        ("  its quartiles over the rounds", quartiles(ratios, ".2f"), ""),
        ("  with the array stages free (the bound of any kernel)", f"{med(bounds):.2f}", ""),
        ("  and the L4/L5 stage's Python too (bare solves left)", f"{med(solves_left):.2f}", ""),
        ("strength + summary, share of single (%)", f"{100 * med(shares):.1f}", "≤ 10"),
        ("  its quartiles over the rounds", quartiles([100 * s for s in shares], ".1f"), ""),
        ("batch of 1000, one core (tasks/s)", f"{med(rates):.0f}", "not slower"),
    ]
    w = max(len(r[0]) for r in rows)
    print(f"{'measure':<{w}}  {'value':>11}  target")
    for name, value, target in rows:
        print(f"{name:<{w}}  {value:>11}  {target}")


if __name__ == "__main__":
    main()

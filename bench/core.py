"""In-process benchmark of the core: single analysis against the solver floor, batches.

    python -m bench.core            # prints a table; --quick for a short run

Ratios are measured in the same run, so a loaded machine moves both sides together.

The batch rows time what ``POST /v1/analyses:batch`` runs, from the parsed JSON items to
the response body's bytes: ``app.routes.analyses.batch_chunk`` (the batch job,
``ssp_core.analyze_items``, and its JSON encoder) and ``batch_body``, in this process or
over the worker pool (``ParallelAnalyzer.map_chunks``) as the service does. Their solver
floor is that of the same items: every Clarabel solve their analysis performs, replayed
bare, per item.
"""

from __future__ import annotations

import argparse
import functools
import gc
import statistics
import time
from collections.abc import Callable
from typing import Any

import ssp_core
from app.routes import analyses
from ssp_core import ParallelAnalyzer, Task, analyze, encode
from ssp_core.lowback import schultz

from .tasks import FLOOR_LIFT, random_valid_tasks
from .timing import median_s


def _median_us(fn: Callable[[], object], repeats: int) -> float:
    return median_s(fn, repeats) * 1e6


def traced_solves(run: Callable[[], object]) -> list[tuple[Any, Any]]:
    """Each Clarabel solve ``run`` performs, as a prebuilt solver and its b (to replay)."""
    progs = schultz._programs()
    programs = (progs.min_sigma, progs.min_c, progs.unique)
    for prog in programs:
        prog.trace = []
    run()
    replay = []
    for prog in programs:
        for p in prog.trace or []:
            replay.append(prog.bare_solver(p))
        prog.trace = None
    return replay


def replay_solves(replay: list[tuple[Any, Any]]) -> Callable[[], None]:
    def bare() -> None:
        for solver, b in replay:
            solver.update(b=b)
            solver.solve()

    return bare


def solver_floor_us(task: Task, repeats: int) -> tuple[float, int]:
    """Median time of the bare Clarabel solves one analysis of ``task`` performs.

    The analysis is traced once to record each solve's parameters; each solve is then
    replayed on its own prebuilt solver (same matrices and sizes) as update(b) + solve().
    """
    replay = traced_solves(lambda: analyze(task))
    return _median_us(replay_solves(replay), repeats), len(replay)


def batch_floor_us(items: list[dict], repeats: int = 3) -> float:
    """The solver floor of a batch per item: every solve of the items' analysis replayed
    bare (median of ``repeats``), over the number of items."""
    replay = traced_solves(lambda: ssp_core.analyze_items(items))
    return _median_us(replay_solves(replay), repeats) / len(items)


def service_batch(items: list[dict], analyzer: ParallelAnalyzer | None = None) -> bytes:
    """The batch route's work on parsed JSON items (fields absent), as the service runs
    it: here, or over the pool (app.compute.run_chunks picks which)."""
    fn = functools.partial(analyses.batch_chunk, None)
    parts = fn(0, items) if analyzer is None else analyzer.map_chunks(fn, items)
    body, _ = analyses.batch_body(parts)
    return body


def batch_rate(tasks: list[dict], analyzer: ParallelAnalyzer | None = None) -> float:
    """Tasks per second from their JSON form (as a batch request brings them) to the
    response body."""
    gc.collect()
    t0 = time.perf_counter()
    service_batch(tasks, analyzer)
    return len(tasks) / (time.perf_counter() - t0)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="fewer repeats and a 2 000-task batch")
    args = ap.parse_args()
    repeats = 300 if args.quick else 2000
    task = Task.from_dict(FLOOR_LIFT)

    # Interleave the two in short rounds and take the ratio within each round: this
    # machine's speed drifts by half over seconds (a shared host), so only measurements
    # a few tens of milliseconds apart are comparable.
    rounds = 5 if args.quick else 10
    singles, floors, ratios = [], [], []
    n_solves = 0
    for _ in range(rounds):
        # as the service answers: the analysis and its JSON shape
        s_us = _median_us(lambda: encode.analysis(analyze(task)), repeats // rounds)
        f_us, n_solves = solver_floor_us(task, repeats // rounds)
        singles.append(s_us)
        floors.append(f_us)
        ratios.append(s_us / f_us)
    single, floor = statistics.median(singles), statistics.median(floors)
    ratio = statistics.median(ratios)
    q = statistics.quantiles(ratios, n=4, method="inclusive")

    sizes = [100, 1000] if args.quick else [100, 1000, 10000]
    pool_n = 2000 if args.quick else 10000
    pool = random_valid_tasks(max(*sizes, pool_n))
    rates = {n: batch_rate(pool[:n]) for n in sizes}
    # the batch path against its own floor, interleaved in rounds as the single's
    per_item, batch_floors, batch_ratios = [], [], []
    sample = pool[:1000]
    for _ in range(3 if args.quick else 5):
        b_us = 1e6 / batch_rate(sample)
        f_us = batch_floor_us(sample)
        per_item.append(b_us)
        batch_floors.append(f_us)
        batch_ratios.append(b_us / f_us)
    with ParallelAnalyzer(2) as par:
        service_batch(pool[:400], par)  # the first chunks of each worker warm its caches
        both = batch_rate(pool[:pool_n], par)

    rows = [
        ("single analysis, median (µs)", f"{single:.0f}", "≤ 1500"),
        (f"solver floor: {n_solves} bare Clarabel solves (µs)", f"{floor:.0f}", ""),
        (f"single / floor, median of {rounds} rounds", f"{ratio:.2f}", "≤ 3"),
        ("  its quartiles over the rounds", f"{q[0]:.2f}–{q[2]:.2f}", ""),
        *[(f"batch {n}, one core (tasks/s)", f"{rates[n]:.0f}", "≥ 1000") for n in sizes],
        ("batch 1000, per item (µs)", f"{statistics.median(per_item):.0f}", ""),
        ("  its solver floor per item (µs)", f"{statistics.median(batch_floors):.0f}", ""),
        (
            f"batch / floor per item, median of {len(batch_ratios)} rounds",
            f"{statistics.median(batch_ratios):.2f}",
            "≤ 2",
        ),
        (f"batch {pool_n}, two processes (tasks/s)", f"{both:.0f}", "≥ 1800"),
    ]
    w = max(len(r[0]) for r in rows)
    print(f"{'measure':<{w}}  {'value':>8}  target")
    for name, value, target in rows:
        print(f"{name:<{w}}  {value:>8}  {target}")
    per_task_us = {n: 1e6 / rates[n] for n in sizes}
    print("per-task cost by batch size (µs):", {n: round(v) for n, v in per_task_us.items()})


if __name__ == "__main__":
    main()

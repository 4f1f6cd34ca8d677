"""``ssp batch`` at scale: Parquet tasks through Dask on 2 workers against one core in process.

    python -m bench.interop            200 000 tasks (and 50 000 for the memory comparison)
    python -m bench.interop --quick    20 000 and 5 000

Each size is written as a Parquet file of varied tasks (row groups of the partition
size), then analysed (1) in this process, one core (``scale.run_local``), and (2) by
``ssp batch``'s Dask path on a LocalCluster of 2 single-thread worker processes. The
worker memory is each worker's peak resident set (psutil, sampled by the worker every
0.1 s while it runs). Prints a Markdown table.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

import numpy as np

from ssp_core.interop import scale, tables


def tasks(n: int, seed: int = 7) -> list[dict[str, Any]]:
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        arm = lambda: {  # noqa: E731
            "upper_arm": {
                "vertical_deg": float(rng.uniform(-80, 0)),
                "horizontal_deg": float(rng.uniform(30, 100)),
            },
            "forearm": {
                "vertical_deg": float(rng.uniform(-60, 20)),
                "horizontal_deg": float(rng.uniform(60, 120)),
            },
        }
        legs = {"upper_leg_deg": float(rng.uniform(90, 130)), "lower_leg_deg": 90.0}
        load = {
            "magnitude_n": float(rng.uniform(0, 150)),
            "vertical_deg": -90.0,
            "horizontal_deg": 90.0,
        }
        out.append(
            {
                "subject": {
                    "sex": "male" if rng.random() < 0.5 else "female",
                    "percentile": float(rng.uniform(5, 95)),
                },
                "posture": {
                    "trunk": {
                        "flexion_deg": float(rng.uniform(30, 90)),
                        "lateral_bend_deg": float(rng.uniform(-10, 10)),
                        "axial_rotation_deg": float(rng.uniform(-20, 20)),
                    },
                    "right": {**arm(), **legs},
                    "left": {**arm(), **legs},
                },
                "hand_loads": {"right": load, "left": load},
            }
        )
    return out


def _start_sampler(dask_worker: Any) -> None:
    import psutil

    proc = psutil.Process()
    state = {"peak": proc.memory_info().rss}

    def loop() -> None:
        while True:
            state["peak"] = max(state["peak"], proc.memory_info().rss)
            time.sleep(0.1)

    threading.Thread(target=loop, daemon=True).start()
    # on the worker object (client.run passes it as dask_worker): this module runs as
    # __main__, whose functions Dask ships by value, each call with a fresh namespace
    dask_worker._ssp_rss = state  # type: ignore[attr-defined]


def _reset(dask_worker: Any) -> None:
    import psutil

    dask_worker._ssp_rss["peak"] = psutil.Process().memory_info().rss  # type: ignore[attr-defined]


def _peak(dask_worker: Any) -> int:
    return int(dask_worker._ssp_rss["peak"])  # type: ignore[attr-defined]


def _write(path: Path, n: int, partition: int) -> None:
    """n tasks as Parquet, a row group per partition, written a partition at a time."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    writer = None
    for start in range(0, n, partition):
        rows = [tables.flatten(t) for t in tasks(min(partition, n - start), seed=start)]
        table = pa.table({name: [r[name] for r in rows] for name in rows[0]})
        if writer is None:
            writer = pq.ParquetWriter(path, table.schema)
        writer.write_table(table, row_group_size=partition)
    if writer is not None:
        writer.close()


def run(sizes: list[int], workers: int, partition: int) -> list[dict[str, Any]]:
    rows = []
    with tempfile.TemporaryDirectory() as d, scale.client(workers) as c:
        c.run(_start_sampler)
        c.submit(tables.analyze_records, tasks(10), pure=False).result()  # warm the workers
        tables.analyze_records(tasks(10))  # and this process
        for n in sizes:
            inp = Path(d) / f"in-{n}.parquet"
            _write(inp, n, partition)
            t0 = time.perf_counter()
            scale.run_local(inp, Path(d) / "local.parquet", partition=partition)
            local_s = time.perf_counter() - t0
            c.run(_reset)
            t0 = time.perf_counter()
            scale.run_dask(inp, Path(d) / "dask.parquet", c, partition=partition)
            dask_s = time.perf_counter() - t0
            peaks = c.run(_peak)
            rows.append(
                {
                    "tasks": n,
                    "in_process_per_s": n / local_s,
                    "dask_per_s": n / dask_s,
                    "speedup": local_s / dask_s,
                    "worker_peak_rss_mib": max(peaks.values()) / 2**20,
                }
            )
            os.remove(inp)
    return rows


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--quick", action="store_true")
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--partition", type=int, default=scale.PARTITION)
    args = p.parse_args()
    sizes = [5_000, 20_000] if args.quick else [50_000, 200_000]
    rows = run(sizes, args.workers, args.partition)
    print(
        f"| tasks | in process (1 core), tasks/s | Dask ({args.workers} workers), tasks/s "
        "| speed-up | worker peak RSS, MiB |"
    )
    print("|---:|---:|---:|---:|---:|")
    for r in rows:
        print(
            f"| {r['tasks']} | {r['in_process_per_s']:.0f} | {r['dask_per_s']:.0f} | "
            f"{r['speedup']:.2f} | {r['worker_peak_rss_mib']:.0f} |"
        )


if __name__ == "__main__":
    main()

"""``ssp batch`` itself, both ways on the same input: ``--in-process`` against
``--workers 2``, each run the whole command in a fresh process (imports, cluster start
and teardown included), as a user runs it.

    python -m bench.batch_cli                        20 000 Parquet tasks, row groups of 5 000
    python -m bench.batch_cli --tasks 40000 --pairs 2
    python -m bench.batch_cli --tasks 10000 --input csv --output csv

The runs alternate (in process, Dask, Dask, in process, ...) so that a drift of the
machine's load moves both sides alike; the speed-up is the ratio of the two modes'
median wall times. On a machine shared with other work the wall times say more about
the others than about the code, so each run also prints:

- the load average before it, and how many of the machine's cores were busy during it
  (all processes, from /proc/stat), against the cores this run's processes used;
- the CPU seconds of each process of the run (the client, the workers' server, each
  worker; psutil, sampled every 50 ms), which do not depend on the load;
- on Dask, the workers' timeline (bench/batch_trace.py): when the first partition
  started, when the last ended, each worker's CPU seconds in its partitions.

From these the serial part is read off (Amdahl): what the run does before the first
partition starts and after the last ends, and what the client does meanwhile; and
:func:`quiet_estimate` gives what each run's wall time would be on a quiet 2-core
machine, with the speed-up of those estimates.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import orjson
import psutil

from ssp_core.interop import tables

from .interop import _write, tasks

MODES = {"in-process": ["--in-process"], "workers-2": ["--workers", "2"]}
CODE = "import sys\nfrom bench.batch_trace import main\nsys.exit(main(sys.argv[1:]))"


def _busy_jiffies() -> tuple[int, int]:
    """(busy, all) CPU jiffies of the whole machine so far (Linux; zeros elsewhere)."""
    try:
        fields = [int(x) for x in Path("/proc/stat").read_text().split("\n")[0].split()[1:]]
    except OSError:
        return 0, 0
    idle = fields[3] + fields[4]
    return sum(fields[:8]) - idle, sum(fields[:8])


def _role(p: psutil.Process, client: int, servers: set[int]) -> str:
    try:
        cmd, parent = " ".join(p.cmdline()), p.ppid()
    except psutil.Error:
        return "?"
    if p.pid == client:
        return "client"
    if parent in servers:
        return f"worker {p.pid}"
    if "forkserver import main" in cmd:
        servers.add(p.pid)
        return "workers' server"
    if "resource_tracker" in cmd:
        return "resource tracker"
    return f"other {p.pid}"


def run(inp: Path, out: Path, mode: str, trace: Path) -> dict[str, Any]:
    """One ``ssp batch`` in a fresh interpreter: wall seconds and CPU seconds by process
    (each process's CPU seconds sampled over time)."""
    argv = [sys.executable, "-c", CODE, "batch", str(inp), "-o", str(out), "-q", *MODES[mode]]
    trace.unlink(missing_ok=True)
    env = {**os.environ, "SSP_BENCH_TRACE": str(trace)}
    b0, a0 = _busy_jiffies()
    t0 = time.time()
    proc = subprocess.Popen(argv, stderr=subprocess.DEVNULL, env=env)
    root = psutil.Process(proc.pid)
    samples: dict[int, list[tuple[float, float]]] = {}
    roles: dict[int, str] = {}
    servers: set[int] = set()
    while proc.poll() is None:
        try:
            procs = [root, *root.children(recursive=True)]
        except psutil.Error:
            procs = []
        for p in sorted(procs, key=lambda p: p.pid):
            try:
                t = p.cpu_times()
                samples.setdefault(p.pid, []).append((time.time() - t0, t.user + t.system))
                if p.pid not in roles:
                    roles[p.pid] = _role(p, proc.pid, servers)
            except psutil.Error:
                pass
        time.sleep(0.05)
    wall = time.time() - t0
    b1, a1 = _busy_jiffies()
    if proc.returncode != 0:
        raise SystemExit(f"ssp batch failed ({proc.returncode}): {' '.join(argv)}")
    lines = trace.read_bytes().splitlines() if trace.exists() else []
    cores = (os.cpu_count() or 1) * (b1 - b0) / max(1, a1 - a0)
    spans = [orjson.loads(line) for line in lines]
    named = {roles.get(pid, "?"): v for pid, v in samples.items()}
    return {"wall_s": wall, "samples": named, "spans": spans, "t0": t0, "machine_cores": cores}


def _cpu_until(samples: list[tuple[float, float]], t: float) -> float:
    """A process's CPU seconds at time ``t`` of the run (its last sample before)."""
    before = [c for s, c in samples if s <= t]
    return before[-1] if before else 0.0


def quiet_estimate(r: dict[str, Any], cores: int = 2) -> float:
    """The run's wall seconds on a quiet machine of ``cores`` cores, from its CPU seconds:
    in process, all of them (one process, one core); on Dask, the start (the longer of
    the client's and the workers' server's CPU before the first partition, plus a
    worker's own start), the partitions (the busiest worker, or all the work of that
    time shared among the cores if that is longer) and the client's CPU after the last."""
    total = {k: v[-1][1] for k, v in r["samples"].items()}
    if not r["spans"]:
        return sum(total.values())
    first = min(s["start"] for s in r["spans"]) - r["t0"]
    last = max(s["end"] for s in r["spans"]) - r["t0"]
    before = {k: _cpu_until(v, first) for k, v in r["samples"].items()}
    until = {k: _cpu_until(v, last) - before[k] for k, v in r["samples"].items()}
    workers = [k for k in total if k.startswith("worker ")]
    start = max(before.get("client", 0.0), before.get("workers' server", 0.0)) + max(
        (before[k] for k in workers), default=0.0
    )
    during = max(max(until[k] for k in workers), sum(until.values()) / cores)
    after = total.get("client", 0.0) - _cpu_until(r["samples"].get("client", [(0, 0)]), last)
    return start + during + after


def _report(mode: str, r: dict[str, Any], load: float) -> None:
    total = {k: v[-1][1] for k, v in r["samples"].items()}
    ours = sum(total.values())
    print(
        f"  {mode:<10} {r['wall_s']:6.2f} s  load before {load:.2f}; machine busy "
        f"{r['machine_cores']:.2f} cores, this run {ours / r['wall_s']:.2f} "
        f"({ours:.1f} CPU s)",
        flush=True,
    )
    spans = r["spans"]
    if not spans:
        cpu = ", ".join(f"{k} {v:.2f}" for k, v in sorted(total.items()) if v >= 0.01)
        print(f"      CPU s: {cpu}; on a quiet machine: {quiet_estimate(r):.2f} s")
        return
    first = min(s["start"] for s in spans) - r["t0"]
    last = max(s["end"] for s in spans) - r["t0"]
    print(
        f"      first partition at {first:.2f} s, last ended {last:.2f} s; CPU s of each "
        "process before the first / until the last / after:"
    )
    for k, v in sorted(r["samples"].items()):
        a, b = _cpu_until(v, first), _cpu_until(v, last)
        if v[-1][1] >= 0.01:
            print(f"        {k:<16} {a:6.2f} {b - a:6.2f} {v[-1][1] - b:6.2f}")
    per: dict[int, list[dict[str, Any]]] = {}
    for s in spans:
        per.setdefault(s["pid"], []).append(s)
    for pid, v in sorted(per.items()):
        print(
            f"        worker {pid}: {len(v)} partitions, {sum(s['tasks'] for s in v)} tasks, "
            f"{sum(s['end'] - s['start'] for s in v):.2f} s in them, "
            f"{sum(s['cpu_s'] for s in v):.2f} CPU s in them, ended "
            f"{max(s['end'] for s in v) - r['t0']:.2f} s"
        )
    print(f"      on a quiet 2-core machine (from the CPU seconds): {quiet_estimate(r):.2f} s")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--tasks", type=int, default=20_000)
    ap.add_argument("--partition", type=int, default=5_000, help="rows per row group")
    ap.add_argument("--pairs", type=int, default=1, help="(in process, Dask) pairs, mirrored")
    ap.add_argument("--input", choices=("parquet", "csv", "jsonl"), default="parquet")
    ap.add_argument("--output", choices=("parquet", "csv", "jsonl"), default="parquet")
    args = ap.parse_args()
    times: dict[str, list[float]] = {m: [] for m in MODES}
    quiet: dict[str, list[float]] = {m: [] for m in MODES}
    order = ["in-process", "workers-2", "workers-2", "in-process"] * args.pairs
    with tempfile.TemporaryDirectory() as d:
        inp = Path(d) / f"in.{args.input}"
        if args.input == "parquet":
            _write(inp, args.tasks, args.partition)
        else:
            tables.write_tasks(inp, tasks(args.tasks))
        print(
            f"{args.tasks} tasks ({args.input}, row groups of {args.partition}) -> "
            f"{args.output}; nproc {os.cpu_count()}"
        )
        outs: dict[str, bytes] = {}
        for mode in order:
            load = os.getloadavg()[0]
            out = Path(d) / f"{mode}.{args.output}"
            r = run(inp, out, mode, Path(d) / "trace.jsonl")
            outs[mode] = out.read_bytes()
            times[mode].append(r["wall_s"])
            quiet[mode].append(quiet_estimate(r))
            _report(mode, r, load)
        same = outs["in-process"] == outs["workers-2"]
    local, dask = (statistics.median(times[m]) for m in MODES)
    print(f"speed-up, workers-2 over in-process (medians): {local / dask:.2f}")
    local, dask = (statistics.median(quiet[m]) for m in MODES)
    print(
        f"on a quiet 2-core machine, from the CPU seconds (medians): in process {local:.2f} s, "
        f"workers-2 {dask:.2f} s, speed-up {local / dask:.2f}"
    )
    print(f"outputs byte-identical: {same}")


if __name__ == "__main__":
    main()

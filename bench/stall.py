"""Single-request latency while a large batch is being computed on the same worker.

    .venv/bin/python -m bench.stall            # 10 000-item batch, 1 and 2 uvicorn workers
    .venv/bin/python -m bench.stall --quick    # a smoke run: 2 000 items, shorter phases

For each worker count it starts the service (``python -m app``, as bench.http does:
SSP_LOG_LEVEL=warning, SSP_BATCH_PROCESSES=--batch-processes, default 0 = the service's
default; SSP_KEEP_ALIVE_S=75 unless set) on a free loopback port, waits for every
worker's /readyz, warms up (singles, and a small pooled batch on every worker), then
measures a steady stream of single ``POST /v1/analyses`` (FLOOR_LIFT) on one keep-alive
connection, one request at a time with ``--gap-ms`` between an answer and the next:

1. idle: ``--idle-requests`` singles (at most ``--idle-s`` s) with nothing else running;
2. during: the same stream while one ``POST /v1/analyses:batch`` of ``--batch-items``
   random valid tasks is in flight on a second connection, which is opened (and
   reopened, a bounded number of times) until the same uvicorn worker as the singles'
   connection has accepted it: the case where a batch could hold that worker's compute
   slot. The singles sent from when the batch's body has been sent until its response
   has been read count (one sent before the end and answered after it too: a stalled
   single is the point). Bounded by the batch's end and ``--max-s``.

The table gives, per phase, the count of singles, their median, p99 (nearest rank) and
maximum latency, how many cores other processes of the machine kept busy meanwhile (on a
shared machine, the noise under the tail), the batch's end-to-end time, and
p99(during)/p99(idle). Latency is
measured in this process from the request's first byte sent to the response read
whole; the client shares the machine's cores with the service, as a colocated client
would. Only loopback traffic; every wait is bounded. The server is stopped at the end,
also on Ctrl-C, SIGTERM or an error.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import threading
import time
from dataclasses import dataclass, field
from http.client import HTTPConnection
from pathlib import Path
from typing import Any

import orjson

from . import proc
from .http import CpuWatch, Server, running, warm_batches
from .tasks import FLOOR_LIFT, random_valid_tasks

HOST = proc.HOST
JSON = {"Content-Type": "application/json"}


def log(msg: str) -> None:
    print(f"[bench.stall] {msg}", file=sys.stderr, flush=True)


def nearest_rank(sorted_values: list[float], p: float) -> float:
    """The p-th percentile by nearest rank (the smallest value with at least p% at or
    below it); NaN for no values."""
    if not sorted_values:
        return math.nan
    rank = max(1, math.ceil(p / 100 * len(sorted_values)))
    return sorted_values[rank - 1]


@dataclass
class Phase:
    latencies_s: list[float] = field(default_factory=list)
    non200: int = 0
    other_cores: float = math.nan  # other processes' CPU meanwhile: the machine's noise
    sent_at_s: list[float] = field(default_factory=list)  # from the phase's start

    def figures(self) -> dict[str, Any]:
        xs = sorted(self.latencies_s)
        return {
            "n": len(xs),
            "median_ms": nearest_rank(xs, 50) * 1e3,
            "p99_ms": nearest_rank(xs, 99) * 1e3,
            "max_ms": (xs[-1] if xs else math.nan) * 1e3,
            "non200": self.non200,
            "other_cores": self.other_cores,
            # the slowest three: when in the phase they were sent, how long they took
            "slowest": sorted(
                (
                    (round(t, 3), round(x * 1e3, 1))
                    for t, x in zip(self.sent_at_s, self.latencies_s, strict=True)
                ),
                key=lambda tx: -tx[1],
            )[:3],
        }


def owner(server: Server, conn: HTTPConnection, tries: int = 50) -> int | None:
    """The worker that accepted ``conn`` (connected): a moment may pass before it has."""
    assert conn.sock is not None
    port = conn.sock.getsockname()[1]
    for _ in range(tries):
        pid = proc.socket_owner(server.port, port, server.worker_pids)
        if pid is not None:
            return pid
        time.sleep(0.01)
    return None


def connect_to(server: Server, worker: int | None, tries: int = 200) -> HTTPConnection:
    """A connection accepted by ``worker`` (any worker if None or only one)."""
    for _ in range(tries):
        conn = HTTPConnection(HOST, server.port, timeout=300)
        conn.connect()
        if worker is None or len(server.worker_pids) == 1 or owner(server, conn) == worker:
            return conn
        conn.close()
    raise RuntimeError(f"no connection reached worker {worker} in {tries} tries")


def single(conn: HTTPConnection, body: bytes) -> tuple[float, int]:
    """One single analysis on ``conn``: (seconds to the whole response, status)."""
    t0 = time.perf_counter()
    conn.request("POST", "/v1/analyses", body=body, headers=JSON)
    resp = conn.getresponse()
    resp.read()
    return time.perf_counter() - t0, resp.status


def stream(
    conn: HTTPConnection,
    body: bytes,
    phase: Phase,
    gap_s: float,
    until: threading.Event,
    max_requests: int,
    max_s: float,
) -> None:
    """Singles one after another until ``until`` is set, ``max_requests`` or ``max_s``."""
    start = time.monotonic()
    end = start + max_s
    while not until.is_set() and len(phase.latencies_s) < max_requests:
        sent_s = time.monotonic()
        if sent_s > end:
            break
        seconds, status = single(conn, body)  # counts if sent before the end
        if status == 200:
            phase.latencies_s.append(seconds)
            phase.sent_at_s.append(sent_s - start)
        else:
            phase.non200 += 1
        time.sleep(gap_s)


@dataclass
class BatchResult:
    seconds: float = math.nan
    status: int = 0
    content: bytes = b""


def send_batch(
    conn: HTTPConnection,
    body: bytes,
    sent: threading.Event,
    done: threading.Event,
    out: BatchResult,
) -> None:
    try:
        t0 = time.perf_counter()
        conn.putrequest("POST", "/v1/analyses:batch")
        conn.putheader("Content-Type", "application/json")
        conn.putheader("Content-Length", str(len(body)))
        conn.endheaders()
        conn.send(body)
        sent.set()
        resp = conn.getresponse()
        out.content = resp.read()
        out.seconds = time.perf_counter() - t0
        out.status = resp.status
    finally:  # parsed later: tens of MiB parsed here would hold this process's GIL, and
        # the singles' thread with it
        sent.set()
        done.set()


def measure(
    workers: int, args: argparse.Namespace, batch_body: bytes, n_items: int, warm_body: bytes
) -> dict[str, Any]:
    # the singles' connection idles while the batch's is being placed on its worker: held
    # open past the default 5 s
    os.environ.setdefault("SSP_KEEP_ALIVE_S", "75")
    server = Server(batch_processes=args.batch_processes, workers=workers)
    body = orjson.dumps(FLOOR_LIFT)
    with running(server):
        log(f"{workers} worker(s), port {server.port}; waiting for /readyz")
        server.wait_ready()
        worker_pids = list(server.worker_pids)
        assert server.proc is not None
        pgid = server.proc.pid
        log(f"workers {worker_pids}; warming up")
        warm_batches(server, warm_body)
        conn = connect_to(server, None)
        target = owner(server, conn) if workers > 1 else worker_pids[0]
        for _ in range(50):
            single(conn, body)
        pools = {w: len(proc.pool_processes(w)) for w in worker_pids}

        log(f"idle: {args.idle_requests} singles on worker {target}")
        idle = Phase()
        with CpuWatch(pgid) as watch:
            stream(
                conn,
                body,
                idle,
                args.gap_ms / 1e3,
                threading.Event(),
                args.idle_requests,
                args.idle_s,
            )
        idle.other_cores = watch.other_cores

        log(f"during a {n_items}-item batch on the same worker")
        bconn = connect_to(server, target)
        sent, done, result = threading.Event(), threading.Event(), BatchResult()
        sender = threading.Thread(target=send_batch, args=(bconn, batch_body, sent, done, result))
        sender.start()
        assert sent.wait(60)
        during = Phase()
        with CpuWatch(pgid) as watch:
            stream(conn, body, during, args.gap_ms / 1e3, done, 10**6, args.max_s)
        during.other_cores = watch.other_cores
        sender.join(args.max_s + 300)
        bconn.close()
        conn.close()
        items = len(orjson.loads(result.content)["items"]) if result.status == 200 else 0
        if result.status != 200 or items != n_items:
            raise RuntimeError(f"the batch got {result.status} with {items} items")
    return {
        "workers": workers,
        "pool_processes": pools,
        "idle": idle.figures(),
        "during": during.figures(),
        "batch_s": result.seconds,
    }


def print_table(runs: list[dict[str, Any]]) -> None:
    head = [
        "workers",
        "pool/worker",
        "phase",
        "n",
        "median ms",
        "p99 ms",
        "max ms",
        "non-200",
        "other CPU",
        "batch s",
        "p99 ratio",
    ]
    lines = [head]
    for r in runs:
        pool = "/".join(str(v) for v in r["pool_processes"].values())
        ratio = r["during"]["p99_ms"] / r["idle"]["p99_ms"]
        for phase in ("idle", "during"):
            f = r[phase]
            lines.append(
                [
                    str(r["workers"]),
                    pool,
                    phase,
                    str(f["n"]),
                    f"{f['median_ms']:.2f}",
                    f"{f['p99_ms']:.2f}",
                    f"{f['max_ms']:.2f}",
                    str(f["non200"]),
                    f"{f['other_cores']:.2f}",
                    f"{r['batch_s']:.2f}" if phase == "during" else "",
                    f"{ratio:.1f}" if phase == "during" else "",
                ]
            )
    widths = [max(len(line[i]) for line in lines) for i in range(len(head))]
    for k, line in enumerate(lines):
        print(
            "  ".join(
                c.rjust(w) if i >= 3 else c.ljust(w)
                for i, (c, w) in enumerate(zip(line, widths, strict=True))
            )
        )
        if k == 0:
            print("  ".join("-" * w for w in widths))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m bench.stall", description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="2 000 items, 100 idle singles")
    ap.add_argument(
        "--workers",
        type=int,
        nargs="+",
        default=[1, 2],
        help="uvicorn worker counts to run (default 1 2)",
    )
    ap.add_argument(
        "--batch-processes",
        type=int,
        default=0,
        help="SSP_BATCH_PROCESSES of the server (default 0, the service's default)",
    )
    ap.add_argument(
        "--batch-items",
        type=int,
        default=None,
        help="tasks in the batch (default 10 000, --quick 2 000)",
    )
    ap.add_argument(
        "--idle-requests",
        type=int,
        default=None,
        help="singles in the idle phase (default 400, --quick 100)",
    )
    ap.add_argument("--idle-s", type=float, default=30.0, help="longest idle phase, s")
    ap.add_argument("--max-s", type=float, default=120.0, help="longest 'during' phase, s")
    ap.add_argument(
        "--gap-ms",
        type=float,
        default=10.0,
        help="pause between an answer and the next single, ms (default 10)",
    )
    ap.add_argument("--json", type=Path, default=None, help="also write the figures here")
    args = ap.parse_args(argv)
    n_items = args.batch_items or (2000 if args.quick else 10_000)
    args.idle_requests = args.idle_requests or (100 if args.quick else 400)

    log(f"making {n_items} random valid tasks")
    tasks = random_valid_tasks(n_items)
    batch_body = orjson.dumps({"items": tasks})
    warm_body = orjson.dumps({"items": tasks[:600]})
    runs = [measure(w, args, batch_body, n_items, warm_body) for w in args.workers]
    print(
        f"ssp stall benchmark: singles on one connection (gap {args.gap_ms:g} ms) idle and "
        f"during a {n_items}-item batch on the same worker; "
        f"SSP_BATCH_PROCESSES={args.batch_processes}; load average "
        + " ".join(Path("/proc/loadavg").read_text().split()[:3])
    )
    print_table(runs)
    for r in runs:
        slowest = ", ".join(f"{ms:g} ms at +{t:g} s" for t, ms in r["during"]["slowest"])
        print(f"{r['workers']} worker(s), slowest singles during the batch: {slowest}")
    if args.json is not None:
        args.json.write_text(json.dumps(runs, indent=1))
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except KeyboardInterrupt:
        log("interrupted; the server was stopped")
        sys.exit(130)

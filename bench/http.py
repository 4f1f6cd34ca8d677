"""HTTP benchmark of the service: single-request latency, throughput, one large batch.

    .venv/bin/python -m bench.http                 # the full run (about 1.5 min), a table
    .venv/bin/python -m bench.http --quick         # a smoke run (short phases, 2 000 items)
    .venv/bin/python -m bench.http --strict        # exit 1 when a target is missed

It starts the service (``python -m app``) as a subprocess on a free loopback port with
SSP_WORKERS=2, SSP_LOG_LEVEL=warning and SSP_BATCH_PROCESSES=--batch-processes, waits
until every worker has answered /readyz, warms up (wrk, and a small batch on every
worker so that each pool has loaded what a batch needs), then measures:

1. ``POST /v1/analyses`` with the FLOOR_LIFT body, driven by ``wrk`` (Debian's package;
   ``apt-get install -y wrk``) with ``bench/post.lua``: one connection for
   ``--duration`` s (median and p99 latency); ``GET /livez`` the same way, the floor
   of the machine and the HTTP stack with no computation; then 32 connections on 2
   threads for twice that (requests/s, p99 against the median, non-2xx responses and
   socket errors);
2. ``POST /v1/analyses:batch`` with ``--batch-items`` random valid tasks through httpx,
   end to end (the whole response read), full results and with ``?fields=``; the peak
   resident memory (VmHWM) of the worker that served it and of its batch processes.

The targets are judged on wrk's own percentiles, which include its correction for
coordinated omission (a stall counts once for every request that would have been sent
at the average rate meanwhile). Alongside: the per-request percentiles (that correction
undone), the service's own request-duration histogram (/metrics, summed over workers),
how much CPU other processes took during each phase, and how much of a 2 s spin on one
core the machine stole: on a shared machine these, not the code, set the tail.

The load generator shares the machine's cores with the service, as a colocated client
would. Only loopback traffic; every wait is bounded. The server is stopped at the end,
also on Ctrl-C, SIGTERM or an error.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from http.client import HTTPConnection
from pathlib import Path
from typing import Any

import httpx
import orjson

from . import proc
from .tasks import FLOOR_LIFT, random_valid_tasks

ROOT = Path(__file__).resolve().parent.parent
LUA = Path(__file__).resolve().parent / "post.lua"
HOST = proc.HOST
FIELDS = "low_back.l5s1.compression_n,balance.status"
MIB = 1024 * 1024


def log(msg: str, prefix: str = "bench.http") -> None:
    print(f"[{prefix}] {msg}", file=sys.stderr, flush=True)


class CpuWatch:
    """How many cores processes other than this benchmark's were busy, on average, over
    a phase: the machine's busy time less the server's, wrk's and this process's."""

    def __init__(self, pgid: int) -> None:
        self.pgid = pgid

    def _ours(self) -> float:
        t = os.times()
        server = sum(proc.cpu_seconds(p) for p in proc.group_members(self.pgid))
        return server + t.user + t.system + t.children_user + t.children_system

    def __enter__(self) -> CpuWatch:
        self.t0, self.busy0, self.ours0 = time.monotonic(), proc.machine_cpu()[0], self._ours()
        return self

    def __exit__(self, *exc: object) -> None:
        elapsed = time.monotonic() - self.t0
        busy = proc.machine_cpu()[0] - self.busy0
        self.ours_cores = (self._ours() - self.ours0) / elapsed
        self.other_cores = max(0.0, busy / elapsed - self.ours_cores)


def scheduling_jitter(seconds: float = 2.0, gap_s: float = 0.005) -> tuple[float, float, int]:
    """Spin one core for ``seconds``: the share of the time lost to stalls over ``gap_s``
    (the process not running: other load on the machine, or the hypervisor), the longest
    stall (s) and their count. A floor under any tail latency measured here."""
    gaps: list[float] = []
    start = last = time.monotonic()
    end = start + seconds
    while last < end:
        now = time.monotonic()
        if now - last > gap_s:
            gaps.append(now - last)
        last = now
    return sum(gaps) / (last - start), max(gaps, default=0.0), len(gaps)


# --- the server -----------------------------------------------------------------------


def _loadavg() -> str:
    return " ".join(Path("/proc/loadavg").read_text().split()[:3])


def server_python() -> str:
    python = ROOT / ".venv" / "bin" / "python"
    return str(python if python.exists() else sys.executable)


@dataclass
class Server:
    batch_processes: int
    workers: int = 2
    port: int = field(default_factory=proc.free_port)
    proc: subprocess.Popen[bytes] | None = None
    log_path: Path | None = None
    worker_pids: list[int] = field(default_factory=list)

    @property
    def base(self) -> str:
        return f"http://{HOST}:{self.port}"

    def start(self) -> None:
        env = dict(os.environ)
        env.update(
            SSP_HOST=HOST,
            SSP_PORT=str(self.port),
            SSP_WORKERS=str(self.workers),
            SSP_LOG_LEVEL="warning",
            SSP_BATCH_PROCESSES=str(self.batch_processes),
        )
        fd, name = tempfile.mkstemp(prefix="ssp-bench-server-", suffix=".log")
        self.log_path = Path(name)
        self.proc = subprocess.Popen(
            [server_python(), "-m", "app"],
            cwd=ROOT,
            env=env,
            stdin=subprocess.DEVNULL,
            stdout=fd,
            stderr=fd,
            start_new_session=True,  # its own process group: stopped as one, spared Ctrl-C
        )
        os.close(fd)

    def log_tail(self, lines: int = 30) -> str:
        if self.log_path is None or not self.log_path.exists():
            return ""
        return "\n".join(self.log_path.read_text(errors="replace").splitlines()[-lines:])

    def _alive(self) -> None:
        assert self.proc is not None
        if self.proc.poll() is not None:
            raise RuntimeError(
                f"the server exited with status {self.proc.returncode}:\n{self.log_tail()}"
            )

    def wait_ready(self, timeout_s: float = 90.0) -> None:
        """Until every worker has answered /readyz 200 on a connection it accepted itself."""
        assert self.proc is not None
        deadline = time.monotonic() + timeout_s
        ready: set[int] = set()
        for _ in range(5000):
            if time.monotonic() > deadline:
                raise RuntimeError(
                    f"not ready after {timeout_s:g} s (ready: {sorted(ready)} of "
                    f"{self.worker_pids}):\n{self.log_tail()}"
                )
            self._alive()
            # one worker: uvicorn serves in the process itself
            one = [self.proc.pid] if self.workers == 1 else []
            self.worker_pids = one or proc.uvicorn_workers(self.proc.pid)
            if len(self.worker_pids) == self.workers and ready >= set(self.worker_pids):
                return
            conn = HTTPConnection(HOST, self.port, timeout=2)
            try:
                conn.request("GET", "/readyz")
                resp = conn.getresponse()
                resp.read()
                if resp.status == 200 and conn.sock is not None:
                    pid = proc.socket_owner(self.port, conn.sock.getsockname()[1], self.worker_pids)
                    if pid is not None:
                        ready.add(pid)
                    continue  # a fresh connection at once: it may reach the other worker
            except OSError:
                pass
            finally:
                conn.close()
            time.sleep(0.1)
        raise RuntimeError(f"readiness polling gave up; ready: {sorted(ready)}")

    def stop(self) -> None:
        if self.proc is None:
            return
        pgid = self.proc.pid
        if self.proc.poll() is None:
            # to uvicorn's supervisor alone, as an orchestrator would: it stops its workers,
            # they their pools (a SIGTERM to the whole group would kill the pool processes
            # and their forkserver under the workers' feet)
            t0 = time.monotonic()
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout=20)
                log(f"server stopped in {time.monotonic() - t0:.1f} s")
            except subprocess.TimeoutExpired:
                log("the server did not stop in 20 s; killing its process group")
                with contextlib.suppress(ProcessLookupError):
                    os.killpg(pgid, signal.SIGKILL)
                with contextlib.suppress(subprocess.TimeoutExpired):
                    self.proc.wait(timeout=5)
        for _ in range(50):  # whatever of the group outlived it (orphaned pool processes)
            left = proc.group_members(pgid)
            if not left:
                break
            for pid in left:
                with contextlib.suppress(ProcessLookupError):
                    os.kill(pid, signal.SIGKILL)
            time.sleep(0.1)
        if self.log_path is not None:
            with contextlib.suppress(OSError):
                self.log_path.unlink()
        self.proc = None


@contextlib.contextmanager
def running(server: Server) -> Iterator[Server]:
    with proc.sigterm_as_interrupt():
        try:
            server.start()
            yield server
        finally:
            server.stop()


METRIC_LINE = re.compile(r"^ssp_http_request_duration_seconds_bucket\{([^}]*)\} (\S+)$")


def latency_buckets(server: Server, route: str = "/v1/analyses") -> dict[float, float]:
    """The service's own request-duration histogram (MetricsMiddleware: from the app's
    first sight of the request to its last byte handed to uvicorn) for 200s of ``POST
    route``, summed over the workers: each keeps its own, so /metrics is read on fresh
    connections until every worker has answered."""
    per_worker: dict[int, dict[float, float]] = {}
    for _ in range(40):
        if set(per_worker) >= set(server.worker_pids):
            break
        conn = HTTPConnection(HOST, server.port, timeout=5)
        try:
            conn.request("GET", "/metrics")
            resp = conn.getresponse()
            text = resp.read().decode()
            if resp.status != 200 or conn.sock is None:
                continue
            pid = proc.socket_owner(server.port, conn.sock.getsockname()[1], server.worker_pids)
        except OSError:
            continue
        finally:
            conn.close()
        if pid is None or pid in per_worker:
            continue
        buckets: dict[float, float] = {}
        for line in text.splitlines():
            m = METRIC_LINE.match(line)
            if not m:
                continue
            labels = dict(re.findall(r'(\w+)="([^"]*)"', m.group(1)))
            if (labels.get("method"), labels.get("route"), labels.get("status")) == (
                "POST",
                route,
                "200",
            ):
                buckets[float(labels["le"])] = float(m.group(2))
        per_worker[pid] = buckets
    total: dict[float, float] = {}
    for buckets in per_worker.values():
        for le, count in buckets.items():
            total[le] = total.get(le, 0.0) + count
    return total


def share_slower(before: dict[float, float], after: dict[float, float], le: float) -> float:
    """The share of the requests between two histogram reads that took longer than ``le``."""
    n = after.get(math.inf, 0.0) - before.get(math.inf, 0.0)
    if n <= 0 or le not in after:
        return math.nan
    return 1.0 - (after[le] - before.get(le, 0.0)) / n


# --- wrk ------------------------------------------------------------------------------


def find_wrk() -> str:
    path = shutil.which("wrk")
    if path is None:
        sys.exit("bench.http needs wrk: apt-get install -y wrk")
    return path


def uncorrected(
    hist: dict[int, int], runtime_us: int, complete: int, connections: int
) -> dict[int, int]:
    """wrk's latency histogram without its correction for coordinated omission.

    At the end of a run wrk adds, for every sample n of at least twice the expected
    interval e (runtime / (requests / connections)), synthetic samples at n - e, n - 2e, …
    above e: what requests sent at the average rate during the stall would have waited.
    Those are its published percentiles. The correction only ever adds below the sample
    that causes it, so it is undone from the top down, giving one sample per response.
    """
    per_connection = complete // connections
    if per_connection <= 0 or not hist:
        return dict(hist)
    e = runtime_us // per_connection
    top = max(hist)
    raw: dict[int, int] = {}
    for n in sorted(hist, reverse=True):
        count = hist[n]
        if e > 0 and n > e:
            m = n + e
            while m <= top:
                count -= raw.get(m, 0)
                m += e
        if count > 0:
            raw[n] = count
    return raw


def percentile(hist: dict[int, int], p: float) -> float:
    """wrk's percentile rule over a histogram {value: count}."""
    total = sum(hist.values())
    if total == 0:
        return math.nan
    rank = math.floor(p / 100 * total + 1)  # C's round(x + 0.5): halves away from zero
    seen = 0
    for value in sorted(hist):
        seen += hist[value]
        if seen >= rank:
            return float(value)
    return float(max(hist))


def run_wrk(
    url: str, body_file: Path | None, threads: int, connections: int, duration_s: float
) -> dict[str, float]:
    """wrk's figures, from post.lua's done() (latencies in µs); GET when no body file."""
    cmd = [
        find_wrk(),
        f"-t{threads}",
        f"-c{connections}",
        f"-d{max(1, round(duration_s))}s",
        "--timeout",
        "5s",
        "-s",
        str(LUA),
        url,
        *(["--", str(body_file)] if body_file is not None else []),
    ]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=duration_s + 60, check=False)
    figures: dict[str, Any] = {}
    hist: dict[int, int] = {}
    for line in done.stdout.splitlines():
        parts = line.split()
        if len(parts) == 3 and parts[0] == "ssp":
            figures[parts[1]] = float(parts[2])
        elif len(parts) == 3 and parts[0] == "ssp_hist":
            hist[int(parts[1])] = int(parts[2])
    if done.returncode != 0 or "requests" not in figures:
        raise RuntimeError(f"wrk failed ({done.returncode}):\n{done.stdout}\n{done.stderr}")
    figures["rps"] = figures["requests"] / (figures["duration_us"] / 1e6)
    raw = uncorrected(hist, int(figures["duration_us"]), int(figures["requests"]), connections)
    for p in (50, 90, 99, 99.9):
        figures[f"raw_p{p}_us"] = percentile(raw, p)
    figures["socket_errors"] = sum(
        figures[f"errors_{k}"] for k in ("connect", "read", "write", "timeout")
    )
    return figures


# --- the batch ------------------------------------------------------------------------


@dataclass
class BatchRun:
    seconds: float
    to_headers_s: float
    response_bytes: int
    results: int
    errors: int
    worker: int | None
    found_by: str
    worker_hwm_mib: float | None
    worker_rss_after_mib: float | None
    pool_hwm_mib: float | None
    other_cores: float


def run_batch(server: Server, body: bytes, n: int, fields: str | None) -> BatchRun:
    url = "/v1/analyses:batch"
    params = {"fields": fields} if fields else None
    cpu_before = {w: proc.cpu_seconds(w) for w in server.worker_pids}
    assert server.proc is not None
    watch = CpuWatch(server.proc.pid)
    with watch, httpx.Client(base_url=server.base, timeout=httpx.Timeout(300.0)) as client:
        headers = {"Content-Type": "application/json"}
        t0 = time.perf_counter()
        with client.stream("POST", url, content=body, params=params, headers=headers) as resp:
            t_headers = time.perf_counter()  # the server has computed the whole answer
            content = resp.read()
        seconds = time.perf_counter() - t0
        worker = None
        stream = resp.extensions.get("network_stream")
        sock = stream.get_extra_info("socket") if stream is not None else None
        if sock is not None:
            with contextlib.suppress(OSError):
                worker = proc.socket_owner(server.port, sock.getsockname()[1], server.worker_pids)
    if resp.status_code != 200:
        raise RuntimeError(f"the batch got {resp.status_code}: {content[:500]!r}")
    found_by = "its socket"
    if worker is None:  # the worker that spent the CPU time
        found_by = "CPU time"
        worker = max(server.worker_pids, key=lambda w: proc.cpu_seconds(w) - cpu_before[w])
    items = orjson.loads(content)["items"]
    results = sum(1 for it in items if "result" in it)
    if len(items) != n:
        raise RuntimeError(f"the batch answered {len(items)} items for {n}")
    hwm = proc.status_kib(worker, "VmHWM")
    rss = proc.status_kib(worker, "VmRSS")
    pool = [
        h for p in proc.pool_processes(worker) if (h := proc.status_kib(p, "VmHWM")) is not None
    ]
    return BatchRun(
        seconds=seconds,
        to_headers_s=t_headers - t0,
        response_bytes=len(content),
        results=results,
        errors=len(items) - results,
        worker=worker,
        found_by=found_by,
        worker_hwm_mib=None if hwm is None else hwm / 1024,
        worker_rss_after_mib=None if rss is None else rss / 1024,
        pool_hwm_mib=max(pool) / 1024 if pool else None,
        other_cores=watch.other_cores,
    )


def warm_batches(server: Server, body: bytes, timeout_s: float = 120.0) -> None:
    """Small batches on fresh connections until every worker has served one, so that
    each worker's pool processes have loaded what a batch needs (the first batch a pool
    process sees imports the app's result encoder there)."""
    served: set[int] = set()
    deadline = time.monotonic() + timeout_s
    headers = {"Content-Type": "application/json"}
    for _ in range(40):
        if served >= set(server.worker_pids) or time.monotonic() > deadline:
            break
        with httpx.Client(base_url=server.base, timeout=60) as client:
            resp = client.post("/v1/analyses:batch", content=body, headers=headers)
            resp.raise_for_status()
            stream = resp.extensions.get("network_stream")
            sock = stream.get_extra_info("socket") if stream is not None else None
            if sock is not None:
                pid = proc.socket_owner(server.port, sock.getsockname()[1], server.worker_pids)
                if pid is not None:
                    served.add(pid)
    if not served >= set(server.worker_pids):
        log(f"warm-up batches reached workers {sorted(served)} of {server.worker_pids} only")


# --- the report -----------------------------------------------------------------------


@dataclass
class Row:
    measure: str
    value: str
    target: str = "—"
    met: bool | None = None


def row(measure: str, value: float, fmt: str, op: str = "", bound: float = 0.0) -> Row:
    if not op:
        return Row(measure, format(value, fmt))
    met = value <= bound if op == "≤" else value >= bound if op == "≥" else value == bound
    return Row(measure, format(value, fmt), f"{op} {bound:g}", met)


def print_table(rows: list[Row]) -> None:
    cols = [
        ("measure", [r.measure for r in rows]),
        ("value", [r.value for r in rows]),
        ("target", [r.target for r in rows]),
        ("met", ["—" if r.met is None else "yes" if r.met else "no" for r in rows]),
    ]
    widths = [max(len(h), *(len(v) for v in vals)) for h, vals in cols]
    print(
        "  ".join(
            h.ljust(w) if i != 1 else h.rjust(w)
            for i, ((h, _), w) in enumerate(zip(cols, widths, strict=True))
        )
    )
    print("  ".join("-" * w for w in widths))
    for i in range(len(rows)):
        cells = [vals[i] for _, vals in cols]
        print(
            "  ".join(
                c.rjust(w) if j == 1 else c.ljust(w)
                for j, (c, w) in enumerate(zip(cells, widths, strict=True))
            )
        )


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m bench.http", description=__doc__.split("\n")[0])
    ap.add_argument(
        "--quick",
        action="store_true",
        help="a smoke run: 3 s / 6 s wrk phases and a 2 000-item batch",
    )
    ap.add_argument(
        "--duration",
        type=float,
        default=None,
        help="seconds of the one-connection phase; the 32-connection phase "
        "runs twice as long (default 10, --quick 3)",
    )
    ap.add_argument(
        "--batch-processes",
        type=int,
        default=2,
        help="SSP_BATCH_PROCESSES of the server (default 2)",
    )
    ap.add_argument(
        "--batch-items",
        type=int,
        default=None,
        help="tasks in the batch (default 10 000, --quick 2 000); the time target scales with it",
    )
    ap.add_argument("--strict", action="store_true", help="exit 1 when a target is missed")
    ap.add_argument("--json", type=Path, default=None, help="also write the figures here")
    args = ap.parse_args(argv)
    duration = args.duration or (3.0 if args.quick else 10.0)
    n_items = args.batch_items or (2000 if args.quick else 10_000)
    find_wrk()

    log(f"making {n_items} random valid tasks")
    tasks = random_valid_tasks(n_items)
    batch_body = orjson.dumps({"items": tasks})
    # above the pool's threshold, in enough chunks to reach each of its processes
    small_body = orjson.dumps({"items": tasks[:600]})

    server = Server(batch_processes=args.batch_processes)
    figures: dict[str, Any] = {"batch_processes": args.batch_processes}
    with tempfile.TemporaryDirectory(prefix="ssp-bench-") as tmp, running(server):
        body_file = Path(tmp) / "floor_lift.json"
        body_file.write_bytes(orjson.dumps(FLOOR_LIFT))
        url = f"{server.base}/v1/analyses"

        log(f"server on port {server.port}; waiting for every worker's /readyz")
        t0 = time.monotonic()
        server.wait_ready()
        stack = figures["uvicorn"] = proc.server_stack(server.worker_pids[0])
        log(f"ready in {time.monotonic() - t0:.1f} s; workers {server.worker_pids}; warming up")
        warm = run_wrk(url, body_file, threads=2, connections=4, duration_s=2)
        if warm["non2xx"] or warm["socket_errors"]:
            raise RuntimeError(f"warm-up saw errors: {warm}")
        warm_batches(server, small_body)

        assert server.proc is not None
        pgid = server.proc.pid
        jitter = scheduling_jitter()
        log(f"1 connection, {duration:g} s")
        h0 = latency_buckets(server)
        with CpuWatch(pgid) as w1:
            one = run_wrk(url, body_file, threads=1, connections=1, duration_s=duration)
        h1 = latency_buckets(server)
        log(f"1 connection to /livez, {duration:g} s (the floor: no computation)")
        floor = run_wrk(f"{server.base}/livez", None, threads=1, connections=1, duration_s=duration)
        log(f"32 connections, {2 * duration:g} s")
        with CpuWatch(pgid) as w32:
            many = run_wrk(url, body_file, threads=2, connections=32, duration_s=2 * duration)
        h2 = latency_buckets(server)

        hwm_before = max(proc.status_kib(p, "VmHWM") or 0 for p in server.worker_pids) / 1024
        log(f"batch of {n_items}, full results")
        full = run_batch(server, batch_body, n_items, None)
        log(f"batch of {n_items}, fields={FIELDS}")
        pruned = run_batch(server, batch_body, n_items, FIELDS)
        figures.update(
            single=one,
            livez=floor,
            concurrent=many,
            other_cores={"single": w1.other_cores, "concurrent": w32.other_cores},
            jitter={"lost_share": jitter[0], "max_stall_s": jitter[1], "stalls": jitter[2]},
            worker_hwm_before_batch_mib=hwm_before,
            batch_full=full.__dict__,
            batch_fields=pruned.__dict__,
            request_bytes=len(batch_body),
        )

    ms = 1e-3

    def raw_pct(f: dict[str, Any], fmt: str = ".2f") -> str:
        return "/".join(format(f[f"raw_p{p}_us"] * ms, fmt) for p in (50, 90, 99, 99.9))

    batch_target = 8.0 * n_items / 10_000
    ratio = many["latency_p99_us"] / many["latency_p50_us"]
    errors = sum(f["non2xx"] + f["socket_errors"] for f in (one, floor, many))
    pct = "/".join(f"{one[f'latency_p{p}_us'] * ms:.2f}" for p in (75, 90, 99.9))
    rows = [
        # one client's median: at most 2.5 ms on a quiet run of the 2-core reference machine
        row("1 conn: median latency (ms)", one["latency_p50_us"] * ms, ".2f", "≤", 2.5),
        row("1 conn: p99 latency (ms)", one["latency_p99_us"] * ms, ".2f", "≤", 6),
        Row("1 conn: p75/p90/p99.9 latency (ms)", pct),
        Row("1 conn: per request p50/p90/p99/p99.9 (ms)", raw_pct(one)),
        Row(
            "1 conn: share > 5 / 10 / 25 ms, server-side",
            "/".join(f"{share_slower(h0, h1, le) * 100:.2f}%" for le in (0.005, 0.01, 0.025)),
        ),
        row("1 conn: requests/s", one["rps"], ".0f"),
        Row(
            "1 conn GET /livez (floor): median/p99 (ms)",
            f"{floor['latency_p50_us'] * ms:.2f}/{floor['latency_p99_us'] * ms:.2f}",
        ),
        Row("1 conn GET /livez: per request p50/p90/p99/p99.9 (ms)", raw_pct(floor)),
        row("32 conn: requests/s", many["rps"], ".0f", "≥", 700),
        row("32 conn: median latency (ms)", many["latency_p50_us"] * ms, ".1f"),
        row("32 conn: p99 latency (ms)", many["latency_p99_us"] * ms, ".1f"),
        row("32 conn: p99 / median", ratio, ".2f", "≤", 3),
        Row("32 conn: per request p50/p90/p99/p99.9 (ms)", raw_pct(many, ".1f")),
        Row(
            "32 conn: share > 50 / 100 / 250 ms, server-side",
            "/".join(f"{share_slower(h1, h2, le) * 100:.2f}%" for le in (0.05, 0.1, 0.25)),
        ),
        row("wrk runs: non-2xx + socket errors", errors, ".0f", "=", 0),
        row(f"batch {n_items} full: end to end (s)", full.seconds, ".2f", "≤", batch_target),
        row("  of which until the response headers (s)", full.to_headers_s, ".2f"),
        row(f"batch {n_items} full: response (MiB)", full.response_bytes / MIB, ".1f"),
        row(f"batch {n_items} fields=2: end to end (s)", pruned.seconds, ".2f"),
        row("  of which until the response headers (s)", pruned.to_headers_s, ".2f"),
        row(f"batch {n_items} fields=2: response (MiB)", pruned.response_bytes / MIB, ".2f"),
        row(f"batch {n_items}: request (MiB)", len(batch_body) / MIB, ".1f"),
        row("batch: items answered with an error", full.errors + pruned.errors, ".0f", "=", 0),
    ]
    if full.worker_hwm_mib is not None:
        peak = max(full.worker_hwm_mib, pruned.worker_hwm_mib or 0)
        rows.append(row("batch: serving worker VmHWM (MiB)", peak, ".0f", "≤", 600))
        rows.append(row("  worker VmHWM before the batches (MiB)", hwm_before, ".0f"))
    if full.worker_rss_after_mib is not None:
        rows.append(row("  worker VmRSS after them (MiB)", full.worker_rss_after_mib, ".0f"))
    pool = [x for x in (full.pool_hwm_mib, pruned.pool_hwm_mib) if x is not None]
    if pool:
        name = f"batch: pool process VmHWM, max of {args.batch_processes} (MiB)"
        rows.append(row(name, max(pool), ".0f"))
    lost, longest, stalls = jitter
    rows.append(
        Row(
            "machine: time lost to >5 ms stalls, 2 s spin",
            f"{lost * 100:.1f}% ({stalls}, max {longest * 1e3:.0f} ms)",
        )
    )
    other = [w1.other_cores, w32.other_cores, full.other_cores, pruned.other_cores]
    rows.append(
        Row("other processes' CPU (cores): 1c/32c/full/fields", "/".join(f"{x:.2f}" for x in other))
    )
    print(
        f"ssp HTTP benchmark: 2 uvicorn workers ({stack}), "
        f"SSP_BATCH_PROCESSES={args.batch_processes}, wrk {duration:g} s / {2 * duration:g} s, "
        f"{os.cpu_count()} CPUs"
    )
    print_table(rows)
    print(f"serving worker found by {full.found_by}; load average {_loadavg()}")
    if args.json is not None:
        args.json.write_text(json.dumps(figures, indent=1, default=str))
    missed = [r.measure for r in rows if r.met is False]
    if missed:
        print("missed: " + "; ".join(missed))
    return 1 if args.strict and missed else 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except KeyboardInterrupt:
        log("interrupted; the server was stopped")
        sys.exit(130)

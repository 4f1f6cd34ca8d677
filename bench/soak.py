"""Soak test of the real service on loopback: load, faults and hostile input at once.

    python -m bench.soak                                 # the documented run: 60 s, 64 connections
    python -m bench.soak --seconds 8 --connections 16    # the short run (tests/test_soak.py)

Starts ``python -m app`` (``SSP_WORKERS=2``) on a free loopback port as a subprocess,
drives it for a warm-up phase and then ``--seconds`` more at ``--connections`` keep-alive
connections, each cycling through a fixed mix of valid and invalid requests (``_mix``:
4 in 10 valid analyses, then one each of a lift-off 422, an out-of-range 422, malformed
JSON 400, a wrong content type 415, a batch of 4 with one bad item, an L4/L5 load), and
stops it. Prints a table and exits 1 if a target is missed:

- no 5xx, and every response the status (and body) its kind of request should get;
  no connection errors or timeouts;
- /livez, sampled every 0.5 s during the measured phase over one keep-alive connection
  to *each* worker (found through /proc/net/tcp, since a new connection goes to whichever
  worker accepts first, the idle one), from a separate process at normal priority, like
  a kubelet's probe: every sample answered, max and p99 within ``--livez-ms``;
- each worker's resident memory (VmRSS of /proc/<pid>/status) grows by less than
  ``--rss-growth-pct`` from the end of the warm-up to the end of the run;
- the same worker processes at the end as at the start (none died and was replaced).

The load generator is a small HTTP/1.1 client over asyncio streams, sending prebuilt
requests, at nice ``--load-nice`` (10): on a 2-core machine it shares the cores with the
service it measures, and a client elsewhere would not take the service's CPU; at equal
priority (``--load-nice 0``) the scheduler takes turns between them, and the /livez tail
shows it (see the report's CPU line, which also tells when other processes took a share).
Everything stays on 127.0.0.1, and every loop is bounded in time and count.
"""

from __future__ import annotations

import argparse
import asyncio
import contextlib
import copy
import http.client
import json
import math
import multiprocessing
import os
import signal
import subprocess
import sys
import tempfile
import time
from collections import Counter, defaultdict
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from .proc import (
    HOST,
    cpu_seconds,
    free_port,
    machine_cpu,
    server_stack,
    sigterm_as_interrupt,
    socket_owner,
    status_kib,
    uvicorn_workers,
)

ROOT = Path(__file__).resolve().parents[1]

START_TIMEOUT_S = 120  # the workers appear and warm up (a guard, not a measurement)
STOP_TIMEOUT_S = 30  # graceful shutdown before the process group is killed
REQUEST_TIMEOUT_S = 30  # one request of the load (a guard)
PROBE_TIMEOUT_S = 10  # one /livez sample (a guard; the target is far below)
SAMPLE_INTERVAL_S = 0.5
MAX_CONNECT_ATTEMPTS = 200  # to find a connection to each worker
MAX_ERRORS = 1000  # connection errors after which the load gives up
LOAD_NICE = 10  # the load generator yields the cores to the service it measures
BUSY_ELSEWHERE_PCT = 15  # CPU used by others (the sampler takes ~2 %) that earns a warning


# --- the request mix ----------------------------------------------------------------------


@dataclass(frozen=True)
class Kind:
    """One kind of request of the mix, and what the service must answer to it."""

    name: str
    method: str
    path: str
    body: bytes
    content_type: str
    status: int
    marker: bytes  # the response body contains this

    def request(self, port: int) -> bytes:
        head = (
            f"{self.method} {self.path} HTTP/1.1\r\nHost: {HOST}:{port}\r\n"
            f"Content-Type: {self.content_type}\r\nContent-Length: {len(self.body)}\r\n\r\n"
        )
        return head.encode("ascii") + self.body


def _mix() -> list[Kind]:
    sys.path.insert(0, str(ROOT))
    from app import examples

    def dumps(value: Any) -> bytes:
        return json.dumps(value, separators=(",", ":")).encode()

    out_of_range = copy.deepcopy(examples.WE1)
    out_of_range["posture"]["trunk"]["flexion_deg"] = 200
    batch = {"items": [examples.WE1, examples.WE3, out_of_range, examples.WE5]}
    fields = "low_back.l5s1.compression_n,balance.status"
    l4l5 = examples.L4L5_EXAMPLES["api"]["value"]
    j = "application/json"
    valid = [
        Kind(f"analysis {name}", "POST", "/v1/analyses", dumps(task), j, 200, b'"low_back"')
        for name, task in (
            ("api", examples.API_EXAMPLE),
            ("WE2", examples.WE2),
            ("WE3", examples.WE3),
            ("WE4", examples.WE4),
        )
    ]
    return [
        # 4 in 10 valid analyses, then one each of the rest
        *valid,
        Kind(
            "lift-off", "POST", "/v1/analyses", dumps(examples.LIFTED_OFF), j, 422, b"/hand_loads"
        ),
        Kind(
            "out of range",
            "POST",
            "/v1/analyses",
            dumps(out_of_range),
            j,
            422,
            b"/posture/trunk/flexion_deg",
        ),
        Kind(
            "malformed JSON",
            "POST",
            "/v1/analyses",
            b'{"subject": {"sex": "male",}',
            j,
            400,
            b"invalid-json",
        ),
        Kind(
            "wrong content type",
            "POST",
            "/v1/analyses",
            dumps(examples.WE1),
            "text/plain",
            415,
            b"unsupported-media-type",
        ),
        Kind(
            "batch of 4",
            "POST",
            f"/v1/analyses:batch?fields={fields}",
            dumps(batch),
            j,
            200,
            b'"index":2,"error"',
        ),
        Kind("l4l5", "POST", "/v1/lowback/l4l5", dumps(l4l5), j, 200, b'"min_intensity"'),
    ]


# --- processes and sockets (Linux /proc) ---------------------------------------------------------


def connect_to_each(port: int, pids: list[int]) -> dict[int, http.client.HTTPConnection]:
    """One keep-alive connection per worker: connect until each worker has accepted one."""
    found: dict[int, http.client.HTTPConnection] = {}
    for _ in range(MAX_CONNECT_ATTEMPTS):
        if len(found) == len(pids):
            break
        conn = http.client.HTTPConnection(HOST, port, timeout=PROBE_TIMEOUT_S)
        try:
            conn.request("GET", "/livez")
            conn.getresponse().read()  # answered: accepted by a worker
            assert conn.sock is not None
            pid = socket_owner(port, conn.sock.getsockname()[1], pids)
        except (OSError, http.client.HTTPException):
            pid = None
        if pid is not None and pid not in found:
            found[pid] = conn
        else:
            conn.close()
    return found


# --- the service ---------------------------------------------------------------------------


class Service:
    """``python -m app`` on a free loopback port, in its own process group, until stopped."""

    def __init__(self, workers: int = 2, env: dict[str, str] | None = None) -> None:
        self.workers = workers
        self.extra_env = env or {}
        self.port = 0
        self.proc: subprocess.Popen[bytes] | None = None
        self.pids: list[int] = []
        # the service's output, kept for the error messages; lives as long as the service
        self.log = tempfile.NamedTemporaryFile(  # noqa: SIM115
            prefix="ssp-soak-", suffix=".log", delete=False
        )

    def __enter__(self) -> Service:
        self._sigterm = sigterm_as_interrupt()
        self._sigterm.__enter__()
        try:
            self.start()
        except BaseException:
            self.__exit__()  # a service that failed to start is not left running
            raise
        return self

    def __exit__(self, *exc: object) -> None:
        try:
            self.stop()
        finally:
            self._sigterm.__exit__(None, None, None)

    def start(self) -> None:
        self.port = free_port()
        env = {
            **os.environ,
            "SSP_HOST": HOST,
            "SSP_PORT": str(self.port),
            "SSP_WORKERS": str(self.workers),
            "SSP_LOG_LEVEL": "warning",
            **self.extra_env,
        }
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "app"],
            cwd=ROOT,
            env=env,
            stdout=self.log,
            stderr=subprocess.STDOUT,
            start_new_session=True,  # its own process group: stopped as one
        )
        deadline = time.monotonic() + START_TIMEOUT_S
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError(f"the service exited with {self.proc.returncode}: {self.tail()}")
            self.pids = uvicorn_workers(self.proc.pid)
            if len(self.pids) == self.workers:
                break
            time.sleep(0.1)
        else:
            raise RuntimeError(f"{self.workers} workers did not start: {self.tail()}")
        self.wait_ready(deadline)

    def wait_ready(self, deadline: float) -> None:
        """Until /readyz is 200 on a connection to each worker (each warms up on its own).

        A connection lost while a worker starts (its loop busy past the keep-alive timeout)
        is replaced; the deadline bounds it all."""
        ready: set[int] = set()
        while time.monotonic() < deadline and len(ready) < self.workers:
            conns = connect_to_each(self.port, [p for p in self.pids if p not in ready])
            try:
                for pid, conn in conns.items():
                    while time.monotonic() < deadline:
                        conn.request("GET", "/readyz")
                        response = conn.getresponse()
                        response.read()
                        if response.status == 200:
                            ready.add(pid)
                            break
                        time.sleep(0.1)
            except (OSError, http.client.HTTPException):
                time.sleep(0.1)  # and connect again
            finally:
                for conn in conns.values():
                    conn.close()
        if len(ready) < self.workers:
            raise RuntimeError(f"not every worker became ready: {self.tail()}")

    def stop(self) -> None:
        proc, self.proc = self.proc, None
        if proc is not None and proc.poll() is None:
            proc.send_signal(signal.SIGTERM)  # uvicorn stops its workers and exits
            try:
                proc.wait(STOP_TIMEOUT_S)
            except subprocess.TimeoutExpired:
                with contextlib.suppress(ProcessLookupError):
                    os.killpg(proc.pid, signal.SIGKILL)  # our own group only
                with contextlib.suppress(subprocess.TimeoutExpired):
                    proc.wait(STOP_TIMEOUT_S)
        self.log.close()
        Path(self.log.name).unlink(missing_ok=True)  # what it said was read before, if needed

    def tail(self, n: int = 2000) -> str:
        self.log.flush()
        return Path(self.log.name).read_bytes()[-n:].decode(errors="replace")


# --- the /livez sampler (a separate process) ------------------------------------------------------


def _sampler(port: int, pids: list[int], start: float, end: float, out: Any) -> None:
    """Sample /livez on each worker's connection every SAMPLE_INTERVAL_S from ``start``
    (time.monotonic, shared by the processes of a machine) to ``end``; send the samples."""
    result: dict[str, Any] = {"samples": {str(p): [] for p in pids}, "errors": [], "ticks": 0}
    try:
        _sample(port, pids, start, end, result)
    except Exception as exc:  # sent back as a failure rather than lost with the process
        result["errors"].append(f"the sampler failed: {exc!r}")
    out.send(result)
    out.close()


def _sample(port: int, pids: list[int], start: float, end: float, result: dict[str, Any]) -> None:
    conns = connect_to_each(port, pids)
    missing = [p for p in pids if p not in conns]
    if missing:
        result["errors"].append(f"no connection reached workers {missing}")
    tick = time.monotonic()
    max_ticks = math.ceil((end - tick) / SAMPLE_INTERVAL_S) + 1
    for _ in range(max_ticks):  # keeps the connections alive in the warm-up, too
        if tick >= end:
            break
        measuring = tick >= start
        result["ticks"] += measuring
        for pid, conn in list(conns.items()):
            t0 = time.perf_counter()
            try:
                conn.request("GET", "/livez")
                response = conn.getresponse()
                response.read()
                status = response.status
            except (OSError, http.client.HTTPException) as exc:
                status = 0
                result["errors"].append(f"worker {pid}: {exc!r}")
                conn.close()
                conns.pop(pid)  # a lost connection is an error; the worker is not sampled again
            ms = (time.perf_counter() - t0) * 1e3
            if measuring:
                if status == 200:
                    result["samples"][str(pid)].append(ms)
                elif status:
                    result["errors"].append(f"worker {pid}: /livez answered {status}")
        tick += SAMPLE_INTERVAL_S
        time.sleep(max(0.0, tick - time.monotonic()))
    for conn in conns.values():
        conn.close()


# --- the load --------------------------------------------------------------------------------


@dataclass
class Tally:
    statuses: Counter[tuple[str, int]] = field(default_factory=Counter)
    unexpected: list[str] = field(default_factory=list)
    errors: Counter[str] = field(default_factory=Counter)
    latencies: dict[str, list[float]] = field(default_factory=lambda: defaultdict(list))


async def _response(reader: asyncio.StreamReader) -> tuple[int, dict[str, str], bytes]:
    head = await reader.readuntil(b"\r\n\r\n")
    lines = head.decode("latin-1").split("\r\n")
    status = int(lines[0].split(" ", 2)[1])
    headers = {}
    for line in lines[1:]:
        if line:
            name, _, value = line.partition(":")
            headers[name.strip().lower()] = value.strip()
    body = await reader.readexactly(int(headers["content-length"]))
    return status, headers, body


async def _connection(
    index: int, port: int, mix: list[Kind], starts: float, ends: float, warm: Tally, hot: Tally
) -> None:
    requests = [k.request(port) for k in mix]
    reader = writer = None
    n = index  # each connection starts elsewhere in the mix
    while time.monotonic() < ends and warm.errors.total() + hot.errors.total() < MAX_ERRORS:
        kind = mix[n % len(mix)]
        request = requests[n % len(mix)]
        n += 1
        t0 = time.monotonic()
        tally = hot if t0 >= starts else warm
        try:
            if writer is None:
                reader, writer = await asyncio.open_connection(HOST, port)
            assert reader is not None
            writer.write(request)
            await writer.drain()
            status, headers, body = await asyncio.wait_for(_response(reader), REQUEST_TIMEOUT_S)
        except (
            OSError,
            EOFError,
            ValueError,
            KeyError,
            TimeoutError,
            asyncio.LimitOverrunError,
        ) as exc:
            tally.errors[f"{kind.name}: {type(exc).__name__}"] += 1
            if writer is not None:
                writer.close()
            reader = writer = None
            continue
        tally.statuses[(kind.name, status)] += 1
        tally.latencies[kind.name].append(time.monotonic() - t0)
        if status != kind.status or kind.marker not in body:
            if len(tally.unexpected) < 20:
                tally.unexpected.append(f"{kind.name}: {status} {body[:200]!r}")
            else:
                tally.unexpected.append("")  # counted, not shown
        if headers.get("connection", "").lower() == "close":
            writer.close()
            reader = writer = None
    if writer is not None:
        writer.close()


@dataclass
class Snapshot:
    """Resident memory and CPU times at one moment (of the workers, this process, the machine)."""

    rss_kib: dict[int, int | None]  # None: the worker has gone
    cpu_s: dict[int, float]
    load_cpu_s: float
    machine: tuple[float, float]

    @classmethod
    def take(cls, pids: list[int]) -> Snapshot:
        return cls(
            {p: status_kib(p, "VmRSS") for p in pids},
            {p: cpu_seconds(p) for p in pids},
            cpu_seconds(os.getpid()),
            machine_cpu(),
        )


async def _load(
    port: int, connections: int, starts: float, ends: float, pids: list[int]
) -> tuple[Tally, Tally, Snapshot]:
    mix = _mix()
    warm, hot = Tally(), Tally()
    after_warmup: list[Snapshot] = []

    async def snapshot_after_warmup() -> None:
        await asyncio.sleep(max(0.0, starts - time.monotonic()))
        after_warmup.append(Snapshot.take(pids))

    await asyncio.gather(
        snapshot_after_warmup(),
        *(_connection(i, port, mix, starts, ends, warm, hot) for i in range(connections)),
    )
    return warm, hot, after_warmup[0]


# --- one run and its report ------------------------------------------------------------------


def percentile(values: list[float], q: float) -> float:
    """Nearest-rank percentile (q in 0..100) of ``values``; nan when empty."""
    if not values:
        return math.nan
    ordered = sorted(values)
    return ordered[max(0, math.ceil(q / 100 * len(ordered)) - 1)]


@dataclass
class Report:
    seconds: float
    warmup: float
    connections: int
    workers: int
    requests: int
    by_class: dict[str, int]
    by_kind: dict[str, dict[str, Any]]
    unexpected: int
    unexpected_examples: list[str]
    errors: dict[str, int]
    rss_kib: dict[str, dict[str, float]]
    cpu_pct: dict[str, float]
    livez: dict[str, dict[str, float]]
    livez_errors: list[str]
    livez_ticks: int
    workers_replaced: bool
    targets: dict[str, bool] = field(default_factory=dict)
    server: str = ""
    load_nice: int = 0

    @property
    def ok(self) -> bool:
        return all(self.targets.values())

    def table(self) -> str:
        rate = self.requests / self.seconds if self.seconds else 0.0
        lines = [
            f"ssp soak: {self.seconds:g} s at {self.connections} connections, "
            f"{self.workers} workers, after a {self.warmup:g} s warm-up (loopback)"
            + (f"; uvicorn on {self.server}" if self.server else "")
            + f"; load generator at nice {self.load_nice}",
            "",
            f"requests            {self.requests:>9}   {rate:8.0f} /s",
        ]
        for cls in ("2xx", "3xx", "4xx", "5xx"):
            lines.append(f"  {cls}               {self.by_class.get(cls, 0):>9}")
        lines.append(f"  unexpected        {self.unexpected:>9}")
        lines.append(f"  connection errors {sum(self.errors.values()):>9}")
        lines += ["", f"{'kind':<22}{'status':>7}{'count':>9}{'p50 ms':>9}{'p99 ms':>9}"]
        for name, k in self.by_kind.items():
            lines.append(
                f"{name:<22}{k['status']:>7}{k['count']:>9}{k['p50_ms']:>9.1f}{k['p99_ms']:>9.1f}"
            )
        lines += ["", f"{'worker':<10}{'RSS warm MiB':>14}{'RSS end MiB':>13}{'growth':>9}"]
        for pid, r in self.rss_kib.items():
            lines.append(
                f"{pid:<10}{r['after_warmup'] / 1024:>14.1f}{r['end'] / 1024:>13.1f}"
                f"{r['growth_pct']:>8.1f}%"
            )
        c = self.cpu_pct
        lines += [
            "",
            f"CPU, % of one core ({c['cores']:g} cores): machine {c['machine_busy_pct']:.0f}, "
            f"service workers {c['service_workers_pct']:.0f}, load generator "
            f"{c['load_generator_pct']:.0f}, everything else {c['everything_else_pct']:.0f} "
            "(the /livez sampler, other processes)",
        ]
        if c["everything_else_pct"] > BUSY_ELSEWHERE_PCT:
            lines.append(
                f"WARNING: other processes used {c['everything_else_pct']:.0f} % of a core during "
                "the run; the service had that much less, and the figures are pessimistic"
            )
        lines += ["", f"{'/livez':<10}{'samples':>9}{'p50 ms':>9}{'p99 ms':>9}{'max ms':>9}"]
        for pid, s in self.livez.items():
            lines.append(
                f"{pid:<10}{s['samples']:>9.0f}{s['p50_ms']:>9.1f}{s['p99_ms']:>9.1f}"
                f"{s['max_ms']:>9.1f}"
            )
        for e in self.livez_errors[:5]:
            lines.append(f"  livez error: {e}")
        for e in [u for u in self.unexpected_examples if u][:5]:
            lines.append(f"  unexpected: {e}")
        for e, n in list(self.errors.items())[:5]:
            lines.append(f"  error: {e} x{n}")
        lines += [""] + [f"{'PASS' if ok else 'FAIL'}  {name}" for name, ok in self.targets.items()]
        return "\n".join(lines)


def _load_process(
    port: int, connections: int, starts: float, ends: float, pids: list[int], nice: int, out: Any
) -> None:
    """The load generator, in a process of its own (at its own niceness): sends back the
    measured phase's tally and the snapshots at its start and end."""
    try:
        if nice:
            os.nice(nice)
        _warm, hot, begin = asyncio.run(_load(port, connections, starts, ends, pids))
        out.send(("ok", hot, begin, Snapshot.take(pids)))
    except Exception as exc:  # sent back rather than lost with the process
        out.send(("error", repr(exc)))
    out.close()


def _receive(receiver: Any, timeout: float) -> Any:
    with contextlib.suppress(EOFError, OSError):  # the process died: None
        if receiver.poll(timeout):
            return receiver.recv()
    return None


def run(
    seconds: float = 60,
    connections: int = 64,
    workers: int = 2,
    warmup: float | None = None,
    livez_ms: float | None = 50,
    rss_growth_pct: float | None = 10,
    load_nice: int = LOAD_NICE,
) -> Report:
    """Start the service, load it, stop it; the report (``livez_ms``/``rss_growth_pct``
    None: measured and reported, not a target)."""
    warmup = min(10.0, max(2.0, seconds / 4)) if warmup is None else warmup
    ctx = multiprocessing.get_context("spawn")
    with Service(workers) as service:
        pids = list(service.pids)
        starts = time.monotonic() + warmup + 1  # (the two processes start within it)
        ends = starts + seconds
        livez_in, livez_out = ctx.Pipe(duplex=False)
        load_in, load_out = ctx.Pipe(duplex=False)
        procs = [
            ctx.Process(
                target=_sampler, args=(service.port, pids, starts, ends, livez_out), daemon=True
            ),
            ctx.Process(
                target=_load_process,
                args=(service.port, connections, starts, ends, pids, load_nice, load_out),
                daemon=True,
            ),
        ]
        for proc in procs:
            proc.start()
        livez_out.close()
        load_out.close()
        grace = REQUEST_TIMEOUT_S + PROBE_TIMEOUT_S + 30
        loaded = _receive(load_in, ends - time.monotonic() + grace)
        livez_raw = _receive(livez_in, SAMPLE_INTERVAL_S * 4 + PROBE_TIMEOUT_S)
        stack = server_stack(pids[0])
        replaced = sorted(uvicorn_workers(service.proc.pid)) != sorted(pids)  # type: ignore[union-attr]
        for proc in procs:
            proc.join(PROBE_TIMEOUT_S)
            if proc.is_alive():
                proc.kill()  # a process we started, by its handle
    if not loaded or loaded[0] != "ok":
        raise RuntimeError(f"the load generator failed: {loaded and loaded[1]}")
    _, hot, begin, end = loaded
    report = _report(
        seconds,
        warmup,
        connections,
        workers,
        hot,
        begin,
        end,
        livez_raw,
        replaced,
        livez_ms,
        rss_growth_pct,
    )
    report.server = stack
    report.load_nice = load_nice
    return report


def _report(
    seconds: float,
    warmup: float,
    connections: int,
    workers: int,
    hot: Tally,
    begin: Snapshot,
    end: Snapshot,
    livez_raw: dict[str, Any] | None,
    replaced: bool,
    livez_ms: float | None,
    rss_growth_pct: float | None,
) -> Report:
    by_class: Counter[str] = Counter()
    by_kind: dict[str, dict[str, Any]] = {}
    for (name, status), n in sorted(hot.statuses.items()):
        by_class[f"{status // 100}xx"] += n
        lat = [x * 1e3 for x in hot.latencies[name]]
        key = name if name not in by_kind else f"{name} ({status})"
        by_kind[key] = {
            "status": status,
            "count": n,
            "p50_ms": percentile(lat, 50),
            "p99_ms": percentile(lat, 99),
        }

    def growth(p: int) -> float:  # NaN for a worker that has gone
        a, b = begin.rss_kib.get(p), end.rss_kib.get(p)
        return (b - a) / a * 100 if a and b is not None else math.nan

    rss: dict[str, dict[str, Any]] = {
        str(p): {"after_warmup": begin.rss_kib[p], "end": end.rss_kib[p], "growth_pct": growth(p)}
        for p in end.rss_kib
    }
    gone = [p for p, v in end.rss_kib.items() if v is None]
    wall = end.machine[1] - begin.machine[1]  # all cores' time over the measured phase
    cores = wall / seconds if seconds else 1.0

    def share(cpu_s: float) -> float:  # of one core, %
        return cpu_s / wall * cores * 100 if wall else math.nan

    service_cpu = sum(end.cpu_s[p] - begin.cpu_s[p] for p in end.cpu_s)
    cpu = {
        "cores": round(cores, 2),
        "machine_busy_pct": share(end.machine[0] - begin.machine[0]),
        "service_workers_pct": share(service_cpu),
        "load_generator_pct": share(end.load_cpu_s - begin.load_cpu_s),
    }
    cpu["everything_else_pct"] = max(  # (tick granularity can make it a little negative)
        0.0, cpu["machine_busy_pct"] - cpu["service_workers_pct"] - cpu["load_generator_pct"]
    )
    livez_raw = livez_raw or {"samples": {}, "errors": ["the sampler sent nothing"], "ticks": 0}
    livez: dict[str, dict[str, float]] = {}
    everything: list[float] = []
    for pid, values in livez_raw["samples"].items():
        everything += values
        livez[pid] = {
            "samples": len(values),
            "p50_ms": percentile(values, 50),
            "p99_ms": percentile(values, 99),
            "max_ms": max(values, default=math.nan),
        }
    livez["all"] = {
        "samples": len(everything),
        "p50_ms": percentile(everything, 50),
        "p99_ms": percentile(everything, 99),
        "max_ms": max(everything, default=math.nan),
    }
    requests = sum(hot.statuses.values())
    report = Report(
        seconds=seconds,
        warmup=warmup,
        connections=connections,
        workers=workers,
        requests=requests,
        by_class=dict(by_class),
        by_kind=by_kind,
        unexpected=len(hot.unexpected),
        unexpected_examples=hot.unexpected,
        errors=dict(hot.errors),
        rss_kib=rss,
        cpu_pct=cpu,
        livez=livez,
        livez_errors=livez_raw["errors"],
        livez_ticks=livez_raw["ticks"],
        workers_replaced=replaced,
    )
    expected_samples = livez_raw["ticks"] * workers
    report.targets = {
        "requests were answered": requests > 0,
        "no 5xx": by_class.get("5xx", 0) == 0,
        "every response as expected for its request": not hot.unexpected,
        "no connection errors or timeouts": not hot.errors,
        "no worker died": not replaced and not gone,
        f"/livez answered every sample ({expected_samples})": (
            not livez_raw["errors"] and 0 < len(everything) == expected_samples
        ),
    }
    if livez_ms is not None:
        report.targets[f"/livez max and p99 <= {livez_ms:g} ms"] = (
            livez["all"]["max_ms"] <= livez_ms and livez["all"]["p99_ms"] <= livez_ms
        )
    if rss_growth_pct is not None:
        report.targets[f"RSS growth < {rss_growth_pct:g} % per worker"] = all(
            r["growth_pct"] < rss_growth_pct for r in rss.values()
        )
    return report


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=60, help="measured phase (default 60)")
    parser.add_argument("--connections", type=int, default=64, help="keep-alive connections")
    parser.add_argument("--workers", type=int, default=2, help="SSP_WORKERS of the service")
    parser.add_argument("--warmup", type=float, default=None, help="s before measuring")
    parser.add_argument("--livez-ms", type=float, default=50, help="max and p99 target")
    parser.add_argument("--rss-growth-pct", type=float, default=10, help="RSS growth target")
    parser.add_argument(
        "--load-nice",
        type=int,
        default=LOAD_NICE,
        help=f"niceness of the load generator (default {LOAD_NICE}; 0: the service's own)",
    )
    parser.add_argument("--json", type=Path, help="also write the report here")
    args = parser.parse_args(argv)
    if not 0 < args.seconds <= 3600 or not 0 < args.connections <= 1024:
        parser.error("--seconds in (0, 3600], --connections in (0, 1024]")
    if not 0 <= args.load_nice <= 19:
        parser.error("--load-nice in [0, 19]")
    report = run(
        args.seconds,
        args.connections,
        args.workers,
        args.warmup,
        args.livez_ms,
        args.rss_growth_pct,
        args.load_nice,
    )
    print(report.table())
    if args.json:
        args.json.write_text(json.dumps(asdict(report), indent=2) + "\n")
    return 0 if report.ok else 1


if __name__ == "__main__":
    sys.exit(main())

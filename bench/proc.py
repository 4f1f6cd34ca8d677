"""Processes, sockets and CPU time from Linux's /proc, for the benchmarks (no psutil in the
project's environment). Every reader returns a neutral value (None, 0, []) for a process
that has gone, so that a benchmark can report a lost worker instead of crashing on it."""

from __future__ import annotations

import contextlib
import os
import re
import signal
import socket
import threading
from collections.abc import Iterator
from pathlib import Path

HOST = "127.0.0.1"
HZ = os.sysconf("SC_CLK_TCK")


def free_port(host: str = HOST) -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind((host, 0))
        return int(s.getsockname()[1])


def _stat(pid: int | str) -> list[str] | None:
    """/proc/<pid>/stat after the command name (which is in parentheses and may hold
    spaces): state, ppid, pgrp, … ; None if the process has gone."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except (OSError, IndexError):
        return None


def _pids() -> list[int]:
    return [int(e) for e in os.listdir("/proc") if e.isdigit()]


def cmdline(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode()
    except OSError:
        return ""


def children(pid: int) -> list[int]:
    return sorted(p for p in _pids() if (s := _stat(p)) is not None and int(s[1]) == pid)


def group_members(pgid: int) -> list[int]:
    """The live (not zombie) processes of process group ``pgid``."""
    return [p for p in _pids() if (s := _stat(p)) is not None and int(s[2]) == pgid and s[0] != "Z"]


def uvicorn_workers(master: int) -> list[int]:
    """uvicorn's worker processes: its children started by multiprocessing's spawn (not
    multiprocessing's resource tracker)."""
    return [
        c
        for c in children(master)
        if "spawn_main" in (line := cmdline(c)) and "resource_tracker" not in line
    ]


def pool_processes(worker: int) -> list[int]:
    """A worker's batch pool: the children of its multiprocessing forkserver."""
    return [p for c in children(worker) if "forkserver" in cmdline(c) for p in children(c)]


def status_kib(pid: int, key: str) -> int | None:
    """A ``kB`` line of /proc/<pid>/status (VmHWM: peak resident set; VmRSS: now)."""
    try:
        text = Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return None
    m = re.search(rf"^{key}:\s+(\d+) kB", text, re.M)
    return int(m.group(1)) if m else None


def cpu_seconds(pid: int) -> float:
    """User and system CPU time of a process (all its threads), s; 0 once it has gone."""
    s = _stat(pid)
    return 0.0 if s is None else (int(s[11]) + int(s[12])) / HZ


def machine_cpu() -> tuple[float, float]:
    """(busy, total) CPU time of the whole machine so far, all CPUs, s (steal counts as
    busy: it is time not ours)."""
    values = [int(v) for v in Path("/proc/stat").read_text().split("\n", 1)[0].split()[1:9]]
    idle = values[3] + values[4]  # idle and iowait
    return (sum(values) - idle) / HZ, sum(values) / HZ


def socket_owner(server_port: int, client_port: int, pids: list[int]) -> int | None:
    """Which of ``pids`` holds the server end of the loopback connection whose client end
    is ``client_port`` (from /proc/net/tcp{,6} and each process's descriptors)."""
    local, remote = f":{server_port:04X}", f":{client_port:04X}"
    inodes = set()
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        with contextlib.suppress(OSError), open(table) as f:
            next(f, None)
            for line in f:
                cols = line.split()
                if cols[1].endswith(local) and cols[2].endswith(remote) and cols[9] != "0":
                    inodes.add(f"socket:[{cols[9]}]")
    for pid in pids:
        with contextlib.suppress(OSError):
            for fd in os.listdir(f"/proc/{pid}/fd"):
                with contextlib.suppress(OSError):
                    if os.readlink(f"/proc/{pid}/fd/{fd}") in inodes:
                        return pid
    return None


def server_stack(pid: int) -> str:
    """What uvicorn runs on in that worker, from the shared objects it has loaded: its
    HTTP parser and event loop (httptools and uvloop when uvicorn[standard] is installed)."""
    try:
        maps = Path(f"/proc/{pid}/maps").read_bytes()
    except OSError:
        return "unknown"
    http = "httptools" if b"httptools" in maps else "h11"
    loop = "uvloop" if b"uvloop" in maps else "asyncio"
    return f"{http}+{loop}"


@contextlib.contextmanager
def sigterm_as_interrupt() -> Iterator[None]:
    """SIGTERM raises KeyboardInterrupt inside (main thread only), so that a benchmark
    stopped by a timeout or a CI cancel still runs its cleanup: the service it started is
    in its own session and would outlive it."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def on_term(signum: int, frame: object) -> None:
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGTERM, on_term)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)

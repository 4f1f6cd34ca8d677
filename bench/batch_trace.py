"""Worker-side trace of ``ssp batch`` on Dask, for bench/batch_cli.py: each partition's
start, end and CPU seconds, one JSON line per partition appended to the file named by
``SSP_BENCH_TRACE``. Installed by :func:`install` in the client, after the CLI has started
the workers' server (so that the import order under test is the CLI's own)."""

from __future__ import annotations

import os
import time
from typing import Any

import orjson


def traced_run_span(*args: Any, **kwargs: Any) -> tuple[int, int]:
    from ssp_core.interop import scale

    t0, c0 = time.time(), time.process_time()
    run = _ORIGINAL[0] if _ORIGINAL else scale._run_span  # a worker process: unwrapped
    out: tuple[int, int] = run(*args, **kwargs)
    rec = {
        "pid": os.getpid(),
        "start": t0,
        "end": time.time(),
        "cpu_s": time.process_time() - c0,
        "process_cpu_s": time.process_time(),
        "tasks": out[0],
    }
    with open(os.environ["SSP_BENCH_TRACE"], "ab") as f:
        f.write(orjson.dumps(rec) + b"\n")
    return out


_ORIGINAL: list[Any] = []


def install() -> None:
    """Wrap ``scale._run_span`` (in the client; workers run the wrapper, which calls the
    function itself)."""
    from ssp_core.interop import scale

    if scale._run_span is not traced_run_span:
        _ORIGINAL[:] = [scale._run_span]
        scale._run_span = traced_run_span


def main(argv: list[str]) -> int:
    """``app.cli.main`` with the trace installed when the batch command starts."""
    from app import cli

    run = cli.cmd_batch

    def traced(args: Any) -> int:
        install()
        return run(args)

    cli.cmd_batch = traced  # type: ignore[assignment]
    return cli.main(argv)

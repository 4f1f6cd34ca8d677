"""Batches of any size: task files through the vectorised core, in process or on Dask.

:func:`run_local` reads tasks in partitions (:func:`tables.read_tasks`), analyses each
with :func:`tables.analyze_records` (validation, one ``analyze_batch``, flat columns) and
writes the columns (:class:`tables.ResultWriter`). Memory is bounded by the partition:
no step holds more than a few partitions' tasks or results.

On Dask (:func:`run_dask`; ``workers`` > 0 or ``scheduler``): a LocalCluster of
``workers`` single-thread processes (every core by default), or the distributed
scheduler at ``scheduler``. This process reads only where the tasks are
(:func:`layout`: a Parquet file's metadata, a text file's line ends) and cuts the input
into partitions (:func:`spans`): rows of a row group, or a CSV or JSON Lines file's
byte range. Each worker reads its partitions from the input itself and writes their
results next to the output (``OUT.parts/part-NNNNN.*``); this process copies the parts,
in order and as they are done, into the one output and removes them. Nothing but a
partition's place and its row counts passes through Dask. (With a distributed
scheduler, the input and output paths must be on storage every worker sees.) Local
workers fork from a server that has imported the core (:func:`start_worker_server`).

Both ways write the same bytes: the same results, CSV and JSON Lines rows written the
same way, and a Parquet output in row groups of ``partition`` rows however the tasks
were cut (tests/test_interop_cli.py compares them).

Progress is a tqdm bar on stderr, quiet when ``progress`` is False.

The output is written to a temporary file next to it and renamed into place when every
task is done: a run that fails leaves no partial output (and an older file of that name
as it was). Each run returns :class:`Done`, the tasks read and how many of them failed.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import sys
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from ..errors import FormatError
from ..extras import require
from . import tables

PARTITION = 5000  # tasks per partition: ~25 MB of a worker's memory while it analyses
#: an input of at most this many tasks runs in process unless workers or a scheduler are
#: asked for: starting a LocalCluster and shipping partitions costs more than it saves
SMALL_INPUT_TASKS = 20_000


class Done(NamedTuple):
    """What a run did: ``tasks`` read, ``failed`` of them with an error row."""

    tasks: int
    failed: int

    @property
    def analysed(self) -> int:
        return self.tasks - self.failed


def _failed(cols: Mapping[str, np.ndarray]) -> int:
    return int(sum(1 for e in cols["error"].tolist() if e))


@contextlib.contextmanager
def atomic(out: str | Path) -> Iterator[Path]:
    """A temporary path next to ``out`` (same extension), renamed to ``out`` on success and
    removed on failure."""
    final = Path(out)
    tmp = final.with_name(f".{final.stem}.{os.getpid()}.partial{final.suffix}")
    try:
        yield tmp
        if tmp.exists():  # nothing written (no tasks at all): no output either
            os.replace(tmp, final)
    finally:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()


def count_tasks(path: str | Path) -> int:
    """How many tasks a file holds (Parquet: its metadata; otherwise its non-blank lines,
    less a CSV's header), without parsing them."""
    k = tables.kind(path)
    if k == "parquet":
        pq = require("pyarrow.parquet", "batch")

        return int(pq.ParquetFile(path).metadata.num_rows)
    with open(path, "rb") as f:
        n = sum(1 for line in f if line.strip())
    return max(0, n - 1) if k == "csv" else n


def _progress_bar(total: int | None, enabled: bool) -> Any:
    if not enabled:
        return contextlib.nullcontext(None)
    tqdm = require("tqdm", "batch").tqdm

    return tqdm(total=total, unit="task", file=sys.stderr, dynamic_ncols=True)


def run_local(
    inp: str | Path, out: str | Path, *, units: str = "si", partition: int = PARTITION,
    progress: bool = False,
) -> Done:  # fmt: skip
    """The whole file in this process."""
    n = failed = 0
    with atomic(out) as tmp:
        writer = tables.ResultWriter(tmp, units, row_group_rows=partition)
        try:
            with _progress_bar(None, progress) as bar:
                for records in tables.read_tasks(inp, partition):
                    cols = tables.analyze_records(records, n, units)
                    writer.write(cols)
                    n += len(records)
                    failed += _failed(cols)
                    if bar is not None:
                        bar.update(len(records))
        finally:
            writer.close()
    return Done(n, failed)


# -- on Dask ----------------------------------------------------------------------------------
#: the fewest tasks of a partition on Dask (but a row group's or the file's last), ~0.25 s
#: of a worker's time; also the step of a text file's scan
GRANULE = 250


class Layout(NamedTuple):
    """Where an input's tasks are, read without parsing them: a Parquet file's row group
    sizes (its metadata) or a text file's :class:`tables.TextLayout` (one pass over its
    lines)."""

    tasks: int
    groups: tuple[int, ...]
    text: tables.TextLayout | None


def layout(inp: str | Path, partition: int = PARTITION) -> Layout:
    """The :class:`Layout` of the task file ``inp``."""
    if tables.kind(inp) == "parquet":
        pq = require("pyarrow.parquet", "batch")

        meta = pq.ParquetFile(inp).metadata
        groups = tuple(meta.row_group(g).num_rows for g in range(meta.num_row_groups))
        return Layout(sum(groups), groups, None)
    text = tables.scan_text(inp, min(GRANULE, max(1, partition)))
    return Layout(text.tasks, (text.tasks,), text)


class Span(NamedTuple):
    """The tasks ``first`` to ``stop`` of an input, one worker's partition: in Parquet,
    the rows of row group ``group`` from its row ``row``; in a text file, the bytes
    ``byte_start`` to ``byte_stop``, whose first line is the file's line ``line``."""

    first: int
    stop: int
    group: int = -1
    row: int = 0
    byte_start: int = 0
    byte_stop: int = 0
    line: int = 1


def spans(lay: Layout, workers: int, partition: int = PARTITION) -> list[Span]:
    """The input cut into partitions for ``workers`` workers, which take them in order:
    at most ``partition`` tasks, none across a row group, and shorter towards the end
    (a ``2 * workers``-th of what is left, at least :data:`GRANULE`), so that the last
    ones end close together and no worker waits long for another."""
    step = lay.text.step if lay.text is not None else 1
    out: list[Span] = []
    first = 0
    for g, size in enumerate(lay.groups):
        end = first + size
        start = first
        while first < end:
            n = min(partition, max(GRANULE, -(-(lay.tasks - first) // (2 * workers))))
            stop = min(end, first + max(step, n // step * step))
            if lay.text is None:
                out.append(Span(first, stop, g, first - start))
            else:
                a = lay.text.marks[first // step]
                b = lay.text.marks[-(-stop // step)]
                out.append(Span(first, stop, byte_start=a[1], byte_stop=b[1], line=a[2]))
            first = stop
    return out


def _read_span(inp: str, span: Span, fieldnames: Sequence[str] | None) -> list[dict[str, Any]]:
    if span.group >= 0:
        pq = require("pyarrow.parquet", "batch")

        group = pq.ParquetFile(inp).read_row_group(span.group)
        rows = group.slice(span.row, span.stop - span.first).to_pylist()
        return [tables.unflatten(r) for r in rows]
    return tables.read_text_range(inp, span.byte_start, span.byte_stop, span.line, fieldnames)


def _run_span(
    inp: str, span: Span, fieldnames: Sequence[str] | None, part: str, units: str
) -> tuple[int, int]:
    """Worker side: analyse the tasks of ``span`` and write their results to the part
    file ``part`` (in the output's kind; an Arrow IPC file for a Parquet output); the
    number of its tasks and of those that failed."""
    records = _read_span(inp, span, fieldnames)
    if len(records) != span.stop - span.first:
        raise FormatError(f"{inp}: changed while it was read (tasks {span.first} to {span.stop})")
    cols = tables.analyze_records(records, span.first, units)
    if part.endswith(".arrow"):
        ipc = require("pyarrow.ipc", "batch")

        table = tables.to_arrow(cols)
        with ipc.new_file(part, table.schema) as w:
            w.write_table(table)
    else:
        writer = tables.ResultWriter(part, units, header=False)
        try:
            writer.write(cols)
        finally:
            writer.close()
    return len(records), _failed(cols)


@contextlib.contextmanager
def client(workers: int | None = None, scheduler: str | None = None,
           processes: bool = True) -> Iterator[Any]:  # fmt: skip
    """A Dask client: on ``scheduler`` if given, else on a LocalCluster of ``workers``
    single-thread workers (default: every core)."""
    distributed = require("distributed", "batch")
    Client, LocalCluster = distributed.Client, distributed.LocalCluster

    if scheduler:
        with Client(scheduler) as c:
            yield c
        return
    n = workers or os.cpu_count() or 1
    dask = require("dask", "batch")
    with (
        dask.config.set(LOCAL_CONFIG),
        _forked_workers(processes),
        LocalCluster(
            n_workers=n, threads_per_worker=1, processes=processes, dashboard_address=None
        ) as cluster,
        Client(cluster) as c,
    ):
        c.run(_warm)  # compile the programs, while nothing waits on a partition yet
        yield c


#: Dask's settings for a LocalCluster, for a run of a few processes that are busy to
#: the end: a worker holds one partition at a time (by default 1.1 per thread, rounded
#: up: two, so that at the end one worker could wait while the other has a partition
#: queued behind the one it runs), so no work stealing either; no statistical profiler
#: in the workers (it samples the running thread every 10 ms); and the event loops' and
#: monitors' timers at 1-2 s instead of 20-500 ms: idle, a cluster of two workers used
#: 7.5 % of one core in all (3.8 % in this process), 1.7 % with these.
LOCAL_CONFIG = {
    "distributed.scheduler.worker-saturation": 1.0,
    "distributed.scheduler.work-stealing": False,
    "distributed.worker.profile.enabled": False,
    "distributed.admin.tick.interval": "1s",
    "distributed.admin.system-monitor.interval": "2s",
    "distributed.worker.memory.monitor-interval": "1s",
}


# What a local worker process needs, imported once in the server the workers fork from,
# and the environment that server starts in: what Dask gives a worker it spawns
# (distributed.nanny.pre-spawn-environ), above all one BLAS thread. Set after numpy is
# imported, it would not hold: forked workers of a server started without it ran their
# partitions 5 times slower, each worker's OpenBLAS threads spinning beside the other's.
# (app/cli.py starts this server before it imports the core itself, with the same two.)
WORKER_MODULES = ("distributed", "ssp_core.interop.scale", "pyarrow.parquet")
WORKER_ENVIRON = {
    "OMP_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
    "OPENBLAS_NUM_THREADS": "1",
    "MALLOC_TRIM_THRESHOLD_": "65536",
}


def start_worker_server(
    modules: Sequence[str] = WORKER_MODULES, environ: Mapping[str, str] = WORKER_ENVIRON
) -> None:
    """Start (if not yet running) the forkserver local Dask workers fork from, importing
    ``modules`` in ``environ``. It starts in the background: a caller that starts it
    before importing the same modules itself overlaps the two imports."""
    from multiprocessing import forkserver

    saved = {k: os.environ.get(k) for k in environ}
    os.environ.update(environ)
    try:
        forkserver.set_forkserver_preload(list(modules))
        forkserver.ensure_running()
    finally:
        for k, v in saved.items():
            if v is None:
                del os.environ[k]
            else:
                os.environ[k] = v


@contextlib.contextmanager
def _forked_workers(processes: bool) -> Iterator[None]:
    """Local worker processes forked from a server that has imported the core.

    Dask spawns its worker processes by default: each started a fresh interpreter and
    imported distributed, numpy, scipy, cvxpy and pyarrow before its first partition,
    about 2.5 s of both cores on this 2-core machine, during which no task ran (a
    10 000-task file took 9.9 s on two workers against 11.2 s in one process). Forked
    from a forkserver that has imported them once, a worker starts in a few ms.
    """
    if not processes:
        yield
        return
    import dask
    import distributed.utils

    start_worker_server()
    # distributed would otherwise import its optional packages (pandas among them) into
    # this process to set a preload list of its own, which the running server ignores
    distributed.utils._forkserver_preload_set = True
    with dask.config.set({"distributed.worker.multiprocessing-method": "forkserver"}):
        yield


def _warm() -> None:
    """Worker side, before the first partition: one BLAS thread (as WORKER_ENVIRON asks
    when the worker's server starts; this holds on a scheduler's workers too) and the
    programs compiled."""
    from threadpoolctl import threadpool_limits

    from ..analysis import warm_up

    threadpool_limits(limits=1)
    warm_up()


def run_dask(
    inp: str | Path, out: str | Path, c: Any, *, units: str = "si", partition: int = PARTITION,
    progress: bool = False, lay: Layout | None = None,
) -> Done:  # fmt: skip
    """The whole file on the Dask client ``c`` (``lay``: its :func:`layout`, if known).

    Each worker reads its partitions (:func:`spans`) from the input itself and writes
    their results to part files next to the output; this process copies the parts into
    the output in order, each as soon as it and those before it are done, and removes
    them. Nothing but a partition's place and its row counts passes through Dask."""
    lay = lay if lay is not None else layout(inp, partition)
    todo = spans(lay, max(1, len(c.nthreads())), partition)
    fieldnames = lay.text.fieldnames if lay.text is not None else None
    ext = ".arrow" if tables.kind(out) == "parquet" else Path(out).suffix
    n = failed = 0
    with atomic(out) as tmp:
        parts = Path(f"{tmp}.parts")
        shutil.rmtree(parts, ignore_errors=True)
        parts.mkdir()
        names = [str(parts / f"part-{k:05d}{ext}") for k in range(len(todo))]
        try:
            futures = [
                c.submit(_run_span, str(inp), s, fieldnames, name, units, pure=False)
                for s, name in zip(todo, names, strict=True)
            ]
            writer = tables.ResultWriter(tmp, units, row_group_rows=partition)
            try:
                with _progress_bar(lay.tasks, progress) as bar:
                    for f, name in zip(futures, names, strict=True):
                        k, e = f.result()
                        writer.append_part(name)
                        os.remove(name)
                        n, failed = n + k, failed + e
                        if bar is not None:
                            bar.update(k)
            except BaseException:
                c.cancel(futures)  # a partition failed (or ^C): the rest are not wanted
                raise
            finally:
                writer.close()
        finally:
            shutil.rmtree(parts, ignore_errors=True)
        if n != lay.tasks:  # never: every span is checked; but never lose a row silently
            raise FormatError(f"{inp}: {n} tasks analysed of {lay.tasks}")
    return Done(n, failed)


def read_results(path: str | Path) -> Mapping[str, np.ndarray]:
    """A results file (any of the three kinds) as columns, for tests and comparisons."""
    k = tables.kind(path)
    if k == "parquet":
        pq = require("pyarrow.parquet", "batch")

        t = pq.read_table(path)
        return {
            name: np.asarray(t.column(name).to_pylist(), dtype=object) for name in t.column_names
        }
    raise ValueError("read_results reads Parquet")

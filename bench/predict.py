"""Benchmark of predicted lifts (docs/model.md §18): WE9, WE10 and WE11 end to end.

    python -m bench.predict            # each worked example 5 times over HTTP
    python -m bench.predict --quick    # 2 times each
    python -m bench.predict --against DIR   # and the same requests to DIR's service

Each request is ``POST /v1/motions:predict`` of the worked example's request, end to end
(the prediction, the motion's §14 analysis, the whole response read), against a service
started as ``bench.http`` starts it (``python -m app`` on a free loopback port, one
worker, no batch pool). Reported per example: the median and the maximum (targets: at
most 1 s median, none over 2 s), the solver's iterations and starts, and the machine's
load average, which shows in the numbers. Beside them, in process, the cost of one
evaluation of J, R and the constraints, of the exact derivatives the solver uses
(``Problem.linearise``) and of the central-difference batch they replace (the 2 · 5K + 1
coefficient sets at once).

``--against DIR`` starts a second service from another source tree of the project (for
example ``git archive <commit> | tar -x -C DIR``; it runs with this interpreter where DIR
has no ``.venv``) and sends each request to both in turn, so that both see the same load:
a before/after comparison in one run, with the ratio of the medians.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import statistics
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import httpx
import numpy as np

from ssp_core import predict as predict_mod
from tests.worked_examples import PREDICTIONS

from . import http as http_mod
from .http import Server, running
from .http import log as _http_log


def log(msg: str) -> None:
    _http_log(msg, "bench.predict")


@dataclass
class _TreeServer(Server):
    """A :class:`Server` of another source tree of the project."""

    root: Path = http_mod.ROOT

    def start(self) -> None:
        saved = http_mod.ROOT
        http_mod.ROOT = self.root  # where Server.start runs ``python -m app``
        try:
            super().start()
        finally:
            http_mod.ROOT = saved


def _evaluation_costs() -> tuple[float, float, float]:
    """(one set, its exact derivatives, one central-difference batch) times, s, for WE9."""
    req = predict_mod.PredictRequest.from_dict(PREDICTIONS["WE9"]["request"])
    body = predict_mod.body_of(req)
    st = predict_mod._setting(req, body)
    start = predict_mod._boundary(req, body, st, "start")
    end = predict_mod._boundary(req, body, st, "end")
    prob = predict_mod.Problem(body, np.radians(start.q_deg), np.radians(end.q_deg), st)
    out = []
    for nb in (1, 2 * prob.n_var + 1):
        c = np.zeros((nb, 5, st.terms))
        t0 = time.perf_counter()
        for _ in range(30):
            prob.evaluate(c)
        out.append((time.perf_counter() - t0) / 30)
        if nb == 1:
            t0 = time.perf_counter()
            for _ in range(30):
                prob.linearise(c[0])
            out.append((time.perf_counter() - t0) / 30)
    return out[0], out[1], out[2]


@contextlib.contextmanager
def _services(against: Path | None) -> Iterator[dict[str, httpx.Client]]:
    """This tree's service ("this") and, with ``against``, that tree's ("against")."""
    servers = {"this": Server(batch_processes=1, workers=1)}
    if against is not None:
        servers["against"] = _TreeServer(batch_processes=1, workers=1, root=against)
    with contextlib.ExitStack() as stack:
        for server in servers.values():
            stack.enter_context(running(server))
        clients = {}
        for name, server in servers.items():
            server.wait_ready()
            clients[name] = stack.enter_context(httpx.Client(base_url=server.base, timeout=300.0))
        yield clients


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument(
        "--against", type=Path, default=None, help="another source tree to compare with"
    )
    args = parser.parse_args(argv)
    repeats = 2 if args.quick else 5
    one, exact, batch = _evaluation_costs()
    log(
        f"in process: one evaluation {one * 1e3:.2f} ms, with its exact derivatives "
        f"{exact * 1e3:.2f} ms ({exact / one:.1f} x one), the central-difference batch of "
        f"41 sets they replace {batch * 1e3:.2f} ms ({batch / one:.1f} x one)"
    )
    against = args.against.resolve() if args.against is not None else None
    with _services(against) as clients:
        for name, ex in PREDICTIONS.items():
            times: dict[str, list[float]] = {k: [] for k in clients}
            solver: dict[str, dict[str, object]] = {}
            loads = []
            for _ in range(repeats):
                for which, client in clients.items():
                    t0 = time.perf_counter()
                    r = client.post("/v1/motions:predict", json=ex["request"])
                    body = r.read()
                    times[which].append(time.perf_counter() - t0)
                    assert r.status_code == 200, body[:300]
                    solver[which] = r.json()["prediction"]["solver"]
                    loads.append(os.getloadavg()[0])
            load = f"load average {min(loads):.1f}-{max(loads):.1f}"
            for which, ts in times.items():
                med, worst = statistics.median(ts), max(ts)
                verdict = "ok" if med <= 1.0 and worst <= 2.0 else "over target"
                last = solver[which]
                label = name if which == "this" else f"{name} ({against})"
                log(
                    f"{label}: median {med:.2f} s, max {worst:.2f} s over {repeats} "
                    f"({last['iterations']} iterations, {last['starts']} start(s), "
                    f"{last['chosen']}); {load}: {verdict}"
                )
            if "against" in times:
                ratio = statistics.median(times["this"]) / statistics.median(times["against"])
                log(f"{name}: this tree's median / the other's = {ratio:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

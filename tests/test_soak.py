"""A short soak of the real service (bench/soak.py): ``python -m app`` with two workers on a
loopback port, 8 s at 16 connections of mixed valid and invalid requests after a 2 s
warm-up.

What it asserts: every request answered with what its kind should get, no 5xx, no
connection error, no worker lost, /livez answering every sample on each worker (how fast
is not asserted: tests do not time things). The documented run (``python -m bench.soak``:
60 s at 64 connections) also holds the /livez tail (max and p99) to 50 ms and the workers'
memory growth to under 10 %; this short run measures and prints both (``pytest -s``) but
does not hold them: in CI the same two cores also run the load generator, the sampler and
the other half of the test suite (pytest -n 2), so a single late sample says more about
the machine than about the service, and a 2 s warm-up is too short for memory to settle.
"""

from __future__ import annotations

import math

import pytest

from bench import soak

pytestmark = pytest.mark.slow

SECONDS = 8
CONNECTIONS = 16


@pytest.fixture(scope="module")
def report() -> soak.Report:
    r = soak.run(
        seconds=SECONDS,
        connections=CONNECTIONS,
        workers=2,
        warmup=2,
        livez_ms=None,  # measured, printed, not a target here (see above)
        rss_growth_pct=None,
    )
    print(r.table())
    return r


def test_every_request_is_answered_as_its_kind_should_be(report):
    assert report.requests > 0
    assert report.by_class.get("5xx", 0) == 0, report.table()
    assert report.unexpected == 0, report.unexpected_examples[:5]
    assert report.errors == {}, report.errors


def test_the_mix_reached_every_kind_of_request(report):
    kinds = {name.split(" (")[0] for name in report.by_kind}
    assert len(kinds) == len(soak._mix())
    statuses = {k["status"] for k in report.by_kind.values()}
    assert statuses == {200, 400, 415, 422}


def test_both_workers_served_and_survived(report):
    assert not report.workers_replaced
    assert len(report.rss_kib) == 2
    assert all(r["end"] > 0 and math.isfinite(r["growth_pct"]) for r in report.rss_kib.values())


def test_livez_answered_every_sample_on_each_worker(report):
    assert report.livez_errors == []
    per_worker = {pid: s for pid, s in report.livez.items() if pid != "all"}
    assert len(per_worker) == 2
    expected = report.livez_ticks  # however many the run fitted in: tests do not time
    assert expected > 0
    assert all(s["samples"] == expected for s in per_worker.values()), report.livez
    assert report.targets[f"/livez answered every sample ({2 * expected})"]


def test_the_report_holds_its_targets_when_asked():
    """The targets are checked, not just printed: the same measurements against a target
    no run can meet (0 ms) fail, and against a generous one pass."""
    tally = soak.Tally()
    tally.statuses[("l4l5", 200)] = 10
    tally.latencies["l4l5"] = [0.01] * 10
    snap = soak.Snapshot({1: 100_000}, {1: 0.0}, 0.0, (0.0, 0.0))
    end = soak.Snapshot({1: 105_000}, {1: 1.0}, 0.5, (2.0, 4.0))
    samples = {"samples": {"1": [3.0, 4.0]}, "errors": [], "ticks": 2}

    def report(livez_ms: float, rss_pct: float, **change) -> soak.Report:
        return soak._report(
            2, 1, 1, 1, tally, snap, end, {**samples, **change}, False, livez_ms, rss_pct
        )

    assert report(50, 10).ok
    assert not report(0, 10).ok  # /livez over 0 ms
    assert not report(50, 1).ok  # 5 % growth over 1 %
    assert not report(50, 10, errors=["worker 1: reset"]).ok
    assert not report(50, 10, ticks=3).ok  # a sample missing
    tally.statuses[("l4l5", 500)] = 1
    assert not report(50, 10).ok

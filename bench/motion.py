"""Benchmark of motions (docs/model.md §14): cost per frame, a motion over HTTP, memory.

    python -m bench.motion            # the full run: 1 000 frames in process, over HTTP,
                                      # and the worker's memory for 20 000 frames
    python -m bench.motion --quick    # a smoke run (300 frames, 2 000 for the memory)

Measures, in one run:

1. In process: the cost per frame of ``analyze_motion`` (smoothing, kinematics, the
   static and the dynamic analysis of every frame with both L4/L5 solutions, the
   summaries) against the cost per task of ``analyze_batch`` of the same frames as
   tasks (one static analysis each), measured alternately; the ratio (target <= 2.5:
   a motion frame is two analyses plus its share of the kinematics). The kinematics
   and inertial loads alone, per frame, beside it.
2. Over HTTP: ``POST /v1/motions`` with a 1 000-frame motion, end to end (the whole
   response read), the median of 3 (target <= 2 s). The service is started as
   ``bench.http`` starts it (``python -m app`` on a free loopback port, here one worker
   and no batch pool), with a request timeout long enough for the memory run.
3. The peak resident memory (VmHWM) of that worker after a 20 000-frame motion (target
   <= 1 GB).

The motion is a repeated stoop lift with both hands holding 6 kg, smoothed at 6 Hz,
60 Hz. The machine's other load shows in the numbers; the ratio is measured
interleaved so that both sides see the same machine.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import time
from typing import Any

import httpx
import numpy as np
import orjson

import ssp_core
from ssp_core import landmarks, linkage, motion
from ssp_core.anthropometry import Bodies

from . import proc
from .http import Server, log, running

RATE_HZ = 60.0


def lift_motion(n: int, rate_hz: float = RATE_HZ) -> dict[str, Any]:
    """A stoop lift repeated every 3 s: trunk 25-90°, knees and arms following, 6 kg in
    each hand, a little twist; ``n`` frames at ``rate_hz``."""
    frames = []
    for k in range(n):
        t = k / rate_hz
        phase = 0.5 * (1 - math.cos(2 * math.pi * t / 3.0))  # 0 stooped .. 1 erect
        flexion = 25 + 65 * phase
        arm = {"vertical_deg": -90 + 30 * (1 - phase), "horizontal_deg": 90}
        fore = {"vertical_deg": -80 + 20 * (1 - phase), "horizontal_deg": 95}
        legs = {"upper_leg_deg": 90 + 25 * (1 - phase), "lower_leg_deg": 90 - 10 * (1 - phase)}
        frames.append(
            {
                "posture": {
                    "trunk": {
                        "flexion_deg": flexion,
                        "lateral_bend_deg": 3 * math.sin(t),
                        "axial_rotation_deg": 10 * math.sin(2 * math.pi * t / 3.0),
                    },
                    "right": {"upper_arm": arm, "forearm": fore, **legs},
                    "left": {"upper_arm": arm, "forearm": fore, **legs},
                },
                "held_mass_kg": {"right": 6.0, "left": 6.0},
            }
        )
    return {"subject": {"sex": "male", "percentile": 50}, "rate_hz": rate_hz, "frames": frames}


def as_tasks(m: dict[str, Any]) -> list[ssp_core.Task]:
    """Each frame as a task (the held masses as hand loads straight down)."""
    out = []
    for f in m["frames"]:
        loads = {
            s: {"magnitude_n": w * 9.81, "vertical_deg": -90, "horizontal_deg": 90}
            for s, w in f["held_mass_kg"].items()
        }
        out.append(
            ssp_core.Task.from_dict(
                {"subject": m["subject"], "posture": f["posture"], "hand_loads": loads}
            )
        )
    return out


def per_frame_costs(n: int, repeats: int) -> dict[str, float]:
    """(µs per motion frame, µs per batch task, µs per frame of kinematics) medians."""
    m = motion.Motion.from_dict(lift_motion(n))
    tasks = as_tasks(lift_motion(n))
    ssp_core.analyze_motion(m)  # warm
    ssp_core.analyze_batch(tasks)
    frame_us, task_us, kin_us = [], [], []
    angles = landmarks.posture_row
    rows = np.array([angles(f.posture.model_dump()) for f in m.frames])  # type: ignore[union-attr]
    H, mass = (
        ssp_core.analyze_batch(tasks[:1]).stature_m[0],
        ssp_core.analyze_batch(tasks[:1]).mass_kg[0],
    )
    bodies = Bodies(np.full(n, H), np.full(n, mass))
    held = np.full((n, 2), 6.0)
    for _ in range(repeats):
        t0 = time.perf_counter()
        ssp_core.analyze_motion(m)
        frame_us.append((time.perf_counter() - t0) / n * 1e6)
        t0 = time.perf_counter()
        ssp_core.analyze_batch(tasks)
        task_us.append((time.perf_counter() - t0) / n * 1e6)
        t0 = time.perf_counter()
        smoothed = motion.smooth(rows, RATE_HZ, 6.0)
        post = landmarks.posture_arrays(smoothed)
        kin = motion.kinematics(linkage.build(bodies, post), post, RATE_HZ)
        motion.inertial_loads("male", float(mass), float(H), kin, held)
        kin_us.append((time.perf_counter() - t0) / n * 1e6)
    return {
        "frame_us": statistics.median(frame_us),
        "task_us": statistics.median(task_us),
        "kinematics_us": statistics.median(kin_us),
    }


def post_motion(client: httpx.Client, body: bytes) -> tuple[float, int]:
    t0 = time.perf_counter()
    r = client.post("/v1/motions", content=body, headers={"content-type": "application/json"})
    r.read()
    elapsed = time.perf_counter() - t0
    if r.status_code != 200:
        raise RuntimeError(f"POST /v1/motions answered {r.status_code}: {r.text[:300]}")
    return elapsed, len(r.content)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="a smoke run")
    args = parser.parse_args(argv)
    n_core = 300 if args.quick else 1000
    n_http = 300 if args.quick else 1000
    n_memory = 2000 if args.quick else 20_000
    repeats = 3

    log(f"in process: {n_core} frames, {repeats} rounds")
    costs = per_frame_costs(n_core, repeats)
    ratio = costs["frame_us"] / costs["task_us"]

    os.environ["SSP_REQUEST_TIMEOUT_S"] = "900"
    os.environ["SSP_MOTION_MAX_FRAMES"] = str(max(20_000, n_memory))
    server = Server(batch_processes=1, workers=1)
    with running(server):
        server.wait_ready()
        worker = server.worker_pids[0]
        with httpx.Client(base_url=server.base, timeout=900) as client:
            body = orjson.dumps(lift_motion(n_http))
            post_motion(client, body)  # warm
            times = [post_motion(client, body)[0] for _ in range(3)]
            http_s = statistics.median(times)
            before_kib = proc.status_kib(worker, "VmHWM") or 0
            log(f"memory: one {n_memory}-frame motion")
            big = orjson.dumps(lift_motion(n_memory))
            big_s, big_bytes = post_motion(client, big)
            hwm_kib = proc.status_kib(worker, "VmHWM") or 0

    rows = [
        (
            "motion frame in process (static + dynamic + kinematics)",
            f"{costs['frame_us']:.0f} µs",
            "",
        ),
        ("single-task analysis in a batch, per task", f"{costs['task_us']:.0f} µs", ""),
        ("  ratio frame / task", f"{ratio:.2f}", "<= 2.5"),
        (
            "  of which smoothing + kinematics + inertial loads, per frame",
            f"{costs['kinematics_us']:.1f} µs",
            "",
        ),
        (
            f"POST /v1/motions, {n_http} frames, end to end (median of 3)",
            f"{http_s:.2f} s",
            "<= 2 s",
        ),
        (f"POST /v1/motions, {n_memory} frames, end to end", f"{big_s:.1f} s", ""),
        ("  request body / response body", f"{len(big) / 1e6:.1f} / {big_bytes / 1e6:.1f} MB", ""),
        ("worker VmHWM before it", f"{before_kib / 1024:.0f} MiB", ""),
        (f"worker VmHWM after {n_memory} frames", f"{hwm_kib / 1024:.0f} MiB", "<= 1024 MiB"),
    ]
    width = max(len(r[0]) for r in rows)
    print(f"\n{'measure':<{width}}  {'value':>18}  target")
    for name, value, target in rows:
        print(f"{name:<{width}}  {value:>18}  {target}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""Random valid tasks for the benchmarks (fixed seed), as HTTP-API dicts."""

from __future__ import annotations

from typing import Any

import numpy as np

from ssp_core import Task, analyze_batch


def random_task(rng: np.random.Generator) -> dict[str, Any]:
    def seg() -> dict[str, float]:
        return {
            "vertical_deg": float(rng.uniform(-90, 90)),
            "horizontal_deg": float(rng.uniform(-180, 180)),
        }

    def side() -> dict[str, Any]:
        return {
            "upper_arm": seg(),
            "forearm": seg(),
            "upper_leg_deg": float(rng.uniform(60, 150)),
            "lower_leg_deg": float(rng.uniform(40, 110)),
        }

    def load() -> dict[str, float]:
        return {
            "magnitude_n": float(rng.uniform(0, 300)),
            "vertical_deg": float(rng.uniform(-90, 90)),
            "horizontal_deg": float(rng.uniform(-180, 180)),
        }

    return {
        "subject": {
            "sex": str(rng.choice(["male", "female"])),
            "percentile": float(rng.uniform(1, 99)),
        },
        "posture": {
            "trunk": {
                "flexion_deg": float(rng.uniform(0, 180)),
                "lateral_bend_deg": float(rng.uniform(-60, 60)),
                "axial_rotation_deg": float(rng.uniform(-90, 90)),
            },
            "right": side(),
            "left": side(),
        },
        "hand_loads": {"right": load(), "left": load()},
        "options": {"support": str(rng.choice(["both", "both", "right", "left"]))},
    }


def random_valid_tasks(n: int, seed: int = 2026) -> list[dict[str, Any]]:
    """``n`` random tasks over the valid domain that the model analyses (none lifted off)."""
    rng = np.random.default_rng(seed)
    out: list[dict[str, Any]] = []
    while len(out) < n:
        batch = [random_task(rng) for _ in range(n - len(out))]
        ok = analyze_batch([Task.from_dict(t) for t in batch]).ok.tolist()
        out += [t for t, valid in zip(batch, ok, strict=True) if valid]
    return out


# A realistic lift: stooped over a box near the floor, 15 kg held in both hands.
FLOOR_LIFT: dict[str, Any] = {
    "subject": {"sex": "male", "percentile": 50},
    "posture": {
        "trunk": {"flexion_deg": 30, "lateral_bend_deg": 0, "axial_rotation_deg": 0},
        **{
            s: {
                "upper_arm": {"vertical_deg": -75, "horizontal_deg": 90},
                "forearm": {"vertical_deg": -80, "horizontal_deg": 90},
                "upper_leg_deg": 110,
                "lower_leg_deg": 75,
            }
            for s in ("right", "left")
        },
    },
    "hand_loads": {
        s: {"magnitude_n": 73.6, "vertical_deg": -90, "horizontal_deg": 90}
        for s in ("right", "left")
    },
}

"""docs/model.md §12: the model's invariants, as property tests over the whole valid domain.

The suite runs over both solver paths: ``single`` analyses each task alone (a batch of
one); ``batch`` analyses the tasks together with others in one array pipeline.
"""

from __future__ import annotations

import json
import math
from typing import Any

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from bench import tasks as bench_tasks
from ssp_core import InvalidInput, Task, analysis
from ssp_core.lowback.schultz import MUSCLE_NAMES
from ssp_core.task import Subject

from . import support as S
from .support import analyses_json as analyze_many

PROPS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
FILLER = [S.WORKED_EXAMPLES["WE3"], S.WORKED_EXAMPLES["WE5"]]


def run(path: str, tasks: list[dict[str, Any]]) -> list[dict[str, Any] | InvalidInput]:
    built = [Task.from_dict(t) for t in tasks]
    if path == "single":
        return [analyze_many([t])[0] for t in built]
    fill = [Task.from_dict(t) for t in FILLER]
    out = analyze_many([*fill, *built, *fill])
    return out[len(fill) : len(fill) + len(built)]


@pytest.fixture(params=["single", "batch"], scope="module")
def path(request: pytest.FixtureRequest) -> str:
    return str(request.param)


# --- equilibrium ------------------------------------------------------------------------
@PROPS
@given(task=S.tasks)
def test_equilibrium_residuals_vanish(path: str, task: dict[str, Any]) -> None:
    (r,) = run(path, [task])
    if isinstance(r, InvalidInput):
        assert r.pointer == "/hand_loads"  # the only rejection left after validation
        return
    bw, h = S.weight_and_height(r)
    assert r["equilibrium"]["max_force_residual_n"] < 1e-9 * bw
    assert r["equilibrium"]["max_moment_residual_nm"] < 1e-9 * bw * h, json.dumps(task)
    for value in S.flatten(r).values():
        if isinstance(value, float):
            assert math.isfinite(value)


# --- mirror symmetry ----------------------------------------------------------------------
def _mirror_joint(name: str) -> str:
    if name.startswith("right_"):
        return "left_" + name[6:]
    if name.startswith("left_"):
        return "right_" + name[5:]
    return name


def mirrored_expectation(r: dict[str, Any]) -> dict[str, float]:
    """What the mirrored task's analysis must be, for the quantities §12 names."""
    out: dict[str, float] = {}
    for j, v in r["joints"].items():
        m = _mirror_joint(j)
        for k in ("position_m", "force_n"):
            x, y, z = v[k]
            out[f"joints/{m}/{k}"] = (-x, y, z)
        mx, my, mz = v["moment_nm"]
        out[f"joints/{m}/moment_nm"] = (mx, -my, -mz)
    l5 = r["low_back"]["l5s1"]
    for k in (
        "compression_n",
        "shear_anterior_n",
        "erector_force_n",
        "rectus_force_n",
        "abdominal_force_n",
        "extension_moment_nm",
    ):
        out[f"l5s1/{k}"] = l5[k]
    for k in ("shear_lateral_n", "lateral_bending_moment_nm", "twisting_moment_nm"):
        out[f"l5s1/{k}"] = -l5[k]
    for sol in ("min_intensity", "min_compression"):
        s = r["low_back"]["l4l5"][sol]
        out[f"{sol}/compression_n"] = s["compression_n"]
        out[f"{sol}/shear_anterior_n"] = s["shear_anterior_n"]
        out[f"{sol}/shear_lateral_n"] = -s["shear_lateral_n"]
        for name, f in s["muscles_n"].items():
            out[f"{sol}/muscles_n/{_mirror_joint(name)}"] = f
    cx, cy = r["balance"]["center_of_pressure_m"]
    out["cop"] = (-cx, cy)
    out["free_moment"] = -r["ground"]["free_moment_nm"]
    out["share_right"] = r["balance"]["load_share"]["left"]
    out["margin"] = r["balance"]["margin_m"]
    return out


def observed(r: dict[str, Any]) -> dict[str, float]:
    out: dict[str, float] = {}
    for j, v in r["joints"].items():
        for k in ("position_m", "force_n", "moment_nm"):
            out[f"joints/{j}/{k}"] = tuple(v[k])
    for k, v in r["low_back"]["l5s1"].items():
        if k not in ("verdict", "disc_tilt_deg"):
            out[f"l5s1/{k}"] = v
    for sol in ("min_intensity", "min_compression"):
        s = r["low_back"]["l4l5"][sol]
        for k in ("compression_n", "shear_anterior_n", "shear_lateral_n"):
            out[f"{sol}/{k}"] = s[k]
        for name, f in s["muscles_n"].items():
            out[f"{sol}/muscles_n/{name}"] = f
    out["cop"] = tuple(r["balance"]["center_of_pressure_m"])
    out["free_moment"] = r["ground"]["free_moment_nm"]
    out["share_right"] = r["balance"]["load_share"]["right"]
    out["margin"] = r["balance"]["margin_m"]
    return out


@PROPS
@given(task=S.tasks)
def test_mirror_symmetry(path: str, task: dict[str, Any]) -> None:
    r, m = run(path, [task, S.mirror_task(task)])
    assert isinstance(r, InvalidInput) == isinstance(m, InvalidInput)
    if isinstance(r, InvalidInput):
        return
    bw, h = S.weight_and_height(r)
    want, got = mirrored_expectation(r), observed(m)
    for key, w in want.items():
        g = got[key]
        w_t, g_t = (w, g) if isinstance(w, tuple) else ((w,), (g,))
        # forces to 1e-7 BW, moments to 1e-7 BW H, lengths to 1e-9 H; the LP answers are
        # unique only up to the solver's tolerance on the optimal face
        scale = (
            h
            if "position" in key or key in ("cop", "margin")
            else bw * h
            if "moment" in key
            else bw
        )
        tol = (1e-9 if "position" in key or key == "cop" else 1e-6) * scale
        for a, b in zip(w_t, g_t, strict=True):
            assert abs(a - b) <= tol, (key, w, g)
    assert sorted(w["code"] for w in r["warnings"]) == sorted(w["code"] for w in m["warnings"])


symmetric_tasks = st.builds(
    lambda subj, trunk, arm, legs, ld, opts: {
        "subject": subj,
        "posture": {
            "trunk": dict(trunk, lateral_bend_deg=0.0, axial_rotation_deg=0.0),
            "right": dict(arm, **legs),
            "left": dict(arm, **legs),
        },
        **(
            {
                "hand_loads": {
                    "right": ld,
                    "left": dict(ld, horizontal_deg=S.wrap_deg(180 - ld["horizontal_deg"])),
                }
            }
            if ld
            else {}
        ),
        "options": opts,
    },
    S.subjects,
    S.trunks,
    st.fixed_dictionaries({"upper_arm": S.segments, "forearm": S.segments}),
    st.fixed_dictionaries({"upper_leg_deg": st.floats(0, 180), "lower_leg_deg": st.floats(0, 180)}),
    st.one_of(st.none(), S.hand_loads),
    st.fixed_dictionaries(
        {},
        optional={
            "trunk": st.fixed_dictionaries(
                {"depth_m": st.floats(0.1, 0.5), "width_m": st.floats(0.15, 0.6)}
            )
        },
    ),
)


@PROPS
@given(task=symmetric_tasks)
def test_symmetric_task_gives_symmetric_muscles(path: str, task: dict[str, Any]) -> None:
    (r,) = run(path, [task])
    assume(not isinstance(r, InvalidInput))
    for sol in ("min_intensity", "min_compression"):
        f = r["low_back"]["l4l5"][sol]["muscles_n"]
        for name in MUSCLE_NAMES[:5]:
            other = "left_" + name[len("right_") :]
            assert abs(f[name] - f[other]) <= 1e-9, (sol, name, f[name], f[other])


# --- monotonicity ----------------------------------------------------------------------------
def _with_downward(load: dict[str, float] | None, added_n: float) -> dict[str, float]:
    """``load`` plus ``added_n`` straight down, as one hand load (the vector sum)."""
    v = [0.0, 0.0, -added_n]
    if load is not None:
        e, a = math.radians(load["vertical_deg"]), math.radians(load["horizontal_deg"])
        m = load["magnitude_n"]
        v = [
            m * math.cos(e) * math.cos(a),
            m * math.cos(e) * math.sin(a),
            m * math.sin(e) - added_n,
        ]
    mag = math.sqrt(sum(c * c for c in v))
    return {
        "magnitude_n": mag,
        "vertical_deg": math.degrees(math.asin(max(-1.0, min(1.0, v[2] / mag)))),
        "horizontal_deg": math.degrees(math.atan2(v[1], v[0])),
    }


@PROPS
@given(
    base=S.tasks,
    flexion=st.floats(66, 180),
    added=st.floats(1, 500),
    hand=st.sampled_from(["right", "left"]),
)
def test_l5s1_compression_grows_with_a_downward_load_in_front(
    path: str, base: dict[str, Any], flexion: float, added: float, hand: str
) -> None:
    base["posture"]["trunk"]["flexion_deg"] = flexion
    heavier = {**base, "hand_loads": dict(base.get("hand_loads", {}))}
    heavier["hand_loads"][hand] = _with_downward(heavier["hand_loads"].get(hand), added)
    assume(heavier["hand_loads"][hand]["magnitude_n"] <= 4448)  # the accepted maximum
    before, after = run(path, [base, heavier])
    assume(not isinstance(before, InvalidInput) and not isinstance(after, InvalidInput))
    assume(
        after["joints"][f"{hand}_hand"]["position_m"][1] > after["joints"]["l5s1"]["position_m"][1]
    )
    # "active" means more than rounding: with the abdominal force at its cap E / d_A the
    # erector force is zero up to ~1e-13 N, and there compression may fall (§6)
    active = 1e-9 * S.weight_and_height(before)[0]
    assume(
        before["low_back"]["l5s1"]["erector_force_n"] > active
        and after["low_back"]["l5s1"]["erector_force_n"] > active
    )
    tol = 1e-9 * max(1.0, before["low_back"]["l5s1"]["compression_n"])
    assert (
        after["low_back"]["l5s1"]["compression_n"]
        >= before["low_back"]["l5s1"]["compression_n"] - tol
    )


def _reaching_forward(task: dict[str, Any], horizontal: float, flexion: float) -> dict[str, Any]:
    """``task`` with both arms' segments at ``horizontal`` deg and the trunk at ``flexion``:
    most such tasks meet the premises below, which drawing the whole domain left to chance
    (hypothesis's filter health check failed now and then)."""
    for side in ("right", "left"):
        for seg in ("upper_arm", "forearm"):
            task["posture"][side][seg] = dict(task["posture"][side][seg], horizontal_deg=horizontal)
    task["posture"]["trunk"]["flexion_deg"] = flexion
    return task


@PROPS
@given(
    task=st.builds(_reaching_forward, symmetric_tasks, st.floats(45, 135), st.floats(30, 150)),
    added=st.floats(1, 500),
)
def test_l4l5_compression_grows_with_symmetric_loads_in_front(
    path: str, task: dict[str, Any], added: float
) -> None:
    task.pop("hand_loads", None)
    heavier = {**task, "hand_loads": {"right": S.load(added), "left": S.load(added)}}
    before, after = run(path, [task, heavier])
    assume(not isinstance(before, InvalidInput) and not isinstance(after, InvalidInput))
    l4y = after["joints"]["l4l5"]["position_m"][1]
    assume(all(after["joints"][f"{s}_hand"]["position_m"][1] > l4y for s in ("right", "left")))
    # a flexing L4/L5 moment: the load tends to bend the trunk forward (local lateral axis)
    assume(before["low_back"]["l4l5"]["load_local"]["moment_nm"][0] < 0)
    # and a trunk axis that rises from L4/L5: docs/model.md §12 leaves this out, but when the
    # axis points below the horizontal (trunk flexed past horizontal with the pelvis
    # rotated) a downward load pulls along it and relieves the disc by more than its
    # small extra moment adds (found by this test: flexion 0, 2 x 1 N, -0.27 N).
    j = after["joints"]
    shoulder_z = 0.5 * (j["right_shoulder"]["position_m"][2] + j["left_shoulder"]["position_m"][2])
    assume(shoulder_z >= j["l4l5"]["position_m"][2])
    for sol in ("min_intensity", "min_compression"):
        c0 = before["low_back"]["l4l5"][sol]["compression_n"]
        c1 = after["low_back"]["l4l5"][sol]["compression_n"]
        assert c1 >= c0 - 1e-6 * max(abs(c0), 1000.0), (sol, c0, c1)


# --- the two L4/L5 solutions ----------------------------------------------------------------------
@PROPS
@given(task=S.tasks)
def test_min_intensity_compression_is_at_least_min_compression(
    path: str, task: dict[str, Any]
) -> None:
    (r,) = run(path, [task])
    assume(not isinstance(r, InvalidInput))
    l4 = r["low_back"]["l4l5"]
    bw, _ = S.weight_and_height(r)
    slack = 1e-6 * max(abs(l4["min_compression"]["compression_n"]), bw)  # the uniqueness slack
    assert l4["min_intensity"]["compression_n"] >= l4["min_compression"]["compression_n"] - slack
    assert l4["min_intensity"]["exceeds_capacity"] == l4["min_compression"]["exceeds_capacity"]
    cap = task.get("options", {}).get("intensity_cap_n_per_cm2", 100.0)
    if not l4["min_intensity"]["exceeds_capacity"]:
        assert l4["min_compression"]["intensity_n_per_cm2"] <= cap * (1 + 1e-9)


# --- neutral standing ------------------------------------------------------------
@pytest.mark.parametrize("sex", ["male", "female"])
@pytest.mark.parametrize("percentile", [1, 5, 25, 50, 75, 95, 99])
def test_neutral_standing_without_load(path: str, sex: str, percentile: float) -> None:
    (r,) = run(path, [S.task(sex, percentile, 90)])
    l5 = r["low_back"]["l5s1"]
    bw = r["subject"]["mass_kg"] * 9.81
    above = (0.418 + 2 * 0.0235 + 2 * 0.0287) * bw  # trunk and both arms (docs/model.md §2)
    assert abs(l5["erector_force_n"]) < 1e-9  # zero up to rounding of cos(-90°)
    assert l5["compression_n"] == pytest.approx(above * math.cos(math.radians(40)), rel=1e-12)


# --- batch and single agree --------------------------------------------------
def _assert_agree(together: list[Any], alone: list[Any]) -> None:
    for a, b in zip(together, alone, strict=True):
        assert isinstance(a, InvalidInput) == isinstance(b, InvalidInput)
        if isinstance(a, InvalidInput):
            assert a.pointer == b.pointer
        else:
            S.assert_close(a, b, rel=1e-12)


@settings(max_examples=25, deadline=None)
@given(batch=st.lists(S.tasks, min_size=1, max_size=6))
def test_batch_and_single_agree(batch: list[dict[str, Any]]) -> None:
    _assert_agree(run("batch", batch), run("single", batch))


@given(subjects=st.lists(S.subjects, min_size=1, max_size=analysis._BODIES_ONE_BY_ONE))
def test_bodies_one_by_one_are_the_bodies_of_a_large_batch(subjects: list[dict[str, Any]]) -> None:
    """A few subjects' bodies come from a memory of percentiles, a large batch's from one
    vectorised pass per sex: bit for bit the same statures and masses."""
    typed = [Subject.model_validate(s) for s in subjects]
    few = analysis.bodies_of(typed)
    repeats = analysis._BODIES_ONE_BY_ONE // len(typed) + 1  # past the one-by-one path
    many = analysis.bodies_of(typed * repeats)
    n = len(typed)
    assert few.stature_m.tobytes() == many.stature_m[:n].tobytes()
    assert few.mass_kg.tobytes() == many.mass_kg[:n].tobytes()
    assert few.body_weight_n.tobytes() == many.body_weight_n[:n].tobytes()


def test_a_batch_over_several_chunks_agrees_with_single_analyses() -> None:
    """analyze_many vectorises in chunks of analysis.CHUNK tasks: across their seams too."""
    tasks = bench_tasks.random_valid_tasks(analysis.CHUNK + 45)
    _assert_agree(run("batch", tasks), run("single", tasks))

"""Properties of the maximum acceptable hand load (docs/model.md §17) through the library
and of the strength options over HTTP (§15)."""

from __future__ import annotations

import copy
from typing import Any

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import ssp_core
from ssp_core import summary

from . import support as S
from .strength_pipeline import task_pattern, with_total

PROPS = settings(
    max_examples=25,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)
# Lifting postures that carry some load before a criterion binds (many random postures
# fail at zero load, where the property says nothing): near-upright to stooped, arms down
# to forward, knees from straight to bent, a weight held in one or both hands.
_arm = st.tuples(st.floats(-90, 0), st.floats(60, 120))
lifting_tasks = st.builds(
    lambda sex, pct, f, r_arm, l_arm, knees, loads: S.task(
        sex,
        pct,
        f,
        right_arm=(r_arm, r_arm),
        left_arm=(l_arm, l_arm),
        legs=(90 + knees, 90 - knees / 2),
        right_load=S.load(loads[0]),
        left_load=S.load(loads[1]) if loads[1] > 0 else None,
    ),
    st.sampled_from(["male", "female"]),
    st.floats(5, 95),
    st.floats(45, 90),
    _arm,
    _arm,
    st.floats(0, 20),
    st.tuples(st.floats(1, 100), st.floats(0, 100)),
)


def at_total(task: dict[str, Any], total_n: float) -> Any:
    """The analysis (typed, a batch of one) of ``task`` with its loads scaled to ``total_n``,
    built as a user would: the task with those hand loads, through ``analyze``."""
    return ssp_core.analyze(with_total(task, task_pattern(task), total_n))


def passing(a: Any, criteria: tuple[str, ...]) -> dict[str, bool]:
    levels = a.summary.levels[0].tolist()
    return {c: levels[k] == 0 for k, c in enumerate(summary.CRITERIA) if c in criteria}


@PROPS
@given(task=lifting_tasks)
def test_at_the_maximum_every_criterion_passes_and_just_above_the_binding_one_fails(
    task: dict[str, Any],
) -> None:
    try:
        r = ssp_core.max_load(task)
    except ssp_core.InvalidInput:  # the task's own loads may lift it off: no posture to load
        assume(False)
        raise
    assume(r.total_n > 0.0 and r.binding in summary.CRITERIA)
    keep = summary.CRITERIA
    assert all(passing(at_total(task, r.total_n), keep).values())
    above = at_total(task, r.total_n + 0.2)
    assert not passing(above, keep)[r.binding]


@PROPS
@given(task=lifting_tasks)
def test_compression_only_stops_where_the_governing_compression_crosses_the_action_limit(
    task: dict[str, Any],
) -> None:
    try:
        r = ssp_core.max_load(task, ["compression"])
    except ssp_core.InvalidInput:
        assume(False)
        raise
    assume(r.total_n > 0.0 and r.binding == "compression")
    below, above = at_total(task, r.total_n), at_total(task, r.total_n + 0.1)
    action = float(below.action_n[0])
    assert float(below.summary.compression_n[0]) < action
    assert not bool(below.l4l5.min_intensity.exceeds_capacity[0])
    # within 0.1 N above, the compression has reached the limit (or the muscles' capacity)
    assert float(above.summary.compression_n[0]) >= action or bool(
        above.l4l5.min_intensity.exceeds_capacity[0]
    )


def test_max_load_bad_criteria_and_task_are_named(client, problem) -> None:
    bad = client.post(
        "/v1/analyses:max-load", json={"task": S.WORKED_EXAMPLES["WE1"], "criteria": ["speed"]}
    )
    body = problem(bad, 422)
    assert body["errors"][0]["pointer"] == "/criteria/0"
    worse = copy.deepcopy(S.WORKED_EXAMPLES["WE1"])
    worse["posture"]["trunk"]["flexion_deg"] = 181
    body = problem(client.post("/v1/analyses:max-load", json={"task": worse}), 422)
    assert body["errors"][0]["pointer"] == "/task/posture/trunk/flexion_deg"


# -- options.strength over HTTP -------------------------------------------------------------
def test_a_callers_table_shows_as_request_and_changes_only_its_joint(client) -> None:
    task = copy.deepcopy(S.WORKED_EXAMPLES["WE3"])
    plain = client.post("/v1/analyses", json=task).json()["strength"]
    task["options"] = {"strength": {"tables": {"elbow_flexion": {"mean_nm": 60, "sd_nm": 15}}}}
    given_ = client.post("/v1/analyses", json=task).json()["strength"]
    for entry in ("right_elbow", "left_elbow"):
        assert plain[entry]["source"] is None and plain[entry]["percent_capable"] is None
        if given_[entry]["direction"] == "flexion":
            assert given_[entry]["source"] == "request"
            assert given_[entry]["mean_nm"] == 60 and given_[entry]["sd_nm"] == 15
            assert given_[entry]["percent_capable"] is not None
    assert given_["right_elbow"]["source"] == "request"  # the loaded arm flexes its elbow
    others = [e for e in plain if not e.endswith("_elbow")]
    assert {e: given_[e] for e in others} == {e: plain[e] for e in others}


@pytest.mark.parametrize(
    ("strength", "pointer"),
    [
        (
            {"tables": {"elbow_flexion": {"mean_nm": 60, "sd_nm": -1}}},
            "/tables/elbow_flexion/sd_nm",
        ),
        ({"tables": {"wrist_flexion": {"mean_nm": 60, "sd_nm": 1}}}, "/tables/wrist_flexion"),
        ({"age_group": "30-40"}, "/age_group"),
        ({"limits": {"design_pct": 20, "upper_pct": 30}}, "/limits/upper_pct"),
    ],
)
def test_an_invalid_strength_option_is_a_422_naming_it(client, problem, strength, pointer) -> None:
    task = copy.deepcopy(S.WORKED_EXAMPLES["WE1"])
    task["options"] = {"strength": strength}
    body = problem(client.post("/v1/analyses", json=task), 422)
    pointers = [e["pointer"] for e in body["errors"]]
    assert any(p.startswith("/options/strength" + pointer) for p in pointers), pointers

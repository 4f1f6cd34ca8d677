"""docs/model.md §16: the summary — the worked examples and the rules, one by one."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from ssp_core import encode
from ssp_core.encode import summary_json as task_json
from ssp_core.limits import verdict_codes
from ssp_core.strength import ENTRIES, ENTRY
from ssp_core.strength import verdict_codes as strength_verdict_codes
from ssp_core.summary import CRITERIA, STATUSES, sagittal_warning_mask, summarize

from . import strength_pipeline as pipe
from .support import WORKED_EXAMPLES

# docs/model.md §11's worked examples (values copied from the reference computation)
EXPECTED_SUMMARY = {
    "WE1": {
        "limiting": None,
        "compression_n": 442.5729382,
        "compression_model": "l4l5",
        "compression_verdict": "below_action_limit",
        "weakest_joint": "right_hip",
        "weakest_percent_capable": 99.94913793,
        "strength_verdict": "above_design_limit",
        "balance": "acceptable",
        "status": "acceptable",
        "fatigue": None,
    },
    "WE2": {
        "limiting": "balance",
        "compression_n": 3645.002284,
        "compression_model": "l4l5",
        "compression_verdict": "above_action_limit",
        "weakest_joint": "right_knee",
        "weakest_percent_capable": 2.151888788,
        "strength_verdict": "between_limits",
        "balance": "unacceptable",
        "status": "unacceptable",
        "fatigue": None,
    },
    "WE3": {
        "limiting": "compression",
        "compression_n": 3710.590061,
        "compression_model": "l4l5",
        "compression_verdict": "above_action_limit",
        "weakest_joint": "right_ankle",
        "weakest_percent_capable": 93.71340457,
        "strength_verdict": "between_limits",
        "balance": "acceptable",
        "status": "caution",
        "fatigue": None,
    },
    "WE4": {
        "limiting": "strength",
        "compression_n": 1362.721044,
        "compression_model": "l4l5",
        "compression_verdict": "below_action_limit",
        "weakest_joint": "right_knee",
        "weakest_percent_capable": 0.0,
        "strength_verdict": "below_upper_limit",
        "balance": "unacceptable",
        "status": "unacceptable",
        "fatigue": None,
    },
    "WE5": {
        "limiting": "strength",
        "compression_n": 2208.591183,
        "compression_model": "l4l5",
        "compression_verdict": "below_action_limit",
        "weakest_joint": "right_ankle",
        "weakest_percent_capable": 20.74891357,
        "strength_verdict": "below_upper_limit",
        "balance": "unacceptable",
        "status": "unacceptable",
        "fatigue": None,
    },
}


@pytest.mark.parametrize("name", sorted(EXPECTED_SUMMARY))
def test_worked_example_summary(name: str) -> None:
    got = task_json(pipe.evaluate([WORKED_EXAMPLES[name]]).summary, 0)
    want = EXPECTED_SUMMARY[name]
    assert set(got) == set(want)
    for key, value in want.items():
        if isinstance(value, float):
            assert got[key] == pytest.approx(value, rel=1e-5, abs=1e-5 if value == 0 else 0), key
        else:
            assert got[key] == value, key


def test_worked_examples_in_one_batch_agree_with_single() -> None:
    names = sorted(EXPECTED_SUMMARY)
    batch = pipe.evaluate([WORKED_EXAMPLES[n] for n in names]).summary
    for i, n in enumerate(names):
        assert task_json(batch, i) == task_json(pipe.evaluate([WORKED_EXAMPLES[n]]).summary, 0)


def one(
    l5s1: float = 1000.0,
    l4l5: float = 900.0,
    exceeds: bool = False,
    pct: dict[str, float] | None = None,
    balance: int = 0,
    design: float = 99.0,
    upper: float = 25.0,
) -> dict:
    p = np.full((1, len(ENTRIES)), np.nan)
    for k, v in (pct or {}).items():
        p[0, ENTRY[k]] = v
    c5, c4, action, maximum = (np.array([v]) for v in (l5s1, l4l5, 3400.0, 6400.0))
    s = summarize(
        c5,
        c4,
        verdict_codes(c5, action, maximum),
        verdict_codes(c4, action, maximum),
        np.array([exceeds]),
        p,
        strength_verdict_codes(p, np.array([[design]]), np.array([[upper]])),
        np.array([balance], dtype=np.int8),
    )
    return task_json(s, 0)


_percent = st.one_of(st.just(math.nan), st.floats(0.0, 100.0), st.sampled_from([25.0, 75.0, 99.0]))
_compression = st.one_of(
    st.just(math.nan), st.floats(0.0, 9000.0), st.sampled_from([3400.0, 6400.0])
)


@given(
    c5=st.lists(_compression, min_size=1, max_size=6),
    c4=st.lists(_compression, min_size=6, max_size=6),
    pct=st.lists(
        st.lists(_percent, min_size=len(ENTRIES), max_size=len(ENTRIES)), min_size=6, max_size=6
    ),
    limits=st.sampled_from([(99.0, 25.0), (75.0, 1.0), (50.0, 50.0)]),
)
def test_the_summary_s_verdicts_are_those_of_its_governing_compression_and_weakest_joint(
    c5: list[float], c4: list[float], pct: list[list[float]], limits: tuple[float, float]
) -> None:
    """The summary takes each model's and each entry's verdict rather than computing
    them again: the greater of them is the verdict of the governing compression and of
    the weakest joint (a verdict is monotone in its value, NaN's -1 loses to any)."""
    n = len(c5)
    l5, l4, p = np.array(c5), np.array(c4[:n]), np.array(pct[:n])
    action, maximum = np.full(n, 3400.0), np.full(n, 6400.0)
    design, upper = np.full((n, 1), limits[0]), np.full((n, 1), limits[1])
    s = summarize(
        l5,
        l4,
        verdict_codes(l5, action, maximum),
        verdict_codes(l4, action, maximum),
        np.zeros(n, dtype=bool),
        p,
        strength_verdict_codes(p, design, upper),
        np.zeros(n, dtype=np.int8),
    )
    governing = np.fmax(l5, l4)
    assert s.compression_verdict.tolist() == verdict_codes(governing, action, maximum).tolist()
    weakest = np.fmin.reduce(p, axis=1)
    assert (
        s.strength_verdict.tolist()
        == strength_verdict_codes(weakest, design[:, 0], upper[:, 0]).tolist()
    )


def test_governing_compression() -> None:
    assert one(l5s1=3500.0, l4l5=3300.0)["compression_model"] == "l5s1"
    got = one(l5s1=3300.0, l4l5=6500.0)
    assert (got["compression_model"], got["compression_n"]) == ("l4l5", 6500.0)
    assert got["compression_verdict"] == "above_maximum_permissible_limit"
    assert one(l5s1=2000.0, l4l5=2000.0)["compression_model"] == "l5s1"  # a tie: the first
    # no L4/L5 solution: L5/S1 governs
    nan = one(l5s1=3400.0, l4l5=math.nan)
    assert (nan["compression_model"], nan["compression_verdict"]) == ("l5s1", "above_action_limit")


def test_weakest_joint_tie_goes_to_the_first_entry() -> None:
    got = one(pct={"left_knee": 50.0, "right_ankle": 50.0, "torso_twist": 70.0})
    assert got["weakest_joint"] == "right_ankle" and got["weakest_percent_capable"] == 50.0
    got = one(pct={"left_hip": 50.0, "right_hip": 50.0})
    assert got["weakest_joint"] == "right_hip"


@pytest.mark.parametrize(
    "kw, status, limiting",
    [
        ({"pct": {"right_hip": 99.0}}, "acceptable", None),  # at the design limit: passes
        ({"pct": {"right_hip": 98.9}}, "caution", "strength"),
        ({"pct": {"right_hip": 25.0}}, "caution", "strength"),  # at the upper limit: between
        ({"pct": {"right_hip": 24.9}}, "unacceptable", "strength"),
        ({"l4l5": 3400.0}, "caution", "compression"),
        ({"l4l5": 6400.0}, "caution", "compression"),
        ({"l4l5": 6400.5}, "unacceptable", "compression"),
        ({"balance": 1}, "caution", "balance"),
        ({"balance": 2}, "unacceptable", "balance"),
        ({"balance": 2, "pct": {"right_hip": 1.0}}, "unacceptable", "strength"),
        ({"balance": 2, "pct": {"right_hip": 1.0}, "l4l5": 7000.0}, "unacceptable", "compression"),
        ({"balance": 1, "pct": {"right_hip": 50.0}, "l4l5": 4000.0}, "caution", "compression"),
        ({"balance": 2, "pct": {"right_hip": 50.0}, "l4l5": 4000.0}, "unacceptable", "balance"),
        ({"exceeds": True}, "unacceptable", "compression"),  # beyond capacity, whatever C
        ({"exceeds": True, "balance": 2}, "unacceptable", "compression"),
        ({}, "acceptable", None),
    ],
)
def test_status_and_limiting(kw, status, limiting) -> None:
    got = one(**kw)
    assert (got["status"], got["limiting"]) == (status, limiting)


def test_no_percent_capable_leaves_strength_out() -> None:
    got = one(balance=1)
    assert got["weakest_joint"] is None and got["weakest_percent_capable"] is None
    assert got["strength_verdict"] is None
    assert (got["status"], got["limiting"]) == ("caution", "balance")


def test_the_tasks_own_strength_limits() -> None:
    female = one(pct={"right_knee": 2.0}, design=75.0, upper=1.0)
    assert female["strength_verdict"] == "between_limits" and female["status"] == "caution"


def test_json_fields_and_codes() -> None:
    got = one(pct={"right_hip": 99.5})
    assert list(got) == [
        "compression_n", "compression_model", "compression_verdict", "weakest_joint",
        "weakest_percent_capable", "strength_verdict", "balance", "status", "limiting",
        "fatigue",
    ]  # fmt: skip
    assert STATUSES == ("acceptable", "caution", "unacceptable")
    assert CRITERIA == ("compression", "strength", "balance", "fatigue")


def test_sagittal_back_model_warning() -> None:
    lateral = np.array([0.0, 20.0, 12.0, 12.0, -15.0, math.nan])
    twist = np.array([0.0, 0.0, 16.0, 16.1, -14.0, 0.0])
    assert sagittal_warning_mask(lateral, twist).tolist() == [
        False,
        False,
        False,
        True,
        True,
        False,
    ]
    assert encode.SAGITTAL_WARNING["code"] == "sagittal_back_model"
    assert "l4l5" in encode.SAGITTAL_WARNING["message"]


def test_sagittal_warning_from_the_pipeline() -> None:
    # WE3 (bent 10 deg, twisted 20 deg, one-handed) is off the sagittal plane; WE2 is not
    e = pipe.evaluate([WORKED_EXAMPLES["WE3"], WORKED_EXAMPLES["WE2"]])
    assert sagittal_warning_mask(e.lateral_bending_nm, e.twisting_nm).tolist() == [True, False]

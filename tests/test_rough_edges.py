"""What a new user tripped over: each fixed, each held here."""

from __future__ import annotations

import copy
import re
from typing import Any

from app import examples

from . import support as S


def _numbers(x: Any):
    if isinstance(x, dict):
        for v in x.values():
            yield from _numbers(v)
    elif isinstance(x, list):
        for v in x:
            yield from _numbers(v)
    elif isinstance(x, float):
        yield x


def test_a_401_digit_number_is_out_of_range_not_a_type_error(client, problem) -> None:
    raw = (
        '{"subject": {"sex": "male", "percentile": 1'
        + "0" * 400
        + '}, "posture": '
        + __import__("json").dumps(examples.WE1["posture"])
        + "}"
    )
    r = client.post("/v1/analyses", content=raw, headers={"content-type": "application/json"})
    body = problem(r, 422)
    (err,) = body["errors"]
    assert err["pointer"] == "/subject/percentile"
    assert "out of range" in err["message"] and "401-digit" in err["message"]
    assert err["accepted"] == "a number from 1 to 99"


def test_round_off_is_reported_as_zero(client) -> None:
    """A symmetric erect task has exact zeros (no twisting, no sideways COP); nothing in
    the answer is a tiny residue of round-off such as 1.67e-31 (the equilibrium audit
    reports residuals, which are round-off by definition)."""
    body = client.post("/v1/analyses", json=examples.WE1).json()
    body.pop("equilibrium")
    tiny = [v for v in _numbers(body) if v != 0.0 and abs(v) < 1e-9]
    assert tiny == []
    assert body["low_back"]["l5s1"]["twisting_moment_nm"] == 0.0
    assert body["balance"]["center_of_pressure_m"][0] == 0.0
    # and -0.0 is written as 0.0
    text = client.post("/v1/analyses", json=examples.WE1).text
    assert "-0.0," not in text and "-0.0]" not in text


def test_table_percentiles_give_the_table_values_exactly() -> None:
    for sex, (stature, mass) in {"male": (1.7636, 86.36), "female": (1.6272, 72.08)}.items():
        got = S.analysis_json(S.task(sex, 50))["subject"]
        assert (got["stature_m"], got["mass_kg"]) == (stature, mass)
    got = S.analysis_json(S.task("female", 95))["subject"]
    assert (got["stature_m"], got["mass_kg"]) == (1.7376, 115.08)


def test_full_precision_is_kept_otherwise() -> None:
    body = S.analysis_json(S.WORKED_EXAMPLES["WE3"])
    c = body["low_back"]["l5s1"]["compression_n"]
    assert len(repr(c).replace(".", "").lstrip("0")) >= 12  # not rounded for display


def test_example_titles_use_the_fields_words() -> None:
    """WE2's title said "stooping 60°" while its flexion_deg is 30: titles name the field's
    value, so an analyst reading the picker and the body sees the same number."""
    for name, ex in examples.ANALYSIS_EXAMPLES.items():
        value = ex["value"]
        if "posture" not in value:
            continue
        flexion = value["posture"]["trunk"]["flexion_deg"]
        for deg in re.findall(r"(\d+)°", ex["summary"]):
            if "flexion" in ex["summary"] or "stoop" in ex["summary"].lower():
                assert int(deg) == flexion, (name, ex["summary"])
    assert "flexion 30°" in examples.ANALYSIS_EXAMPLES["we2"]["summary"]


def test_noise_rule_does_not_touch_a_task_given_with_mirrored_loads() -> None:
    """The rule zeroes round-off only: a deliberately tiny but real asymmetry survives."""
    task = copy.deepcopy(S.WORKED_EXAMPLES["WE1"])
    task["hand_loads"] = {"right": S.load(1e-3), "left": S.load(0.0)}
    body = S.analysis_json(task)
    assert body["joints"]["right_hand"]["force_n"][2] == -1e-3
    assert body["ground"]["reaction_n"][0] == 0.0

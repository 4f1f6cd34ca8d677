"""Every hard limit of docs/model.md §2, §3, §7, §8 raises the one error type, naming the field."""

from __future__ import annotations

import copy
import math
from typing import Any

import pytest

from ssp_core import InvalidInput, Task

from . import support as S
from .support import analysis_json as analyze
from .support import l4l5_json as l4l5_distribution

BASE = S.task(right_load=S.load(10), left_load=S.load(10))

# (JSON pointer, a value just outside below, just outside above, accepted bounds)
LIMITS = [
    ("/subject/percentile", 0.99, 99.01),
    ("/posture/trunk/flexion_deg", -0.01, 180.01),
    ("/posture/trunk/lateral_bend_deg", -60.01, 60.01),
    ("/posture/trunk/axial_rotation_deg", -90.01, 90.01),
    *[
        (f"/posture/{s}/{seg}/{k}", lo, hi)
        for s in ("right", "left")
        for seg in ("upper_arm", "forearm")
        for k, lo, hi in (("vertical_deg", -90.01, 90.01), ("horizontal_deg", -180.01, 180.01))
    ],
    *[
        (f"/posture/{s}/{k}", -0.01, 180.01)
        for s in ("right", "left")
        for k in ("upper_leg_deg", "lower_leg_deg")
    ],
    *[
        (f"/hand_loads/{s}/{k}", lo, hi)
        for s in ("right", "left")
        for k, lo, hi in (
            ("magnitude_n", -0.01, 4448.01),
            ("vertical_deg", -90.01, 90.01),
            ("horizontal_deg", -180.01, 180.01),
        )
    ],
    ("/options/intensity_cap_n_per_cm2", 9.99, 1000.01),
    ("/options/trunk/depth_m", 0.099, 0.501),
    ("/options/trunk/width_m", 0.149, 0.601),
]


def with_value(pointer: str, value: Any) -> dict[str, Any]:
    d = copy.deepcopy(BASE)
    d.setdefault("options", {})["trunk"] = {"depth_m": 0.2, "width_m": 0.3}
    keys = pointer.strip("/").split("/")
    node = d
    for k in keys[:-1]:
        node = node[k]
    node[keys[-1]] = value
    return d


def rejects(d: dict[str, Any]) -> InvalidInput:
    with pytest.raises(InvalidInput) as info:
        Task.from_dict(d)
    return info.value


@pytest.mark.parametrize(("pointer", "low", "high"), LIMITS, ids=[p for p, *_ in LIMITS])
def test_out_of_range_names_the_field_and_range(pointer: str, low: float, high: float) -> None:
    Task.from_dict(with_value(pointer, (low + high) / 2 if "magnitude" not in pointer else 5.0))
    for bad in (low, high, math.nan, math.inf, -math.inf):
        err = rejects(with_value(pointer, bad))
        assert err.pointer == pointer
        assert "from" in err.accepted and "to" in err.accepted


@pytest.mark.parametrize(
    "pointer",
    ["/posture/trunk/flexion_deg", "/subject/percentile", "/hand_loads/right/magnitude_n"],
)
@pytest.mark.parametrize("bad", ["90", True, None, [1]])
def test_wrong_types_are_rejected(pointer: str, bad: Any) -> None:
    err = rejects(with_value(pointer, bad))
    assert err.pointer == pointer


def test_stature_and_mass_ranges() -> None:
    ok = copy.deepcopy(BASE)
    ok["subject"] = {"sex": "female", "stature_m": 1.6, "mass_kg": 60}
    assert analyze(Task.from_dict(ok))["subject"]["percentile"] is None
    for key, bad in (
        ("stature_m", 1.19),
        ("stature_m", 2.31),
        ("mass_kg", 29.9),
        ("mass_kg", 250.1),
    ):
        d = copy.deepcopy(ok)
        d["subject"][key] = bad
        assert rejects(d).pointer == f"/subject/{key}"


def test_both_subject_forms_is_an_error() -> None:
    d = copy.deepcopy(BASE)
    d["subject"] = {"sex": "male", "percentile": 50, "stature_m": 1.8, "mass_kg": 80}
    assert rejects(d).pointer == "/subject/percentile"


def test_half_explicit_subject_names_the_missing_field() -> None:
    d = copy.deepcopy(BASE)
    d["subject"] = {"sex": "male", "stature_m": 1.8}
    assert rejects(d).pointer == "/subject/mass_kg"


def test_unknown_sex_and_support() -> None:
    d = copy.deepcopy(BASE)
    d["subject"]["sex"] = "other"
    assert rejects(d).pointer == "/subject/sex"
    d = copy.deepcopy(BASE)
    d["options"] = {"support": "one"}
    assert rejects(d).pointer == "/options/support"


@pytest.mark.parametrize(
    ("action", "maximum", "pointer"),
    [
        (0, 100, "/options/limits/action_n"),
        (5000, 4000, "/options/limits/action_n"),
        (3000, 20001, "/options/limits/maximum_n"),
    ],
)
def test_custom_limits(action: float, maximum: float, pointer: str) -> None:
    d = copy.deepcopy(BASE)
    d["options"] = {"limits": {"action_n": action, "maximum_n": maximum}}
    assert rejects(d).pointer == pointer


def test_named_limits() -> None:
    d = copy.deepcopy(BASE)
    d["options"] = {"limits": "3dsspp"}
    assert analyze(Task.from_dict(d))["limits"] == {"action_n": 3425.0, "maximum_n": 6361.0}
    d["options"] = {"limits": "osha"}
    assert rejects(d).pointer == "/options/limits"


def test_missing_posture_field() -> None:
    d = copy.deepcopy(BASE)
    del d["posture"]["left"]["forearm"]
    assert rejects(d).pointer == "/posture/left/forearm"


def test_lifting_off_the_ground_is_an_error_naming_hand_loads() -> None:
    up = S.load(4000, 90, 0)  # 4000 N pulling each hand straight up
    d = S.task(right_load=up, left_load=up)
    with pytest.raises(InvalidInput) as info:
        analyze(Task.from_dict(d))
    assert info.value.pointer == "/hand_loads"
    # just under the threshold is still analysed: R_z = 0.05 BW + 1 N
    r = analyze(Task.from_dict(S.task()))
    bw = r["ground"]["reaction_n"][2]
    lift = (bw / 1.0005 * (1 - 0.05) * 1.0005 - 1.0) / 2
    ok = analyze(
        Task.from_dict(S.task(right_load=S.load(lift, 90, 0), left_load=S.load(lift, 90, 0)))
    )
    assert ok["ground"]["reaction_n"][2] > 0


def test_warnings_are_returned_not_raised() -> None:
    d = S.task(flexion=130, bend=40, rotation=70, legs=(170, 10))
    d["posture"]["right"]["forearm"] = S.segment(90, 90)  # upper arm down, forearm up: folded
    r = analyze(Task.from_dict(d))
    got = {(w["code"], w["field"]) for w in r["warnings"]}
    assert got == {
        ("elbow_angle_small", "/posture/right/forearm"),
        ("knee_flexion_large", "/posture/right/lower_leg_deg"),
        ("knee_flexion_large", "/posture/left/lower_leg_deg"),
        ("lateral_bend_large", "/posture/trunk/lateral_bend_deg"),
        ("axial_rotation_large", "/posture/trunk/axial_rotation_deg"),
        ("trunk_flexion_large", "/posture/trunk/flexion_deg"),
        # knees flexed 160°: past the end of the knee's strength curve (docs/model.md §15)
        ("strength_out_of_range", "/posture/right/lower_leg_deg"),
        ("strength_out_of_range", "/posture/left/lower_leg_deg"),
        ("sagittal_back_model", "/posture/trunk"),  # bent 40° and twisted 70°
        # the torso's demands have no population (docs/model.md §15.3)
        ("upper_body_strength_unchecked", "/options/strength/tables"),
    }
    hyper = analyze(Task.from_dict(S.task(legs=(80, 95))))
    assert [w["code"] for w in hyper["warnings"]] == ["knee_hyperextended", "knee_hyperextended"]
    assert analyze(Task.from_dict(S.task()))["warnings"] == []


def test_standalone_l4l5_checks_its_inputs() -> None:
    out = l4l5_distribution([0, 0, -450], [-49, 0, 0], 0.22, 0.32)
    assert out["min_intensity"]["compression_n"] > 450
    with pytest.raises(InvalidInput) as info:
        l4l5_distribution([0, 0, -450], [-49, 0, 0], 0.05, 0.32)
    assert info.value.pointer == "/trunk/depth_m"
    with pytest.raises(InvalidInput) as info:
        l4l5_distribution([0, 0, math.nan], [-49, 0, 0], 0.22, 0.32)
    assert info.value.pointer == "/force_n/2"


def test_a_body_of_many_errors_lists_the_first_exactly_as_pydantic_does() -> None:
    """Past a few hundred errors only the first are built (from ValidationError.json()):
    they are pydantic's own first errors, field by field, and all of them are counted."""
    import copy

    from pydantic import ValidationError

    from app import examples
    from ssp_core.motion import Motion
    from ssp_core.validation import _FEW_ERRORS, first_errors

    m = copy.deepcopy(examples.LANDMARK_MOTION)
    # unknown keys spread over the frames, and a value with a quote and braces in it
    for k, frame in enumerate(m["frames"][:20]):
        frame.update({f'k{i}"}},{{"type":': i for i in range(50)})
        frame["landmarks"]["right_hand"] = [1.0, 2.0] if k % 2 else "x"
    try:
        Motion.model_validate(m)
    except ValidationError as exc:
        assert exc.error_count() > _FEW_ERRORS
        full = exc.errors(include_url=False)
        head = first_errors(exc)
    assert len(head) == _FEW_ERRORS
    for a, b in zip(full, head, strict=False):
        assert (a["type"], tuple(a["loc"]), a["msg"], a.get("ctx")) == (
            b["type"], b["loc"], b["msg"], b.get("ctx")
        )  # fmt: skip


def test_a_motion_of_a_great_many_unknown_keys_is_one_short_422(client) -> None:
    """Nested unknown keys (not the top level, which is screened before validation) are
    answered with the first MAX_FIELD_ERRORS of them, all counted."""
    import copy

    from app import examples
    from ssp_core.validation import MAX_FIELD_ERRORS

    m = copy.deepcopy(examples.LANDMARK_MOTION)
    m["frames"][0]["landmarks"] = {**m["frames"][0]["landmarks"],
                                   **{f"k{i}": 1 for i in range(20_000)}}  # fmt: skip
    r = client.post("/v1/motions", json=m)
    assert r.status_code == 422, r.text[:300]
    body = r.json()
    assert len(body["errors"]) == MAX_FIELD_ERRORS
    assert body["errors"][0]["pointer"].startswith("/frames/0/landmarks/k")
    assert body["detail"] == (
        f"more than {MAX_FIELD_ERRORS} fields failed validation; "
        f"the first {MAX_FIELD_ERRORS} are in errors"
    )

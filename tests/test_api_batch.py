"""POST /v1/analyses:batch: order, per-item errors, and the fields parameter."""

from __future__ import annotations

import copy

import pytest

from app import examples, schemas

from . import support as S


def batch(client, items, **params):
    r = client.post("/v1/analyses:batch", json={"items": items}, params=params)
    assert r.status_code == 200, r.text
    return r.json()["items"]


def test_results_in_request_order_equal_single_analyses(client, conforms):
    tasks = [examples.WE1, examples.WE2, examples.WE3, examples.WE4, examples.WE5]
    items = batch(client, tasks)
    assert [it["index"] for it in items] == [0, 1, 2, 3, 4]
    for task, item in zip(tasks, items, strict=True):
        single = client.post("/v1/analyses", json=task).json()
        S.assert_close(item["result"], single)  # docs/model.md §5: batch and single agree to 1e-12
    body = {"items": items}
    schemas.BatchResponse.model_validate(body)
    conforms("BatchResponse", body)


def test_a_bad_item_fails_alone(client, conforms):
    bad = copy.deepcopy(examples.WE1)
    bad["posture"]["trunk"]["flexion_deg"] = 200
    items = batch(client, [examples.WE1, bad, examples.API_EXAMPLE])
    assert [sorted(it) for it in items] == [
        ["index", "result"],
        ["error", "index"],
        ["index", "result"],
    ]
    error = items[1]["error"]
    assert error["status"] == 422
    assert error["type"] == "urn:ssp:problem:validation-error"
    assert error["errors"] == [
        {
            "pointer": "/items/1/posture/trunk/flexion_deg",
            "message": "200 is out of range",
            "accepted": "a number from 0 to 180 deg",
        }
    ]
    conforms("BatchResponse", {"items": items})


def test_an_item_the_core_rejects_fails_alone(client):
    items = batch(client, [examples.LIFTED_OFF, examples.WE1])
    assert items[0]["index"] == 0
    assert items[0]["error"]["type"] == "urn:ssp:problem:invalid-task"
    assert [e["pointer"] for e in items[0]["error"]["errors"]] == ["/items/0/hand_loads"]
    assert "result" in items[1]


@pytest.mark.parametrize(("item", "message"), [(5, "must be an object"), ([], "must be an object")])
def test_an_item_that_is_not_an_object(client, item, message):
    items = batch(client, [examples.WE1, item])
    assert items[1]["error"]["errors"][0]["pointer"] == "/items/1"
    assert items[1]["error"]["errors"][0]["message"] == message


def test_empty_batch(client):
    assert batch(client, []) == []


@pytest.mark.parametrize(
    ("body", "pointer"),
    [({}, "/items"), ({"items": {}}, "/items"), ({"items": [], "extra": 1}, "/extra")],
)
def test_a_bad_envelope_fails_the_call(client, problem, body, pointer):
    r = client.post("/v1/analyses:batch", json=body)
    assert [e["pointer"] for e in problem(r, 422, "validation-error")["errors"]] == [pointer]


def test_fields_prune_each_result(client, conforms):
    fields = "low_back.l5s1.compression_n,balance.status,subject"
    full = batch(client, [examples.WE2])[0]["result"]
    pruned = batch(client, [examples.WE2, {"bad": 1}], fields=fields)
    assert pruned[0]["result"] == {
        "low_back": {"l5s1": {"compression_n": full["low_back"]["l5s1"]["compression_n"]}},
        "balance": {"status": full["balance"]["status"]},
        "subject": full["subject"],
    }
    assert pruned[1]["error"]["status"] == 422  # errors are never pruned
    conforms("BatchResponse", {"items": pruned})


def test_a_broader_field_keeps_the_whole_object(client):
    items = batch(client, [examples.WE1], fields="low_back.l5s1.compression_n, low_back")
    assert items[0]["result"].keys() == {"low_back"}
    assert items[0]["result"]["low_back"].keys() == {"l5s1", "l4l5"}


@pytest.mark.parametrize("fields", ["low_back.l5s1.nope", "", "warnings.0.code"])
def test_unknown_fields_are_422(client, problem, fields):
    r = client.post("/v1/analyses:batch", json={"items": [examples.WE1]}, params={"fields": fields})
    body = problem(r, 422, "validation-error")
    assert {e["parameter"] for e in body["errors"]} == {"fields"}
    assert all(e["pointer"] is None for e in body["errors"])


def test_worker_processes_give_the_same_answers(client, make_client):
    """batch_processes > 1 splits a large batch over processes; the answers do not change."""
    bad = copy.deepcopy(examples.WE1)
    bad["subject"]["percentile"] = 0
    tasks = [examples.WE1, examples.WE2, examples.WE3, examples.LIFTED_OFF, bad] * 50
    fields = "low_back.l5s1,balance.status"
    parallel = make_client(batch_processes=2)
    assert parallel.app.state.analyzer.processes == 2
    there = batch(parallel, tasks, fields=fields)
    here = batch(client, tasks, fields=fields)
    assert client.app.state.analyzer.processes == 1
    S.assert_close(there, here)
    assert [("error" in it) for it in there[:5]] == [False, False, False, True, True]


def test_an_item_with_a_great_many_unknown_fields_is_listed_without_validating_it(
    client, monkeypatch
):
    """Pydantic builds one error per unknown field (a million keys: seconds of a pool
    process), so such an item is answered from its keys alone, like a whole body is."""
    real = schemas.Task.model_validate

    def guarded(obj, *args, **kw):
        assert not (isinstance(obj, dict) and len(obj) > 100), "validated key by key"
        return real(obj, *args, **kw)

    monkeypatch.setattr(schemas.Task, "model_validate", guarded)
    flooded = {**examples.WE1, **{f"junk_{i}": i for i in range(5000)}}
    items = batch(client, [examples.WE2, flooded])
    assert "result" in items[0]
    error = items[1]["error"]
    assert error["detail"].startswith("item 1: more than 50 fields failed validation")
    assert len(error["errors"]) == 50
    assert error["errors"][0]["pointer"] == "/items/1/junk_0"
    assert error["errors"][0]["accepted"].startswith("one of subject")


def test_an_item_with_more_errors_than_listed_says_so(client):
    item = copy.deepcopy(examples.WE1)
    item["posture"].update({f"extra_{i}": i for i in range(60)})  # nested: left to pydantic
    (result,) = batch(client, [item])
    error = result["error"]
    assert len(error["errors"]) == 50
    assert error["detail"] == (
        "item 0: more than 50 fields failed validation; the first 50 are in errors"
    )
    assert error["errors"][0]["pointer"].startswith("/items/0/posture/extra_")


def test_an_item_with_a_few_errors_counts_them(client):
    item = copy.deepcopy(examples.WE1)
    item["posture"].update({"extra_a": 1, "extra_b": 2})
    (result,) = batch(client, [item])
    assert result["error"]["detail"] == "item 0: 2 fields failed validation; see errors"

"""bench.stages' bounds measure the pipeline they claim to: with stages made free, one
analysis still gives the real answer (the recorded results are the real ones), and the
pipeline still calls every stage the benchmark replaces."""

from __future__ import annotations

from unittest import mock

import pytest

from bench import stages
from bench.tasks import FLOOR_LIFT
from ssp_core import Task, analyze, encode
from ssp_core.lowback import schultz


@pytest.mark.parametrize("solves_only", [False, True])
def test_with_stages_free_one_analysis_gives_the_real_answer(solves_only: bool) -> None:
    task = Task.from_dict(FLOOR_LIFT)
    real = encode.analysis(analyze(task))
    with stages.numeric_stages_free(task, solves_only=solves_only):
        assert encode.analysis(analyze(task)) == real


def test_with_the_l4l5_python_free_its_bare_solves_still_run() -> None:
    task = Task.from_dict(FLOOR_LIFT)
    runs: list[int] = []
    real_replay = stages.replay_solves

    def counted(replay: list[tuple[object, object]]) -> object:
        bare = real_replay(replay)
        runs.append(len(replay))  # the number of solves each replay performs
        return lambda: (runs.append(-1), bare())

    with (
        mock.patch.object(stages, "replay_solves", counted),
        stages.numeric_stages_free(task, solves_only=True),
        mock.patch.object(schultz, "solve_batch") as solve_batch,
    ):
        analyze(task)
    solve_batch.assert_not_called()  # the stage's Python is not run ...
    assert runs == [5, -1]  # ... but its five solves are, bare, once


def test_a_stage_the_pipeline_does_not_call_is_refused() -> None:
    task = Task.from_dict(FLOOR_LIFT)
    never = (stages.summary_mod, "balance_codes")  # not a stage of one analysis
    with (
        mock.patch.object(stages, "NUMERIC_STAGES", (*stages.NUMERIC_STAGES, never)),
        pytest.raises(RuntimeError, match="balance_codes"),
        stages.numeric_stages_free(task),
    ):
        pass


def test_the_strength_and_summary_stage_answers_as_the_analysis_does() -> None:
    task = Task.from_dict(FLOOR_LIFT)
    strengths, summary = stages.strength_and_summary(task)()
    full = encode.analysis(analyze(task))
    assert summary == full["summary"]
    assert strengths == [full["strength"]]

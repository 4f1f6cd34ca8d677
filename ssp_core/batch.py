"""A batch of items as a caller sends it: each validated, the valid ones analysed together.

This is the one batch job of the library and the service: ``POST /v1/analyses:batch``
(JSON or CSV), the 3DSSPP import's analyses and ``ssp batch``'s partitions all run
:func:`analyze_items` and differ only in the encoder over its result: JSON bytes
(``app/routes/analyses.py``), CSV rows and Parquet columns
(:func:`ssp_core.interop.columns.item_columns`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from . import gcpause
from .analysis import analyze_batch
from .errors import InvalidInput
from .results import Analyses
from .task import Task
from .validation import validate


@dataclass(frozen=True)
class ItemResults:
    """``count`` items as analysed: the typed result of those that passed validation and
    every item's error by its index.

    ``analyses`` has one row per validated item, in order (None if none passed), and
    ``rows`` gives each row's item index. ``errors`` holds the items without a result:
    those that failed validation and those the pipeline could not analyse (hand loads
    that lift the subject off the ground; their row is there, with ``ok`` False).
    """

    count: int
    analyses: Analyses | None
    rows: tuple[int, ...]
    errors: Mapping[int, InvalidInput]

    def ok_count(self) -> int:
        """How many items have a result."""
        return self.count - len(self.errors)


def analyze_items(items: Sequence[Task | Mapping[str, Any]]) -> ItemResults:
    """Each item (a :class:`Task` or its JSON shape) validated by the core's one
    validator, the valid ones analysed as one batch (:func:`analyze_batch`), each
    error kept at its item's index."""
    valid: list[Task] = []
    rows: list[int] = []
    errors: dict[int, InvalidInput] = {}
    with gcpause.paused():  # many small models, no cycles (see gcpause)
        for i, item in enumerate(items):
            try:
                valid.append(validate(Task, item))
            except InvalidInput as exc:
                errors[i] = exc
                continue
            rows.append(i)
    if not valid:
        return ItemResults(len(items), None, (), errors)
    a = analyze_batch(valid)
    for i, e in zip(rows, a.errors, strict=True):
        if e is not None:
            errors[i] = e
    return ItemResults(len(items), a, tuple(rows), dict(sorted(errors.items())))

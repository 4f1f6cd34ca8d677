"""ssp_core: the University of Michigan static strength model, framework-free.

The public surface:

- :class:`Task` (and its parts, :mod:`ssp_core.task`) — the input, one set of rules;
  ``Task.from_dict`` reads the JSON shape of the HTTP API and, like the service, lists
  every bad field in one :class:`InvalidInput`.
- :func:`analyze` — one task (or its dict) to a typed :class:`Analyses` of one;
  :func:`analyze_batch` — many validated tasks through the same array pipeline, each
  quantity an array over the batch, each task's error (if any) in ``errors``.
- :func:`analyze_items` — a batch as a caller sends it (tasks or their dicts): each
  validated, the valid ones analysed together, each error at its item's index.
- :func:`analyze_inputs` — the pipeline over arrays (:class:`Inputs`, built from tasks
  by :func:`stack` or from a subject's frames by :func:`frame_inputs`).
- :mod:`ssp_core.encode` — a typed result to the JSON shape of the HTTP API.
- :class:`Motion` and :func:`analyze_motion` — a lifting motion, frame by frame, static and
  dynamic (docs/model.md §14); ``encode.motion`` gives its JSON shape.
- :class:`ParallelAnalyzer` — ``analyze_batch`` over several processes, for large batches.
- :func:`max_load` — the maximum acceptable hand load of a posture (docs/model.md §17).
- :func:`l4l5_distribution` — the Schultz L4/L5 muscle model alone.
- :func:`reference_tables` — the population, segment and muscle tables in use.

The model itself is explained in docs/model.md, section by section as the modules are.
"""

from . import encode
from .analysis import (
    Inputs,
    MaxLoadResult,
    analyze,
    analyze_batch,
    analyze_inputs,
    frame_inputs,
    l4l5_distribution,
    max_load,
    stack,
    warm_up,
)
from .batch import ItemResults, analyze_items
from .encode import reference_tables
from .errors import FieldError, InvalidInput, SspError
from .motion import Motion, MotionAnalysis, analyze_motion
from .parallel import ParallelAnalyzer
from .results import Analyses
from .task import (
    CustomLimits,
    HandLoad,
    HandLoads,
    L4L5Load,
    Options,
    Posture,
    Segment,
    Side,
    Subject,
    Task,
    Trunk,
    TrunkSize,
)

__all__ = [
    "Analyses",
    "CustomLimits",
    "FieldError",
    "HandLoad",
    "HandLoads",
    "Inputs",
    "InvalidInput",
    "ItemResults",
    "L4L5Load",
    "MaxLoadResult",
    "Motion",
    "MotionAnalysis",
    "Options",
    "ParallelAnalyzer",
    "Posture",
    "Segment",
    "Side",
    "SspError",
    "Subject",
    "Task",
    "Trunk",
    "TrunkSize",
    "analyze",
    "analyze_batch",
    "analyze_inputs",
    "analyze_items",
    "analyze_motion",
    "encode",
    "frame_inputs",
    "l4l5_distribution",
    "max_load",
    "reference_tables",
    "stack",
    "warm_up",
]

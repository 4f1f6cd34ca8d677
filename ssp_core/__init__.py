"""ssp_core: the University of Michigan static strength model, framework-free.

The public surface:

- :class:`~ssp_core.model.Task` (and its parts) — the input, checked when built;
  ``Task.from_dict`` reads the JSON shape of the HTTP API.
- :func:`analyze` — one task to one analysis (a JSON-ready ``dict`` whose names are
  those of the HTTP API); raises :class:`InvalidInput`.
- :func:`analyze_many` — many tasks through the same array pipeline; each item is
  its analysis or its own :class:`InvalidInput`.
- :class:`ParallelAnalyzer` — ``analyze_many`` over several processes, for large batches.
- :func:`l4l5_distribution` — the Schultz L4/L5 muscle model alone.
- :func:`reference_tables` — the population and segment tables in use.
"""

from .analysis import analyze, analyze_many, l4l5_distribution, reference_tables, warm_up
from .errors import InvalidInput, SspError
from .model import (
    HandLoad,
    HandLoads,
    Limits,
    Options,
    Posture,
    Segment,
    Side,
    Subject,
    Task,
    Trunk,
    TrunkSize,
)
from .parallel import ParallelAnalyzer

__all__ = [
    "HandLoad",
    "HandLoads",
    "InvalidInput",
    "Limits",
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
    "analyze_many",
    "l4l5_distribution",
    "reference_tables",
    "warm_up",
]

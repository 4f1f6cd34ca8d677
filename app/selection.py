"""The batch endpoint's ``fields`` parameter: keep only the named parts of each analysis.

A path is dotted (``low_back.l5s1.compression_n``) and names a field of
:class:`~app.schemas.Analysis` at any depth; a path to an object keeps all of it.
"""

from __future__ import annotations

from functools import cache
from typing import Any

from pydantic import BaseModel

from .errors import VALIDATION, ProblemError, field_error
from .schemas import Analysis

Tree = dict[str, "Tree | None"]  # None: keep the whole value

EXAMPLE = "low_back.l5s1.compression_n,low_back.l4l5.min_intensity.compression_n,balance.status"


@cache
def known_paths() -> frozenset[str]:
    """Every dotted path into an Analysis (through objects, not into arrays)."""
    out: set[str] = set()

    def walk(model: type[BaseModel], prefix: str) -> None:
        for name, field in model.model_fields.items():
            path = prefix + name
            out.add(path)
            tp = field.annotation
            if isinstance(tp, type) and issubclass(tp, BaseModel):
                walk(tp, path + ".")

    walk(Analysis, "")
    return frozenset(out)


def parse(text: str | None) -> Tree | None:
    """The selection tree of ``fields``; None when the parameter is absent."""
    if text is None:
        return None
    paths = [p.strip() for p in text.split(",") if p.strip()]
    top = ", ".join(Analysis.model_fields)
    accepted = f"comma-separated dotted paths into the analysis, e.g. {EXAMPLE}; top level: {top}"
    bad = [p for p in paths if p not in known_paths()]
    if not paths or bad:
        errors = [
            field_error(None, f"{p!r} is not a field of the analysis", accepted, parameter="fields")
            for p in bad
        ] or [field_error(None, "names no field", accepted, parameter="fields")]
        raise ProblemError(VALIDATION, "the fields parameter is not valid", errors)
    tree: Tree = {}
    for path in sorted(paths, key=lambda p: p.count(".")):  # broader paths first
        node = tree
        *parents, leaf = path.split(".")
        for part in parents:
            child = node.setdefault(part, {})
            if child is None:
                break  # an enclosing path already keeps everything
            node = child
        else:
            node[leaf] = None
    return tree


def prune(value: dict[str, Any], tree: Tree) -> dict[str, Any]:
    return {
        key: value[key] if sub is None else prune(value[key], sub)
        for key, sub in tree.items()
        if key in value
    }

"""Typed results -> the JSON shape of the HTTP API: the only place that builds dicts.

Names come from the core's own tuples (``linkage.JOINTS``, ``schultz.MUSCLE_NAMES``,
``limits.VERDICTS``, ``balance.STATUSES``, ``posture.WARNINGS``), so the service's
schema and this shape cannot drift apart. Numbers that are not finite (an unsolved L4/L5
program) are reported as null. Each batch is turned into plain Python lists once
(``tolist``): indexing those is far cheaper than indexing numpy arrays per value.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import operator
import typing
from collections.abc import Iterator, Sequence
from typing import Any

import numpy as np

from . import fatigue as fatigue_mod
from . import gcpause
from . import landmarks as landmarks_mod
from . import motion as motion_mod
from . import strength as strength_mod
from . import summary as summary_mod
from .balance import STATUSES as BALANCE_STATUSES
from .data import constants as K
from .data import table
from .errors import InvalidInput
from .limits import VERDICTS
from .linkage import JOINTS, SIDES
from .lowback.chaffin import L5S1
from .lowback.schultz import MUSCLE_NAMES
from .posture import WARNING_MESSAGES, WARNINGS
from .results import Analyses, L4L5Solutions, Strength, Summary, take

# each warning as reported (code, message, field), in the columns of warning_flags
WARNING_ITEMS: tuple[dict[str, str], ...] = tuple(
    {"code": code, "message": WARNING_MESSAGES[code].format(thr), "field": ptr}
    for code, ptr, thr in WARNINGS
)
L5S1_FIELDS = tuple(f.name for f in dataclasses.fields(L5S1))
# every warning code an analysis can carry (the schema's enum)
WARNING_CODES: tuple[str, ...] = (
    *dict.fromkeys(code for code, _, _ in WARNINGS),
    "strength_out_of_range",
    summary_mod.SAGITTAL_CODE,
    strength_mod.UNCHECKED_CODE,
    *dict.fromkeys(code for code, _, _ in landmarks_mod.FIT_WARNINGS),
)


def _num(x: float) -> float | None:
    return x if math.isfinite(x) else None


def _nums(a: Sequence[float]) -> list[float | None]:
    return [v if math.isfinite(v) else None for v in a]


def _verdict(code: int) -> str | None:
    return VERDICTS[code] if code >= 0 else None


class _Solutions:
    """One L4/L5 program's results as lists, and one task's solution from them."""

    __slots__ = ("c", "exceeds", "intensity", "muscles", "sa", "sl", "solved", "status")

    def __init__(self, s: L4L5Solutions, forces: bool = True) -> None:
        """``forces`` False: the forces come rounded with each task (see :meth:`item`)."""
        if forces:
            self.c, self.sa, self.sl = (
                s.compression_n.tolist(),
                s.shear_anterior_n.tolist(),
                s.shear_lateral_n.tolist(),
            )
            self.muscles = s.muscles_n.tolist()
        self.intensity = s.intensity_n_per_cm2.tolist()
        self.exceeds, self.solved = s.exceeds_capacity.tolist(), s.solved.tolist()
        self.status = s.solver_status

    def item(self, i: int, forces: Sequence[Any] | None = None) -> dict[str, Any]:
        """Task ``i``'s solution; ``forces`` its (compression, anterior and lateral shear,
        muscles), else those of the lists."""
        c, sa, sl, muscles = (
            (self.c[i], self.sa[i], self.sl[i], self.muscles[i]) if forces is None else forces
        )
        return {
            "compression_n": _num(c),
            "shear_anterior_n": _num(sa),
            "shear_lateral_n": _num(sl),
            "intensity_n_per_cm2": _num(self.intensity[i]),
            "exceeds_capacity": self.exceeds[i],
            "status": "solved" if self.solved[i] else "solver_failed",
            "solver_status": self.status[i],
            "muscles_n": dict(zip(MUSCLE_NAMES, _nums(muscles), strict=True)),
        }


def solution(s: L4L5Solutions, i: int = 0) -> dict[str, Any]:
    """One task's L4/L5 solution in the JSON shape (``low_back.l4l5.min_intensity``)."""
    return _Solutions(s).item(i)


def l4l5_distribution(pair: tuple[L4L5Solutions, L4L5Solutions]) -> dict[str, Any]:
    """The answer of ``POST /v1/lowback/l4l5``."""
    return {"min_intensity": solution(pair[0]), "min_compression": solution(pair[1])}


# --- the round-off rule -------------------------------------------------------------------------
# Every reported value below REPORT_ZERO_RELATIVE of its scale is round-off and reported as
# 0 (see data/constants.py): one table, field path -> scale, applied in the encoder's one
# pass. A new reported array is one line here.
FORCE, MOMENT, LENGTH, RATIO = range(4)  # body weight, body weight x stature, stature, 1
_L5S1_FORCES = (
    "compression_n",
    "shear_anterior_n",
    "shear_lateral_n",
    "erector_force_n",
    "rectus_force_n",
    "abdominal_force_n",
)
_SOLUTION_FORCES = ("compression_n", "shear_anterior_n", "shear_lateral_n", "muscles_n")
ROUNDED: dict[str, int] = {
    "joint_force_n": FORCE,
    **{f"l5s1.{k}": FORCE for k in _L5S1_FORCES},
    "l5s1.abdominal_pressure_pa": FORCE,  # per 1 m² of the abdomen's area: a force's scale
    **{
        f"l4l5.{s}.{k}": FORCE
        for s in ("min_intensity", "min_compression")
        for k in _SOLUTION_FORCES
    },
    "l4l5.load_force_local_n": FORCE,
    "ground.reaction_n": FORCE,
    "joint_moment_nm": MOMENT,
    **{
        f"l5s1.{k}": MOMENT
        for k in ("extension_moment_nm", "lateral_bending_moment_nm", "twisting_moment_nm")
    },
    "l4l5.load_moment_local_nm": MOMENT,
    "ground.free_moment_nm": MOMENT,
    "strength.demand_nm": MOMENT,
    "joint_position_m": LENGTH,
    "ground.foot_point_m": LENGTH,
    "balance.center_of_pressure_m": LENGTH,
    "balance.center_of_gravity_m": LENGTH,
    "balance.margin_m": LENGTH,
    "balance.friction_required": RATIO,
}
#: polygons (a tuple of (k, 2) arrays per batch, k differing between tasks), scale stature
ROUNDED_POLYGONS = ("balance.support_polygon_m", "balance.stability_region_m")


def _get(a: Any, path: str) -> Any:
    return operator.attrgetter(path)(a)


_ROUNDED_GET = operator.attrgetter(*ROUNDED)  # every array of ROUNDED at once, in order


def _thresholds(a: Analyses) -> np.ndarray:
    """(n, 4) each task's round-off threshold per scale (FORCE, MOMENT, LENGTH, RATIO)."""
    force = a.mass_kg * K.G_M_PER_S2
    scales = np.empty((len(force), 4))
    scales[:, FORCE] = force
    scales[:, MOMENT] = force * a.stature_m
    scales[:, LENGTH] = a.stature_m
    scales[:, RATIO] = 1.0
    out: np.ndarray = K.REPORT_ZERO_RELATIVE * scales
    return out


# path: (first column, then the per-task shape as (rows, columns): (0, 0) a number,
# (k, 0) a vector of k, (k, m) k vectors of m)
Layout = dict[str, tuple[int, int, int]]


@functools.cache
def _layout(tails: tuple[tuple[int, ...], ...]) -> tuple[np.ndarray, Layout]:
    """Each column's scale and each field's place in the joined rows, from the per-task
    shapes of the arrays of ROUNDED (fixed for the Analyses type: computed once)."""
    if any(len(t) > 2 for t in tails):
        raise ValueError(f"per-task shapes of at most two axes, not {tails}")
    widths = [math.prod(t) for t in tails]
    scales = np.repeat(np.array(list(ROUNDED.values()), dtype=np.intp), widths)
    starts = np.cumsum([0, *widths[:-1]]).tolist()
    shapes = [(*t, 0, 0)[:2] for t in tails]
    places = [(start, a, b) for start, (a, b) in zip(starts, shapes, strict=True)]
    return scales, dict(zip(ROUNDED, places, strict=True))


def _cut(a: Analyses) -> tuple[np.ndarray, Layout, np.ndarray, tuple[np.ndarray, ...]]:
    """Every array of ROUNDED side by side, (n, columns), round-off set to 0 (and -0 to 0)
    in one operation; its layout, the (n, 4) thresholds and the arrays themselves."""
    n = len(a.ok)
    arrays = _ROUNDED_GET(a)
    scales, layout = _layout(tuple(x.shape[1:] for x in arrays))
    thresholds = _thresholds(a)
    joined = np.concatenate([x.reshape(n, -1) for x in arrays], axis=1)
    cut = np.where(np.abs(joined) < thresholds[:, scales], 0.0, joined)
    return cut, layout, thresholds, arrays


def _unflatten(row: list[float], start: int, rows: int, columns: int) -> Any:
    """One field of one task's joined row (its place in the Layout) as nested lists."""
    if not rows:
        return row[start]
    if not columns:
        return row[start : start + rows]
    return [row[k : k + columns] for k in range(start, start + rows * columns, columns)]


# Up to this many tasks, each task's fields are sliced from its row in Python (a few list
# slices per field); above it, each field goes to lists by one numpy call for the batch.
# The values are the same either way; only the cost differs.
_ROWS_UP_TO = 16


def _per_task(cut: np.ndarray, layout: Layout) -> dict[str, list[Any]]:
    """Every field of ROUNDED from the cut rows: path -> one value per task, as lists."""
    n = cut.shape[0]
    if n <= _ROWS_UP_TO:
        rows = cut.tolist()
        return {path: [_unflatten(r, *place) for r in rows] for path, place in layout.items()}
    out: dict[str, list[Any]] = {}
    for path, (start, a, b) in layout.items():
        shape = (n, a, b)[: 1 + (a > 0) + (b > 0)]
        out[path] = cut[:, start : start + max(a, 1) * max(b, 1)].reshape(shape).tolist()
    return out


def _rounded_arrays(a: Analyses) -> tuple[list[np.ndarray], np.ndarray]:
    """Every array of ROUNDED (in its order, shapes kept) with round-off cut, and the
    (n, 4) thresholds."""
    cut, layout, thresholds, arrays = _cut(a)
    out = [
        cut[:, start : start + max(a, 1) * max(b, 1)].reshape(x.shape)
        for (start, a, b), x in zip(layout.values(), arrays, strict=True)
    ]
    return out, thresholds


def _rounded_polygon(p: np.ndarray, threshold: float) -> list[list[float]]:
    return [[0.0 if abs(v) < threshold else v for v in point] for point in p.tolist()]


def denoised(a: Analyses) -> Analyses:
    """``a`` with round-off reported as 0 (the rule of ROUNDED and ROUNDED_POLYGONS), for
    the encoders that write arrays rather than JSON."""
    arrays, thresholds = _rounded_arrays(a)
    updates: dict[str, Any] = dict(zip(ROUNDED, arrays, strict=True))
    length = thresholds[:, LENGTH].tolist()
    for path in ROUNDED_POLYGONS:
        updates[path] = tuple(
            np.array(_rounded_polygon(p, t), dtype=float).reshape(-1, 2)
            for p, t in zip(_get(a, path), length, strict=True)
        )
    return _replace(a, updates)


def _replace(obj: Any, updates: dict[str, Any]) -> Any:
    """``obj`` with the values at dotted paths replaced (nested frozen dataclasses)."""
    here: dict[str, Any] = {}
    below: dict[str, dict[str, Any]] = {}
    for path, value in updates.items():
        head, _, rest = path.partition(".")
        if rest:
            below.setdefault(head, {})[rest] = value
        else:
            here[head] = value
    for head, sub in below.items():
        here[head] = _replace(getattr(obj, head), sub)
    return dataclasses.replace(obj, **here)


# --- the analysis ---------------------------------------------------------------------------------
_VERDICT_NAMES = (*VERDICTS, None)  # index -1 reads None
_STRENGTH_VERDICT_NAMES = (*strength_mod.VERDICTS, None)
_SOURCE_NAMES = (*strength_mod.SOURCES, None)
_ENTRY_NAMES = strength_mod.ENTRIES


def _strength(s: Strength, demand: list[list[float]]) -> Iterator[dict[str, dict[str, Any]]]:
    """Every task's ``strength`` object: {entry: {direction, angle_deg, demand_nm, mean_nm,
    sd_nm, percent_capable, verdict, source}}, null where no value applies (NaN != NaN)."""
    direction, angle, mean, sd, pct, verdict, source = (
        x.tolist()
        for x in (s.direction, s.angle_deg, s.mean_nm, s.sd_nm, s.percent_capable, s.verdict,
                  s.source)
    )  # fmt: skip
    names, verdicts, sources = strength_mod.DIRECTIONS, _STRENGTH_VERDICT_NAMES, _SOURCE_NAMES
    return (
        {
            e: {
                "direction": names[d],
                "angle_deg": an if an == an else None,
                "demand_nm": dm,
                "mean_nm": mn if mn == mn else None,
                "sd_nm": sn if sn == sn else None,
                "percent_capable": pc if pc == pc else None,
                "verdict": verdicts[v],
                "source": sources[src],
            }
            for e, d, an, dm, mn, sn, pc, v, src in zip(_ENTRY_NAMES, *task, strict=True)
        }
        for task in zip(direction, angle, demand, mean, sd, pct, verdict, source, strict=True)
    )


def _summaries(s: Summary) -> list[dict[str, Any]]:
    """Every task's ``summary`` object (the API's names; null where no value applies)."""
    return [
        {
            "compression_n": _num(c),
            "compression_model": summary_mod.COMPRESSION_MODELS[model],
            "compression_verdict": _VERDICT_NAMES[cv],
            "weakest_joint": _ENTRY_NAMES[w] if w >= 0 else None,
            "weakest_percent_capable": _num(p),
            "strength_verdict": _STRENGTH_VERDICT_NAMES[sv],
            "balance": BALANCE_STATUSES[b],
            "status": summary_mod.STATUSES[st],
            "limiting": summary_mod.CRITERIA[lim] if lim >= 0 else None,
            "fatigue": fatigue_mod.VERDICTS[f] if f >= 0 else None,
        }
        for c, model, cv, w, p, sv, b, st, lim, f in zip(
            s.compression_n.tolist(),
            s.compression_model.tolist(),
            s.compression_verdict.tolist(),
            s.weakest_joint.tolist(),
            s.weakest_percent_capable.tolist(),
            s.strength_verdict.tolist(),
            s.balance.tolist(),
            s.status.tolist(),
            s.limiting.tolist(),
            s.fatigue.tolist(),
            strict=True,
        )
    ]


def strength_json(s: Strength, i: int = 0) -> dict[str, dict[str, Any]]:
    """Task ``i``'s ``strength`` object (the values as computed: no round-off rule)."""
    one = s if len(s.demand_nm) == 1 else take(s, i)
    return next(_strength(one, one.demand_nm.tolist()))


def strengths_json(s: Strength) -> list[dict[str, dict[str, Any]]]:
    """Every task's ``strength`` object (the values as computed: no round-off rule)."""
    return list(_strength(s, s.demand_nm.tolist()))


def summary_json(s: Summary, i: int = 0) -> dict[str, Any]:
    """Task ``i``'s ``summary`` object."""
    return _summaries(s if len(s.status) == 1 else take(s, i))[0]


SAGITTAL_WARNING: dict[str, str] = {
    "code": summary_mod.SAGITTAL_CODE,
    "message": summary_mod.SAGITTAL_MESSAGE,
    "field": summary_mod.SAGITTAL_FIELD,
}


def out_of_range_warnings(s: Strength, i: int) -> list[dict[str, str]]:
    """Task ``i``'s ``strength_out_of_range`` warnings, one per entry, {code, message, field}."""
    return [
        {
            "code": "strength_out_of_range",
            "message": strength_mod.OUT_OF_RANGE_MESSAGE.format(
                entry=_ENTRY_NAMES[k],
                angle_deg=float(s.angle_deg[i, k]),
                direction=strength_mod.DIRECTIONS[int(s.direction[i, k])],
            ),
            "field": strength_mod.OUT_OF_RANGE_FIELDS[_ENTRY_NAMES[k]],
        }
        for k in np.flatnonzero(s.out_of_range[i]).tolist()
    ]


def unchecked_warning(unchecked: np.ndarray) -> dict[str, str]:
    """The ``upper_body_strength_unchecked`` warning (docs/model.md §15.3) naming the
    entries flagged in ``unchecked`` (len(ENTRIES),) bool, of which one at least is True."""
    entries = [_ENTRY_NAMES[k] for k in np.flatnonzero(unchecked).tolist()]
    return {
        "code": strength_mod.UNCHECKED_CODE,
        "message": strength_mod.UNCHECKED_MESSAGE.format(
            entries=", ".join(entries), threshold_nm=K.STRENGTH_UNCHECKED_DEMAND_NM
        ),
        "field": strength_mod.UNCHECKED_FIELD,
    }


def analyses(a: Analyses) -> list[dict[str, Any] | InvalidInput]:
    """Every task's analysis in the JSON shape, or its error, in order."""
    with gcpause.paused():  # the whole batch's dicts at once, with no cycles (see gcpause)
        return list(iter_analyses(a))


def iter_analyses(a: Analyses) -> Iterator[dict[str, Any] | InvalidInput]:
    """:func:`analyses` one task at a time: a caller that writes each answer out before
    it takes the next holds one task's objects at a time, not the batch's (a batch of
    1000 analyses is ~60 MB of Python objects)."""
    # The batch's lists, built at once with the collector paused: they hold no cycles,
    # and with it on, its full passes walked them again and again as they piled up
    # (1000 tasks: ~90 µs a task of 800; see gcpause)
    with gcpause.paused():
        cut, layout, thresholds_a, _ = _cut(a)
        fields, thresholds = _per_task(cut, layout), thresholds_a.tolist()
        # the L5/S1 fields not under the round-off rule (the disc tilt), as lists
        l5_plain = {
            k: getattr(a.l5s1, k).tolist() for k in L5S1_FIELDS if f"l5s1.{k}" not in layout
        }
        l5_verdict = a.l5s1_verdict.tolist()
        l4 = a.l4l5
        mi, mc = _Solutions(l4.min_intensity, False), _Solutions(l4.min_compression, False)
        l4_verdict = l4.verdict.tolist()
        depth, width = l4.depth_m.tolist(), l4.width_m.tolist()
        H, mass, pct = a.stature_m.tolist(), a.mass_kg.tolist(), a.percentile.tolist()
        action, maximum = a.action_n.tolist(), a.maximum_n.tolist()
        shares = a.ground.share.tolist()
        status = a.balance.status.tolist()
        polygons, regions = (_get(a, path) for path in ROUNDED_POLYGONS)
        demands = fields["strength.demand_nm"]
        pos_l, frc_l = fields["joint_position_m"], fields["joint_force_n"]
        mom_l = fields["joint_moment_nm"]
        L = {k: fields[f"l5s1.{k}"] if k not in l5_plain else l5_plain[k] for k in L5S1_FIELDS}
        mi_l, mc_l = (
            [fields[f"l4l5.{s}.{k}"] for k in _SOLUTION_FORCES]
            for s in ("min_intensity", "min_compression")
        )
        lF_l, lM_l = fields["l4l5.load_force_local_n"], fields["l4l5.load_moment_local_nm"]
        R_l, Tz_l = fields["ground.reaction_n"], fields["ground.free_moment_nm"]
        fpt_l = fields["ground.foot_point_m"]
        cop_l, cog_l = fields["balance.center_of_pressure_m"], fields["balance.center_of_gravity_m"]
        margin_l, friction_l = fields["balance.margin_m"], fields["balance.friction_required"]
        res_F, res_M = a.max_force_residual_n.tolist(), a.max_moment_residual_nm.tolist()
        flags = a.warnings.tolist()
        strengths = _strength(a.strength, demands)  # one task's object at a time
        summaries = _summaries(a.summary)
        sagittal = a.sagittal_warning.tolist()
        from_landmarks = a.landmark_fit.from_landmarks.tolist()
        out_of_range = typing.cast(list[bool], a.strength.out_of_range.any(axis=1).tolist())
        unchecked = typing.cast(list[bool], a.strength.unchecked.any(axis=1).tolist())

    for i, (error, strength) in enumerate(zip(a.errors, strengths, strict=True)):
        if error is not None:
            yield error
            continue
        share = dict(zip(SIDES, shares[i], strict=True))
        length = thresholds[i][LENGTH]

        pos, frc, mom = pos_l[i], frc_l[i], mom_l[i]
        lF, lM, R, Tz, fpt = lF_l[i], lM_l[i], R_l[i], Tz_l[i], fpt_l[i]
        cop, cog, margin, friction = cop_l[i], cog_l[i], margin_l[i], friction_l[i]
        warnings = _warnings(a, i, flags[i], out_of_range[i], sagittal[i], unchecked[i])
        item: dict[str, Any] = {
            "subject": {
                "sex": a.sex[i],
                "percentile": _num(pct[i]),
                "stature_m": H[i],
                "mass_kg": mass[i],
            },
            "joints": {
                j: {"position_m": p, "force_n": f, "moment_nm": m}
                for j, p, f, m in zip(JOINTS, pos, frc, mom, strict=True)
            },
            "low_back": {
                "l5s1": {
                    **{name: L[name][i] for name in L5S1_FIELDS},
                    "verdict": VERDICTS[l5_verdict[i]],
                },
                "l4l5": {
                    "min_intensity": mi.item(i, [x[i] for x in mi_l]),
                    "min_compression": mc.item(i, [x[i] for x in mc_l]),
                    "verdict": _verdict(l4_verdict[i]),
                    "load_local": {"force_n": lF, "moment_nm": lM},
                    "trunk": {"depth_m": depth[i], "width_m": width[i]},
                },
            },
            "limits": {"action_n": action[i], "maximum_n": maximum[i]},
            "ground": {
                "reaction_n": R,
                "free_moment_nm": Tz,
                "feet": {
                    s: {
                        "force_n": [share[s] * v for v in R],
                        "point_m": fpt[k],
                        "free_moment_nm": share[s] * Tz,
                    }
                    for k, s in enumerate(SIDES)
                },
            },
            "balance": {
                "status": BALANCE_STATUSES[status[i]],
                "center_of_pressure_m": cop,
                "center_of_gravity_m": cog,
                "support_polygon_m": _rounded_polygon(polygons[i], length),
                "stability_region_m": _rounded_polygon(regions[i], length),
                "margin_m": _num(margin),
                "load_share": share,
                "friction_required": friction,
            },
            "equilibrium": {
                "max_force_residual_n": res_F[i],
                "max_moment_residual_nm": res_M[i],
            },
            "strength": strength,
            "summary": summaries[i],
            "warnings": warnings,
        }
        if from_landmarks[i]:
            _add_landmark_parts(item, a, i)
        _add_task_parts(item, a, i)
        yield item


def _add_task_parts(item: dict[str, Any], a: Analyses, i: int) -> None:
    """The task's name, echoed, and the fatigue answer (docs/model.md §19.7) when the task
    gives options.fatigue (the strength entries' directions and demands as reported)."""
    if a.name[i] is not None:
        item["name"] = a.name[i]
    if a.fatigue.given[i]:
        entries = item["strength"]
        item["fatigue"] = fatigue_json(
            a.fatigue,
            i,
            [entries[e]["direction"] for e in strength_mod.ENTRIES],
            [entries[e]["demand_nm"] for e in strength_mod.ENTRIES],
        )


def fatigue_json(
    f: fatigue_mod.Fatigue, i: int, direction: Sequence[str], demand_nm: Sequence[float]
) -> dict[str, Any]:
    """Task ``i``'s ``fatigue`` object (docs/model.md §19.7), for a task with
    options.fatigue; ``direction`` and ``demand_nm`` (len(ENTRIES)) are the task's
    strength entries' as the analysis reports them."""
    strength, pct = f.strength_nm[i].tolist(), f.percent_mvc[i].tolist()
    max_dc, max_dur = f.max_duty_cycle_percent[i].tolist(), f.max_duration_s[i].tolist()
    exceeded, population = f.exceeded[i].tolist(), f.population[i].tolist()
    limiting = int(f.limiting[i])
    return {
        "duty_cycle_percent": float(f.duty_cycle_percent[i]),
        "verdict": fatigue_mod.VERDICTS[int(f.verdict[i])],
        "limiting_joint": strength_mod.ENTRIES[limiting] if limiting >= 0 else None,
        "entries": {
            e: {
                "direction": direction[k],
                "demand_nm": demand_nm[k],
                "endurance_source": fatigue_mod.CURVES[fatigue_mod.ENTRY_CURVE[k]],
                "levels": [
                    {
                        "strength_percentile": fatigue_mod.LEVELS[p],
                        "strength_nm": strength[k][p],
                        "percent_mvc": pct[k][p] if math.isfinite(pct[k][p]) else None,
                        "max_duty_cycle_percent": max_dc[k][p],
                        "max_duration_s": max_dur[k][p] if max_dur[k][p] == max_dur[k][p] else None,
                        "exceeded": exceeded[k][p],
                    }
                    for p in range(len(fatigue_mod.LEVELS))
                ],
            }
            for k, e in enumerate(strength_mod.ENTRIES)
            if population[k]
        },
    }


def _warnings(
    a: Analyses, i: int, flags: list[bool], out_of_range: bool, sagittal: bool, unchecked: bool
) -> list[dict[str, str]]:
    """Task ``i``'s warnings but the landmark fit's, from its flags (one place for both
    the whole-batch encoder and :func:`task_warnings`)."""
    warnings = [dict(WARNING_ITEMS[k]) for k, up in enumerate(flags) if up]
    if out_of_range:
        warnings += out_of_range_warnings(a.strength, i)
    if sagittal:
        warnings.append(dict(SAGITTAL_WARNING))
    if unchecked:
        warnings.append(unchecked_warning(a.strength.unchecked[i]))
    return warnings


def task_warnings(a: Analyses, i: int = 0) -> list[dict[str, str]]:
    """Task ``i``'s ``warnings`` as its analysis reports them (the figures list them)."""
    out = _warnings(
        a,
        i,
        a.warnings[i].tolist(),
        bool(a.strength.out_of_range[i].any()),
        bool(a.sagittal_warning[i]),
        bool(a.strength.unchecked[i].any()),
    )
    if a.landmark_fit.from_landmarks[i]:
        out += fit_warnings(a.landmark_fit.flags[i])
    return out


def _add_landmark_parts(item: dict[str, Any], a: Analyses, i: int) -> None:
    """A task given by landmarks also reports its derived posture and the fit (§13)."""
    fit = a.landmark_fit
    item["posture"] = landmarks_mod.posture_dict(a.posture_deg[i])
    item["landmark_fit"] = landmark_fit(fit.measured_m[i], fit.model_m[i])
    item["warnings"] += fit_warnings(fit.flags[i])


def landmark_fit(measured_m: np.ndarray, model_m: np.ndarray) -> dict[str, dict[str, float]]:
    """One frame's ``landmark_fit``: {link: {measured_m, model_m}} (links of FIT_LINKS)."""
    return {
        link: {"measured_m": m, "model_m": model}
        for link, m, model in zip(
            landmarks_mod.FIT_LINKS, measured_m.tolist(), model_m.tolist(), strict=True
        )
    }


#: each landmark-fit warning as reported (code, message, field), columns of FIT_WARNINGS
FIT_WARNING_ITEMS: tuple[dict[str, str], ...] = tuple(
    {"code": code, "message": message, "field": field}
    for code, field, message in landmarks_mod.FIT_WARNINGS
)


def fit_warnings(flags: np.ndarray) -> list[dict[str, str]]:
    """One frame's landmark-fit warnings from its flags (FIT_WARNINGS columns)."""
    return [dict(FIT_WARNING_ITEMS[k]) for k in np.flatnonzero(flags).tolist()]


def max_load(r: Any) -> dict[str, Any]:
    """The answer of ``POST /v1/analyses:max-load`` from ``analysis.max_load``."""
    at = analysis(r.analysis)  # carries upper_body_strength_unchecked by §15.3's rule
    return {
        "max_total_n": r.total_n,
        "hands": dict(r.hands_n),
        "binding": r.binding,
        "evaluations": r.evaluations,
        "analysis": at,
    }


def analysis(a: Analyses, i: int = 0) -> dict[str, Any]:
    """Task ``i``'s analysis in the JSON shape of ``POST /v1/analyses`` (InvalidInput if
    that task could not be analysed)."""
    item = analyses(a if len(a) == 1 else take(a, i))[0]
    if isinstance(item, InvalidInput):
        raise item
    return item


# --- motions (docs/model.md §14) ----------------------------------------------------------------

MOTION_NOT_STILL = {
    "code": "motion_not_still_at_ends",
    "message": "a smoothed angle moves faster than {:g} deg/s over the {} of the motion: its "
    "derivatives there are one-sided and the filter's padding shapes them, so record the "
    "motion from stillness to stillness",
}
#: every warning code a motion can carry (the schema's enum)
MOTION_WARNING_CODES: tuple[str, ...] = (
    *WARNING_CODES,
    *dict.fromkeys(code for code, _, _ in landmarks_mod.FIT_WARNINGS),
    MOTION_NOT_STILL["code"],
)


def _series(s: motion_mod.SeriesSummary, a: Analyses, time_s: list[float]) -> dict[str, Any]:
    rows = s.series.tolist()
    values, frames = s.peak_value.tolist(), s.peak_frame.tolist()
    return {
        "series": {
            **{name: _nums(row) for name, row in zip(motion_mod.PEAKS, rows, strict=True)},
            "center_of_pressure_m": a.balance.center_of_pressure_m.tolist(),
            "balance": [BALANCE_STATUSES[k] for k in a.balance.status.tolist()],
        },
        "peaks": {
            name: {"value": _num(v), "frame": k, "time_s": time_s[k]}
            for name, v, k in zip(motion_mod.PEAKS, values, frames, strict=True)
        },
        "min": {"ground_vertical_n": s.min_ground_vertical_n},
        "time_above_action_limit_s": s.time_above_action_limit_s,
        "cumulative_l5s1_compression_ns": s.cumulative_l5s1_compression_ns,
        "verdict": {"l5s1": _verdict(s.verdict_l5s1), "l4l5": _verdict(s.verdict_l4l5)},
        "worst_balance": BALANCE_STATUSES[s.worst_balance],
    }


def _ratio(dynamic: float, static: float) -> float | None:
    r = dynamic / static if static else math.nan
    return _num(r)


class _Groups:
    """Warnings grouped by (code, field): the first frame's message, the first and last frame."""

    def __init__(self) -> None:
        self.items: dict[tuple[str, str], dict[str, Any]] = {}

    def add(self, w: dict[str, str], frame: int) -> None:
        key = (w["code"], w["field"])
        item = self.items.get(key)
        if item is None:
            self.items[key] = {**w, "frames": [frame, frame]}
        else:
            fr = item["frames"]
            fr[0], fr[1] = min(fr[0], frame), max(fr[1], frame)

    def add_columns(self, flags: np.ndarray, items: Sequence[dict[str, str]], frames: Any) -> None:
        """Columns of a flag matrix (frames x warnings), one warning item per column."""
        for col in np.flatnonzero(flags.any(axis=0)).tolist():
            hit = np.asarray(frames)[np.flatnonzero(flags[:, col])]
            self.add(items[col], int(hit.min()))
            self.add(items[col], int(hit.max()))


def _motion_warnings(m: motion_mod.MotionAnalysis) -> list[dict[str, Any]]:
    g = _Groups()
    n = len(m)
    every = np.arange(n)
    s, d = m.static, m.dynamic
    g.add_columns(s.warnings, WARNING_ITEMS, every)
    # strength outside its tables' angles: the posture decides, the same in both series
    for i in np.flatnonzero(s.strength.out_of_range.any(axis=1)).tolist():
        for w in out_of_range_warnings(s.strength, i):
            g.add(w, i)
    sagittal = s.sagittal_warning | d.sagittal_warning
    g.add_columns(sagittal[:, None], [SAGITTAL_WARNING], every)
    # entries without a population (the demands differ between the series: either counts),
    # one warning naming every such entry of any frame
    unchecked = s.strength.unchecked | d.strength.unchecked
    frames = np.flatnonzero(unchecked.any(axis=1)).tolist()
    if frames:
        w = unchecked_warning(unchecked.any(axis=0))
        g.add(w, frames[0])
        g.add(w, frames[-1])
    if len(m.landmark_frames):
        g.add_columns(m.fit_flags, FIT_WARNING_ITEMS, m.landmark_frames)
    k = motion_mod.K.MOTION_END_FRAMES
    speed = motion_mod.K.WARN_MOTION_END_SPEED_DEG_PER_S
    for moving, where, first in zip(m.not_still, ("start", "end"), (0, n - k), strict=True):
        if moving:
            g.add(
                {
                    "code": MOTION_NOT_STILL["code"],
                    "message": MOTION_NOT_STILL["message"].format(speed, where),
                    "field": f"/frames/{first}",
                },
                first,
            )
            g.add({"code": MOTION_NOT_STILL["code"], "field": f"/frames/{first}"}, first + k - 1)
    return list(g.items.values())


def motion(m: motion_mod.MotionAnalysis, include_frames: bool = False) -> dict[str, Any]:
    """The answer of ``POST /v1/motions``; ``include_frames`` adds ``frames_detail``, each
    frame's static and dynamic analysis in the shape of ``POST /v1/analyses``."""
    time_s = m.time_s.tolist()
    s, d = m.static_summary, m.dynamic_summary
    sv, dv = s.peak_value.tolist(), d.peak_value.tolist()
    peak = dict(zip(motion_mod.PEAKS, zip(dv, sv, strict=True), strict=True))
    out: dict[str, Any] = {
        "frames": len(m),
        "rate_hz": m.rate_hz,
        "smoothing": {"method": "none"}
        if m.cutoff_hz is None
        else {"method": "butterworth", "cutoff_hz": m.cutoff_hz},
        "time_s": time_s,
        "postures": [landmarks_mod.posture_dict(row) for row in m.angles_deg],
        "static": _series(s, m.static, time_s),
        "dynamic": _series(d, m.dynamic, time_s),
        "peak_ratio": {ratio: _ratio(*peak[f"{ratio}_n"]) for ratio in motion_mod.RATIOS},
        "warnings": _motion_warnings(m),
        "gaps_filled": [g.as_dict() for g in m.gaps_filled],
    }
    if include_frames:
        static_items, dynamic_items = analyses(m.static), analyses(m.dynamic)
        out["frames_detail"] = [
            {"static": a, "dynamic": b} for a, b in zip(static_items, dynamic_items, strict=True)
        ]
    return out


def reference_tables() -> dict[str, Any]:
    """The population, segment, muscle and strength tables in use, with their sources
    (``GET /v1/reference``): the data files as they are read."""
    return {name: table(name) for name in ("population", "segments", "muscles", "strength")}

"""The pipeline: tasks -> typed batch results (:class:`~ssp_core.results.Analyses`).

Written once, for arrays: a single task is a batch of one. The stages follow
docs/model.md: anthropometry and posture (§2, §3) -> link model (§4) -> statics (§5) ->
Chaffin at L5/S1 (§6) -> Schultz at L4/L5 (§7) -> limits (§8) -> balance (§9). Geometry,
statics, Chaffin's model and the verdicts run vectorised over the batch; only the Schultz
programs (one Clarabel call per program) and the small balance polygons loop per task.
Nothing here builds the JSON shape: that is :mod:`ssp_core.encode`.
"""

from __future__ import annotations

import functools
import math
import typing
from collections.abc import Mapping, Sequence
from typing import Any, NamedTuple

import numpy as np

from . import balance as balance_mod
from . import fatigue as fatigue_mod
from . import gcpause, linkage, maxload, results, statics
from . import landmarks as landmarks_mod
from . import strength as strength_mod
from . import summary as summary_mod
from .anthropometry import Bodies, body_at_percentile, from_percentile
from .balance import STATUSES as BALANCE_STATUSES
from .data import constants as K
from .errors import InvalidInput
from .limits import verdict_codes
from .linkage import ANKLES, JOINTS, SIDES
from .lowback import chaffin, schultz
from .posture import LEFT, RIGHT, leg_direction, limb_direction, warning_flags
from .results import L4L5, Analyses, Balance, Ground, L4L5Solutions
from .task import FatigueOptions, L4L5Load, Options, StrengthOptions, Subject, Task
from .vec import cross, dot, norm

# Tasks vectorised together. Larger chunks gain nothing per task and their arrays leave
# the caches: 10 000 tasks took 553 µs a task in one chunk, 489 µs in chunks of 256.
CHUNK = 256
# the right foot's share of the ground reaction for each support (NaN: from the COP)
_FORCED_SHARE = {"both": math.nan, "right": 1.0, "left": 0.0}


class Inputs(NamedTuple):
    """A batch's input as arrays, one row per task (or per frame of a motion): what the
    pipeline (:func:`analyze_inputs`) reads, and all it reads.

    :func:`stack` builds it from validated tasks; :func:`frame_inputs` from one subject and
    its options with a posture and hand loads per frame. The last two are loads added to
    each segment (a motion's inertial loads, :func:`statics.solve`), None for none.
    """

    bodies: Bodies
    posture: linkage.PostureArrays
    posture_deg: np.ndarray  # (n, 15) the Michigan angles, in landmarks.ANGLES order
    hand_force_n: np.ndarray  # (n, 2 sides, 3)
    forced_share_right: np.ndarray  # (n,) 1 or 0 on one foot, NaN on both
    depth_m: np.ndarray
    width_m: np.ndarray
    cap: np.ndarray
    action_n: np.ndarray
    maximum_n: np.ndarray
    sex: tuple[str, ...]
    percentile: np.ndarray  # (n,) NaN where stature and mass were given
    feet_down: tuple[tuple[str, ...], ...]
    strength: tuple[StrengthOptions | None, ...]  # None: the defaults
    # the joint centres in the body frame (§13.2, derived when the task was validated) of
    # each task given by landmarks, else None
    landmarks: tuple[landmarks_mod.BodyFrame | None, ...]
    fatigue: tuple[FatigueOptions | None, ...]  # options.fatigue, None: not asked (§19)
    name: tuple[str | None, ...]  # each task's name, echoed
    segment_force_n: np.ndarray | None = None  # (n, SEGMENTS, 3)
    segment_moment_nm: np.ndarray | None = None


_NO_LOAD = (0.0, 0.0, 0.0)


def _numbers(t: Task) -> tuple[float, ...]:
    """One task's numbers, in the columns stack reads (the slices below)."""
    p, loads, opts = t.angles, t.loads, t.settings
    tr, r, l = p.trunk, p.right, p.left  # noqa: E741
    hr, hl = loads.right, loads.left
    right = _NO_LOAD if hr is None else (hr.magnitude_n, hr.vertical_deg, hr.horizontal_deg)
    left = _NO_LOAD if hl is None else (hl.magnitude_n, hl.vertical_deg, hl.horizontal_deg)
    return (
        tr.flexion_deg, tr.lateral_bend_deg, tr.axial_rotation_deg,
        r.upper_arm.vertical_deg, r.forearm.vertical_deg,
        l.upper_arm.vertical_deg, l.forearm.vertical_deg, right[1], left[1],
        r.upper_arm.horizontal_deg, r.forearm.horizontal_deg,
        l.upper_arm.horizontal_deg, l.forearm.horizontal_deg, right[2], left[2],
        r.upper_leg_deg, r.lower_leg_deg, l.upper_leg_deg, l.lower_leg_deg,
        right[0], left[0],
        opts.intensity_cap_n_per_cm2, *opts.limits_n,
        _FORCED_SHARE[opts.support],
    )  # fmt: skip


# Column slices of the matrix of _numbers. The arm segments (linkage.ARM_SEGMENTS) and
# then the two hand loads share one direction formula (§3), so their vertical and
# horizontal angles sit side by side and one call gives all six unit vectors.
_TRUNK, _LIMB_V, _LIMB_H, _LEG = slice(0, 3), slice(3, 9), slice(9, 15), slice(15, 19)
_ANGLES = slice(0, 19)
_LOAD_N, _CAP, _ACTION, _MAXIMUM, _SHARE = slice(19, 21), 21, 22, 23, 24
# the 15 posture angles among them, in landmarks.ANGLES order (trunk, arm elevations,
# arm azimuths, legs): the loads' two angles sit after each arm block
_POSTURE_COLUMNS = np.r_[0:7, 9:13, 15:19]
_LIMB_SIDE = np.array([RIGHT, RIGHT, LEFT, LEFT, RIGHT, RIGHT])  # loads: a from +X on both


# Up to this many subjects, each body comes from body_at_percentile's memory; above it,
# each sex's percentiles go through from_percentile at once. The same values either way.
_BODIES_ONE_BY_ONE = 16


def bodies_of(subjects: Sequence[Subject]) -> Bodies:
    """The bodies (stature, mass; §2) of ``subjects``."""
    n = len(subjects)
    if n <= _BODIES_ONE_BY_ONE:
        pairs = [
            (s.stature_m, s.mass_kg)
            if s.percentile is None
            else body_at_percentile(s.sex, float(s.percentile))
            for s in subjects
        ]
        values = np.array(pairs, dtype=float).reshape(n, 2)
        return Bodies(values[:, 0].copy(), values[:, 1].copy())
    stature = np.empty(n)
    mass = np.empty(n)
    by_sex: dict[str, list[int]] = {"male": [], "female": []}
    for i, s in enumerate(subjects):
        if s.percentile is not None:
            by_sex[s.sex].append(i)
        else:
            stature[i], mass[i] = s.stature_m, s.mass_kg
    for sex, idx in by_sex.items():
        if idx:
            pct = np.array([subjects[i].percentile for i in idx])
            stature[idx], mass[idx] = from_percentile(sex, pct)
    return Bodies(stature, mass)


def _trunks(bodies: Bodies, options: Sequence[Options]) -> tuple[np.ndarray, np.ndarray]:
    depth, width = schultz.reference_trunk(bodies.stature_m, bodies.mass_kg)
    for i, o in enumerate(options):
        if o.trunk is not None:
            depth[i], width[i] = o.trunk.depth_m, o.trunk.width_m
    return depth, width


def _feet_down(o: Options) -> tuple[str, ...]:
    return SIDES if o.support == "both" else (o.support,)


def stack(tasks: Sequence[Task]) -> Inputs:
    """The adapter from validated tasks to the pipeline's arrays (one row per task)."""
    n = len(tasks)
    x = np.array([_numbers(t) for t in tasks], dtype=float).reshape(n, 25)
    subjects = [t.subject for t in tasks]
    options = [t.settings for t in tasks]
    bodies = bodies_of(subjects)
    # every posture and load angle through one sin and one cos
    rad = np.radians(x[:, _ANGLES])
    sin, cos = np.sin(rad), np.cos(rad)
    directions = limb_direction(  # (n, 6, 3)
        sin[:, _LIMB_V], cos[:, _LIMB_V], sin[:, _LIMB_H], cos[:, _LIMB_H], _LIMB_SIDE
    )
    depth, width = _trunks(bodies, options)
    return Inputs(
        bodies=bodies,
        posture_deg=x[:, _POSTURE_COLUMNS],
        posture=linkage.PostureArrays(
            trunk_deg=x[:, _TRUNK],
            trunk_sin=sin[:, _TRUNK],
            trunk_cos=cos[:, _TRUNK],
            arm_dir=directions[:, :4],
            leg_deg=x[:, _LEG],
            leg_dir=leg_direction(sin[:, _LEG], cos[:, _LEG]),
        ),
        hand_force_n=x[:, _LOAD_N, None] * directions[:, 4:],
        forced_share_right=x[:, _SHARE],
        depth_m=depth,
        width_m=width,
        cap=x[:, _CAP],
        action_n=x[:, _ACTION],
        maximum_n=x[:, _MAXIMUM],
        sex=tuple(s.sex for s in subjects),
        percentile=np.array([math.nan if s.percentile is None else s.percentile for s in subjects]),
        feet_down=tuple(_feet_down(o) for o in options),
        strength=tuple(o.strength for o in options),
        landmarks=tuple(t.landmark_body for t in tasks),
        fatigue=tuple(o.fatigue for o in options),
        name=tuple(t.name for t in tasks),
    )


def frame_inputs(
    subject: Subject,
    options: Options | None,
    posture_deg: np.ndarray,
    hand_force_n: np.ndarray,
    segment_force_n: np.ndarray | None = None,
    segment_moment_nm: np.ndarray | None = None,
) -> Inputs:
    """The pipeline's arrays for one subject (and options; None: the defaults) in the
    postures ``posture_deg`` (n, 15; landmarks.ANGLES order) with hand forces
    ``hand_force_n`` (n, 2, 3), and loads added to the segments if given: a motion's
    frames."""
    o = options if options is not None else Options()
    n = posture_deg.shape[0]
    one = bodies_of([subject])
    depth, width = _trunks(one, [o])
    action, maximum = o.limits_n
    full = functools.partial(np.full, n)
    return Inputs(
        bodies=Bodies(full(one.stature_m[0]), full(one.mass_kg[0])),
        posture=landmarks_mod.posture_arrays(posture_deg),
        posture_deg=np.asarray(posture_deg, dtype=float),
        hand_force_n=hand_force_n,
        forced_share_right=full(_FORCED_SHARE[o.support]),
        depth_m=full(depth[0]),
        width_m=full(width[0]),
        cap=full(o.intensity_cap_n_per_cm2),
        action_n=full(float(action)),
        maximum_n=full(float(maximum)),
        sex=(subject.sex,) * n,
        percentile=full(math.nan if subject.percentile is None else subject.percentile),
        feet_down=(_feet_down(o),) * n,
        strength=(o.strength,) * n,
        landmarks=(None,) * n,
        fatigue=(None,) * n,  # a motion's frames are its exertion (§19.1)
        name=(None,) * n,
        segment_force_n=segment_force_n,
        segment_moment_nm=segment_moment_nm,
    )


def _lift_off_error(bw: float, rz: float) -> InvalidInput:
    return InvalidInput(
        "/hand_loads",
        f"the hand loads lift the subject off the ground (vertical ground reaction {rz:.1f} N "
        f"is under {K.LIFT_OFF_FRACTION_BW:g} of body weight, {K.LIFT_OFF_FRACTION_BW * bw:.1f} N)",
        "hand loads whose upward part leaves at least 5 % of body weight on the feet",
    )


def _l4l5_local_load(link: linkage.Linkage, st: statics.Statics) -> tuple[np.ndarray, np.ndarray]:
    """The L4/L5 load (§1) on the local axes of §7: axial n, lateral l (the shoulder line
    less its n part), anterior a = n x l. Each (n, 3)."""
    n_ax = link.point("shoulder_center") - link.point("l4l5")
    n_ax /= norm(n_ax)[:, None]
    line = link.shoulder_line
    l_ax = line - dot(line, n_ax)[:, None] * n_ax
    l_ax /= norm(l_ax)[:, None]
    frame = np.empty((len(n_ax), 3, 3))  # (n, axes l a n, components)
    frame[:, 0], frame[:, 1], frame[:, 2] = l_ax, cross(n_ax, l_ax), n_ax
    F4, M4 = st.joint("l4l5")
    FM4 = np.empty((len(n_ax), 3, 2))
    FM4[:, :, 0], FM4[:, :, 1] = F4, M4
    load = frame @ FM4  # (n, axes, force / moment)
    return load[:, :, 0], load[:, :, 1]


def schultz_stage(
    force_local_n: np.ndarray,
    moment_local_nm: np.ndarray,
    depth_m: np.ndarray,
    width_m: np.ndarray,
    cap: np.ndarray,
    body_weight_n: np.ndarray,
    skip: np.ndarray,
    compression_only: bool = False,
) -> tuple[L4L5Solutions, L4L5Solutions]:
    """Both L4/L5 solutions (§7) of every task not in ``skip`` (those get NaN).

    ``compression_only``: only the minimum-intensity compression and capacity flag (two
    solves instead of five; the muscles and the other solution are NaN), for searches.
    """
    if compression_only:
        only = schultz.min_intensity_compressions(
            force_local_n, moment_local_nm, depth_m, width_m, cap, skip
        )
        return only, only
    return schultz.solve_batch(
        force_local_n, moment_local_nm, depth_m, width_m, cap, body_weight_n, skip
    )


def balance_stage(
    bodies: Bodies, link: linkage.Linkage, st: statics.Statics, feet_down: Sequence[tuple[str, ...]]
) -> Balance:
    """Balance (§9) of every task: support polygon, stability region, status, margin."""
    ank = link.points[:, ANKLES, :2].tolist()
    cop = st.cop_m.tolist()
    H = bodies.stature_m.tolist()
    heel = bodies.dimension_m("heel_behind_ankle").tolist()
    toe = bodies.dimension_m("toe_in_front_of_ankle").tolist()
    half_w = (0.5 * bodies.dimension_m("foot_breadth")).tolist()
    status, margin, polygons, regions = [], [], [], []
    for i, down in enumerate(feet_down):
        b = balance_mod.assess(
            dict(zip(SIDES, ank[i], strict=True)), down, heel[i], toe[i], half_w[i], cop[i], H[i]
        )
        status.append(BALANCE_STATUSES.index(b.status))
        margin.append(b.margin_m)
        polygons.append(np.array(b.support_polygon_m, dtype=float).reshape(-1, 2))
        regions.append(np.array(b.stability_region_m, dtype=float).reshape(-1, 2))
    R = st.reaction_n
    return Balance(
        status=np.array(status, dtype=np.int8),
        center_of_pressure_m=st.cop_m,
        center_of_gravity_m=st.cog_m,
        margin_m=np.array(margin, dtype=float),
        friction_required=np.hypot(R[:, 0], R[:, 1]) / R[:, 2],
        support_polygon_m=tuple(polygons),
        stability_region_m=tuple(regions),
    )


def _landmark_fit(inp: Inputs) -> results.LandmarkFit:
    """The fit report (§13.7) of the tasks given by landmarks, NaN rows for the others."""
    n, links = len(inp.sex), len(landmarks_mod.FIT_LINKS)
    rows = [i for i, lm in enumerate(inp.landmarks) if lm is not None]
    measured, model = np.full((n, links), np.nan), np.full((n, links), np.nan)
    flags = np.zeros((n, len(landmarks_mod.FIT_WARNINGS)), dtype=bool)
    if rows:
        # each task's body frame, derived once when it was validated
        body = results.concat(
            [typing.cast(landmarks_mod.BodyFrame, inp.landmarks[i]) for i in rows]
        )
        fit = landmarks_mod.fit_report(body, inp.bodies.stature_m[rows])
        measured[rows], model[rows], flags[rows] = fit.measured_m, fit.model_m, fit.flags
    from_landmarks = np.zeros(n, dtype=bool)
    from_landmarks[rows] = True
    return results.LandmarkFit(from_landmarks, measured, model, flags)


def _strength_options(inp: Inputs) -> list[StrengthOptions | None] | None:
    """Each row's options.strength (None: the defaults), or None when no row gives any."""
    given = list(inp.strength)
    return None if all(o is None for o in given) else given


def analyze_inputs(inputs: Inputs, *, compression_only: bool = False) -> Analyses:
    """The pipeline over arrays: every stage of docs/model.md over the rows of
    ``inputs``, vectorised in chunks of :data:`CHUNK` rows.

    ``compression_only``: the L4/L5 stage solves only the compression the summary needs
    (see :func:`schultz_stage`), for searches. A row whose hand loads lift the subject
    off the ground is not an exception: ``ok`` is False there and ``errors`` says why.
    """
    n = len(inputs.sex)
    if n == 0:
        raise ValueError("analyze_inputs needs at least one row")
    if n <= CHUNK:
        return _analyze_chunk(inputs, compression_only)
    with gcpause.paused():  # the chunks' arrays hold no cycles (see gcpause)
        parts = [
            _analyze_chunk(results.take(inputs, slice(s, s + CHUNK)), compression_only)
            for s in range(0, n, CHUNK)
        ]
        return results.concat(parts)


def _analyze_chunk(inp: Inputs, search: bool) -> Analyses:
    """The stages over one chunk."""
    bodies, post = inp.bodies, inp.posture
    link = linkage.build(bodies, post)  # §4
    st = statics.solve(  # §5
        bodies,
        link,
        inp.hand_force_n,
        inp.forced_share_right,
        inp.segment_force_n,
        inp.segment_moment_nm,
    )
    leg = post.leg_deg
    F5, M5 = st.joint("l5s1")
    l5 = chaffin.solve(  # §6
        F5,
        M5,
        link.disc_tilt_rad,
        link.disc_compression_axis,
        st.joint("hip_center")[1][:, 0],
        chaffin.hip_flexion_deg(0.5 * (leg[:, 0] + leg[:, 2]), post.flexion_deg),
    )
    bw = bodies.body_weight_n
    lifted = st.lifted
    force_local, moment_local = _l4l5_local_load(link, st)
    mi, mc = schultz_stage(  # §7
        force_local, moment_local, inp.depth_m, inp.width_m, inp.cap, bw, lifted, search
    )
    bal = balance_stage(bodies, link, st, inp.feet_down)  # §9
    sexes = inp.sex
    demands = strength_mod.demands(
        st.moment_nm,
        post.leg_deg,
        post.flexion_deg,
        post.arm_dir,
        link.trunk_axis,
        link.shoulder_line,
        link.disc_compression_axis,
        link.disc_shear_axis,
    )
    strength = strength_mod.assess(  # §15
        demands, sexes, bodies.mass_kg, bodies.stature_m, _strength_options(inp)
    )
    fatigue = fatigue_mod.assess(strength, list(inp.fatigue))  # §19
    l5_verdict = verdict_codes(l5.compression_n, inp.action_n, inp.maximum_n)  # §8
    l4_verdict = verdict_codes(mi.compression_n, inp.action_n, inp.maximum_n)
    summary = summary_mod.summarize(  # §16
        l5.compression_n,
        mi.compression_n,
        l5_verdict,
        l4_verdict,
        mi.exceeds_capacity,
        strength.percent_capable,
        strength.verdict,
        bal.status,
        fatigue.verdict,
    )
    errors = tuple(
        _lift_off_error(b, rz) if up else None
        for up, b, rz in zip(
            lifted.tolist(), bw.tolist(), st.reaction_n[:, 2].tolist(), strict=True
        )
    )
    return Analyses(
        ok=~lifted,
        errors=errors,
        sex=sexes,
        percentile=inp.percentile,
        stature_m=bodies.stature_m,
        mass_kg=bodies.mass_kg,
        joint_position_m=link.points[:, : len(JOINTS)],
        joint_force_n=st.force_n,
        joint_moment_nm=st.moment_nm,
        l5s1=l5,
        l5s1_verdict=l5_verdict,
        l4l5=L4L5(
            min_intensity=mi,
            min_compression=mc,
            verdict=l4_verdict,
            load_force_local_n=force_local,
            load_moment_local_nm=moment_local,
            depth_m=inp.depth_m,
            width_m=inp.width_m,
        ),
        action_n=inp.action_n,
        maximum_n=inp.maximum_n,
        ground=Ground(
            reaction_n=st.reaction_n,
            free_moment_nm=st.free_moment_nm,
            share=st.share,
            foot_point_m=st.foot_point_m,
        ),
        balance=bal,
        max_force_residual_n=st.max_force_residual_n,  # the disc forces close the L4/L5 balance
        max_moment_residual_nm=np.fmax(
            st.max_moment_residual_nm,
            np.fmax(mi.max_moment_residual_nm, mc.max_moment_residual_nm),
        ),
        warnings=warning_flags(post.trunk_deg, post.arm_dir, leg),
        strength=strength,
        summary=summary,
        sagittal_warning=summary_mod.sagittal_warning_mask(
            l5.lateral_bending_moment_nm, l5.twisting_moment_nm
        ),
        posture_deg=inp.posture_deg,
        landmark_fit=_landmark_fit(inp),
        fatigue=fatigue,
        name=inp.name,
    )


def analyze_batch(tasks: Sequence[Task]) -> Analyses:
    """Analyse ``tasks`` (validated :class:`Task` values) through one array pipeline:
    :func:`analyze_inputs` of :func:`stack`, a chunk of tasks stacked at a time.

    A task whose hand loads lift the subject off the ground is not an exception here:
    ``ok[i]`` is False and ``errors[i]`` says why, so one such task does not fail the rest.
    """
    if not tasks:
        raise ValueError("analyze_batch needs at least one task")
    if len(tasks) <= CHUNK:
        return analyze_inputs(stack(tasks))
    with gcpause.paused():  # the chunks' arrays hold no cycles (see gcpause)
        parts = [analyze_inputs(stack(tasks[s : s + CHUNK])) for s in range(0, len(tasks), CHUNK)]
        return results.concat(parts)


def analyze(task: Task | Mapping[str, Any]) -> Analyses:
    """Analyse one task (a batch of one); a dict in the JSON shape of ``POST /v1/analyses``
    is validated first. Raises :class:`InvalidInput` naming every bad field, or naming
    ``/hand_loads`` when the loads lift the subject off the ground.

    >>> from ssp_core import analyze, encode
    >>> a = analyze({"subject": {"sex": "male", "percentile": 50}, "posture": {...}})
    >>> a.l5s1.compression_n[0]            # N, an array over the batch of one
    >>> encode.analysis(a, 0)              # the JSON shape of the HTTP API
    """
    result = analyze_batch([Task.from_dict(task)])
    error = result.errors[0]
    if error is not None:
        raise error
    return result


class MaxLoadResult(NamedTuple):
    """The maximum acceptable hand load (docs/model.md §17) of one task's posture."""

    total_n: float  # the largest passing total hand load, N
    hands_n: dict[str, float]  # each hand's share of it, N
    binding: str  # one of summary.CRITERIA or maxload.CAP_REASONS
    evaluations: int  # analyses it took (1 + 64 + the bisection's)
    analysis: Analyses  # the full analysis at the answer (a batch of one)


def max_load(
    task: Task | Mapping[str, Any], criteria: Sequence[str] | None = None
) -> MaxLoadResult:
    """The largest total hand load that keeps ``criteria`` (default: compression,
    strength and balance, and fatigue when the task has options.fatigue), split and
    directed as the task's hand loads are (docs/model.md §17, §19.9). The 64-step grid
    goes through the pipeline as one batch."""
    t = Task.from_dict(task)
    keep = maxload.criteria(criteria, t.settings.fatigue is not None)
    loads = t.loads
    p = maxload.pattern(loads.right, loads.left)
    one = stack([t])
    cap, reason = maxload.cap_total(p, float(one.bodies.body_weight_n[0]))

    def at(totals_n: np.ndarray, search: bool = False) -> Analyses:
        inputs = results.take(one, np.zeros(len(totals_n), dtype=int))  # the task, once per load
        inputs = inputs._replace(hand_force_n=maxload.hand_forces(p, totals_n))
        return analyze_inputs(inputs, compression_only=search)

    def evaluate(totals_n: np.ndarray) -> np.ndarray:
        a = at(totals_n, search=True)
        # a load that lifts the subject off the ground keeps no criterion
        passed: np.ndarray = maxload.passes(a.summary, keep) & a.ok[:, None]
        return passed

    found = maxload.search(evaluate, cap, reason)
    total, evaluations = found.total_n, found.evaluations
    final = at(np.array([total]))
    # never answer a load whose full analysis fails a kept criterion: the search's
    # compression-only solves can put the limit a solver tolerance (~1e-4 N) further out
    for _ in range(K.MAX_LOAD_BACKOFF_STEPS):
        if total <= 0.0 or bool((maxload.passes(final.summary, keep) & final.ok[:, None]).all()):
            break
        total = max(0.0, total - 0.5 * K.MAX_LOAD_TOLERANCE_N)
        final, evaluations = at(np.array([total])), evaluations + 1
    return MaxLoadResult(
        total_n=total,
        hands_n=maxload.hand_magnitudes(p, total),
        binding=found.binding,
        evaluations=evaluations,
        analysis=final,
    )


def l4l5_distribution(
    load: L4L5Load | Mapping[str, Any],
) -> tuple[L4L5Solutions, L4L5Solutions]:
    """The Schultz L4/L5 model alone (§7) for an L4/L5 load (§1 convention) on the local
    axes (lateral, anterior, axial): (minimum intensity, minimum compression), each a
    batch of one. A dict in the JSON shape of ``POST /v1/lowback/l4l5`` is validated."""
    q = L4L5Load.from_dict(load)
    one = np.ones(1)
    return schultz_stage(
        np.array([q.force_n], dtype=float),
        np.array([q.moment_nm], dtype=float),
        one * q.trunk.depth_m,
        one * q.trunk.width_m,
        one * q.intensity_cap_n_per_cm2,
        one * K.STANDALONE_BODY_WEIGHT_N,
        np.zeros(1, dtype=bool),
    )


WARM_UP_TASK: dict[str, Any] = {
    "subject": {"sex": "male", "percentile": 50},
    "posture": {
        "trunk": {"flexion_deg": 60, "lateral_bend_deg": 0, "axial_rotation_deg": 0},
        **{
            side: {
                "upper_arm": {"vertical_deg": -60, "horizontal_deg": 90},
                "forearm": {"vertical_deg": -30, "horizontal_deg": 90},
                "upper_leg_deg": 100,
                "lower_leg_deg": 80,
            }
            for side in SIDES
        },
    },
    "hand_loads": {"right": {"magnitude_n": 50, "vertical_deg": -90, "horizontal_deg": 90}},
}


def warm_up() -> None:
    """Compile this thread's programs and run one analysis (for readiness and workers)."""
    analyze(WARM_UP_TASK)

"""The task: subject, posture, hand loads and options, as small immutable values.

Each value checks itself when built and raises :class:`~ssp_core.errors.InvalidInput`
naming the field (a JSON pointer as the HTTP API spells it) and its accepted range.
Angles are in degrees here, at the edge; the computation converts them once.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

from .data import constants as K
from .errors import InvalidInput, located

Sex = Literal["male", "female"]
Support = Literal["both", "right", "left"]
SIDES = ("right", "left")


def _fmt(x: float) -> str:
    return f"{x:g}"


def check_range(value: Any, lo: float, hi: float, name: str, unit: str = "") -> float:
    """``value`` as a float if it is a finite real in [lo, hi]; otherwise InvalidInput."""
    if isinstance(value, float | int) and not isinstance(value, bool) and lo <= value <= hi:
        return float(value)  # the common case, first and cheap (NaN fails the comparison)
    accepted = f"a number from {_fmt(lo)} to {_fmt(hi)}{(' ' + unit) if unit else ''}"
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise InvalidInput(f"/{name}", "must be a number", accepted)
    v = float(value)
    if not math.isfinite(v):
        raise InvalidInput(f"/{name}", "must be a finite number", accepted)
    raise InvalidInput(f"/{name}", f"{v:g} is out of range", accepted)


def _choice(value: Any, options: tuple[str, ...], name: str) -> str:
    if value not in options:
        raise InvalidInput(
            f"/{name}" if name else "", f"{value!r} is not accepted", " | ".join(options)
        )
    return str(value)


def _mapping(d: Any, name: str = "") -> Mapping[str, Any]:
    if not isinstance(d, Mapping):
        raise InvalidInput(f"/{name}" if name else "", "must be an object", "a JSON object")
    return d


def _require(d: Mapping[str, Any], key: str) -> Any:
    if key not in d:
        raise InvalidInput(f"/{key}", "is required", "see the schema")
    return d[key]


@dataclass(frozen=True, slots=True)
class Subject:
    """Sex with either a population ``percentile`` or explicit ``stature_m`` and ``mass_kg``."""

    sex: Sex
    percentile: float | None = None
    stature_m: float | None = None
    mass_kg: float | None = None

    def __post_init__(self) -> None:
        _choice(self.sex, ("male", "female"), "sex")
        explicit = (self.stature_m is not None, self.mass_kg is not None)
        if self.percentile is not None:
            if any(explicit):
                raise InvalidInput(
                    "/percentile",
                    "give either percentile or stature_m and mass_kg, not both",
                    "percentile alone, or stature_m with mass_kg",
                )
            object.__setattr__(
                self, "percentile", check_range(self.percentile, *K.PERCENTILE_RANGE, "percentile")
            )
        elif all(explicit):
            object.__setattr__(
                self, "stature_m", check_range(self.stature_m, *K.STATURE_RANGE_M, "stature_m", "m")
            )
            object.__setattr__(
                self, "mass_kg", check_range(self.mass_kg, *K.MASS_RANGE_KG, "mass_kg", "kg")
            )
        else:
            missing = "mass_kg" if explicit[0] else "stature_m" if explicit[1] else "percentile"
            raise InvalidInput(
                f"/{missing}", "is required", "percentile alone, or stature_m with mass_kg"
            )


@dataclass(frozen=True, slots=True)
class Segment:
    """An arm segment's direction: elevation ``vertical_deg`` and azimuth ``horizontal_deg``."""

    vertical_deg: float
    horizontal_deg: float

    def __post_init__(self) -> None:
        object.__setattr__(
            self,
            "vertical_deg",
            check_range(self.vertical_deg, *K.ARM_VERTICAL_RANGE_DEG, "vertical_deg", "deg"),
        )
        object.__setattr__(
            self,
            "horizontal_deg",
            check_range(self.horizontal_deg, *K.ARM_HORIZONTAL_RANGE_DEG, "horizontal_deg", "deg"),
        )


@dataclass(frozen=True, slots=True)
class Trunk:
    """Trunk flexion (90 = erect), lateral bend (+ to the right), axial rotation, degrees."""

    flexion_deg: float
    lateral_bend_deg: float
    axial_rotation_deg: float

    def __post_init__(self) -> None:
        for name, rng in (
            ("flexion_deg", K.TRUNK_FLEXION_RANGE_DEG),
            ("lateral_bend_deg", K.LATERAL_BEND_RANGE_DEG),
            ("axial_rotation_deg", K.AXIAL_ROTATION_RANGE_DEG),
        ):
            object.__setattr__(self, name, check_range(getattr(self, name), *rng, name, "deg"))


@dataclass(frozen=True, slots=True)
class Side:
    """One side's arm segments and sagittal leg angles (degrees, 90/90 = standing straight)."""

    upper_arm: Segment
    forearm: Segment
    upper_leg_deg: float
    lower_leg_deg: float

    def __post_init__(self) -> None:
        for name in ("upper_leg_deg", "lower_leg_deg"):
            object.__setattr__(
                self, name, check_range(getattr(self, name), *K.LEG_RANGE_DEG, name, "deg")
            )


@dataclass(frozen=True, slots=True)
class Posture:
    trunk: Trunk
    right: Side
    left: Side


@dataclass(frozen=True, slots=True)
class HandLoad:
    """The force acting on a hand: ``magnitude_n`` along (cos e cos a, cos e sin a, sin e)."""

    magnitude_n: float
    vertical_deg: float
    horizontal_deg: float

    def __post_init__(self) -> None:
        object.__setattr__(
            self,
            "magnitude_n",
            check_range(self.magnitude_n, 0.0, K.HAND_LOAD_MAX_N, "magnitude_n", "N"),
        )
        object.__setattr__(
            self,
            "vertical_deg",
            check_range(self.vertical_deg, *K.HAND_LOAD_VERTICAL_RANGE_DEG, "vertical_deg", "deg"),
        )
        object.__setattr__(
            self,
            "horizontal_deg",
            check_range(
                self.horizontal_deg, *K.HAND_LOAD_HORIZONTAL_RANGE_DEG, "horizontal_deg", "deg"
            ),
        )


@dataclass(frozen=True, slots=True)
class HandLoads:
    right: HandLoad | None = None
    left: HandLoad | None = None


@dataclass(frozen=True, slots=True)
class Limits:
    """Compression limits (N): under ``action_n`` safe; over ``maximum_n`` hazardous for most."""

    action_n: float
    maximum_n: float

    def __post_init__(self) -> None:
        object.__setattr__(
            self, "action_n", check_range(self.action_n, 0.0, K.CUSTOM_LIMIT_MAX_N, "action_n", "N")
        )
        object.__setattr__(
            self,
            "maximum_n",
            check_range(self.maximum_n, 0.0, K.CUSTOM_LIMIT_MAX_N, "maximum_n", "N"),
        )
        if not 0.0 < self.action_n < self.maximum_n:
            raise InvalidInput(
                "/action_n",
                "the action limit must be positive and below the maximum limit",
                f"0 < action_n < maximum_n <= {_fmt(K.CUSTOM_LIMIT_MAX_N)} N",
            )

    @classmethod
    def named(cls, name: str) -> Limits:
        """``"niosh"`` (3400/6400 N, NIOSH 1981) or ``"3dsspp"`` (3425/6361 N)."""
        pairs = {"niosh": K.NIOSH_LIMITS_N, "3dsspp": K.THREEDSSPP_LIMITS_N}
        _choice(name, tuple(pairs), "")
        return cls(*pairs[name])


@dataclass(frozen=True, slots=True)
class TrunkSize:
    """Trunk depth and width at L4/L5 (m) for the Schultz model."""

    depth_m: float
    width_m: float

    def __post_init__(self) -> None:
        object.__setattr__(
            self, "depth_m", check_range(self.depth_m, *K.TRUNK_DEPTH_RANGE_M, "depth_m", "m")
        )
        object.__setattr__(
            self, "width_m", check_range(self.width_m, *K.TRUNK_WIDTH_RANGE_M, "width_m", "m")
        )


@dataclass(frozen=True, slots=True)
class Options:
    limits: Limits = field(default_factory=lambda: Limits.named("niosh"))
    trunk: TrunkSize | None = None
    intensity_cap_n_per_cm2: float = K.INTENSITY_CAP_DEFAULT_N_PER_CM2
    support: Support = "both"

    def __post_init__(self) -> None:
        object.__setattr__(
            self,
            "intensity_cap_n_per_cm2",
            check_range(
                self.intensity_cap_n_per_cm2,
                *K.INTENSITY_CAP_RANGE_N_PER_CM2,
                "intensity_cap_n_per_cm2",
                "N/cm²",
            ),
        )
        _choice(self.support, ("both", "right", "left"), "support")


@dataclass(frozen=True, slots=True)
class Task:
    """Everything one analysis needs."""

    subject: Subject
    posture: Posture
    hand_loads: HandLoads = field(default_factory=HandLoads)
    options: Options = field(default_factory=Options)

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> Task:
        """Build a task from the JSON shape of the HTTP API (``POST /v1/analyses``)."""
        d = _mapping(d)
        s = _mapping(_require(d, "subject"), "subject")
        with located("/subject"):
            subject = Subject(
                sex=_require(s, "sex"),
                percentile=s.get("percentile"),
                stature_m=s.get("stature_m"),
                mass_kg=s.get("mass_kg"),
            )
        p = _mapping(_require(d, "posture"), "posture")
        with located("/posture"):
            t = _mapping(_require(p, "trunk"), "trunk")
            with located("/trunk"):
                trunk = Trunk(**{k: _require(t, k) for k in Trunk.__dataclass_fields__})
            sides = {}
            for name in SIDES:
                sd = _mapping(_require(p, name), name)
                with located(f"/{name}"):
                    segs = {}
                    for seg in ("upper_arm", "forearm"):
                        g = _mapping(_require(sd, seg), seg)
                        with located(f"/{seg}"):
                            segs[seg] = Segment(
                                _require(g, "vertical_deg"), _require(g, "horizontal_deg")
                            )
                    sides[name] = Side(
                        segs["upper_arm"],
                        segs["forearm"],
                        _require(sd, "upper_leg_deg"),
                        _require(sd, "lower_leg_deg"),
                    )
            posture = Posture(trunk, sides["right"], sides["left"])
        loads: dict[str, HandLoad | None] = {"right": None, "left": None}
        h = _mapping(d.get("hand_loads") or {}, "hand_loads")
        with located("/hand_loads"):
            for name in SIDES:
                if h.get(name) is not None:
                    hl = _mapping(h[name], name)
                    with located(f"/{name}"):
                        loads[name] = HandLoad(
                            _require(hl, "magnitude_n"),
                            _require(hl, "vertical_deg"),
                            _require(hl, "horizontal_deg"),
                        )
        o = _mapping(d.get("options") or {}, "options")
        with located("/options"):
            kwargs: dict[str, Any] = {}
            lim = o.get("limits")
            if lim is not None:
                with located("/limits"):
                    kwargs["limits"] = (
                        Limits.named(lim)
                        if isinstance(lim, str)
                        else Limits(_require(_mapping(lim), "action_n"), _require(lim, "maximum_n"))
                    )
            if o.get("trunk") is not None:
                tr = _mapping(o["trunk"], "trunk")
                with located("/trunk"):
                    kwargs["trunk"] = TrunkSize(_require(tr, "depth_m"), _require(tr, "width_m"))
            if o.get("intensity_cap_n_per_cm2") is not None:
                kwargs["intensity_cap_n_per_cm2"] = o["intensity_cap_n_per_cm2"]
            if o.get("support") is not None:
                kwargs["support"] = o["support"]
            options = Options(**kwargs)
        return cls(subject, posture, HandLoads(**loads), options)

"""Parameters as validated frozen dataclasses, in SI units.

Config files give each value with its unit in the key name (``x0_12_um``,
``viscosity_cP``, ``youngs_modulus_GPa``); the loaders here convert to SI once
and every object below holds SI values only (m, kg, s, Pa).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from cradle.errors import CradleInputError
from cradle.physics.inputs import NUMERIC_TEXT, known_keys, number, p_gt_value, text
from cradle.physics.lubrication import excess_thickness, reduced, theta_pair

OUTCOME_NAMES = ("FA", "NC", "RNC", "FS")
TWO_BODY_OUTCOMES = ("agglomerate", "rebound")

# --------------------------------------------------------------------------- helpers


#: Physical bounds (in the config's units) of library values: outside them a value is a typo,
#: and the computations it feeds (masses ~ a^3, St ~ m / (mu a^2), forces) stay representable.
PHYSICAL_BOUNDS = {
    "radius_mm": (1e-4, 1e3),
    "density_kg_m3": (1e-3, 1e5),
    "youngs_modulus_GPa": (1e-6, 1e4),
    "roughness_um": (1e-6, 1e4),
    "viscosity_cP": (1e-3, 1e10),
    "surface_tension_N_m": (1e-6, 10.0),
    "x0_12_um": (1e-6, 1e5),
    "x0_23_um": (1e-6, 1e5),
    "x_excess_23_um": (1e-6, 1e5),
    "bridge_height_um": (1e-6, 1e5),
    "x0_um": (1e-6, 1e5),
    "velocity_range_m_s": (0.0, 1e4),
}


def positive_number(key: str, value: Any) -> float:
    """``value`` as a finite float above 0; ``CradleInputError`` naming ``key`` otherwise."""
    v = finite_number(key, value)
    if not v > 0:
        raise CradleInputError(key, f"must be positive, got {value!r}")
    return v


def bounded_positive(key: str, value: Any) -> float:
    v = positive_number(key, value)
    bounds = PHYSICAL_BOUNDS.get(key.rsplit(".", 1)[-1])
    if bounds is not None and not bounds[0] <= v <= bounds[1]:
        raise CradleInputError(key, f"must lie in [{bounds[0]:g}, {bounds[1]:g}], got {value!r}")
    return v


def text_value(key: str, value: Any) -> str:
    if isinstance(value, bool) or not isinstance(value, (str, int, float)):
        raise CradleInputError(key, f"must be text, got {type(value).__name__}")
    return text(key, str(value))


def finite_number(key: str, value: Any) -> float:
    """``value`` as a finite float; ``CradleInputError`` naming ``key`` otherwise (bools are not numbers;
    a number written as text, as PyYAML reads ``5.5e8``, is a number)."""
    return number(key, value)


def require_key(d: Mapping[str, Any], key: str, path: str) -> Any:
    if key not in d:
        raise CradleInputError(f"{path}.{key}", "is required but missing")
    return d[key]


def _outcomes(key: str, value: Any, allowed: tuple[str, ...] = OUTCOME_NAMES) -> tuple[str, ...]:
    if value is None:
        return ()
    if isinstance(value, str):
        value = [s.strip() for s in value.split(",") if s.strip()]
    if not isinstance(value, (list, tuple)):
        raise CradleInputError(key, f"must be a list of outcomes or 'A,B,...', got {value!r}")
    seq = tuple(str(v) for v in value)
    for s in seq:
        if s not in allowed:
            raise CradleInputError(key, f"unknown outcome {s!r}; allowed: {', '.join(allowed)}")
    return seq


# --------------------------------------------------------------------------- dataclasses


@dataclass(frozen=True)
class Material:
    """A particle material (all particles of a case are of one material)."""

    name: str
    dry_restitution: float  # e_d, dimensionless, (0, 1]
    youngs_modulus: float  # E, Pa
    poisson_ratio: float  # nu, (-1, 0.5)
    density: float  # kg/m^3
    radius: float  # particle radius a, m
    roughness: float  # bump size x_b, m
    label: str = ""

    def __post_init__(self) -> None:
        p = f"materials.{self.name}"
        if not 0 < self.dry_restitution <= 1:
            raise CradleInputError(f"{p}.dry_restitution", f"must lie in (0, 1], got {self.dry_restitution!r}")
        if not -1 < self.poisson_ratio < 0.5:
            raise CradleInputError(f"{p}.poisson_ratio", f"must lie in (-1, 0.5), got {self.poisson_ratio!r}")
        for attr, key in (
            ("youngs_modulus", "youngs_modulus_GPa"),
            ("density", "density_kg_m3"),
            ("radius", "radius_mm"),
            ("roughness", "roughness_um"),
        ):
            if not getattr(self, attr) > 0:
                raise CradleInputError(f"{p}.{key}", f"must be positive, got {getattr(self, attr)!r} (SI)")

    @property
    def mass(self) -> float:
        """Mass of one particle, kg."""
        return 4.0 / 3.0 * math.pi * self.radius**3 * self.density

    KEYS = (
        "label",
        "dry_restitution",
        "youngs_modulus_GPa",
        "poisson_ratio",
        "density_kg_m3",
        "radius_mm",
        "roughness_um",
    )

    @classmethod
    def from_config(cls, name: str, d: Mapping[str, Any]) -> Material:
        p = f"materials.{name}"
        if not isinstance(d, Mapping):
            raise CradleInputError(p, f"must be a mapping, got {d!r}")
        known_keys(d, cls.KEYS, p)
        return cls(
            name=name,
            label=text_value(f"{p}.label", d.get("label", name)),
            dry_restitution=finite_number(f"{p}.dry_restitution", require_key(d, "dry_restitution", p)),
            youngs_modulus=bounded_positive(f"{p}.youngs_modulus_GPa", require_key(d, "youngs_modulus_GPa", p)) * 1e9,
            poisson_ratio=finite_number(f"{p}.poisson_ratio", require_key(d, "poisson_ratio", p)),
            density=bounded_positive(f"{p}.density_kg_m3", require_key(d, "density_kg_m3", p)),
            radius=bounded_positive(f"{p}.radius_mm", require_key(d, "radius_mm", p)) * 1e-3,
            roughness=bounded_positive(f"{p}.roughness_um", d.get("roughness_um", 1.0)) * 1e-6,
        )


@dataclass(frozen=True)
class Oil:
    """A Newtonian oil (constant viscosity below the glass transition)."""

    name: str
    viscosity: float  # mu, Pa s
    density: float  # kg/m^3
    surface_tension: float  # N/m (only for the capillary-number check)
    label: str = ""
    #: pressure-viscosity coefficient alpha, 1/Pa (model ehd-pv), None if not given
    pressure_viscosity: float | None = None
    #: (low, high) of alpha's reported range, 1/Pa, None if not given
    pressure_viscosity_range: tuple[float, float] | None = None
    #: where alpha comes from: "measured" (on this oil), "literature_range" (a range reported
    #: for the fluid class) or "unverified" (an assumption; also when the data file says nothing)
    pressure_viscosity_status: str = "unverified"
    #: the citation or note of the data file ("" if none)
    pressure_viscosity_source: str = ""

    def __post_init__(self) -> None:
        p = f"oils.{self.name}"
        for attr, key in (
            ("viscosity", "viscosity_cP"),
            ("density", "density_kg_m3"),
            ("surface_tension", "surface_tension_N_m"),
        ):
            if not getattr(self, attr) > 0:
                raise CradleInputError(f"{p}.{key}", f"must be positive, got {getattr(self, attr)!r} (SI)")

    KEYS = (
        "label",
        "viscosity_cP",
        "density_kg_m3",
        "surface_tension_N_m",
        "pressure_viscosity_coefficient_per_GPa",
        "pressure_viscosity_coefficient_range_per_GPa",
        "pressure_viscosity_coefficient_source",
        "pressure_viscosity_coefficient_status",
    )

    @classmethod
    def from_config(cls, name: str, d: Mapping[str, Any]) -> Oil:
        p = f"oils.{name}"
        if not isinstance(d, Mapping):
            raise CradleInputError(p, f"must be a mapping, got {d!r}")
        known_keys(d, cls.KEYS, p)
        return cls(
            name=name,
            label=text_value(f"{p}.label", d.get("label", name)),
            viscosity=bounded_positive(f"{p}.viscosity_cP", require_key(d, "viscosity_cP", p)) * 1e-3,
            density=bounded_positive(f"{p}.density_kg_m3", require_key(d, "density_kg_m3", p)),
            surface_tension=bounded_positive(f"{p}.surface_tension_N_m", d.get("surface_tension_N_m", 0.0215)),
            pressure_viscosity=_pressure_viscosity(d, p),
            pressure_viscosity_range=_pressure_viscosity_range(d, p),
            pressure_viscosity_status=_pressure_viscosity_status(d, p),
            pressure_viscosity_source=text_value(
                f"{p}.pressure_viscosity_coefficient_source", d.get("pressure_viscosity_coefficient_source", "")
            ),
        )


def _pressure_viscosity(d: Mapping[str, Any], p: str) -> float | None:
    key = "pressure_viscosity_coefficient_per_GPa"
    if key not in d:
        return None
    return bounded_positive(f"{p}.{key}", d[key]) * 1e-9


#: allowed values of oils.<oil>.pressure_viscosity_coefficient_status
PRESSURE_VISCOSITY_STATUSES = ("measured", "literature_range", "unverified")


def _pressure_viscosity_status(d: Mapping[str, Any], p: str) -> str:
    key = "pressure_viscosity_coefficient_status"
    status = d.get(key, "unverified")
    if status not in PRESSURE_VISCOSITY_STATUSES:
        raise CradleInputError(f"{p}.{key}", f"must be one of {', '.join(PRESSURE_VISCOSITY_STATUSES)}, got {status!r}")
    if status != "unverified" and not str(d.get("pressure_viscosity_coefficient_source", "")).strip():
        raise CradleInputError(
            f"{p}.pressure_viscosity_coefficient_source", f"status {status!r} needs the citation of the value (empty)"
        )
    return status


def _pressure_viscosity_range(d: Mapping[str, Any], p: str) -> tuple[float, float] | None:
    key = "pressure_viscosity_coefficient_range_per_GPa"
    if key not in d:
        return None
    r = d[key]
    if not (isinstance(r, (list, tuple)) and len(r) == 2):
        raise CradleInputError(f"{p}.{key}", f"must be [low, high] in 1/GPa, got {r!r}")
    lo, hi = (bounded_positive(f"{p}.{key}", v) for v in r)
    if not lo <= hi:
        raise CradleInputError(f"{p}.{key}", f"low must not exceed high, got {r!r}")
    nominal = d.get("pressure_viscosity_coefficient_per_GPa")
    if nominal is not None and not lo <= nominal <= hi:
        raise CradleInputError(
            f"{p}.pressure_viscosity_coefficient_per_GPa", f"{nominal!r} lies outside its range {r!r}"
        )
    return (lo * 1e-9, hi * 1e-9)


@dataclass(frozen=True)
class Film:
    """The liquid layer between a pair: initial gap x0, final gap x_f, x_max (m).

    ``x_max`` may be ``math.inf`` (no finite-layer correction, as in Ennis 1991).
    """

    x0: float
    x_f: float
    x_max: float
    where: str = "film"

    def __post_init__(self) -> None:
        if not (self.x0 > 0 and math.isfinite(self.x0)):
            raise CradleInputError(f"{self.where}.x0", f"must be positive and finite, got {self.x0!r} m")
        if not self.x_f >= self.x0 or not math.isfinite(self.x_f):
            raise CradleInputError(f"{self.where}.x_f", f"must be finite and >= x0 = {self.x0!r} m, got {self.x_f!r} m")
        if not self.x_max >= self.x_f:
            raise CradleInputError(f"{self.where}.x_max", f"must be >= x_f = {self.x_f!r} m, got {self.x_max!r} m")


@dataclass(frozen=True)
class Pair:
    """Everything a two-body collision needs, SI units."""

    mass1: float
    mass2: float
    radius1: float
    radius2: float
    viscosity: float
    dry_restitution: float
    theta: float  # elastic constant of eq 13 (corrected), 1/Pa
    roughness: float  # x_b, m
    film: Film
    #: pressure-viscosity coefficient of the film liquid, 1/Pa (model ehd-pv; None: not given)
    pressure_viscosity: float | None = None

    def __post_init__(self) -> None:
        if not self.film.x0 > self.roughness:
            raise CradleInputError(
                f"{self.film.where}.x0",
                f"initial gap {self.film.x0 * 1e6:.6g} um must exceed the roughness x_b = "
                f"{self.roughness * 1e6:.6g} um",
            )

    @property
    def reduced_mass(self) -> float:
        return reduced(self.mass1, self.mass2)

    @property
    def reduced_radius(self) -> float:
        return reduced(self.radius1, self.radius2)

    @property
    def stokes_velocity(self) -> float:
        """K = 6 pi mu a~^2 / m~ (m/s): St = v0 / K for this pair (eq 1)."""
        return 6.0 * math.pi * self.viscosity * self.reduced_radius**2 / self.reduced_mass


def pair_of(material: Material, oil: Oil, film: Film) -> Pair:
    """A pair of two like particles of ``material`` wetted by ``oil``."""
    return Pair(
        mass1=material.mass,
        mass2=material.mass,
        radius1=material.radius,
        radius2=material.radius,
        viscosity=oil.viscosity,
        dry_restitution=material.dry_restitution,
        theta=theta_pair(
            material.youngs_modulus, material.poisson_ratio, material.youngs_modulus, material.poisson_ratio
        ),
        roughness=material.roughness,
        film=film,
        pressure_viscosity=oil.pressure_viscosity,
    )


@dataclass(frozen=True)
class ThreeBodyCase:
    """A Table 2 row: striker 1 hits targets 2 and 3, which share a liquid bridge."""

    name: str
    material: Material
    oil: Oil
    x0_12: float  # m
    x0_23: float  # m
    x_excess_23: float  # m, final thickness of the 2-3 film with the bridge (eq 8)
    velocity_range: tuple[float, float] = (math.nan, math.nan)  # experimental, m/s
    experimental_outcomes: tuple[str, ...] = ()
    paper_predicted_outcomes: tuple[str, ...] = ()
    bridge_height: float | None = None  # h of eq 8, m, if given
    label: str = ""
    kind: str = field(default="three_body", init=False)

    def __post_init__(self) -> None:
        p = f"cases.three_body.{self.name}"
        for attr in ("x0_12", "x0_23"):
            v = getattr(self, attr)
            if not v > self.material.roughness:
                raise CradleInputError(
                    f"{p}.{attr}_um",
                    f"must exceed the roughness x_b = {self.material.roughness * 1e6:.6g} um of "
                    f"material {self.material.name}, got {v * 1e6:.6g} um",
                )
        if not self.x_excess_23 >= self.x0_23:
            raise CradleInputError(
                f"{p}.x_excess_23_um",
                f"must be >= x0_23 = {self.x0_23 * 1e6:.6g} um, got {self.x_excess_23 * 1e6:.6g} um",
            )
        lo, hi = self.velocity_range
        if not (math.isnan(lo) and math.isnan(hi)) and not (0 < lo <= hi):
            raise CradleInputError(
                f"{p}.velocity_range_m_s", f"must be [min, max] with 0 < min <= max, got [{lo}, {hi}]"
            )

    @property
    def particle_masses(self) -> tuple[float, float, float]:
        m = self.material.mass
        return (m, m, m)

    @property
    def viscosity_cP(self) -> float:
        return self.oil.viscosity * 1e3

    KEYS = (
        "label",
        "material",
        "oil",
        "x0_12_um",
        "x0_23_um",
        "x_excess_23_um",
        "bridge_height_um",
        "velocity_range_m_s",
        "experimental_outcomes",
        "paper_predicted_outcomes",
    )

    @classmethod
    def from_config(
        cls, name: str, d: Mapping[str, Any], materials: Mapping[str, Material], oils: Mapping[str, Oil]
    ) -> ThreeBodyCase:
        p = f"cases.three_body.{name}"
        if not isinstance(d, Mapping):
            raise CradleInputError(p, f"must be a mapping, got {d!r}")
        known_keys(d, cls.KEYS, p)
        material = lookup_entry(materials, require_key(d, "material", p), f"{p}.material", "material")
        oil = lookup_entry(oils, require_key(d, "oil", p), f"{p}.oil", "oil")
        x0_12 = bounded_positive(f"{p}.x0_12_um", require_key(d, "x0_12_um", p)) * 1e-6
        x0_23 = bounded_positive(f"{p}.x0_23_um", require_key(d, "x0_23_um", p)) * 1e-6
        has_x = "x_excess_23_um" in d
        has_h = "bridge_height_um" in d
        if has_x == has_h:
            raise CradleInputError(p, "give exactly one of x_excess_23_um (Table 2) or bridge_height_um (eq 8)")
        h = None
        if has_h:
            h = bounded_positive(f"{p}.bridge_height_um", d["bridge_height_um"]) * 1e-6
            if h > 2 * material.radius:
                raise CradleInputError(
                    f"{p}.bridge_height_um",
                    f"bridge height {h * 1e6:.6g} um exceeds the particle diameter {2 * material.radius * 1e6:.6g} um",
                )
            x_excess = float(excess_thickness(h, material.radius, x0_23))
        else:
            x_excess = bounded_positive(f"{p}.x_excess_23_um", d["x_excess_23_um"]) * 1e-6
        vr = d.get("velocity_range_m_s", None)
        if vr is None:
            vrange = (math.nan, math.nan)
        else:
            if not isinstance(vr, (list, tuple)) or len(vr) != 2:
                raise CradleInputError(f"{p}.velocity_range_m_s", f"must be [min, max], got {vr!r}")
            vrange = (
                finite_number(f"{p}.velocity_range_m_s[0]", vr[0]),
                finite_number(f"{p}.velocity_range_m_s[1]", vr[1]),
            )
            if not vrange[1] <= PHYSICAL_BOUNDS["velocity_range_m_s"][1]:
                raise CradleInputError(f"{p}.velocity_range_m_s[1]", f"must not exceed 1e4 m/s, got {vr[1]!r}")
        return cls(
            name=name,
            label=text_value(f"{p}.label", d.get("label", name)),
            material=material,
            oil=oil,
            x0_12=x0_12,
            x0_23=x0_23,
            x_excess_23=x_excess,
            bridge_height=h,
            velocity_range=vrange,
            experimental_outcomes=_outcomes(f"{p}.experimental_outcomes", d.get("experimental_outcomes")),
            paper_predicted_outcomes=_outcomes(f"{p}.paper_predicted_outcomes", d.get("paper_predicted_outcomes")),
        )


@dataclass(frozen=True)
class TwoBodyCase:
    """A two-body wetted collision (Figure 7): x0 = x_f = x_max."""

    name: str
    material: Material
    oil: Oil
    x0: float  # m
    label: str = ""
    kind: str = field(default="two_body", init=False)

    def __post_init__(self) -> None:
        if not self.x0 > self.material.roughness:
            raise CradleInputError(
                f"cases.two_body.{self.name}.x0_um",
                f"must exceed the roughness x_b = {self.material.roughness * 1e6:.6g} um, got {self.x0 * 1e6:.6g} um",
            )

    @property
    def viscosity_cP(self) -> float:
        return self.oil.viscosity * 1e3

    KEYS = ("label", "material", "oil", "x0_um")

    @classmethod
    def from_config(
        cls, name: str, d: Mapping[str, Any], materials: Mapping[str, Material], oils: Mapping[str, Oil]
    ) -> TwoBodyCase:
        p = f"cases.two_body.{name}"
        if not isinstance(d, Mapping):
            raise CradleInputError(p, f"must be a mapping, got {d!r}")
        known_keys(d, cls.KEYS, p)
        return cls(
            name=name,
            label=text_value(f"{p}.label", d.get("label", name)),
            material=lookup_entry(materials, require_key(d, "material", p), f"{p}.material", "material"),
            oil=lookup_entry(oils, require_key(d, "oil", p), f"{p}.oil", "oil"),
            x0=bounded_positive(f"{p}.x0_um", require_key(d, "x0_um", p)) * 1e-6,
        )


Case = ThreeBodyCase | TwoBodyCase


def lookup_entry(table: Mapping[str, Any], name: Any, key: str, what: str) -> Any:
    if not isinstance(name, str) or name not in table:
        raise CradleInputError(key, f"unknown {what} {name!r}; available: {', '.join(sorted(table)) or '(none)'}")
    return table[name]


def check_p_gt(p_gt: float, key: str = "p_gt") -> float:
    """Validate a glass-transition pressure (absolute, Pa): in (p_atm, P_GT_MAX], as at every door."""
    if isinstance(p_gt, str) and NUMERIC_TEXT.fullmatch(p_gt):  # as PyYAML reads 5.5e8
        p_gt = float(p_gt)
    return p_gt_value(key, p_gt)

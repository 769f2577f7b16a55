"""Collinear chains of bodies and the contacts between neighbours (docs/chains.md).

A chain is an ordered list of bodies, the striker first, and one contact between each pair of
neighbours. A body is a sphere (a material and its own radius) or a wall (infinite radius and
mass, immobile, its own material for the elastic coupling), and a wall may only be the last body.
A contact is wetted (an oil, a layer x0, optionally a bridge with excess liquid x_excess as the
2-3 contact of the paper) or dry (an instantaneous collision with restitution e_d), and carries
its dry restitution coefficient e_d: for two bodies of one material it defaults to that
material's; for two materials it must be given (no rule derives it from the two values).

Each contact is a two-body problem with its own numbers (physics-notes section 4b):
m~ = m_i m_j / (m_i + m_j) (m_i against a wall), a~ = a_i a_j / (a_i + a_j) (a_i against a
wall), theta = (1 - nu_i^2)/(pi E_i) + (1 - nu_j^2)/(pi E_j), x_b the larger of the two surfaces'
roughness, St = m~ v / (6 pi mu a~^2).

The two- and three-body cases of the paper are chains (:func:`chain_of`); a chain built from
one of them gives the same pairs as :func:`cradle.physics.models.build_pairs`.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any

from cradle.errors import CradleInputError
from cradle.physics.inputs import known_keys
from cradle.physics.lubrication import excess_thickness, reduced, theta_pair
from cradle.physics.models import Model
from cradle.physics.parameters import (
    PHYSICAL_BOUNDS,
    Film,
    Material,
    Oil,
    Pair,
    ThreeBodyCase,
    TwoBodyCase,
    bounded_positive,
    finite_number,
    lookup_entry,
    require_key,
    text_value,
)

#: Body labels of the cluster partition (``12|3|45``); a wall is ``W``.
BODY_LABELS = "123456789"
#: Most spheres in one chain (one label character each).
MAX_SPHERES = len(BODY_LABELS)
WALL_LABEL = "W"


@dataclass(frozen=True)
class Body:
    """A sphere of ``material`` with radius ``radius`` (m), or a wall (``radius`` = inf)."""

    name: str
    material: Material
    radius: float

    def __post_init__(self) -> None:
        if not (self.radius > 0):
            raise CradleInputError(f"bodies.{self.name}.radius_mm", f"must be positive, got {self.radius!r} m")

    @property
    def wall(self) -> bool:
        return math.isinf(self.radius)

    @property
    def mass(self) -> float:
        """kg; inf for a wall."""
        if self.wall:
            return math.inf
        return 4.0 / 3.0 * math.pi * self.radius**3 * self.material.density


@dataclass(frozen=True)
class Contact:
    """The contact between bodies ``between`` (names): a film or dry, and its e_d."""

    between: tuple[str, str]
    dry_restitution: float
    oil: Oil | None = None  # None: a dry contact (no liquid)
    x0: float | None = None  # layer thickness, m
    x_excess: float | None = None  # final thickness with the bridge, m (None: no bridge)
    bridge_height: float | None = None  # h of eq 8, m, if the bridge was given by its height

    @property
    def dry(self) -> bool:
        return self.oil is None

    @property
    def bridge(self) -> bool:
        return self.x_excess is not None

    @property
    def label(self) -> str:
        return f"{self.between[0]}-{self.between[1]}"


@dataclass(frozen=True)
class ChainCase:
    """Bodies 1 ... N in a line, the striker first at v0 and the others at rest."""

    name: str
    bodies: tuple[Body, ...]
    contacts: tuple[Contact, ...]
    label: str = ""
    velocity_range: tuple[float, float] = (math.nan, math.nan)
    kind: str = field(default="chain", init=False)

    def __post_init__(self) -> None:
        p = f"cases.chains.{self.name}"
        n = len(self.bodies)
        if n < 2:
            raise CradleInputError(f"{p}.bodies", f"a chain needs at least 2 bodies, got {n}")
        for i, b in enumerate(self.bodies):
            if b.wall and i != n - 1:
                raise CradleInputError(
                    f"{p}.bodies[{i}]",
                    "a wall may only be the last body (the striker moves; a wall is immobile and ends the chain)",
                )
        spheres = sum(not b.wall for b in self.bodies)
        if spheres > MAX_SPHERES:
            raise CradleInputError(f"{p}.bodies", f"at most {MAX_SPHERES} spheres (and a wall), got {spheres}")
        if len(self.contacts) != n - 1:
            raise CradleInputError(f"{p}.contacts", f"{n} bodies need {n - 1} contacts, got {len(self.contacts)}")
        for i, c in enumerate(self.contacts):
            want = (self.bodies[i].name, self.bodies[i + 1].name)
            if tuple(c.between) != want:
                raise CradleInputError(
                    f"{p}.contacts[{i}].between", f"must be the neighbours {list(want)}, got {list(c.between)}"
                )
            if not 0 < c.dry_restitution <= 1:
                raise CradleInputError(
                    f"{p}.contacts[{i}].dry_restitution", f"must lie in (0, 1], got {c.dry_restitution!r}"
                )
            if c.dry:
                continue
            rough = max(self.bodies[i].material.roughness, self.bodies[i + 1].material.roughness)
            if c.x0 is None or not c.x0 > rough:
                raise CradleInputError(
                    f"{p}.contacts[{i}].x0_um",
                    f"must exceed the roughness x_b = {rough * 1e6:.6g} um, got "
                    f"{None if c.x0 is None else c.x0 * 1e6!r} um",
                )
            if c.x_excess is not None and not c.x_excess >= c.x0:
                raise CradleInputError(
                    f"{p}.contacts[{i}].x_excess_um",
                    f"must be >= x0 = {c.x0 * 1e6:.6g} um, got {c.x_excess * 1e6:.6g} um",
                )

    @property
    def n_bodies(self) -> int:
        return len(self.bodies)

    @property
    def has_wall(self) -> bool:
        return self.bodies[-1].wall

    @property
    def masses(self) -> tuple[float, ...]:
        return tuple(b.mass for b in self.bodies)

    @property
    def body_labels(self) -> tuple[str, ...]:
        return tuple(WALL_LABEL if b.wall else BODY_LABELS[i] for i, b in enumerate(self.bodies))

    @property
    def contact_labels(self) -> tuple[str, ...]:
        lab = self.body_labels
        return tuple(f"{lab[i]}-{lab[i + 1]}" for i in range(len(self.contacts)))

    @property
    def first_dry_contact(self) -> str | None:
        """The label of the first dry contact (None: a film at every contact)."""
        return next((lab for lab, con in zip(self.contact_labels, self.contacts) if con.dry), None)

    def reduced_mass(self, c: int) -> float:
        return reduced(self.bodies[c].mass, self.bodies[c + 1].mass)

    def reduced_radius(self, c: int) -> float:
        return reduced(self.bodies[c].radius, self.bodies[c + 1].radius)

    def stokes_velocity(self, c: int) -> float:
        """K = 6 pi mu a~^2 / m~ of contact ``c`` (m/s), so St = v / K; inf for a dry contact."""
        con = self.contacts[c]
        if con.oil is None:  # dry
            return math.inf
        return 6.0 * math.pi * con.oil.viscosity * self.reduced_radius(c) ** 2 / self.reduced_mass(c)

    def pair(self, c: int, model: Model) -> Pair | None:
        """The two-body problem of wetted contact ``c`` under ``model`` (None for a dry contact).

        x0 = the layer; x_f = x_max = x_excess with the bridge if the model keeps it, else x0
        (``build_pairs``' reading); x_max = inf without the finite-layer terms."""
        con = self.contacts[c]
        if con.oil is None or con.x0 is None:  # dry
            return None
        bi, bj = self.bodies[c], self.bodies[c + 1]
        x_f = con.x_excess if (con.x_excess is not None and model.bridge) else con.x0
        film = Film(
            x0=con.x0,
            x_f=x_f,
            x_max=x_f if model.finite_layer else math.inf,
            where=f"cases.chains.{self.name}.contacts[{c}]",
        )
        return Pair(
            mass1=bi.mass,
            mass2=bj.mass,
            radius1=bi.radius,
            radius2=bj.radius,
            viscosity=con.oil.viscosity,
            dry_restitution=con.dry_restitution,
            theta=theta_pair(
                bi.material.youngs_modulus,
                bi.material.poisson_ratio,
                bj.material.youngs_modulus,
                bj.material.poisson_ratio,
            ),
            roughness=max(bi.material.roughness, bj.material.roughness),
            film=film,
            pressure_viscosity=con.oil.pressure_viscosity,
        )

    def pairs(self, model: Model) -> tuple[Pair | None, ...]:
        return tuple(self.pair(c, model) for c in range(len(self.contacts)))

    BODY_KEYS = ("name", "material", "radius_mm", "wall")
    CONTACT_KEYS = ("between", "oil", "x0_um", "x_excess_um", "bridge_height_um", "dry", "dry_restitution")
    KEYS = ("label", "bodies", "contacts", "velocity_range_m_s")

    @classmethod
    def from_config(
        cls, name: str, d: Mapping[str, Any], materials: Mapping[str, Material], oils: Mapping[str, Oil]
    ) -> ChainCase:
        p = f"cases.chains.{name}"
        if not isinstance(d, Mapping):
            raise CradleInputError(p, f"must be a mapping, got {d!r}")
        known_keys(d, cls.KEYS, p)
        raw_bodies = require_key(d, "bodies", p)
        if not isinstance(raw_bodies, list) or not raw_bodies:
            raise CradleInputError(f"{p}.bodies", f"must be a non-empty list of bodies, got {raw_bodies!r}")
        bodies = [_body_from_config(f"{p}.bodies[{i}]", i, b, materials) for i, b in enumerate(raw_bodies)]
        names = [b.name for b in bodies]
        if len(set(names)) != len(names):
            raise CradleInputError(f"{p}.bodies", f"body names must be unique, got {names}")
        by_name = {b.name: b for b in bodies}
        raw_contacts = require_key(d, "contacts", p)
        if not isinstance(raw_contacts, list):
            raise CradleInputError(f"{p}.contacts", f"must be a list of contacts, got {raw_contacts!r}")
        contacts = [_contact_from_config(f"{p}.contacts[{i}]", c, by_name, oils) for i, c in enumerate(raw_contacts)]
        contacts.sort(key=lambda c: names.index(c.between[0]))
        return cls(
            name=name,
            label=text_value(f"{p}.label", d.get("label", name)),
            bodies=tuple(bodies),
            contacts=tuple(contacts),
            velocity_range=_velocity_range(f"{p}.velocity_range_m_s", d.get("velocity_range_m_s")),
        )


def _velocity_range(key: str, vr: Any) -> tuple[float, float]:
    if vr is None:
        return (math.nan, math.nan)
    if not isinstance(vr, (list, tuple)) or len(vr) != 2:
        raise CradleInputError(key, f"must be [min, max], got {vr!r}")
    lo, hi = finite_number(f"{key}[0]", vr[0]), finite_number(f"{key}[1]", vr[1])
    if not 0 < lo <= hi <= PHYSICAL_BOUNDS["velocity_range_m_s"][1]:
        raise CradleInputError(key, f"must be [min, max] with 0 < min <= max <= 1e4, got {vr!r}")
    return (lo, hi)


def _body_from_config(p: str, i: int, d: Any, materials: Mapping[str, Material]) -> Body:
    if not isinstance(d, Mapping):
        raise CradleInputError(p, f"must be a mapping (material, radius_mm or wall), got {d!r}")
    known_keys(d, ChainCase.BODY_KEYS, p)
    material = lookup_entry(materials, require_key(d, "material", p), f"{p}.material", "material")
    name = text_value(f"{p}.name", d.get("name", str(i + 1)))
    wall = d.get("wall", False)
    if not isinstance(wall, bool):
        raise CradleInputError(f"{p}.wall", f"must be true or false, got {wall!r}")
    if wall:
        if "radius_mm" in d:
            raise CradleInputError(f"{p}.radius_mm", "a wall has no radius (infinite); remove the key")
        return Body(name=name, material=material, radius=math.inf)
    radius = bounded_positive(f"{p}.radius_mm", d["radius_mm"]) * 1e-3 if "radius_mm" in d else material.radius
    return Body(name=name, material=material, radius=radius)


def _contact_from_config(p: str, d: Any, bodies: Mapping[str, Body], oils: Mapping[str, Oil]) -> Contact:
    if not isinstance(d, Mapping):
        raise CradleInputError(p, f"must be a mapping, got {d!r}")
    known_keys(d, ChainCase.CONTACT_KEYS, p)
    between = require_key(d, "between", p)
    if not isinstance(between, (list, tuple)) or len(between) != 2:
        raise CradleInputError(f"{p}.between", f"must name two bodies [a, b], got {between!r}")
    between = tuple(str(b) for b in between)
    for b in between:
        if b not in bodies:
            raise CradleInputError(f"{p}.between", f"names a missing body {b!r}; bodies: {', '.join(bodies)}")
    bi, bj = bodies[between[0]], bodies[between[1]]
    if "dry_restitution" in d:
        e_d = finite_number(f"{p}.dry_restitution", d["dry_restitution"])
    elif bi.material.name == bj.material.name:
        e_d = bi.material.dry_restitution
    else:
        raise CradleInputError(
            f"{p}.dry_restitution",
            f"is required: the bodies are of two materials "
            f"({bi.material.name}, {bj.material.name}) and no rule derives a pair's e_d "
            "from the two materials' own values",
        )
    dry = d.get("dry", False)
    if not isinstance(dry, bool):
        raise CradleInputError(f"{p}.dry", f"must be true or false, got {dry!r}")
    if dry:
        extra = sorted(set(d) & {"oil", "x0_um", "x_excess_um", "bridge_height_um"})
        if extra:
            raise CradleInputError(f"{p}.{extra[0]}", "a dry contact has no liquid; remove the key")
        return Contact(between=between, dry_restitution=e_d)
    oil = lookup_entry(oils, require_key(d, "oil", p), f"{p}.oil", "oil")
    x0 = bounded_positive(f"{p}.x0_um", require_key(d, "x0_um", p)) * 1e-6
    if "x_excess_um" in d and "bridge_height_um" in d:
        raise CradleInputError(p, "give at most one of x_excess_um or bridge_height_um (eq 8)")
    h = None
    x_excess = None
    if "x_excess_um" in d:
        x_excess = bounded_positive(f"{p}.x_excess_um", d["x_excess_um"]) * 1e-6
    elif "bridge_height_um" in d:
        h = bounded_positive(f"{p}.bridge_height_um", d["bridge_height_um"]) * 1e-6
        x_excess = bridge_excess_thickness(h, bi.radius, bj.radius, x0, f"{p}.bridge_height_um")
    return Contact(between=between, dry_restitution=e_d, oil=oil, x0=x0, x_excess=x_excess, bridge_height=h)


def bridge_radius(a1: float, a2: float) -> float:
    """The radius of the equal-sphere pair that eqs 6-8 are applied to for spheres a1, a2 (m):
    2 a~ = 2 a1 a2 / (a1 + a2), the equal pair with the same gap near the axis,
    x0 + r^2 / (2 a~); a for equal spheres, 2 a1 against a wall."""
    return 2.0 * reduced(a1, a2)


def bridge_excess_thickness(h: float, a1: float, a2: float, x0: float, key: str = "bridge_height_um") -> float:
    """x_excess (eq 8) of a bridge of height h (m) between spheres a1, a2 (m; inf: a wall)."""
    smallest = min(a1, a2)
    if h > 2 * smallest:
        raise CradleInputError(
            key, f"bridge height {h * 1e6:.6g} um exceeds the smaller sphere's diameter {2 * smallest * 1e6:.6g} um"
        )
    return float(excess_thickness(h, bridge_radius(a1, a2), x0))


def chain_of(case: ThreeBodyCase | TwoBodyCase) -> ChainCase:
    """A paper's case as a chain: three like spheres (1-2 film x_0,1-2; 2-3 film x_0,2-3 with the
    bridge's x_excess,2-3), or a dry striker on a wetted target (one film x0)."""
    m = case.material
    if isinstance(case, ThreeBodyCase):
        bodies = tuple(Body(str(i + 1), m, m.radius) for i in range(3))
        contacts = (
            Contact(("1", "2"), m.dry_restitution, case.oil, case.x0_12),
            Contact(("2", "3"), m.dry_restitution, case.oil, case.x0_23, case.x_excess_23, case.bridge_height),
        )
        return ChainCase(case.name, bodies, contacts, label=case.label, velocity_range=case.velocity_range)
    if isinstance(case, TwoBodyCase):
        bodies = (Body("1", m, m.radius), Body("2", m, m.radius))
        return ChainCase(
            case.name, bodies, (Contact(("1", "2"), m.dry_restitution, case.oil, case.x0),), label=case.label
        )
    raise CradleInputError("case", f"not a two- or three-body case: {case!r}")


def uniform_chain(
    name: str, n: int, body: Body, first: Contact, other: Contact | None = None, label: str = ""
) -> ChainCase:
    """``n`` copies of ``body`` (named 1 ... n), contact 1-2 like ``first`` and every other
    like ``other`` (default ``first``)."""
    if not (isinstance(n, int) and 2 <= n <= MAX_SPHERES):
        raise CradleInputError("n_bodies", f"must be an integer in [2, {MAX_SPHERES}], got {n!r}")
    other = first if other is None else other
    bodies = tuple(Body(str(i + 1), body.material, body.radius) for i in range(n))
    contacts = tuple(
        Contact((str(i + 1), str(i + 2)), c.dry_restitution, c.oil, c.x0, c.x_excess, c.bridge_height)
        for i, c in enumerate([first] + [other] * (n - 2))
    )
    return ChainCase(name, bodies, contacts, label=label or name)


def cradle_chain(case: ThreeBodyCase, n: int) -> ChainCase:
    """``n`` like spheres with a three-body case's films: contact 1-2 the striker's film
    (x_0,1-2), every other contact the targets' bridged film (x_0,2-3, x_excess,2-3), as the
    paper's targets 2-3 hang together; n = 3 is the case itself."""
    three = chain_of(case)
    return uniform_chain(
        f"{case.name}_n{n}",
        n,
        three.bodies[0],
        three.contacts[0],
        three.contacts[1],
        label=f"{n} spheres, {case.label or case.name}'s films",
    )


def striker_chain(case: ThreeBodyCase, radius_ratio: float) -> ChainCase:
    """A three-body case with the striker's radius ``radius_ratio`` times the targets' (same material
    and films)."""
    if not (radius_ratio > 0 and math.isfinite(radius_ratio)):
        raise CradleInputError("radius_ratio", f"must be positive and finite, got {radius_ratio!r}")
    three = chain_of(case)
    b = three.bodies[0]
    striker = Body(b.name, b.material, b.radius * radius_ratio)
    return ChainCase(
        f"{case.name}_striker{radius_ratio:g}",
        (striker,) + three.bodies[1:],
        three.contacts,
        label=f"{case.label or case.name}, striker radius x{radius_ratio:g}",
    )


def partition_label(labels: tuple[str, ...], agglomerated: Iterable[Any]) -> str:
    """The chain's clusters, e.g. ``12|3|45``: bodies joined by an agglomerated contact share a cluster."""
    out = labels[0]
    for c, a in enumerate(agglomerated):
        out += ("" if a else "|") + labels[c + 1]
    return out


__all__ = [
    "MAX_SPHERES",
    "Body",
    "ChainCase",
    "Contact",
    "bridge_excess_thickness",
    "bridge_radius",
    "chain_of",
    "cradle_chain",
    "partition_label",
    "striker_chain",
    "uniform_chain",
]

"""Models as named bundles of choices (Table 1 of the paper, physics-notes section 2).

A model is data plus a default solver, not a class hierarchy. ``build_pairs``
turns a case and a model into the two-body problems the solvers take.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from cradle.errors import CradleInputError
from cradle.physics.constants import P_ATM, P_GT_DEFAULT, XR_PREFACTOR_DRG, XR_PREFACTOR_EQ12
from cradle.physics.inputs import p_gt_values
from cradle.physics.lubrication import elastohydrodynamic_coefficient
from cradle.physics.parameters import Film, Pair, ThreeBodyCase, TwoBodyCase, check_p_gt, pair_of


@dataclass(frozen=True)
class Model:
    """Which rebound criteria, resistances and films a model uses."""

    name: str
    description: str
    glass_transition: bool  # rebound at x_gt (eq 11), instantaneous relative speed
    xr_mode: str  # "none" | "initial" (eq 12, pair's v0) | "instantaneous" (modified DRG)
    xr_prefactor: float  # 3 (eq 12) or 6 (modified DRG)
    roughness: bool  # rebound at x_b
    outbound_resistance: bool  # lubrication resists the rebound too
    bridge: bool  # x_f,2-3 = x_max,2-3 = x_excess,2-3 (else x_0,2-3)
    finite_layer: bool  # keep the (1 - x/x_max)^2 terms of eq 4
    solver: str  # default solver
    solvers: tuple[str, ...] = ("closed_form", "ode")  # every solver that integrates this physics
    reference: str = ""

    @property
    def criteria_names(self) -> tuple[str, ...]:
        out = []
        if self.glass_transition:
            out.append("gt")
        if self.xr_mode != "none":
            out.append("r")
        if self.roughness:
            out.append("b")
        return tuple(out)


MODELS: dict[str, Model] = {
    "current": Model(
        name="current",
        description="Donahue et al. (2010): rebound at the largest of x_gt, x_r (eq 12), x_b; "
        "outbound resistance; excess liquid of the 2-3 bridge",
        glass_transition=True,
        xr_mode="initial",
        xr_prefactor=XR_PREFACTOR_EQ12,
        roughness=True,
        outbound_resistance=True,
        bridge=True,
        finite_layer=True,
        solver="closed_form",
        reference="Donahue et al. 2010, J. Fluid Mech.",
    ),
    "drg2002": Model(
        name="drg2002",
        description="modified Davis, Rager & Good (2002): rebound at the largest of x_r "
        "(6 pi, instantaneous v) and x_b; outbound resistance; no glass transition",
        glass_transition=False,
        xr_mode="instantaneous",
        xr_prefactor=XR_PREFACTOR_DRG,
        roughness=True,
        outbound_resistance=True,
        bridge=True,
        finite_layer=True,
        solver="closed_form",
        reference="Davis, Rager & Good 2002, J. Fluid Mech. 468, modified per Table 1",
    ),
    "no-bridge": Model(
        name="no-bridge",
        description="current model without the excess bridge liquid: x_f,2-3 = x_0,2-3",
        glass_transition=True,
        xr_mode="initial",
        xr_prefactor=XR_PREFACTOR_EQ12,
        roughness=True,
        outbound_resistance=True,
        bridge=False,
        finite_layer=True,
        solver="closed_form",
        reference="Donahue et al. 2010, figure 5 thin lines",
    ),
    "ennis1991": Model(
        name="ennis1991",
        description="Ennis, Tardos & Pfeffer (1991): rigid immersed spheres (no finite-layer "
        "terms), rebound at x_b only, outbound resistance over the same layer",
        glass_transition=False,
        xr_mode="none",
        xr_prefactor=XR_PREFACTOR_EQ12,
        roughness=True,
        outbound_resistance=True,
        bridge=True,
        finite_layer=False,
        solver="closed_form",
        reference="Ennis, Tardos & Pfeffer 1991, Powder Technol. 65; eqs 15-16 (erratum 6)",
    ),
    "kd2006": Model(
        name="kd2006",
        description="Kantak & Davis (2006): formal elastohydrodynamic coupling, no outbound "
        "resistance (cavitating film), perfectly elastic spheres",
        glass_transition=False,
        xr_mode="none",
        xr_prefactor=XR_PREFACTOR_EQ12,
        roughness=False,
        outbound_resistance=False,
        bridge=False,
        finite_layer=True,
        solver="ehd",
        solvers=("ehd",),
        reference="Kantak & Davis 2006, J. Fluid Mech. 509",
    ),
    "simultaneous": Model(
        name="simultaneous",
        description="current model's films and rebound criteria, but both films act at once on the "
        "middle ball (simultaneous three-body lubrication, time integration with per-film events)",
        glass_transition=True,
        xr_mode="initial",
        xr_prefactor=XR_PREFACTOR_EQ12,
        roughness=True,
        outbound_resistance=True,
        bridge=True,
        finite_layer=True,
        solver="simultaneous",
        solvers=("simultaneous",),
        reference="beyond the paper: its section 5 refinement (i), see cradle.solvers.simultaneous.model",
    ),
    "ehd-pv": Model(
        name="ehd-pv",
        description="formal elastohydrodynamics (kd2006) with a pressure-dependent viscosity (Barus or "
        "Roelands, alpha from oils.yaml); three-body cases simultaneous with both films resolved and the "
        "2-3 film's liquid from the bridge (eq 8)",
        glass_transition=False,
        xr_mode="none",
        xr_prefactor=XR_PREFACTOR_EQ12,
        roughness=False,
        outbound_resistance=False,
        bridge=True,
        finite_layer=True,
        solver="ehd-pv",
        solvers=("ehd-pv",),
        reference="beyond the paper: its section 5 refinement (ii), see cradle.solvers.ehd.piezoviscous",
    ),
}


def get_model(name: str) -> Model:
    if not isinstance(name, str) or name not in MODELS:
        raise CradleInputError("model", f"unknown model {name!r}; available: {', '.join(MODELS)}")
    return MODELS[name]


@dataclass(frozen=True)
class Criteria:
    """Rebound criteria of one pair under one model, in the solvers' terms."""

    p_gt: float | np.ndarray | None  # absolute glass-transition pressure, Pa (per lane allowed; None: off)
    xr_mode: str  # "none" | "initial" | "instantaneous"
    xr_coefficient: float  # c of eq 12, x_r = (c v)^{2/5} (lubrication.elastohydrodynamic_coefficient)
    x_b: float | None  # roughness gap, m (None: off)
    outbound_resistance: bool

    @property
    def gt_threshold(self) -> npt.NDArray[np.float64] | None:
        """p_gt - p_atm, Pa."""
        return None if self.p_gt is None else np.asarray(self.p_gt) - P_ATM


def _check_p_gt_any(p_gt: Any) -> float | npt.NDArray[np.float64]:
    if np.ndim(p_gt) == 0:
        return check_p_gt(p_gt)
    return p_gt_values("p_gt", p_gt)


def criteria_for(pair: Pair, model: Model, p_gt: npt.ArrayLike = P_GT_DEFAULT) -> Criteria:
    """The rebound criteria of ``pair`` under ``model`` at glass-transition pressure ``p_gt``
    (Pa, absolute; a scalar or one value per lane)."""
    c = elastohydrodynamic_coefficient(pair.theta, pair.viscosity, pair.reduced_radius, model.xr_prefactor)
    return Criteria(
        p_gt=_check_p_gt_any(p_gt) if model.glass_transition else None,
        xr_mode=model.xr_mode,
        xr_coefficient=c,
        x_b=pair.roughness if model.roughness else None,
        outbound_resistance=model.outbound_resistance,
    )


def _film(x0: float, x_f: float, model: Model, where: str) -> Film:
    return Film(x0=x0, x_f=x_f, x_max=x_f if model.finite_layer else math.inf, where=where)


def build_pairs(case: ThreeBodyCase, model: Model, x_f23: float | None = None) -> tuple[Pair, Pair]:
    """The 1-2 and 2-3 two-body problems of a three-body case under ``model``.

    1-2: x0 = x_f = x_max = x_0,1-2. 2-3: x0 = x_0,2-3, and x_f = x_max =
    x_excess,2-3 with the bridge (``x_f23`` overrides it, as Figure 6 sweeps it),
    x_0,2-3 without.
    """
    if x_f23 is None:
        x_f23 = case.x_excess_23 if model.bridge else case.x0_23
    elif not x_f23 >= case.x0_23:
        raise CradleInputError(
            "x_f23", f"final 2-3 gap {x_f23 * 1e6:.6g} um must be >= x_0,2-3 = {case.x0_23 * 1e6:.6g} um"
        )
    f12 = _film(case.x0_12, case.x0_12, model, f"cases.three_body.{case.name}.x0_12_um")
    f23 = _film(case.x0_23, x_f23, model, f"cases.three_body.{case.name}.x0_23_um")
    return pair_of(case.material, case.oil, f12), pair_of(case.material, case.oil, f23)


def build_two_body_pair(case: TwoBodyCase, model: Model) -> Pair:
    """The single pair of a two-body case: x0 = x_f = x_max."""
    return pair_of(case.material, case.oil, _film(case.x0, case.x0, model, f"cases.two_body.{case.name}.x0_um"))

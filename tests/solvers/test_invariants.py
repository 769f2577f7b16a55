"""Invariants on every solver result, the models' domain of validity, and run-time checks of the
time integrators: reproductions of quiet wrong results, and property tests over the declared
input box."""

from __future__ import annotations

import logging
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as hs

import cradle
from cradle.config.study import load_studies
from cradle.errors import CradleInputError
from cradle.physics.parameters import PHYSICAL_BOUNDS, Material, Oil, ThreeBodyCase, TwoBodyCase
from cradle.physics.validity import VALIDITY_BIT, ValidityThresholds, stokes_floor
from cradle.runner.study import run_part
from cradle.solvers.base import TwoBodyResult
from cradle.solvers.invariants import INVARIANT_BIT, ROUNDOFF, check_three_body, check_two_body
from cradle.solvers.ode.solver import RTOL_FLOOR, ODEOptions
from cradle.solvers.series import ThreeBodyResult

LIB = cradle.load_library()

# --------------------------------------------------------------------------- extreme Stokes numbers

# A nearly weightless, soft particle in a very viscous oil: St ~ 1e-17, every value inside the
# declared physical bounds.
FEATHER = Material(
    name="feather",
    dry_restitution=0.99,
    youngs_modulus=0.12e9,
    poisson_ratio=0.28,
    density=0.0035,
    radius=0.157e-3,
    roughness=1e-6,
)
TAR = Oil(name="tar", viscosity=3.1e6, density=970.0, surface_tension=0.0215)
FEATHER_TWO = TwoBodyCase(name="feather_two", material=FEATHER, oil=TAR, x0=157e-6)
FEATHER_THREE = ThreeBodyCase(
    name="feather_three", material=FEATHER, oil=TAR, x0_12=157e-6, x0_23=10e-6, x_excess_23=300e-6
)
FEATHER_SPEEDS = np.linspace(1e-4, 1.2e-4, 5)


@pytest.mark.parametrize("model", ["drg2002", "current"])
def test_tiny_stokes_numbers_agree_with_the_integrator(model):
    # The layer integral near x0 used to cancel to ~1e-15 absolute against St ~ 1e-17 (e_w = 10 and
    # more with e_d = 0.99); in its stable form the closed form agrees with the time integrator.
    cf = cradle.collide(FEATHER_TWO, model, FEATHER_SPEEDS)
    ode = cradle.collide(FEATHER_TWO, model, FEATHER_SPEEDS, solver="ode")
    assert np.all(cf.stokes < 1e-16)
    assert np.array_equal(cf.agglomerated, ode.agglomerated) and np.all(cf.e_w <= FEATHER.dry_restitution)
    assert np.all(cf.agglomerated)  # the approach stops ~3e-6 x0 inside the film, long before any criterion
    assert not np.any(cf.diagnostics["invariant"])
    # the x0 = x_max film resolves such a St; the case is still outside validity (x0 = 2 a~)
    assert not np.any(cf.diagnostics["outside_validity"] & VALIDITY_BIT["stokes_unresolved"])
    assert np.all(cf.diagnostics["outside_validity"] & VALIDITY_BIT["gap_ratio"])


def test_stable_layer_integral_against_exact_arithmetic():
    from decimal import Decimal, getcontext

    from cradle.solvers.closed_form.kernel import _layer_integral_stable

    getcontext().prec = 50
    for xa_over_xb, xb, xm in [
        (1 - 3e-6, 1e-4, 1e-4),
        (1 - 1e-9, 1e-4, 3e-4),
        (0.5, 1e-4, 3e-4),
        (1e-2, 1e-4, 1e-4),
        (0.96, 2e-5, 1e-3),
    ]:
        ua, ub = math.log(xb * xa_over_xb), math.log(xb)
        a, b, m = Decimal(ua).exp(), Decimal(ub).exp(), Decimal(xm)
        exact = float((Decimal(ub) - Decimal(ua)) - 2 * (b - a) / m + (b * b - a * a) / (2 * m * m))
        ratio = math.exp(ua) / math.exp(ub)
        # r = 1 - x_a/x_b carries ~eps absolute: I to ~eps/r relative (far below the roots' 1e-13 in ln x)
        tol = max(1e-9, 10 * np.finfo(float).eps / (1 - xa_over_xb))
        assert _layer_integral_stable(ua, ub, ratio, math.exp(ub) / xm) == pytest.approx(exact, rel=tol)


def test_unresolved_stokes_numbers_of_the_bridge_film_are_flagged():
    # the 2-3 film (x0 < x_max) resolves St only to ~1e-9: the feather's 2-3 pair is beyond it
    three = cradle.collide(FEATHER_THREE, "current", FEATHER_SPEEDS)
    assert np.all(three.diagnostics["outside_validity"] & VALIDITY_BIT["stokes_unresolved"])
    floor = stokes_floor(10e-6, 300e-6)
    assert 1e-10 < floor < 1e-8
    assert stokes_floor(157e-6, 157e-6) < 1e-30


def test_outside_validity_lanes_are_flagged_in_the_dataset():
    lib = {
        "materials": {
            "feather": {
                "dry_restitution": 0.99,
                "youngs_modulus_GPa": 0.12,
                "poisson_ratio": 0.28,
                "density_kg_m3": 0.0035,
                "radius_mm": 0.157,
                "roughness_um": 1.0,
            }
        },
        "oils": {"tar": {"viscosity_cP": 3.1e9, "density_kg_m3": 970.0, "surface_tension_N_m": 0.0215}},
        "cases": {"two_body": {"feather": {"material": "feather", "oil": "tar", "x0_um": 157}}},
    }
    studies = load_studies(
        {
            **lib,
            "studies": {
                "s": {
                    "cases": ["feather"],
                    "models": ["drg2002"],
                    "velocity_m_s": {"min": 1e-4, "max": 1.2e-4, "count": 5},
                }
            },
        }
    )
    ds, log = run_part(studies["s"].job_spec("feather", 0, 0))
    assert int(ds["flagged"].sum()) == 5
    assert np.all(ds["outside_validity"].values & VALIDITY_BIT["gap_ratio"])
    assert np.all(ds["e_w"].values == 0) and not np.any(ds["invariant"].values)
    assert "gap_ratio" in ds["outside_validity"].attrs["flag_meanings"]
    assert any("outside validity gap_ratio" in line for line in log)


# --------------------------------------------------------------------------- validity of the paper's cases


def test_paper_cases_inside_validity_over_their_experimental_speeds():
    for name in LIB.three_body_cases:
        case = LIB.case(name)
        v = np.linspace(*case.velocity_range, 25)
        res = cradle.collide(case, "current", v)
        assert not np.any(res.diagnostics["outside_validity"]), name
        # the paper's bound Re < 0.06 over Table 2 (section 3.1), with x = x0: at most 0.061
        assert res.diagnostics["reynolds"].max() < 0.062
        assert res.diagnostics["capillary"].min() > 1e3


def test_reynolds_number_is_rho_v_x0_over_mu_and_thresholds_configurable():
    case = LIB.case("tb_lmu_cs")
    res = cradle.collide(case, "current", [1.0, 4.0])
    expected = case.oil.density * np.array([1.0, 4.0]) * case.x0 / case.oil.viscosity
    np.testing.assert_allclose(res.diagnostics["reynolds"], expected, rtol=1e-14)
    assert res.diagnostics["outside_validity"][1] & VALIDITY_BIT["reynolds"]  # Re = 0.136 > 0.1
    loose = cradle.collide(case, "current", [1.0, 4.0], validity=ValidityThresholds(re_max=1.0))
    assert not np.any(loose.diagnostics["outside_validity"])
    with pytest.raises(CradleInputError, match="validity.re_max"):
        ValidityThresholds(re_max=-1.0)


# --------------------------------------------------------------------------- time integrators


def test_lsoda_misclassification_near_the_fs_boundary_is_flagged():
    case = LIB.case("lmu_cs_tn")
    v = np.linspace(0.879, 0.918, 5)
    exact = cradle.collide(case, "current", v)
    assert exact.outcome_names == ["FS"] * 5
    res = cradle.collide(case, "current", v, solver="ode", options=ODEOptions(method="LSODA", rtol=1e-3))
    wrong = res.outcome != exact.outcome
    assert wrong.any()  # the integrator really is wrong here
    assert np.all(res.marginal[wrong])
    assert any("the exact closed_form FS" in m for m in res.messages)


@pytest.mark.slow  # 30 lanes of scipy Radau at rtol 1e-10: about 20 s
def test_accurate_integrator_lanes_are_not_flagged():
    case = LIB.case("lmu_cs_tn")
    v = np.linspace(0.2, 3.0, 30)
    res = cradle.collide(case, "current", v, solver="ode", options=ODEOptions(method="Radau", rtol=1e-10, atol=1e-16))
    assert not res.marginal.any()
    assert np.array_equal(res.outcome, cradle.collide(case, "current", v).outcome)


def test_loose_absolute_tolerance_is_refused_and_a_wrong_pair_decision_flagged():
    with pytest.raises(CradleInputError, match=r"ode\.atol.*1\.0"):
        ODEOptions(method="Radau", rtol=1e-6, atol=1.0)
    # the pair level: an integrator run whose pair decision differs from the closed form is flagged
    case = LIB.case("lmu_cs_tn")
    res = cradle.collide(case, "current", [0.8], solver="ode", options=ODEOptions(method="Radau", rtol=1e-6, atol=1e-6))
    exact = cradle.collide(case, "current", [0.8])
    agree = (res.outcome == exact.outcome) & (np.abs(res.e_w23 - exact.e_w23) <= 1e-4)
    assert np.all(agree | res.marginal)


@pytest.mark.parametrize("method,rtol", [("Radau", 1e-16), ("LSODA", 1e-20), ("compiled_dopri5", 1e-25), ("BDF", 0.5)])
def test_tolerances_a_method_cannot_honour_are_refused(method, rtol):
    with pytest.raises(CradleInputError, match=r"ode\.rtol") as exc:
        ODEOptions(method=method, rtol=rtol)
    assert repr(rtol) in str(exc.value) and f"{RTOL_FLOOR:.3g}" in str(exc.value)
    with pytest.raises(CradleInputError, match=r"studies\.s\.ode\.rtol"):
        load_studies(
            {
                "studies": {
                    "s": {
                        "cases": ["hmu_cs_tk"],
                        "models": ["current"],
                        "solver": "ode",
                        "ode": {"method": method, "rtol": rtol},
                        "velocity_m_s": {"values": [0.5]},
                    }
                }
            }
        )


def test_tolerance_used_is_recorded():
    opt = ODEOptions(method="Radau", rtol=1e-7)
    res = cradle.collide(LIB.case("tb_lmu_cs"), "current", [0.5], solver="ode", options=opt)
    assert res.diagnostics["rtol"] == 1e-7 and res.diagnostics["atol"] == pytest.approx(1e-13)


# --------------------------------------------------------------------------- the invariant checks themselves


def _two_body(e_w, agglomerated, v0=1.0):
    n = len(e_w)
    e_w = np.asarray(e_w, float)
    return TwoBodyResult(
        v0=np.full(n, v0),
        stokes=np.ones(n),
        separating_speed=e_w * v0,
        e_w=e_w,
        agglomerated=np.asarray(agglomerated, bool),
        rebound_gap=np.ones(n),
        criterion=np.zeros(n, np.int8),
        immediate=np.zeros(n, bool),
        final_gap=np.ones(n),
        phase=np.zeros(n, np.int8),
        status=np.zeros(n, np.int8),
        nfev=np.zeros(n, np.int64),
    )


def test_roundoff_above_e_d_is_clipped_and_counted_beyond_it_flagged(caplog):
    ed = 0.9
    res = _two_body([ed * (1 + 2e-7), ed * (1 + 10 * ROUNDOFF), 0.5, 0.0, -1e-3, 0.0], [0, 0, 0, 1, 0, 0])
    with caplog.at_level(logging.WARNING, "cradle.invariants"):
        check_two_body(res, ed)
    bits = res.diagnostics["invariant"]
    assert res.e_w[0] == ed and res.separating_speed[0] == ed and res.diagnostics["roundoff_clipped"][0]
    assert bits[0] == 0
    assert bits[1] & INVARIANT_BIT["e_w_above_e_d"] and res.e_w[1] > ed  # not clipped: flagged
    assert bits[2] == 0 and bits[3] == 0
    assert bits[4] & INVARIANT_BIT["e_w_negative"]
    assert bits[5] & INVARIANT_BIT["outcome_inconsistent"]  # separated with e_w = 0
    assert "e_w_above_e_d" in caplog.text


@pytest.mark.parametrize(
    "e_w, sep, agg, bit",
    [
        (math.nan, 0.5, False, "non_finite"),
        (0.5, math.inf, False, "non_finite"),
        (-math.inf, -math.inf, False, "non_finite"),
        (-1e-3, -1e-3, False, "e_w_negative"),
        (0.9 * (1 + 10 * ROUNDOFF), 0.9 * (1 + 10 * ROUNDOFF), False, "e_w_above_e_d"),
        (0.9 * (1 + 2e-7), 0.9 * (1 + 2e-7), False, None),  # roundoff: clipped, not flagged
        (0.0, 0.0, False, "outcome_inconsistent"),  # separated with e_w = 0
        (0.3, 0.3, True, "outcome_inconsistent"),  # agglomerated with e_w > 0
        (0.0, 0.2, True, "outcome_inconsistent"),  # agglomerated, yet separating
    ],
)
def test_one_broken_lane_among_many_that_hold_is_found(e_w, sep, agg, bit):
    """A batch whose lanes all hold but one: that lane alone is flagged (or clipped), whichever
    invariant it breaks (the check first tests the whole batch at once, then lane by lane)."""
    n, k = 1000, 617
    e = np.where(np.arange(n) % 3 == 0, 0.0, 0.5)
    a = e == 0.0
    e[k], a[k] = e_w, agg
    res = _two_body(e, a)
    res.separating_speed[k] = sep
    check_two_body(res, 0.9)
    bits = res.diagnostics["invariant"]
    clipped = res.diagnostics["roundoff_clipped"]
    others = np.arange(n) != k
    assert not bits[others].any() and not clipped[others].any()
    if bit is None:
        assert bits[k] == 0 and clipped[k] and res.e_w[k] == 0.9
    else:
        assert bits[k] & INVARIANT_BIT[bit] and not clipped[k]


def test_a_batch_that_holds_gets_no_flag():
    res = _two_body([0.0, 0.5, 0.9, 1e-300], [1, 0, 0, 0])
    check_two_body(res, 0.9)
    assert res.diagnostics["invariant"].dtype == np.int8 and not res.diagnostics["invariant"].any()
    assert not res.diagnostics["roundoff_clipped"].any() and res.diagnostics["roundoff_clipped"].shape == (4,)


def test_energy_rise_and_inconsistent_outcome_of_three_bodies_are_flagged():
    m = (1.0, 1.0, 1.0)
    v0 = np.ones(3)
    final = np.array(
        [
            [0.0, 0.0, 1.0],  # dry Newton's cradle: energy kept, NC consistent
            [0.0, 0.1, 1.2],  # energy rises
            [0.0, 0.0, 1.0],  # said FA, but 2-3 separates
        ]
    )
    e12 = final[:, 1] - final[:, 0]
    e23 = final[:, 2] - final[:, 1]
    res = ThreeBodyResult(
        velocity=v0,
        stokes=v0,
        e_w12=e12,
        e_w23=e23,
        outcome=np.array([1, 3, 0], np.int8),
        n_collisions=np.ones(3, np.int32),
        capped=np.zeros(3, bool),
        shortcut=np.zeros(3, bool),
        first_criterion_12=np.zeros(3, np.int8),
        first_criterion_23=np.zeros(3, np.int8),
        final_velocities=final,
        solver_status=np.zeros(3, np.int8),
        nfev=np.zeros(3, np.int64),
        n_rebounds_12=np.zeros(3, np.int32),
        n_rebounds_23=np.zeros(3, np.int32),
    )
    check_three_body(res, m)
    bits = res.diagnostics["invariant"]
    assert bits[0] == 0
    assert bits[1] & INVARIANT_BIT["energy_rise"]
    assert bits[2] & INVARIANT_BIT["outcome_inconsistent"]


# --------------------------------------------------------------------------- property tests over the input box


def _log_uniform(lo, hi):
    return hs.floats(math.log10(lo), math.log10(hi)).map(lambda e: 10.0**e)


B = PHYSICAL_BOUNDS
MATERIALS = hs.builds(
    lambda ed, e, nu, rho, a, xb: Material(
        name="m",
        dry_restitution=ed,
        youngs_modulus=e * 1e9,
        poisson_ratio=nu,
        density=rho,
        radius=a * 1e-3,
        roughness=xb * 1e-6,
    ),
    hs.floats(0.05, 1.0),
    _log_uniform(*B["youngs_modulus_GPa"]),
    hs.floats(-0.9, 0.49),
    _log_uniform(*B["density_kg_m3"]),
    _log_uniform(*B["radius_mm"]),
    _log_uniform(1e-3, 10.0),
)
OILS = hs.builds(
    lambda mu: Oil(name="o", viscosity=mu * 1e-3, density=970.0, surface_tension=0.0215),
    _log_uniform(*B["viscosity_cP"]),
)
#: gap as a multiple of the roughness (a film thinner than x_b is refused at the door)
GAP_FACTORS = _log_uniform(1.01, 1e4)
SPEEDS = hs.lists(_log_uniform(1e-6, 1e2), min_size=1, max_size=6)
MODELS = hs.sampled_from(["current", "drg2002", "no-bridge", "ennis1991"])

#: Examples of the closed-form property tests (the ci profile's count is for the slower ones).
CLOSED_FORM_EXAMPLES = max(1000, settings.default.max_examples)


def _assert_invariants_hold(res, e_d, masses=None):
    """Independently of the checks: lanes inside validity obey the invariants."""
    inside = res.diagnostics["outside_validity"] == 0
    assert not np.any(res.diagnostics["invariant"][inside]), (res.diagnostics["invariant"], res.diagnostics)
    if masses is None:
        e_w = res.e_w[inside]
        assert np.all(np.isfinite(e_w)) and np.all((e_w >= 0) & (e_w <= e_d))
        assert np.array_equal(res.agglomerated[inside], e_w == 0)
    else:
        ok = inside & ~res.capped
        v = res.final_velocities[ok]
        assert np.all(0.5 * (v**2 @ np.asarray(masses)) <= 0.5 * masses[0] * res.velocity[ok] ** 2 * (1 + ROUNDOFF))
        assert np.all(res.e_w12[ok] >= 0) and np.all(res.e_w23[ok] >= 0)


@settings(max_examples=CLOSED_FORM_EXAMPLES)
@given(material=MATERIALS, oil=OILS, gap=GAP_FACTORS, speeds=SPEEDS, model=MODELS)
def test_closed_form_two_body_obeys_the_invariants(material, oil, gap, speeds, model):
    case = TwoBodyCase(name="c", material=material, oil=oil, x0=material.roughness * gap)
    res = cradle.collide(case, model, speeds)
    _assert_invariants_hold(res, material.dry_restitution)


@settings(max_examples=CLOSED_FORM_EXAMPLES)
@given(
    material=MATERIALS,
    oil=OILS,
    g12=GAP_FACTORS,
    g23=GAP_FACTORS,
    excess=hs.floats(1.0, 200.0),
    speeds=SPEEDS,
    model=MODELS,
)
def test_closed_form_three_body_obeys_the_invariants(material, oil, g12, g23, excess, speeds, model):
    xb = material.roughness
    case = ThreeBodyCase(
        name="c", material=material, oil=oil, x0_12=xb * g12, x0_23=xb * g23, x_excess_23=xb * g23 * excess
    )
    res = cradle.collide(case, model, speeds)
    _assert_invariants_hold(res, material.dry_restitution, case.particle_masses)


@settings(max_examples=60)
@given(
    material=MATERIALS,
    oil=OILS,
    gap=GAP_FACTORS,
    speeds=hs.lists(_log_uniform(1e-4, 1e1), min_size=1, max_size=2),
    method=hs.sampled_from(["Radau", "LSODA", "compiled_dopri5"]),
    rtol=_log_uniform(1e-10, 1e-4),
)
def test_time_integrator_two_body_obeys_the_invariants_or_is_flagged(material, oil, gap, speeds, method, rtol):
    case = TwoBodyCase(name="c", material=material, oil=oil, x0=material.roughness * gap)
    res = cradle.collide(case, "current", speeds, solver="ode", options=ODEOptions(method=method, rtol=rtol))
    inside = (res.diagnostics["outside_validity"] == 0) & (res.status == 0)
    assert not np.any(res.diagnostics["invariant"][inside])
    # where the integrator disagrees with the exact closed form, the lane is flagged
    exact = cradle.collide(case, "current", speeds)
    differs = inside & (res.agglomerated != exact.agglomerated)
    assert np.all(res.diagnostics["marginal"][differs])


@settings(max_examples=8)
@given(
    speeds=hs.lists(_log_uniform(0.05, 5.0), min_size=1, max_size=2), case=hs.sampled_from(["hmu_cs_tk", "lmu_ss_tn"])
)
def test_simultaneous_three_body_obeys_the_invariants(speeds, case):
    c = LIB.case(case)
    res = cradle.collide(c, "simultaneous", speeds)
    _assert_invariants_hold(res, c.material.dry_restitution, c.particle_masses)


def test_validity_section_reaches_the_jobs_and_is_checked():
    cfg = {"studies": {"s": {"cases": ["tb_lmu_cs"], "models": ["current"], "velocity_m_s": {"values": [1.0, 4.0]}}}}
    ds, _ = run_part(load_studies(cfg)["s"].job_spec("tb_lmu_cs", 0, 0))
    assert ds["outside_validity"].values[0, 0, 0].tolist() == [0, VALIDITY_BIT["reynolds"]]  # Re 0.034, 0.136
    loose = load_studies({**cfg, "validity": {"re_max": 1.0}})["s"]
    assert loose.job_spec("tb_lmu_cs", 0, 0)["validity"]["re_max"] == 1.0
    ds, _ = run_part(loose.job_spec("tb_lmu_cs", 0, 0))
    assert not ds["outside_validity"].any() and not ds["flagged"].any()
    for bad, key in (({"re_max": 0}, "validity.re_max"), ({"remax": 1}, "validity.remax"), ([1], "validity")):
        with pytest.raises(CradleInputError) as exc:
            load_studies({**cfg, "validity": bad})
        assert exc.value.key == key


def test_outside_validity_is_shaded_in_figures_and_noted_in_table2():
    import matplotlib.pyplot as plt

    from cradle.io.datasets import merge_parts
    from cradle.plot.figures import mark_flagged
    from cradle.plot.style import FLAGGED_LABEL, OUTSIDE_VALIDITY_LABEL
    from cradle.report.table2 import table_rows

    two = load_studies(
        {"studies": {"s": {"cases": ["tb_lmu_cs"], "models": ["current"], "velocity_m_s": {"values": [1.0, 4.0]}}}}
    )["s"]
    ds, _ = run_part(two.job_spec("tb_lmu_cs", 0, 0))
    fig, ax = plt.subplots()
    handle = mark_flagged(ax, ds, "tb_lmu_cs", "current", "e_w")
    labels = ax.get_legend_handles_labels()[1]
    assert handle is not None and handle.get_label() == OUTSIDE_VALIDITY_LABEL and FLAGGED_LABEL not in labels
    plt.close(fig)
    three = load_studies(
        {
            "studies": {
                "t": {
                    "cases": ["hmu_ss_tk"],
                    "models": ["current"],
                    "table": True,
                    "velocity_m_s": {"min": 0.1, "max": 3.5, "count": 30},
                }
            }
        }
    )["t"]
    merged = merge_parts([run_part(three.job_spec(*job))[0] for job in three.jobs()], three.spec())
    (row,) = table_rows(merged, n_grid=60, rtol=1e-6)
    n_out = int((merged["outside_validity"] != 0).sum())
    assert n_out > 0 and f"{n_out} lanes outside validity (reynolds" in row["notes"]
    assert row["matches_paper"] is not None  # validity flags note lanes, they do not undecide the row

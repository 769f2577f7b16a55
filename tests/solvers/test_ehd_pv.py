"""Model ehd-pv: piezoviscous elastohydrodynamics, two-body and simultaneous three-body.

Limits (alpha -> 0, rigid solids), energy, convergence, a film whose viscosity rises by hundreds
of orders of magnitude, failure reporting, the physics of mu(p), and the public entry points.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest
from scipy.integrate import quad

import cradle
from cradle.errors import CradleInputError
from cradle.physics import piezoviscosity as pv
from cradle.physics.models import build_two_body_pair
from cradle.solvers.ehd import films as kf
from cradle.solvers.ehd.collision import EHDSettings, ehd_collision
from cradle.solvers.ehd.piezoviscous import PiezoviscousSettings, ehd_pv_collision, log10_viscosity_rise
from cradle.solvers.ehd.scales import rigid_lubrication_force
from cradle.solvers.ehd.three_body import ThreeBodyEHDSettings, collide_case

LIB = cradle.load_library()
TB = LIB.case("tb_hmu_ss")
PAIR = build_two_body_pair(TB, cradle.get_model("ehd-pv"))
ARGS = (PAIR.reduced_mass, PAIR.reduced_radius, PAIR.viscosity, PAIR.theta, PAIR.film.x0)
ALPHA_NOM = TB.oil.pressure_viscosity  # 15 /GPa (unverified nominal value, oils.yaml)
S24 = EHDSettings(n_radial=24)


def v_st(St):
    return St * PAIR.stokes_velocity


# ---------------------------------------------------------------------------------- physics


def test_viscosity_laws():
    """Barus and Roelands share mu0 and the initial slope alpha; Roelands grows more slowly; the
    kernel's dimensionless reduced pressure times the pressure scale is the physical q(p)."""
    mu0, a = 12.0, 15e-9
    for law in ("barus", "roelands"):
        L = pv.ViscosityLaw(law, a)
        assert float(pv.viscosity(L, 0.0, mu0)) == pytest.approx(mu0, rel=1e-14)
        h = 1e3
        slope = (math.log(float(pv.viscosity(L, h, mu0))) - math.log(float(pv.viscosity(L, -h, mu0)))) / (2 * h)
        assert slope == pytest.approx(a, rel=1e-6)
    p = np.array([1e7, 1e8, 1e9])
    assert np.all(pv.roelands_viscosity(p, mu0, a) < pv.barus_viscosity(p, mu0, a))
    scale = 2.2e5
    for law in ("barus", "roelands"):
        L = pv.ViscosityLaw(law, a)
        code, va, vb, vc = pv.dimensionless_law(L, mu0, scale)
        for pp in (1e5, 3e7, 4e8, 2e9):
            q_kernel = kf.reduced_pressure(pp / scale, code, va, vb, vc)[0] * scale
            assert q_kernel == pytest.approx(pv.reduced_pressure(L, pp, mu0), rel=1e-9)
    # Barus reduced pressure saturates at 1/alpha (the film solidifies)
    assert pv.reduced_pressure(pv.ViscosityLaw("barus", a), 1e10, mu0) == pytest.approx(1 / a, rel=1e-12)


def test_bad_inputs_name_the_key():
    with pytest.raises(CradleInputError, match="viscosity_law"):
        pv.ViscosityLaw("exponential", 1e-8)
    with pytest.raises(CradleInputError, match="pressure_viscosity_coefficient"):
        pv.ViscosityLaw("barus", -1e-8)
    with pytest.raises(CradleInputError, match="alpha_per_Pa"):
        PiezoviscousSettings(alpha_per_Pa=float("nan"))
    with pytest.raises(CradleInputError, match="law"):
        PiezoviscousSettings(law="vogel")
    bad = {
        "silicone_12000cP": {
            "viscosity_cP": 12000.0,
            "density_kg_m3": 970.0,
            "pressure_viscosity_coefficient_per_GPa": 30.0,
            "pressure_viscosity_coefficient_range_per_GPa": [10.0, 20.0],
        }
    }
    with pytest.raises(CradleInputError, match="pressure_viscosity_coefficient_per_GPa"):
        cradle.load_library(extra_oils=bad)


def test_alpha_status_is_validated_and_honest():
    """oils.yaml states where alpha comes from: a status of measured / literature_range /
    unverified (absent: unverified), and a citation whenever it claims a source; the silicone
    oils of the paper carry no measured value and say so."""
    base = {"viscosity_cP": 100.0, "density_kg_m3": 970.0, "pressure_viscosity_coefficient_per_GPa": 15.0}
    with pytest.raises(CradleInputError, match="pressure_viscosity_coefficient_status"):
        cradle.load_library(extra_oils={"o": {**base, "pressure_viscosity_coefficient_status": "sourced"}})
    with pytest.raises(CradleInputError, match="pressure_viscosity_coefficient_source"):
        cradle.load_library(extra_oils={"o": {**base, "pressure_viscosity_coefficient_status": "measured"}})
    lib = cradle.load_library(
        extra_oils={
            "o": base,
            "m": {
                **base,
                "pressure_viscosity_coefficient_status": "measured",
                "pressure_viscosity_coefficient_source": "a paper",
            },
        }
    )
    assert lib.oils["o"].pressure_viscosity_status == "unverified"
    assert (
        lib.oils["m"].pressure_viscosity_status == "measured" and lib.oils["m"].pressure_viscosity_source == "a paper"
    )
    for name in ("silicone_12000cP", "silicone_5120cP"):
        assert LIB.oils[name].pressure_viscosity_status == "unverified"
        assert LIB.oils[name].pressure_viscosity_source


def test_oils_carry_alpha_and_its_range():
    for name in ("silicone_12000cP", "silicone_5120cP"):
        oil = LIB.oils[name]
        lo, hi = oil.pressure_viscosity_range
        assert lo <= oil.pressure_viscosity <= hi and lo > 0


# ---------------------------------------------------------------------------------- two-body


@pytest.mark.parametrize("law", ["barus", "roelands"])
def test_alpha_to_zero_is_kd2006(law):
    """alpha = 1e-16 /Pa (alpha p < 1e-5 at the peak pressure): e_w equals kd2006's to the
    integration tolerance; alpha = 0 is kd2006 exactly (same code path, isoviscous Q = P)."""
    for St in (3.0, 12.0):
        ref = ehd_collision(v_st(St), *ARGS, settings=S24)
        r0 = ehd_pv_collision(v_st(St), *ARGS, pv.ViscosityLaw(law, 0.0), settings=S24)
        r = ehd_pv_collision(v_st(St), *ARGS, pv.ViscosityLaw(law, 1e-16), settings=S24)
        assert r0.e_w == ref.e_w
        assert r.status == "ok" and abs(r.e_w - ref.e_w) < 2e-6, (St, r.e_w, ref.e_w)


def test_rigid_limit_reproduces_the_closed_forms():
    """theta = 1e-18 /Pa (eps ~ 1e-11): without piezoviscosity the force follows eq 4,
    6 pi mu a^2 v/x (1 - x/x0)^2 (rigid_lubrication_force); with Barus it follows the
    rigid piezoviscous closed form F = 2 pi int p r dr, p = -ln(1 - alpha q)/alpha,
    q = 3 mu a v (1/h^2 - 1/x0^2) (quadrature here, independent of the solver). Tolerance 5e-3:
    the 48-cell discretisation error of the rigid test in test_ehd."""
    a, mu, x0, m = 6.35e-3, 12.0, 294e-6, 0.0344
    alpha = 1e-9
    s = EHDSettings(n_radial=48, keep_history=True)
    for law in (pv.ViscosityLaw("barus", 0.0), pv.ViscosityLaw("barus", alpha)):
        r = ehd_pv_collision(1.0, m, a, mu, 1e-18, x0, law, settings=s)
        h = r.history
        x, v = h["X"] * x0, h["V"] * 1.0
        F = 2 * math.pi * mu * 1.0 * a**2 / x0 * h["force"]
        q_axis = 3 * mu * a * v * (1 / x**2 - 1 / x0**2)
        sel = (x > 0.02 * x0) & (x < 0.95 * x0) & (v > 1e-3) & (law.alpha_per_Pa * q_axis < 0.8)
        assert sel.sum() > 15

        def f_ref(xx, vv):
            if law.alpha_per_Pa == 0:
                return rigid_lubrication_force(vv, xx, a, mu, x0)
            rmax = math.sqrt(2 * a * (x0 - xx))

            def p_of_r(rr):
                q = 3 * mu * a * vv * (1 / (xx + rr * rr / (2 * a)) ** 2 - 1 / x0**2)
                return -math.log1p(-alpha * q) / alpha

            return 2 * math.pi * quad(lambda rr: p_of_r(rr) * rr, 0, rmax, limit=200, epsrel=1e-10)[0]

        ratio = np.array([F[k] / f_ref(x[k], v[k]) for k in np.flatnonzero(sel)])
        assert np.all(np.abs(ratio - 1) < 5e-3), (law, ratio.min(), ratio.max())


def test_viscosity_rising_hundreds_of_orders_is_resolved_or_flagged():
    """alpha = 15 /GPa at St = 3: the peak film pressure reaches ~2e11 Pa, mu rises by ~10^1300 (the
    film is solid there); the run ends normally, reports the rise, keeps the energy bound
    non-increasing, and a starved run is flagged, never returned as a result."""
    law = pv.ViscosityLaw("barus", ALPHA_NOM)
    r = ehd_pv_collision(v_st(3.0), *ARGS, law, settings=EHDSettings(n_radial=32, keep_history=True))
    assert r.status == "ok" and 0 < r.e_w < 1
    rise = log10_viscosity_rise(law, PAIR.viscosity, r.peak_pressure_Pa)
    assert rise > 100
    E = r.history["energy_bound"]
    assert np.all(np.diff(E) <= 1e-6 * E[0]), np.diff(E).max()
    starved = ehd_pv_collision(v_st(3.0), *ARGS, law, settings=EHDSettings(n_radial=32, max_nfev=300))
    assert starved.status == "nfev_limit" and starved.e_w == 0.0 and starved.agglomerated and starved.message


def test_grid_and_tolerance_convergence_with_observed_order():
    """Barus at the nominal alpha, St = 6: e_w on 24/48/96 cells converges monotonically with an
    observed order p = log2(|e24 - e48| / |e48 - e96|) > 0.5; the Richardson estimate of the 96-cell
    error, |e48 - e96| / (2^p - 1), is below 1e-3; rtol 1e-5 -> 1e-7 moves e_w by < 1e-4."""
    law = pv.ViscosityLaw("barus", ALPHA_NOM)
    e = {n: ehd_pv_collision(v_st(6.0), *ARGS, law, settings=EHDSettings(n_radial=n)).e_w for n in (24, 48, 96)}
    d1, d2 = abs(e[24] - e[48]), abs(e[48] - e[96])
    assert d2 < d1
    p = math.log2(d1 / d2)
    assert p > 0.5
    assert d2 / (2**p - 1) < 1e-3
    e5 = ehd_pv_collision(v_st(6.0), *ARGS, law, settings=EHDSettings(n_radial=48, rtol=1e-5)).e_w
    e7 = ehd_pv_collision(v_st(6.0), *ARGS, law, settings=EHDSettings(n_radial=48, rtol=1e-7)).e_w
    assert abs(e5 - e7) < 1e-4


# ---------------------------------------------------------------------------------- three-body

S3 = ThreeBodyEHDSettings(ehd=EHDSettings(n_radial=24, grid_stretch=5.0))


def test_three_body_alpha_to_zero_and_energy():
    """hmu_cs_tk: alpha = 1e-16 /Pa reproduces the isoviscous three-body EHD run (same outcome, e_w
    within 2e-6); the energy (kinetic in the centre-of-mass frame + elastic) never rises."""
    case = LIB.case("hmu_cs_tk")
    for v in (0.3, 1.5):
        iso = collide_case(case, [v], None, S3)[0]
        tiny = collide_case(case, [v], pv.ViscosityLaw("barus", 1e-16), S3)[0]
        assert iso.status == tiny.status == "ok"
        assert iso.outcome == tiny.outcome
        assert abs(iso.e_w12 - tiny.e_w12) < 2e-6 and abs(iso.e_w23 - tiny.e_w23) < 2e-6
        E = iso.energy[:, 1]
        assert E[0] <= 1 + 1e-9 and np.all(np.diff(E) <= 1e-6), E
    assert iso.outcome == "FS" and iso.e_w12 > 0 and iso.e_w23 > 0


def test_three_body_first_rebound_matches_the_two_body_collision():
    """With the 2-3 film far away (x_0,2-3 = x_excess = 10 x_0,1-2, so ball 2 meets it long after
    the 1-2 rebound), the 1-2 film's first separation speed is the two-body kd2006 e_w of the pair
    with the reduced mass (tolerance: the integration tolerance and the restarts, 1e-4)."""
    case = LIB.case("hmu_cs_tk")
    from cradle.solvers.ehd.three_body import three_body_ehd_collision

    p12, _ = cradle.build_pairs(case, cradle.get_model("current"))
    m = case.particle_masses
    rad = (case.material.radius,) * 3
    L12 = p12.film.x0
    s = ThreeBodyEHDSettings(ehd=EHDSettings(n_radial=24, grid_stretch=3.0), max_time=8.0)
    v0 = 6.0 * p12.stokes_velocity
    r3 = three_body_ehd_collision(v0, m, rad, p12.viscosity, p12.theta, (L12, 10 * L12), (L12, 10 * L12), None, s)
    r2 = ehd_collision(v0, p12.reduced_mass, p12.reduced_radius, p12.viscosity, p12.theta, L12, S24)
    assert math.isfinite(r3.first_rebound_e12)
    assert r3.first_rebound_e12 == pytest.approx(r2.e_w, abs=1e-4)


def test_three_body_run_ends_soon_after_its_outcome_is_fixed():
    """lmu_ss_tk at St 2.45 (nominal alpha, default numerics): the 1-2 pair agglomerates while
    ball 3 leaves. The outcome (NC) is fixed at T ~ 1.4; checked once per time unit the run went
    on into the phase where the bound film's pressure is ~1e-11 at every node, the steps collapsed
    and it ended at max_nfev (flagged, counted FA). Checked every 0.25-0.4 time units it ends ok,
    NC, with a few thousand steps and e_w,2-3 between the neighbouring values 0.0154 (St 2.32)
    and 0.0991 (St 2.8)."""
    case = LIB.case("lmu_ss_tk")
    K = cradle.build_pairs(case, cradle.get_model("ehd-pv"))[0].stokes_velocity
    r = collide_case(case, [2.45 * K], pv.ViscosityLaw("barus", case.oil.pressure_viscosity))[0]
    assert r.status == "ok" and r.outcome == "NC", r.message
    assert 0.0154 < r.e_w23 < 0.0991 and r.e_w12 == 0.0
    assert r.n_steps < 10_000 and r.nfev < 50_000


def test_collide_and_cli_entry_points():
    r = cradle.collide(TB, "ehd-pv", [3.0], options=PiezoviscousSettings(ehd=S24))
    assert r.solver == "ehd-pv" and r.e_w.shape == (1,) and "log10_viscosity_rise" in r.diagnostics
    r3 = cradle.collide(LIB.case("hmu_cs_tk"), "ehd-pv", [0.5], options=PiezoviscousSettings(three_body=S3))
    assert r3.outcome_names[0] in ("FA", "NC", "RNC", "FS") and r3.solver_status[0] == 0
    out = subprocess.run(
        [
            sys.executable,
            "-m",
            "cradle",
            "collide",
            "--case",
            "tb_hmu_ss",
            "--model",
            "ehd-pv",
            "--velocity",
            "3",
            "--json",
        ],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert out.returncode == 0, out.stderr
    row = json.loads(out.stdout)[0]
    assert row["model"] == "ehd-pv" and row["status"] == "ok" and 0 < row["e_w"] < 1

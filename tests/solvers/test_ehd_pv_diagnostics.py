"""The film measures of the EHD models that converge under grid refinement (peak force, mean
contact pressure, central gap, frozen-film radius), the axis-cell peak pressure that does not, the
viscosity rise in log space, and the keys the command line prints for a film model."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy.integrate import quad

import cradle
from cradle.analysis.convergence import richardson
from cradle.cli import main
from cradle.physics import piezoviscosity as pv
from cradle.physics.models import build_two_body_pair
from cradle.solvers.ehd.collision import EHDSettings, contact_radius_squared, ehd_collision
from cradle.solvers.ehd.piezoviscous import ehd_pv_collision, log10_viscosity_rise

LIB = cradle.load_library()
TB = LIB.case("tb_hmu_ss")
PAIR = build_two_body_pair(TB, cradle.get_model("ehd-pv"))
ARGS = (PAIR.reduced_mass, PAIR.reduced_radius, PAIR.viscosity, PAIR.theta, PAIR.film.x0)
BARUS = pv.ViscosityLaw("barus", TB.oil.pressure_viscosity)  # 15 /GPa, the nominal (unverified) value


def test_contact_radius_is_exact_for_hertz():
    """a_c^2 = (5/2) int p r^3 dr / int p r dr returns a^2 for p = p0 sqrt(1 - r^2/a^2)."""
    a = 1.7e-4
    m1 = quad(lambda r: math.sqrt(1 - (r / a) ** 2) * r, 0, a)[0]
    m3 = quad(lambda r: math.sqrt(1 - (r / a) ** 2) * r**3, 0, a)[0]
    assert contact_radius_squared(m1, m3) == pytest.approx(a * a, rel=1e-10)
    assert math.isnan(contact_radius_squared(0.0, 1.0))


def test_viscosity_rise_in_log_space_never_overflows():
    """log10(mu/mu0) equals log10 of mu itself where mu is representable, and stays finite
    (Barus: alpha p / ln 10 exactly) at pressures where mu overflows to inf."""
    mu0 = TB.oil.viscosity
    for law in ("barus", "roelands"):
        L = pv.ViscosityLaw(law, 15e-9)
        for p in (1e6, 1e8, 1e9):
            direct = math.log10(float(pv.viscosity(L, p, mu0)) / mu0)
            assert log10_viscosity_rise(L, mu0, p) == pytest.approx(direct, rel=1e-10)
        with np.errstate(over="ignore"):
            assert not np.isfinite(float(pv.viscosity(L, 1e13, mu0))) or law == "roelands"
        rise = log10_viscosity_rise(L, mu0, 1e13)
        assert math.isfinite(rise) and rise > log10_viscosity_rise(L, mu0, 1e11) > 0
    assert log10_viscosity_rise(BARUS, mu0, 7e11) == pytest.approx(15e-9 * 7e11 / math.log(10), rel=1e-14)
    assert math.isnan(log10_viscosity_rise(BARUS, mu0, math.nan))


def test_peak_force_scale_from_the_momentum_balance():
    """kd2006 (no piezoviscosity: the film never freezes): the impulse of the reported film force
    over the resolved phase equals the change of momentum, m v0 (V_start - V_end), with the force
    2 pi p_scale a x0 int P R dR of the history; the frozen radius is 0."""
    v0 = 3.0 * PAIR.stokes_velocity
    r = ehd_collision(v0, *ARGS, settings=EHDSettings(n_radial=24, keep_history=True))
    h = r.history
    x0, a = PAIR.film.x0, PAIR.reduced_radius
    pscale = PAIR.viscosity * v0 * a / x0**2
    force_N = 2 * math.pi * pscale * a * x0 * h["force"]
    impulse = np.trapezoid(force_N, h["T"] * x0 / v0)
    assert impulse == pytest.approx(PAIR.reduced_mass * v0 * (h["V"][0] - h["V"][-1]), rel=2e-3)
    assert r.peak_force_N == pytest.approx(force_N.max(), rel=1e-12)
    assert r.frozen_radius_m == 0.0
    assert 0 < r.central_gap_m < x0 and r.mean_contact_pressure_Pa > 0


def test_grid_refinement_converges_the_reported_measures_not_the_axis_peak():
    """tb_hmu_ss at 0.7 m/s, Barus at 15 /GPa, 24 / 48 / 96 cells. Once the film centre freezes the
    axis cell holds a one-cell spike: the largest nodal pressure about doubles with each grid
    doubling (a grid diagnostic). e_w, the central gap, the mean contact pressure and the frozen
    radius converge: their differences shrink monotonically with an observed order above 1; the
    peak force converges too, more slowly (the spike carries a force of the axis cell's size)."""
    runs = [ehd_pv_collision(0.7, *ARGS, BARUS, settings=EHDSettings(n_radial=n)) for n in (24, 48, 96)]
    assert all(r.status == "ok" for r in runs)
    peaks = [r.peak_pressure_Pa for r in runs]
    assert 1.6 < peaks[1] / peaks[0] < 2.4 and 1.6 < peaks[2] / peaks[1] < 2.4
    for key in ("e_w", "central_gap_m", "mean_contact_pressure_Pa", "frozen_radius_m"):
        f = [getattr(r, key) for r in runs]
        d1, d2 = f[0] - f[1], f[1] - f[2]
        assert d1 * d2 > 0 and abs(d2) < 0.5 * abs(d1), (key, f)  # observed order > 1
        assert abs(d2) < 0.02 * abs(f[2]), (key, f)
        order = float(richardson(*f)["order"])
        assert order == pytest.approx(math.log2(d1 / d2), rel=1e-12)
    force = [r.peak_force_N for r in runs]
    assert (force[0] - force[1]) * (force[1] - force[2]) > 0 and abs(force[1] - force[2]) < abs(force[0] - force[1])
    assert abs(force[1] - force[2]) < 1e-3 * force[2]
    assert runs[2].frozen_radius_m > 0


def test_command_line_prints_the_keys_of_a_film_model(capsys):
    """ehd-pv, two-body: no p_gt and no rebound criterion (they do not apply), the status, the
    solver's message and the converged measures (valid JSON: non-finite values are null)."""
    rc = main(["collide", "--case", "tb_hmu_ss", "--model", "ehd-pv", "--velocity", "0.7", "--json"])
    row = json.loads(capsys.readouterr().out)[0]
    assert rc == 0 and row["status"] == "ok" and row["message"]
    assert "p_gt" not in row and "criterion" not in row
    for key in ("peak_force_N", "mean_contact_pressure_Pa", "central_gap_m", "frozen_radius_m", "log10_viscosity_rise"):
        assert row[key] is None or math.isfinite(row[key])
    assert row["frozen_radius_m"] > 0 and row["log10_viscosity_rise"] > 0
    rc = main(["collide", "--case", "tb_hmu_ss", "--model", "current", "--velocity", "0.7", "--json"])
    row = json.loads(capsys.readouterr().out)[0]
    assert "p_gt" in row and "criterion" in row and "message" not in row

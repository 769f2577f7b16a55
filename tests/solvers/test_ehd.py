"""Tests of the formal elastohydrodynamic solver (cradle.solvers.ehd.collision, model kd2006).

Every tolerance below is justified next to its assertion by a measured discretisation error
or an analytic bound; the runs use coarse grids where the quantity tested allows it so that
the whole file stays well under a minute on two cores.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq
from scipy.special import ellipkm1

from cradle.solvers.ehd.collision import EHDSettings, ehd_collision
from cradle.solvers.ehd.deformation import deformation_matrix, half_space_deflection, radial_grid
from cradle.solvers.ehd.scales import ehd_epsilon, ehd_stokes, ehd_theta, rigid_layer_integral

# case tb_hmu_ss of Figure 7(a): stainless steel, 12000 cP, x0 = 294 um
E_SS, NU_SS, RHO_SS, A_SS = 1.93e11, 0.35, 8030.0, 12.7e-3
MU_SS, X0_SS = 12.0, 294e-6
M_SS = RHO_SS * 4.0 / 3.0 * math.pi * A_SS**3
SS = dict(
    reduced_mass_kg=M_SS / 2,
    reduced_radius_m=A_SS / 2,
    viscosity_Pa_s=MU_SS,
    theta_per_Pa=ehd_theta(E_SS, NU_SS),
    x0_m=X0_SS,
)
K_SS = 6 * math.pi * MU_SS * (A_SS / 2) ** 2 / (M_SS / 2)  # v0 = St * K


def v_for(St: float, case=SS) -> float:
    return St * 6 * math.pi * case["viscosity_Pa_s"] * case["reduced_radius_m"] ** 2 / case["reduced_mass_kg"]


# ---------------------------------------------------------------------------------------------
# groups and the deformation operator
# ---------------------------------------------------------------------------------------------


def test_dimensionless_groups():
    v0, m, a, mu, th, x0 = 0.7, 0.03, 6e-3, 5.0, 3e-12, 2e-4
    assert ehd_stokes(v0, m, a, mu) == pytest.approx(m * v0 / (6 * math.pi * mu * a**2), rel=1e-15)
    assert ehd_epsilon(v0, a, mu, th, x0) == pytest.approx(4 * th * mu * v0 * a**1.5 / x0**2.5, rel=1e-15)
    # like spheres: theta = 2 (1 - nu^2) / (pi E) (eq. 13 with the E^2 erratum corrected)
    assert ehd_theta(2e11, 0.3) == pytest.approx(2 * (1 - 0.09) / (math.pi * 2e11), rel=1e-15)
    assert ehd_theta(2e11, 0.3, 1e11, 0.2) == pytest.approx(0.91 / (math.pi * 2e11) + 0.96 / (math.pi * 1e11))


def test_deformation_matrix_matches_adaptive_quadrature():
    """The cell-by-cell rule (Gauss-Legendre + product integration of the log) against scipy
    quad on each cell, for the same piecewise-linear pressure: agreement to 1e-6 relative is
    the quadrature error alone (no interpolation error enters)."""
    n = 16
    xi = radial_grid(n, 3.0)
    M = deformation_matrix(n, 3.0)
    p = (1 - xi**2) ** 2 * np.cos(3 * xi)

    def kern(r, s):
        if r == 0.0:
            return math.pi / 2
        m1 = ((r - s) / (r + s)) ** 2
        return s / (r + s) * float(ellipkm1(m1)) if m1 > 0 else 0.0

    ref = np.array(
        [
            sum(
                quad(
                    lambda s: np.interp(s, xi, p) * kern(r, s), xi[c], xi[c + 1], limit=200, epsabs=1e-15, epsrel=1e-13
                )[0]
                for c in range(n)
            )
            for r in xi
        ]
    )
    assert np.max(np.abs(M @ p - ref)) < 1e-6 * np.max(np.abs(ref))


def test_hertz_pressure_deflection():
    """Johnson (1985) eq. 3.41: p = p0 sqrt(1 - r^2/c^2) on each half-space gives
    u = (1-nu^2) pi p0 (2c^2 - r^2) / (4 c E) for r <= c, so the sum of both surfaces is
    w = theta pi^2 p0 (2c^2 - r^2) / (4 c). The sqrt edge limits piecewise-linear accuracy to
    O(h^1.5): 0.3% on 128 cells, asserted at 0.5%."""
    c, p0, theta = 2e-4, 1e9, 3e-12
    xi = radial_grid(128, 0.0)
    r = xi * c
    p = p0 * np.sqrt(np.clip(1 - xi**2, 0, None))
    w = half_space_deflection(r, p, theta)
    exact = theta * math.pi**2 * p0 * (2 * c**2 - r**2) / (4 * c)
    assert np.max(np.abs(w - exact)) < 5e-3 * exact.max()


def test_centre_deflection_of_rigid_pressure():
    """w(0) = 4 theta (pi/2) int p ds = 2 pi theta int_0^inf p ds; for p = 3 mu a v / h^2,
    h = x + r^2/(2a): int p ds = 3 mu a v sqrt(2 a x) pi / (4 x^2), so
    w(0) = (3 sqrt2 pi^2 / 2) theta mu a^1.5 v x^-1.5. The pressure is truncated at r = 60
    sqrt(a x) (missing tail 2e-6 of the integral) on a stretched grid."""
    a, mu, v, x, theta = 6.35e-3, 12.0, 1.0, 5e-6, 2.9e-12
    L = 60 * math.sqrt(a * x)
    r = radial_grid(400, 6.0) * L
    p = 3 * mu * a * v / (x + r**2 / (2 * a)) ** 2
    w = half_space_deflection(r, p, theta)
    w0 = 1.5 * math.sqrt(2) * math.pi**2 * theta * mu * a**1.5 * v * x**-1.5
    assert w[0] == pytest.approx(w0, rel=2e-4)
    # identity with the discrete integral (axis row) and continuity of the general kernel at r -> 0
    assert w[0] == pytest.approx(2 * math.pi * theta * np.trapezoid(p, r), rel=1e-12)
    assert w[1] == pytest.approx(w[0], rel=1e-3)


# ---------------------------------------------------------------------------------------------
# rigid limit
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("n,tol", [(32, 1e-2), (48, 5e-3)])
def test_rigid_limit_force(n, tol):
    """eps -> 0 (theta = 1e-18/Pa, eps ~ 1e-11): the force from the computed pressure field
    follows 6 pi mu a^2 v / x (1 - x/x0)^2, the rigid finite-layer law (eq. 4), over the whole
    approach. Measured worst ratio 0.9951 (32 cells), 0.9978 (48 cells): second order in the
    cell size, hence the tolerances. The stall gap agrees with the closed form I(x*, x0) = St."""
    a, mu, x0, m = 6.35e-3, 12.0, 294e-6, 0.0344
    v0 = 1.0
    r = ehd_collision(v0, m, a, mu, 1e-18, x0, EHDSettings(n_radial=n, keep_history=True))
    assert r.status == "ok" and r.agglomerated and r.epsilon < 1e-10
    h = r.history
    x, v = h["X"] * x0, h["V"] * v0
    F = 2 * math.pi * mu * v0 * a**2 / x0 * h["force"]  # dimensional force from int P R dR
    sel = (x > 0.02 * x0) & (x < 0.95 * x0) & (v > 1e-3 * v0)
    assert sel.sum() > 20
    F_rigid = 6 * math.pi * mu * a**2 * v[sel] / x[sel] * (1 - x[sel] / x0) ** 2
    ratio = F[sel] / F_rigid
    assert np.all(np.abs(ratio - 1) < tol), (ratio.min(), ratio.max())
    x_star = brentq(lambda X: rigid_layer_integral(X) - r.stokes, 1e-12, 0.999) * x0
    assert r.x_turn_m == pytest.approx(x_star, rel=2 * tol) or h["X"][-1] * x0 == pytest.approx(x_star, rel=2 * tol)


# ---------------------------------------------------------------------------------------------
# collisions: convergence, critical Stokes number, stiffness
# ---------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def grid_study():
    St = 4.0
    return {n: ehd_collision(v_for(St), **SS, settings=EHDSettings(n_radial=n)) for n in (32, 48, 64)}


def test_grid_convergence(grid_study):
    """tb_hmu_ss at St = 4: e_w changes by < 1e-3 between the two finest grids (48 -> 64 cells,
    measured 2.4e-4) and the change shrinks with refinement."""
    e = {n: r.e_w for n, r in grid_study.items()}
    assert all(r.status == "ok" and not r.agglomerated for r in grid_study.values())
    assert abs(e[48] - e[64]) < 1e-3
    assert abs(e[48] - e[64]) < abs(e[32] - e[48])
    for r in grid_study.values():
        assert 0 < r.e_w < 1  # energy: the film only dissipates
        assert r.min_gap_m > 0 and r.max_deformation_m > 0 and r.peak_pressure_Pa > 0


def test_radau_and_bdf_agree(grid_study):
    """The default BDF and Radau IIA integrate the same semi-discretisation to the same e_w
    (measured difference < 1e-6 at rtol 1e-6)."""
    r = ehd_collision(v_for(4.0), **SS, settings=EHDSettings(n_radial=48, method="Radau"))
    assert r.status == "ok"
    assert abs(r.e_w - grid_study[48].e_w) < 1e-5


def test_entry_depth_convergence(grid_study):
    """Finite layer: the domain is the physical wetted disc (meniscus radius), so the numerical
    'domain' parameter is the closed-form rigid entry depth. Halving it changes e_w by < 1e-3."""
    r = ehd_collision(v_for(4.0), **SS, settings=EHDSettings(n_radial=48, start_depth=0.02))
    assert abs(r.e_w - grid_study[48].e_w) < 1e-3


def test_immersed_domain_convergence():
    """Immersed spheres (DSH 1986 setting): the truncated far field converges algebraically in
    the domain radius (rigid-force correction ~ 4 X/R^2): the change from R = 6 to 10 is below
    1e-2 (measured 5.4e-3 at 32 cells; the far-field error shrinks like 1/R^2)."""
    s6 = EHDSettings(n_radial=32, layer="immersed", domain_radius=6.0, grid_stretch=3.5)
    s10 = EHDSettings(n_radial=32, layer="immersed", domain_radius=10.0, grid_stretch=4.0)
    r6 = ehd_collision(v_for(10.0), **SS, settings=s6)
    r10 = ehd_collision(v_for(10.0), **SS, settings=s10)
    assert r6.status == r10.status == "ok"
    assert abs(r6.e_w - r10.e_w) < 1e-2


def _st_c(theta_factor: float, lo: float, hi: float, n: int = 24, iters: int = 6) -> float:
    case = dict(SS, theta_per_Pa=SS["theta_per_Pa"] * theta_factor)
    s = EHDSettings(n_radial=n)
    out = lambda St: ehd_collision(v_for(St, case), **case, settings=s)  # noqa: E731
    assert out(lo).agglomerated and not out(hi).agglomerated
    for _ in range(iters):
        mid = 0.5 * (lo + hi)
        if out(mid).agglomerated:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def test_critical_stokes_and_its_trend_with_eps():
    """e_w = 0 below a critical St and rises above it; a softer solid (theta x 8, so eps x 8 at
    every St) has the smaller St_c (Davis, Serayssol & Hinch 1986: St_c falls as eps grows)."""
    s = EHDSettings(n_radial=24)
    e = [ehd_collision(v_for(St), **SS, settings=s) for St in (1.5, 3.0, 6.0, 12.0)]
    assert e[0].agglomerated and e[0].e_w == 0.0 and e[0].status == "ok"
    ew = [r.e_w for r in e[1:]]
    assert 0 < ew[0] < ew[1] < ew[2] < 1
    st_stiff = _st_c(1.0, 1.5, 3.0)
    st_soft = _st_c(8.0, 1.0, 3.0)
    assert 2.0 < st_stiff < 2.6  # measured 2.26 at 24 cells
    # measured 1.49 for theta x 8
    assert st_soft < st_stiff - 0.1


@pytest.mark.filterwarnings("ignore::RuntimeWarning")  # RK45 overflows on its way to the budget
def test_explicit_stepper_is_impractical():
    """Same semi-discretisation, same tolerances: RK45 is limited by the stiffness
    (eigenvalues ~ H^3 / (12 eps dxi^3)), not by accuracy. Given 30 times the right-hand-side
    evaluations that Radau needs for the whole collision it still has not finished."""
    St = 2.0
    imp = ehd_collision(v_for(St), **SS, settings=EHDSettings(n_radial=24, method="Radau"))
    assert imp.status == "ok"
    budget = 30 * imp.nfev
    exp = ehd_collision(v_for(St), **SS, settings=EHDSettings(n_radial=24, method="RK45", max_nfev=budget))
    # measured: Radau 2362 evaluations; RK45 exhausts 70860 with its iterates overflowing
    assert exp.status in ("nfev_limit", "solver_failed"), exp.message
    assert exp.agglomerated and exp.e_w == 0.0 and exp.message


def test_scaling_invariance():
    """Only St and eps matter: doubling viscosity and x0 while keeping St and eps fixed (by
    adjusting mass and theta) reproduces e_w to integrator tolerance."""
    s = EHDSettings(n_radial=24)
    r1 = ehd_collision(v_for(6.0), **SS, settings=s)
    mu2, x02 = 2 * SS["viscosity_Pa_s"], 2 * SS["x0_m"]
    m2 = SS["reduced_mass_kg"] * 2  # St ~ m / mu at fixed v0 and a
    th2 = SS["theta_per_Pa"] / 2 * 2**2.5  # eps ~ theta mu / x0^2.5
    case2 = dict(SS, viscosity_Pa_s=mu2, x0_m=x02, reduced_mass_kg=m2, theta_per_Pa=th2)
    r2 = ehd_collision(v_for(6.0), **case2, settings=s)
    assert r2.stokes == pytest.approx(r1.stokes) and r2.epsilon == pytest.approx(r1.epsilon)
    assert r2.e_w == pytest.approx(r1.e_w, abs=1e-5)
    assert r2.min_gap_m == pytest.approx(2 * r1.min_gap_m, rel=1e-4)


def test_suction_only_resists():
    """With the film able to hold 1 atm of tension before cavitating, the rebound can only be
    slower than with no suction (the default kd2006 reading)."""
    s0 = EHDSettings(n_radial=24)
    s1 = EHDSettings(n_radial=24, cavitation_gauge_pressure_Pa=-1.0e5)
    r0 = ehd_collision(v_for(8.0), **SS, settings=s0)
    r1 = ehd_collision(v_for(8.0), **SS, settings=s1)
    assert r0.status == "ok" and r1.status in ("ok", "time_limit")
    assert r1.e_w <= r0.e_w


def test_failures_are_reported_not_hidden():
    v = v_for(6.0)
    r = ehd_collision(v, **SS, settings=EHDSettings(n_radial=16, max_nfev=50))
    assert r.status == "nfev_limit" and r.e_w == 0.0 and r.agglomerated and r.message
    r = ehd_collision(v, **SS, settings=EHDSettings(n_radial=16, max_time=0.5))
    assert r.status == "time_limit" and r.e_w == 0.0 and r.agglomerated and "max_time" in r.message
    r = ehd_collision(v, **SS, settings=EHDSettings(n_radial=16, min_gap_floor=0.5))
    assert r.status == "film_collapse" and r.e_w == 0.0


@pytest.mark.parametrize(
    "kw",
    [
        dict(n_radial=2),
        dict(rtol=0),
        dict(layer="dry"),
        dict(start_depth=0.7),
        dict(cavitation_gauge_pressure_Pa=1e5),
        dict(max_time=-1),
    ],
)
def test_bad_settings_name_the_field(kw):
    name = next(iter(kw))
    with pytest.raises(ValueError, match=name):
        EHDSettings(**kw)


def test_bad_inputs():
    with pytest.raises(ValueError, match="viscosity_Pa_s"):
        ehd_collision(1.0, SS["reduced_mass_kg"], SS["reduced_radius_m"], -1.0, SS["theta_per_Pa"], SS["x0_m"])
    with pytest.raises(ValueError, match="x0_m"):
        ehd_collision(1.0, SS["reduced_mass_kg"], SS["reduced_radius_m"], 1.0, SS["theta_per_Pa"], float("nan"))

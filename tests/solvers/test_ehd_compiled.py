"""The compiled EHD path (cradle.solvers.ehd.films) against independent references.

* the compiled BDF against scipy's BDF integrating the same semi-discrete system;
* e_w against values computed by the former pure-numpy implementation (docs/ehd.md table);
* the analytic Jacobian against finite differences of the right-hand side;
* the reduced pressure Q(P) of the viscosity laws against quadrature of the fluidity.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

from cradle.solvers.ehd import films as kf
from cradle.solvers.ehd.collision import EHDSettings, FilmSystem, ehd_collision
from cradle.solvers.ehd.scales import ehd_theta

E_SS, NU_SS, RHO_SS, A_SS, MU_SS, X0_SS = 1.93e11, 0.35, 8030.0, 12.7e-3, 12.0, 294e-6
E_CS, NU_CS, RHO_CS, MU_CS, X0_CS = 2.03e11, 0.28, 7830.0, 5.12, 180e-6


def _case(E, nu, rho, mu, x0):
    m = rho * 4.0 / 3.0 * math.pi * A_SS**3
    return dict(
        reduced_mass_kg=m / 2, reduced_radius_m=A_SS / 2, viscosity_Pa_s=mu, theta_per_Pa=ehd_theta(E, nu), x0_m=x0
    )


SS = _case(E_SS, NU_SS, RHO_SS, MU_SS, X0_SS)
CS = _case(E_CS, NU_CS, RHO_CS, MU_CS, X0_CS)


def v_for(St, case):
    return St * 6 * math.pi * case["viscosity_Pa_s"] * case["reduced_radius_m"] ** 2 / case["reduced_mass_kg"]


def test_compiled_bdf_matches_scipy_bdf_on_the_same_system():
    """Same algorithm (a port of scipy's BDF and its event location): the two integrations of one
    system agree to the integration tolerance (measured 1e-9 .. 1e-7 at rtol 1e-6)."""
    for St in (2.5, 8.0):
        a = ehd_collision(v_for(St, SS), **SS, settings=EHDSettings(n_radial=24))
        b = ehd_collision(v_for(St, SS), **SS, settings=EHDSettings(n_radial=24, method="BDF"))
        assert a.status == b.status == "ok"
        assert a.agglomerated == b.agglomerated
        assert abs(a.e_w - b.e_w) < 2e-6, (St, a.e_w, b.e_w)
        assert a.min_gap_m == pytest.approx(b.min_gap_m, rel=1e-4)


@pytest.mark.parametrize("case,St,ref", [(SS, 6.0, 0.399299), (CS, 3.0, 0.035781), (SS, 15.0, 0.706844)])
def test_matches_the_former_numpy_implementation(case, St, ref):
    """e_w at the default grid and tolerances, against the six-digit values of docs/ehd.md that the
    former solve_ivp/numpy implementation produced: agreement within rounding (5e-7) plus the
    integration tolerance (1e-6)."""
    r = ehd_collision(v_for(St, case), **case)
    assert r.status == "ok"
    assert abs(r.e_w - ref) < 1.5e-6, r.e_w


def _fd_jacobian(sysm, y, h=1e-7):
    f0 = sysm.rhs(0.0, y)
    J = np.empty((y.size, y.size))
    for k in range(y.size):
        dk = h * max(abs(y[k]), 1e-3)
        y2 = y.copy()
        y2[k] += dk
        J[:, k] = (sysm.rhs(0.0, y2) - f0) / dk
    return J


@pytest.mark.parametrize("V,visc", [(0.8, (0, 0.0, 0.0, 0.0)), (-0.3, (0, 0.0, 0.0, 0.0)), (0.8, (1, 0.05, 0.0, 0.0))])
def test_analytic_jacobian_matches_finite_differences(V, visc):
    """A loaded film (V > 0) and a separating, partly cavitated one (V < 0, negative Z at the rim),
    isoviscous and Barus: the analytic Z and V columns agree with one-sided differences of the
    compiled right-hand side to 1e-4 of the Jacobian's scale (difference truncation error)."""
    s = EHDSettings(n_radial=16)
    sysm = FilmSystem(5.0, 1e-3, 0.0, s, visc)
    n = sysm.n
    X = 0.3
    Rw = sysm.rw(X)
    H0 = sysm.H0(X, Rw)
    P = 3.0 * abs(V) * (1.0 / H0[:n] ** 2 - 1.0)
    Z = Rw * (sysm.Mnn @ P)
    if V < 0:
        Z[n // 2 :] *= -0.5  # outer nodes cavitate
    y = np.concatenate((Z, [X, V]))
    sysm._parts(y)  # settle the cavitation set
    Ja = sysm.jac(0.0, y)
    Jn = _fd_jacobian(sysm, y)
    scale = np.abs(Ja).max()
    assert np.max(np.abs(Ja - Jn)) < 1e-4 * scale, np.max(np.abs(Ja - Jn)) / scale


def test_reduced_pressure_of_barus_and_roelands():
    """Q(P) = int_0^P mu0/mu ds: closed form for Barus, and for Roelands the incomplete-gamma
    evaluation against adaptive quadrature of the fluidity; dQ/dP is the fluidity."""
    # Barus, alpha* = 0.3: Q = (1 - exp(-0.3 P)) / 0.3
    for P in (1e-9, 0.5, 3.0, 40.0, 400.0):
        q, fl = kf.reduced_pressure(P, kf.VISC_BARUS, 0.3, 0.0, 0.0)
        assert q == pytest.approx(-math.expm1(-0.3 * P) / 0.3, rel=1e-14)
        assert fl == pytest.approx(math.exp(-0.3 * P), rel=1e-14)
    # Roelands for mu0 = 12 Pa s, alpha = 2e-8 /Pa, pressure scale 2e5 Pa
    mu0, alpha, pscale, p_r = 12.0, 2e-8, 2e5, 1.96e8
    Cr = math.log(mu0) + 9.67
    Zr = alpha * p_r / Cr
    pr = p_r / pscale

    def fluidity(P):
        return math.exp(-Cr * ((1 + P / pr) ** Zr - 1))

    for P in (1e-3, 10.0, 500.0, 5e3, 5e4, 5e5):
        q, fl = kf.reduced_pressure(P, kf.VISC_ROELANDS, Cr, Zr, pr)
        ref = quad(fluidity, 0.0, P, limit=400, epsrel=1e-13, epsabs=0.0)[0]
        assert q == pytest.approx(ref, rel=1e-9), P
        assert fl == pytest.approx(fluidity(P), rel=1e-13)
    # low-pressure agreement of the two laws (Z chosen so that the initial slopes match)
    P = 1.0
    qb = kf.reduced_pressure(P, kf.VISC_BARUS, alpha * pscale, 0.0, 0.0)[0]
    qr = kf.reduced_pressure(P, kf.VISC_ROELANDS, Cr, Zr, pr)[0]
    assert qr == pytest.approx(qb, rel=1e-5)


@pytest.mark.parametrize("nblk,n,m", [(2, 48, 5), (3, 7, 4), (2, 5, 1), (1, 6, 2)])
def test_bordered_factorisation_solves_block_bordered_systems(nblk, n, m):
    """kf.bordered_factor / bordered_solve (the three-body iteration matrix: one dense block per
    film, bordered by the gaps and body speeds) against numpy's dense solve, on random matrices
    with that structure whose blocks are not diagonally dominant (so rows are swapped), and with
    the first block the identity (a film in its rigid zone); residual at rounding level."""
    rng = np.random.default_rng(7 + nblk + n + m)
    N = nblk * n + m
    for trial in range(10):
        A = np.zeros((N, N))
        for b in range(nblk):
            A[b * n : (b + 1) * n, b * n : (b + 1) * n] = rng.normal(size=(n, n))
        if trial == 0:
            A[:n, :n] = np.eye(n)
        A[nblk * n :, :] = 10.0 * rng.normal(size=(m, N))
        A[:, nblk * n :] = rng.normal(size=(N, m))
        x = rng.normal(size=N)
        rhs = A @ x
        F = A.copy()
        piv = np.empty(N, np.int64)
        LT = np.empty((N, N))
        kf.bordered_factor(F, piv, nblk, n, LT)
        sol = kf.bordered_solve(F, LT, piv, nblk, n, rhs)
        assert np.allclose(sol, np.linalg.solve(A, rhs), rtol=0, atol=1e-11 * np.linalg.cond(A) * np.abs(x).max())
        assert np.abs(A @ sol - rhs).max() < 1e-12 * np.abs(A).max() * np.abs(sol).max() * N


def test_column_sweep_adds_in_the_order_of_a_row_dot_product():
    """The film products run as column sweeps over transposed operators (they vectorise); each
    entry must still add its terms in the order of a row dot product, so the results are the
    same to the last bit as the row-by-row loops (plain Python floats here, one rounding per
    operation, the same order)."""
    from cradle.solvers.ehd.films.film import _sweep

    rng = np.random.default_rng(3)
    for m, k in ((49, 48), (48, 48), (7, 5)):
        A = rng.normal(size=(m, k)) * 10.0 ** rng.integers(-8, 8, size=(m, k))
        x = rng.normal(size=k)
        start = rng.normal(size=m)
        out = start.copy()
        _sweep(np.ascontiguousarray(A.T), x, out, np.int64(m))
        for i in range(m):
            acc = float(start[i])
            for j in range(k):
                acc += float(A[i, j]) * float(x[j])
            assert out[i] == acc, (m, k, i)


def test_the_events_of_a_point_share_its_film_measures_without_changing_them():
    """The integrator solves each film's pressure once per accepted point and lets the events and
    the history row read those measures (event_at_point); every event must equal its value
    from a pressure solve of its own (event_value) exactly, in the approach (no cavitation) and
    in the exit (cavitated film)."""
    from cradle.solvers.ehd.films.events import event_at_point

    St = 6.0
    v = v_for(St, SS)
    r = ehd_collision(v, **SS, settings=EHDSettings(keep_history=True))
    assert r.status == "ok"
    sysm = FilmSystem(r.stokes, r.epsilon, 0.0, EHDSettings())
    n = sysm.n
    X_s = 0.99
    Rw = sysm.rw(X_s)
    H0 = sysm.H0(X_s, Rw)
    V_s = 0.99
    y0 = np.concatenate((Rw * (sysm.Mnn @ (3.0 * V_s * (1.0 / H0[:n] ** 2 - 1.0))), [X_s, V_s]))
    kinds, films, levels, dirs, aux = sysm.events(X_s, 1e-3, True)
    states = []
    for T_end in (0.5, 50.0):
        st, T, y, *_ = kf.bdf_integrate(sysm.sys, 0.0, y0.copy(), T_end, 1e-6, 1e-8, kinds, films, levels, dirs, aux)
        states.append((y, int(kf.cavitation_sets(sysm.sys).sum())))
    assert states[0][1] == 0 and states[1][1] > 0  # one point without, one with cavitation
    for y, _ in states:
        meas = np.empty((1, kf.N_FILM_MEASURES))
        have = np.zeros(1, np.int64)
        for kind in (kf.EV_COLLAPSE, kf.EV_SPENT2, kf.EV_FREE, kf.EV_GAP_UP, kf.EV_ENERGY):
            shared = event_at_point(sysm.sys, y, kind, 0, 0.01, aux, meas, have)
            alone = kf.event_value(sysm.sys, y, kind, 0, 0.01, aux)
            assert shared == alone, kind
        assert have[0] == 1
        m = np.empty(kf.N_FILM_MEASURES)
        assert kf.film_measures(sysm.sys, 0, y, m)
        assert np.array_equal(m, meas[0])

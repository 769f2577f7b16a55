"""Compiled semi-discrete elastohydrodynamic films (numba): pressure, right-hand side, Jacobian.

One or more lubricated contacts ("films") between rigid-body masses, each film a method-of-lines
discretisation of the axisymmetric Reynolds equation coupled to the half-space deflection, in
the scaled variables of :mod:`cradle.solvers.ehd.collision` (docs/ehd.md): per film f the state is
Z_f = (Phi - H0)/eps_f on the n radial nodes and the gap X_f; after the films come the body
speeds V_b. Film f approaches at V_f = sum_b A[f, b] V_b, and body b feels
dV_b/dT = -sum_f C[b, f] F_f with F_f = int P R dR of film f. Each film runs on its own clock
factor lam_f = (time unit) / (x0_f / v0), so that films of different thickness share one time.

Viscosity enters through the reduced pressure Q(P) = int_0^P mu0/mu(s) ds: the discrete flux
between nodes i and i+1 is g_f (Q_{i+1} - Q_i), which is exact for the integrated fluidity of the
segment whatever the pressure-viscosity law (isoviscous: Q = P; Barus and Roelands in
:mod:`cradle.physics.piezoviscosity`, whose formulas are mirrored in ``reduced_pressure``).

Film modes: 1 = resolved (the PDE above); 0 = rigid entry/exit zone of the finite layer, where
the film exerts the rigid finite-layer force 3 V (1 - X)^2 / X (eq. 4 scaled) while approaching
and nothing while separating, and its Z is frozen.

Everything here is compiled with ``cache=True``; the system is a tuple of arrays
(:func:`make_system`), so that one compiled integrator (:func:`bdf_integrate`) serves every model
without first-class functions (which numba cannot cache).

Modules, one idea each: ``layout`` (the system's buffers and their accessors), ``linalg`` (dense
loops), ``viscosity`` (reduced pressure), ``film`` (complementarity pressure and one film's
fields), ``equations`` (right-hand side and Jacobian), ``events`` (diagnostics and event
functions), ``bdf`` (the integrator). Their compiled functions call each other, so the package
is one kernel group of :mod:`cradle.solvers.compiled.cache`: an edit to any of its files
refreshes numba's disk cache of all of them. None of them is a C callback, so numba builds no
C-callable wrapper for them (``no_cfunc_wrapper=True``).
"""

from cradle.solvers.compiled import linalg as _shared_linalg
from cradle.solvers.compiled import roots as _shared_roots
from cradle.solvers.compiled.cache import package_group

# before the modules below are imported: their decorators choose the cache locator
KERNEL_FILES = package_group(__file__, depends_on=(_shared_linalg.__file__, _shared_roots.__file__))

from cradle.solvers.compiled.linalg import lu_factor, lu_solve
from cradle.solvers.ehd.films.bdf import (
    EPS,
    MAX_FACTOR,
    MAX_ORDER,
    MIN_FACTOR,
    NEWTON_MAXITER,
    ST_DONE,
    ST_EVENT,
    ST_LCP,
    ST_NFEV,
    ST_NONFINITE,
    ST_SMALL_STEP,
    bdf_integrate,
)
from cradle.solvers.ehd.films.equations import (
    jac_into,
    rhs_into,
)
from cradle.solvers.ehd.films.events import (
    event_value,
    film_measures,
)
from cradle.solvers.ehd.films.film import (
    film_rw,
    film_speed,
    film_state,
    rigid_force,
)
from cradle.solvers.ehd.films.layout import (
    C_LCP_FAIL,
    C_NFEV,
    C_NONFINITE,
    CACHE_SLOTS,
    EV_COLLAPSE,
    EV_ENERGY,
    EV_FREE,
    EV_GAP_DOWN,
    EV_GAP_UP,
    EV_SPEED_DOWN,
    EV_SPEED_UP,
    EV_SPENT2,
    F_EPS,
    F_FLOOR,
    F_LAM,
    F_PC,
    F_RDOM,
    F_VA,
    F_VB,
    F_VC,
    F_VISC,
    I_FINITE,
    I_MAXNFEV,
    I_N,
    I_NB,
    I_NF,
    LN_FROZEN_VISCOSITY_RATIO,
    N_CNT,
    N_FILM_MEASURES,
    N_FPAR,
    N_HEAD,
    O_A,
    O_AREA,
    O_C,
    O_CAV,
    O_CCPL,
    O_CINV,
    O_CKEY,
    O_CNEXT,
    O_CNT,
    O_CNW,
    O_DXI,
    O_FPAR,
    O_M,
    O_MASS,
    O_MINV,
    O_MNN,
    O_MODE,
    O_QW,
    O_XI,
    O_XIF,
    VISC_BARUS,
    VISC_ISO,
    VISC_ROELANDS,
    cavitation_sets,
    counters,
    make_system,
    modes,
)
from cradle.solvers.ehd.films.linalg import (
    bordered_factor,
    bordered_solve,
    dot,
    vecmat,
)
from cradle.solvers.ehd.films.viscosity import (
    log_viscosity_ratio,
    reduced_pressure,
)

__all__ = [
    "CACHE_SLOTS",
    "C_LCP_FAIL",
    "C_NFEV",
    "C_NONFINITE",
    "EPS",
    "EV_COLLAPSE",
    "EV_ENERGY",
    "EV_FREE",
    "EV_GAP_DOWN",
    "EV_GAP_UP",
    "EV_SPEED_DOWN",
    "EV_SPEED_UP",
    "EV_SPENT2",
    "F_EPS",
    "F_FLOOR",
    "F_LAM",
    "F_PC",
    "F_RDOM",
    "F_VA",
    "F_VB",
    "F_VC",
    "F_VISC",
    "I_FINITE",
    "I_MAXNFEV",
    "I_N",
    "I_NB",
    "I_NF",
    "KERNEL_FILES",
    "MAX_FACTOR",
    "MAX_ORDER",
    "MIN_FACTOR",
    "NEWTON_MAXITER",
    "N_CNT",
    "N_FPAR",
    "N_HEAD",
    "O_A",
    "O_AREA",
    "O_C",
    "O_CAV",
    "O_CCPL",
    "O_CINV",
    "O_CKEY",
    "O_CNEXT",
    "O_CNT",
    "O_CNW",
    "O_DXI",
    "O_FPAR",
    "O_M",
    "O_MASS",
    "O_MINV",
    "O_MNN",
    "O_MODE",
    "O_QW",
    "O_XI",
    "O_XIF",
    "ST_DONE",
    "ST_EVENT",
    "ST_LCP",
    "ST_NFEV",
    "ST_NONFINITE",
    "ST_SMALL_STEP",
    "VISC_BARUS",
    "VISC_ISO",
    "VISC_ROELANDS",
    "bdf_integrate",
    "bordered_factor",
    "bordered_solve",
    "cavitation_sets",
    "counters",
    "dot",
    "event_value",
    "film_measures",
    "LN_FROZEN_VISCOSITY_RATIO",
    "N_FILM_MEASURES",
    "log_viscosity_ratio",
    "film_rw",
    "film_speed",
    "film_state",
    "jac_into",
    "lu_factor",
    "lu_solve",
    "make_system",
    "modes",
    "reduced_pressure",
    "rhs_into",
    "rigid_force",
    "vecmat",
]

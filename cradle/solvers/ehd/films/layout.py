"""Layout of the compiled film system: parameter rows, counters, event kinds, the flat buffers of
the system tuple and their compiled accessors.
"""

from __future__ import annotations

import numpy as np
from numba import njit

# ---- layout of the per-film parameter rows (fpar[f, k]) ------------------------------------
F_EPS, F_LAM, F_PC, F_RDOM, F_VISC, F_VA, F_VB, F_VC, F_FLOOR = range(9)
N_FPAR = 9
VISC_ISO, VISC_BARUS, VISC_ROELANDS = 0, 1, 2

# ---- per-film measures (film_measures, one history column each) -----------------------------
#: int P R dR, max P, min H, max eps*Wd, int P W R dR / eps, H on the axis, frozen radius
#: (R where ln(mu/mu0) falls through LN_FROZEN_VISCOSITY_RATIO, 0 if nowhere), int P R^3 dR
N_FILM_MEASURES = 8
#: a film is "frozen" where its viscosity exceeds 1000 mu0: it drains 1000 times slower than the
#: isoviscous film, on the collision's time scale not at all
LN_FROZEN_VISCOSITY_RATIO = 6.907755278982137  # ln 1000

# ---- counters (cnt[k]) ---------------------------------------------------------------------
C_NFEV, C_LCP_FAIL, C_NONFINITE = range(3)

# ---- event kinds -----------------------------------------------------------------------------
EV_GAP_UP = 0  # X_f - level, rising (film leaves through X = level)
EV_GAP_DOWN = 1  # X_f - level, falling (film enters the resolved zone)
EV_COLLAPSE = 2  # min H_f - floor, falling
EV_FREE = 3  # separating with the whole film cavitated: max P_f - level, falling
EV_SPENT2 = 4  # two-body energy bound V^2 + eps/(3 St) int P W R dR - level, falling
EV_SPEED_UP = 5  # V_f - level, rising (used for turning points)
EV_SPEED_DOWN = 6  # V_f - level, falling
EV_ENERGY = 7  # total mechanical energy (kinetic + elastic, see energy()) - level, falling

CACHE_SLOTS = 16

# ---- the system: three flat buffers (float, int, uint8) and offsets in the int header -------
# (a tuple of a few flat arrays keeps numba's compile time low; a namedtuple of twenty arrays
# made every call site carry ~150 scalars and the compile take minutes)
I_N, I_NF, I_NB, I_FINITE, I_MAXNFEV = range(5)
(
    O_XI,
    O_M,
    O_MNN,
    O_MINV,
    O_DXI,
    O_XIF,
    O_AREA,
    O_QW,
    O_FPAR,
    O_A,
    O_C,
    O_MASS,
    O_CINV,
    O_CCPL,
    O_MODE,
    O_CNW,
    O_CNEXT,
    O_CNT,
    O_CAV,
    O_CKEY,
    O_MT,
    O_MNNT,
    O_MINVT,
) = range(5, 28)
N_HEAD = 28
N_CNT = 4


def make_system(ops, fpar, A, C, mass, finite: bool, max_nfev: int):
    """Pack the grid operators ``ops`` = (xi, M, Mnn, Minv, dxi, xif, area, qw) and the film/body
    parameters into the system tuple (fb, ib, ub) (fresh warm-start and factorisation caches)."""
    xi, M, Mnn, Minv, dxi, xif, area, qw = (np.asarray(a, float) for a in ops)
    n = Mnn.shape[0]
    fpar = np.atleast_2d(np.asarray(fpar, float))
    nf = fpar.shape[0]
    A = np.asarray(A, float).reshape(nf, -1)
    nb = A.shape[1]
    C = np.asarray(C, float).reshape(nb, nf)
    mass = np.asarray(mass, float).reshape(nb)
    K = CACHE_SLOTS
    fparts = [xi, M, Mnn, Minv, dxi, xif, area, qw, fpar, A, C, mass, np.zeros(nf * K * n * n), np.zeros(nf * K * n)]
    # the operators also transposed: a product M x is then swept column by column over
    # contiguous memory, which vectorises and sums each entry in the same order as a row dot product
    tparts = [M.T.copy(), Mnn.T.copy(), Minv.T.copy()]
    iparts = [np.ones(nf, np.int64), np.full(nf * K, -1, np.int64), np.zeros(nf, np.int64), np.zeros(N_CNT, np.int64)]
    head = np.zeros(N_HEAD, np.int64)
    head[:5] = (n, nf, nb, 1 if finite else 0, int(max_nfev))
    off = 0
    for k, a in enumerate(fparts):
        head[O_XI + k] = off
        off += a.size
    for k, a in enumerate(tparts):
        head[O_MT + k] = off
        off += a.size
    fb = np.concatenate([a.ravel() for a in fparts + tparts])
    off = N_HEAD
    for k, a in enumerate(iparts):
        head[O_MODE + k] = off
        off += a.size
    ib = np.concatenate([head] + iparts)
    head = ib  # offsets now live in ib
    ib[O_CAV] = 0
    ib[O_CKEY] = nf * n
    ub = np.zeros(nf * n + nf * K * n, np.uint8)
    return (fb, ib, ub)


def counters(S):
    """(nfev, complementarity failure flag, non-finite flag, spare) of a system (numpy view)."""
    return S[1][S[1][O_CNT] : S[1][O_CNT] + N_CNT]


def modes(S):
    """Film modes (1 resolved, 0 rigid zone), writable numpy view."""
    return S[1][S[1][O_MODE] : S[1][O_MODE] + S[1][I_NF]]


def cavitation_sets(S):
    """Warm-start cavitation sets (nf, n), writable numpy view."""
    n, nf = S[1][I_N], S[1][I_NF]
    return S[2][: nf * n].reshape(nf, n)


@njit(cache=True)
def sys_ipar(S):
    return S[1]


# The accessors pass their slot as np.int64(O_...), bools and counts elsewhere are passed as
# np.bool_(...) / np.int64(...): numba types a literal argument (a module constant, True, 0) by
# its value and compiles one specialisation of the callee per value, which costs compile time only.


@njit(cache=True)
def _fv(S, k, size):
    o = S[1][k]
    return S[0][o : o + size]


@njit(cache=True)
def sys_xi(S):
    return _fv(S, np.int64(O_XI), S[1][I_N] + 1)


@njit(cache=True)
def sys_M(S):
    n = S[1][I_N]
    return _fv(S, np.int64(O_M), (n + 1) * n).reshape((n + 1, n))


@njit(cache=True)
def sys_Mnn(S):
    n = S[1][I_N]
    return _fv(S, np.int64(O_MNN), n * n).reshape((n, n))


@njit(cache=True)
def sys_MT(S):
    n = S[1][I_N]
    return _fv(S, np.int64(O_MT), (n + 1) * n).reshape((n, n + 1))


@njit(cache=True)
def sys_MnnT(S):
    n = S[1][I_N]
    return _fv(S, np.int64(O_MNNT), n * n).reshape((n, n))


@njit(cache=True)
def sys_MinvT(S):
    n = S[1][I_N]
    return _fv(S, np.int64(O_MINVT), n * n).reshape((n, n))


@njit(cache=True)
def sys_Minv(S):
    n = S[1][I_N]
    return _fv(S, np.int64(O_MINV), n * n).reshape((n, n))


@njit(cache=True)
def sys_dxi(S):
    return _fv(S, np.int64(O_DXI), S[1][I_N])


@njit(cache=True)
def sys_xif(S):
    return _fv(S, np.int64(O_XIF), S[1][I_N])


@njit(cache=True)
def sys_area(S):
    return _fv(S, np.int64(O_AREA), S[1][I_N])


@njit(cache=True)
def sys_qw(S):
    return _fv(S, np.int64(O_QW), S[1][I_N])


@njit(cache=True)
def sys_fpar(S):
    nf = S[1][I_NF]
    return _fv(S, np.int64(O_FPAR), nf * N_FPAR).reshape((nf, N_FPAR))


@njit(cache=True)
def sys_A(S):
    nf, nb = S[1][I_NF], S[1][I_NB]
    return _fv(S, np.int64(O_A), nf * nb).reshape((nf, nb))


@njit(cache=True)
def sys_C(S):
    nf, nb = S[1][I_NF], S[1][I_NB]
    return _fv(S, np.int64(O_C), nf * nb).reshape((nb, nf))


@njit(cache=True)
def sys_mass(S):
    return _fv(S, np.int64(O_MASS), S[1][I_NB])


@njit(cache=True)
def sys_cinv(S):
    n, nf = S[1][I_N], S[1][I_NF]
    return _fv(S, np.int64(O_CINV), nf * CACHE_SLOTS * n * n).reshape((nf, CACHE_SLOTS, n, n))


@njit(cache=True)
def sys_ccpl(S):
    n, nf = S[1][I_N], S[1][I_NF]
    return _fv(S, np.int64(O_CCPL), nf * CACHE_SLOTS * n).reshape((nf, CACHE_SLOTS, n))


@njit(cache=True)
def _iv(S, k, size):
    o = S[1][k]
    return S[1][o : o + size]


@njit(cache=True)
def sys_mode(S):
    return _iv(S, np.int64(O_MODE), S[1][I_NF])


@njit(cache=True)
def sys_cnw(S):
    nf = S[1][I_NF]
    return _iv(S, np.int64(O_CNW), nf * CACHE_SLOTS).reshape((nf, CACHE_SLOTS))


@njit(cache=True)
def sys_cnext(S):
    return _iv(S, np.int64(O_CNEXT), S[1][I_NF])


@njit(cache=True)
def sys_cnt(S):
    return _iv(S, np.int64(O_CNT), np.int64(N_CNT))


@njit(cache=True)
def sys_cav(S):
    n, nf = S[1][I_N], S[1][I_NF]
    o = S[1][O_CAV]
    return S[2][o : o + nf * n].reshape((nf, n))


@njit(cache=True)
def sys_ckey(S):
    n, nf = S[1][I_N], S[1][I_NF]
    o = S[1][O_CKEY]
    return S[2][o : o + nf * CACHE_SLOTS * n].reshape((nf, CACHE_SLOTS, n))

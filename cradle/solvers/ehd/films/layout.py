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
#: the header also holds each view's shape: slot k's dimensions are ib[shape_at(k) + 0 .. 3]
_MAX_DIMS = 4
N_HEADER = N_HEAD + _MAX_DIMS * (N_HEAD - O_XI)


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
    floats = {
        O_XI: xi,
        O_M: M,
        O_MNN: Mnn,
        O_MINV: Minv,
        O_DXI: dxi,
        O_XIF: xif,
        O_AREA: area,
        O_QW: qw,
        O_FPAR: fpar,
        O_A: A,
        O_C: C,
        O_MASS: mass,
        O_CINV: np.zeros((nf, K, n, n)),
        O_CCPL: np.zeros((nf, K, n)),
        # the operators also transposed: a product M x is then swept column by column over
        # contiguous memory, which vectorises and sums each entry in the same order as a row dot product
        O_MT: M.T.copy(),
        O_MNNT: Mnn.T.copy(),
        O_MINVT: Minv.T.copy(),
    }
    ints = {
        O_MODE: np.ones(nf, np.int64),
        O_CNW: np.full((nf, K), -1, np.int64),
        O_CNEXT: np.zeros(nf, np.int64),
        O_CNT: np.zeros(N_CNT, np.int64),
    }
    bytes_ = {O_CAV: np.zeros((nf, n), np.uint8), O_CKEY: np.zeros((nf, K, n), np.uint8)}
    head = np.zeros(N_HEADER, np.int64)
    head[:5] = (n, nf, nb, 1 if finite else 0, int(max_nfev))
    parts = []
    for buffer, first in ((floats, 0), (ints, N_HEADER), (bytes_, 0)):
        off = first
        for k, a in buffer.items():
            head[k] = off
            off += a.size
            at = shape_at(k)
            head[at : at + a.ndim] = a.shape
        parts.append(np.concatenate([a.ravel() for a in buffer.values()]))
    fb, ints_flat, ub = parts
    return (fb, np.concatenate([head, ints_flat]), ub)


def shape_at(k):
    """Where in the int header the dimensions of the view in slot ``k`` start."""
    return N_HEAD + _MAX_DIMS * (k - O_XI)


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


# The compiled views of the buffers, one function per buffer and number of dimensions (every
# function compiled separately costs its own front end, optimisation and machine code): the
# slot (an O_* constant) picks the view, whose offset and shape the header holds. Pass the slot
# as np.int64(O_...), as bools and counts elsewhere as np.bool_(...) / np.int64(...): numba
# types a literal argument (a module constant, True, 0) by its value and compiles one
# specialisation of the callee per value, which costs compile time only.


@njit(cache=True, no_cfunc_wrapper=True)
def vec_f(S, k):
    """The 1-D float view in slot ``k``."""
    ib = S[1]
    o, d = ib[k], ib[N_HEAD + _MAX_DIMS * (k - O_XI)]
    return S[0][o : o + d]


@njit(cache=True, no_cfunc_wrapper=True)
def mat_f(S, k):
    """The 2-D float view in slot ``k``."""
    ib = S[1]
    o, at = ib[k], N_HEAD + _MAX_DIMS * (k - O_XI)
    d0, d1 = ib[at], ib[at + 1]
    return S[0][o : o + d0 * d1].reshape((d0, d1))


@njit(cache=True, no_cfunc_wrapper=True)
def arr3_f(S, k):
    """The 3-D float view in slot ``k``."""
    ib = S[1]
    o, at = ib[k], N_HEAD + _MAX_DIMS * (k - O_XI)
    d0, d1, d2 = ib[at], ib[at + 1], ib[at + 2]
    return S[0][o : o + d0 * d1 * d2].reshape((d0, d1, d2))


@njit(cache=True, no_cfunc_wrapper=True)
def arr4_f(S, k):
    """The 4-D float view in slot ``k``."""
    ib = S[1]
    o, at = ib[k], N_HEAD + _MAX_DIMS * (k - O_XI)
    d0, d1, d2, d3 = ib[at], ib[at + 1], ib[at + 2], ib[at + 3]
    return S[0][o : o + d0 * d1 * d2 * d3].reshape((d0, d1, d2, d3))


@njit(cache=True, no_cfunc_wrapper=True)
def vec_i(S, k):
    """The 1-D int view in slot ``k`` (mutable state: modes, cache cursors, counters)."""
    ib = S[1]
    o, d = ib[k], ib[N_HEAD + _MAX_DIMS * (k - O_XI)]
    return ib[o : o + d]


@njit(cache=True, no_cfunc_wrapper=True)
def mat_i(S, k):
    """The 2-D int view in slot ``k``."""
    ib = S[1]
    o, at = ib[k], N_HEAD + _MAX_DIMS * (k - O_XI)
    d0, d1 = ib[at], ib[at + 1]
    return ib[o : o + d0 * d1].reshape((d0, d1))


@njit(cache=True, no_cfunc_wrapper=True)
def mat_u8(S, k):
    """The 2-D uint8 view in slot ``k`` (cavitation sets)."""
    ib = S[1]
    o, at = ib[k], N_HEAD + _MAX_DIMS * (k - O_XI)
    d0, d1 = ib[at], ib[at + 1]
    return S[2][o : o + d0 * d1].reshape((d0, d1))


@njit(cache=True, no_cfunc_wrapper=True)
def arr3_u8(S, k):
    """The 3-D uint8 view in slot ``k`` (cache keys)."""
    ib = S[1]
    o, at = ib[k], N_HEAD + _MAX_DIMS * (k - O_XI)
    d0, d1, d2 = ib[at], ib[at + 1], ib[at + 2]
    return S[2][o : o + d0 * d1 * d2].reshape((d0, d1, d2))
